"""Particle-controller benchmark (seed 001 section 3.2): time per filter step against the number of particles
(100 to 10^4) on one and two threads, next to one RNEA (the floor: eq. 4 needs one per particle) measured in the
same run by the same program (cpp/demos/control_bench.cpp, built as hmmotion_control_bench). Each figure is the
median of 9 batches; the machine is shared, so the ratios (measured together) are the figures to read.

    python bench/bench_control.py [--cpp build/release/hmmotion_control_bench] [--model hmm.json] [--out bench/results/control.md]
"""
from __future__ import annotations

import argparse
import datetime
import glob
import os
import platform
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _common import cpu_name, write_markdown  # noqa: E402


def find_cpp(explicit):
    if explicit:
        return explicit
    hits = sorted(glob.glob(os.path.join(os.path.dirname(HERE), "build*", "**", "hmmotion_control_bench"),
                            recursive=True), key=os.path.getmtime)
    if not hits:
        sys.exit("hmmotion_control_bench not found: build with HMMOTION_BUILD_DEMOS=ON (tools/test.sh does)")
    return hits[-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cpp")
    ap.add_argument("--model", default="-", help="an HMM file over [angles, torques] (default: synthetic 30 states)")
    ap.add_argument("--out", default=os.path.join(HERE, "results", "control.md"))
    ap.add_argument("--reps", type=int, default=20)
    args = ap.parse_args()
    exe = find_cpp(args.cpp)
    out = subprocess.run([exe, args.model, str(args.reps)], capture_output=True, text=True, check=True).stdout
    rnea = rnea_w = None
    rows = []
    model = ""
    for line in out.splitlines():
        f = line.split()
        if f[0] == "model":
            model = " ".join(f[1:])
        elif f[0] == "rnea_us":
            rnea = float(f[1])
        elif f[0] == "rnea_wrench_us":
            rnea_w = float(f[1])
        elif f[0] == "step":
            n, threads, us, per, r_row = int(f[2]), int(f[4]), float(f[6]), float(f[8]), float(f[10])
            rows.append((n, threads, us, per, r_row))
    table = []
    for n, threads, us, per, r_row in rows:
        # threads share the work: the cost per particle per core is threads x the wall time per particle
        table.append([str(n), str(threads), f"{us:.1f}", f"{per * 1000:.0f}", f"{r_row * 1000:.0f}",
                      f"{per / r_row:.2f}", f"{per * threads / r_row:.2f}", f"{1000.0 / per:.0f}"])
    import hmmotion

    intro = (f"Machine: {cpu_name()}, {os.cpu_count()} cores (shared with other jobs), {platform.platform()}; "
             f"hmmotion {hmmotion.__version__}; {datetime.datetime.utcnow():%Y-%m-%d %H:%M} UTC. Program: `{os.path.relpath(exe)}` "
             f"(`python bench/bench_control.py`). Model: {model}, 7-DOF Panda, desired wrench at panda_hand_tcp.\n\n"
             f"At the start of the run: one RNEA {rnea * 1000:.0f} ns, one RNEA with the wrench (forward kinematics + "
             f"RNEA with f_ext, what eq. 4 calls) {rnea_w * 1000:.0f} ns; each row's ratio uses a plain RNEA timed "
             f"just before and after it (median of 5 batches each). A particle costs: state draw, 7 normals, the angle "
             f"Cholesky product, eq. 3, eq. 4 (RNEA with the wrench), a 14-dimensional full-covariance log density; "
             f"the step adds log-sum-exp, eqs. 8-9 and systematic resampling. Paper: 200 particles in 100 ms on 8 "
             f"processes. Target: >= 1000 particles per 1 ms on one core, within 2x of one RNEA per particle.")
    header = ["particles", "threads", "step (us)", "wall per particle (ns)", "RNEA beside it (ns)",
              "wall per particle / RNEA", "core time per particle / RNEA", "particles per ms"]
    from pathlib import Path

    text = write_markdown(Path(args.out), "Particle controller: filter step cost", intro, header, table,
                          align=["---:"] * len(header))
    print(text)


if __name__ == "__main__":
    main()
