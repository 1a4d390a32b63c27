"""Compare the speed of two hmmotion builds on the HMM calls, interleaved (A, B, A, B, ...) on a shared machine.

Each build is named by the python of its virtual environment. One round runs this script's worker (``--worker``)
once under each python, alternately; the worker times the LASA-sized HMM calls of issue 14 in-process (CPU time,
time.process_time, one thread) and prints them as JSON. The report gives, per call, the median over rounds for
each build and the ratio B / A, and checks that both builds return the same log-likelihoods (to 1e-9) and the
same classifier accuracy.

Calls (18-state left-to-right, features [x, y, vx, vy, ax, ay] of LASA GShape, 7 demos x 100 frames; diag and
full): ``posteriors`` (forward-backward, one demo), ``score`` (forward only), ``score_many`` (7 demos),
``fit`` (20 EM iterations), ``HMMClassifier.fit`` (6 shapes x 7 demos, 20 iterations) and its accuracy.

    python bench/compare_builds.py A_PYTHON B_PYTHON [--rounds 3] [--out bench/results/compare_builds.md]
        [--bench-hmm A_REPO B_REPO]

With ``--bench-hmm``, each round also runs ``bench/bench_hmm.py --quick`` of each repository (A_REPO with
A_PYTHON, B_REPO with B_PYTHON, output to a temporary file) and compares hmmotion's rows: section A's ms per
EM iteration and section B's whole-run CPU seconds and accuracy.

With ``--cpp A_REPO B_REPO``, each round also runs the C++ bench binaries of each repository's ``build/release``
(A, B alternately): ``hmmotion_mlpg_bench`` (bench_mlpg.py's solver cases; its own per-call medians),
``hmmotion_control_bench - 1`` (bench_control.py's particle steps, fixed work), ``hmmotion_ik_bench 500 0``
(bench_ik.py's protocol with an iteration cap instead of the clock: fixed work) and ``profile_loo`` (bench_hmm.py
section B's leave-one-out run in C++, compiled from each repository's ``bench/profile_loo.cpp`` against its own
libraries; fixed work), each timed by the child's CPU time (user + system, from wait4), and compares the numbers the
binaries print (the results must be identical; their times are wall-clock medians).

With ``--callgrind A_REPO B_REPO``, the same binaries with small fixed inputs run once per build under
``valgrind --tool=callgrind`` and the report gives their instruction counts (Ir, the whole process): independent
of the machine's load, so a B / A above 1.03 is a real 3% regression on this code path, whatever the load
(``--runs`` picks some of mlpg, control, ik, loo: control takes about 7 minutes per build under callgrind; ik counts
inside ``hmmotion::ik::solve`` only, as the binary also runs KDL when the build found it). With ``--callgrind-py
A_PYTHON B_PYTHON``, the instructions per call of ``score``, ``posteriors`` and ``score_many`` through the bindings
(2000 calls minus none, under callgrind, PYTHONHASHSEED=0 so the interpreter's own work repeats exactly).

e.g. ``python bench/compare_builds.py /work/main/.venv/bin/python .venv/bin/python`` from the repository root;
``python bench/compare_builds.py --callgrind /work/main . --out bench/results/compare_builds_callgrind.md`` (no
pythons needed for the C++-only modes).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shlex
import struct
import subprocess
import tempfile
import time
from pathlib import Path

SHAPES = ["GShape", "Angle", "Sshape", "CShape", "WShape", "Leaf_1"]
K = 18


def _best_per_call(fn, n_calls: int, n_best: int = 5) -> float:
    """Best over n_best batches of the CPU seconds per call of fn (n_calls calls per batch)."""
    best = float("inf")
    for _ in range(n_best):
        t0 = time.process_time()
        for _ in range(n_calls):
            fn()
        best = min(best, (time.process_time() - t0) / n_calls)
    return best


def worker() -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    import numpy as np

    import hmmotion
    from hmmotion.datasets import lasa_features, load_lasa

    shapes = load_lasa(SHAPES)
    feats = {s: lasa_features(shapes[s], 100) for s in SHAPES}
    demos = feats["GShape"]
    out: dict = {"version": hmmotion.__version__}
    for cov in ("diag", "full"):
        hmm = hmmotion.GaussianHMM(n_states=K, covariance_type=cov, n_iter=20, tol=-np.inf).fit(demos)
        x = demos[0]
        out[f"posteriors {cov} (us)"] = 1e6 * _best_per_call(lambda: hmm.posteriors(x), 1000)
        out[f"score {cov} (us)"] = 1e6 * _best_per_call(lambda: hmm.score(x), 1000)
        out[f"score_many 7 {cov} (us)"] = 1e6 * _best_per_call(lambda: hmm.score_many(demos), 300)
        fitter = hmmotion.GaussianHMM(n_states=K, covariance_type=cov, n_iter=20, tol=-np.inf)
        out[f"fit 20 iter {cov} (ms)"] = 1e3 * _best_per_call(lambda: fitter.fit(demos), 10, 3)
        X = [d for s in SHAPES for d in feats[s]]
        y = [s for s in SHAPES for _ in feats[s]]
        clf = hmmotion.HMMClassifier(n_states=K, covariance_type=cov, n_iter=20, tol=-np.inf)
        out[f"HMMClassifier.fit {cov} (ms)"] = 1e3 * _best_per_call(lambda: clf.fit(X, y), 3, 3)
        # results, not times: compared between the builds
        out[f"_loglik {cov}"] = [float(hmm.score(d)) for d in demos] + [float(fitter.score(demos[1]))]
        out[f"_posteriors {cov}"] = float(hmm.posteriors(x)[0])
        out[f"_accuracy {cov}"] = float(clf.score(X, y))
    print(json.dumps(out))


def call_worker(call: str, cov: str, n: int) -> None:
    """n calls of one GaussianHMM method on one LASA demo (for --callgrind-py: the instructions of n calls minus
    those of 0 calls are the calls' own)."""
    import numpy as np

    import hmmotion
    from hmmotion.datasets import lasa_features, load_lasa

    demos = lasa_features(load_lasa(["GShape"])["GShape"], 100)
    hmm = hmmotion.GaussianHMM(n_states=K, covariance_type=cov, n_iter=5, tol=-np.inf).fit(demos)
    fn = getattr(hmm, call)
    for _ in range(n):
        fn(demos[0] if call != "score_many" else demos)


def run_callgrind_py(pythons: dict, n: int, progress) -> list[str]:
    lines = [
        f"A: {pythons['A']}, B: {pythons['B']}; instructions (Ir, valgrind --tool=callgrind) per call of GaussianHMM "
        f"methods through the bindings: (Ir of {n} calls - Ir of 0 calls) / {n}, 18 states, LASA GShape, 100 frames\n",
        "| call | A Ir per call | B Ir per call | B / A |",
        "|---|---|---|---|",
    ]
    from concurrent.futures import ThreadPoolExecutor

    script = str(Path(__file__).resolve())
    env = dict(os.environ, PYTHONHASHSEED="0", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    jobs = [(side, call, cov, m) for cov in ("diag", "full") for side in pythons for call, m in [("score", 0)]]
    jobs += [
        (side, call, cov, n)
        for cov in ("diag", "full")
        for side in pythons
        for call in ("score", "posteriors", "score_many")
    ]
    # two runs at once (valgrind runs one thread: the counts do not depend on what else runs)
    with ThreadPoolExecutor(2) as pool:
        irs = list(
            progress(
                pool.map(
                    lambda j: callgrind_ir([pythons[j[0]], script, "--call-worker", j[1], j[2], str(j[3])], env=env),
                    jobs,
                ),
                len(jobs),
            )
        )
    got = {j: ir for j, ir in zip(jobs, irs)}
    for cov in ("diag", "full"):
        for call in ("score", "posteriors", "score_many"):
            per = {side: (got[(side, call, cov, n)] - got[(side, "score", cov, 0)]) / n for side in pythons}
            lines.append(f"| {call} {cov} | {per['A']:,.0f} | {per['B']:,.0f} | {per['B'] / per['A']:.4f} |")
    return lines


def run_worker(python: str) -> dict:
    r = subprocess.run(
        [python, str(Path(__file__).resolve()), "--worker"], capture_output=True, text=True, check=True, cwd="/tmp"
    )
    return json.loads(r.stdout.strip().splitlines()[-1])


def run_bench_hmm(python: str, repo: str) -> dict:
    """hmmotion's numbers from one bench/bench_hmm.py --quick run of `repo` under `python`."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "hmm.md"
        subprocess.run(
            [python, "bench/bench_hmm.py", "--quick", "--out", str(out)], cwd=repo, capture_output=True, check=True
        )
        text = out.read_text()
    res: dict = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and cells[0].startswith("7 x"):  # demos | covariance | hmmotion ms/iter | ...
            res[f"bench_hmm A {cells[0]} {cells[1]} (ms/iter)"] = float(cells[2])
        if len(cells) == 6 and cells[0] == "hmmotion":  # method | cov | accuracy | failed | CPU s | wall s
            res[f"bench_hmm B LOO {cells[1]} CPU (s)"] = float(cells[4])
            res[f"_bench_hmm accuracy {cells[1]}"] = cells[2]
    return res


# ---- the C++ bench binaries (--cpp, --callgrind) ----

# small fixed inputs of each binary: (name, arguments) for the CPU-time rounds and for callgrind
CPP_RUNS = {
    "mlpg": ["hmmotion_mlpg_bench", "0.2"],
    "control": ["hmmotion_control_bench", "-", "1"],
    "ik": ["hmmotion_ik_bench", "500", "0", "1"],
}
CALLGRIND_RUNS = {
    "mlpg": ["hmmotion_mlpg_bench", "0"],
    "control": ["hmmotion_control_bench", "-", "1"],
    "ik": ["hmmotion_ik_bench", "2000", "0", "1"],
}
# instructions counted inside these functions only (callgrind --toggle-collect): hmmotion_ik_bench also runs KDL's
# solver when the build found liborocos-kdl, which two builds of the same code need not agree on
CALLGRIND_COLLECT = {"ik": "hmmotion::ik::solve*"}


def build_profile_loo(repo: Path, out_dir: Path) -> Path:
    """Compile repo's bench/profile_loo.cpp against repo's build/release (into out_dir, never into repo)."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from profile_loo import ninja_flags

    build = repo / "build" / "release"
    cflags, libs = ninja_flags(build)
    exe = out_dir / "profile_loo"
    cmd = f"c++ {cflags} {repo / 'bench' / 'profile_loo.cpp'} -o {exe} {libs}"
    subprocess.run(shlex.split(cmd), check=True, cwd=build)
    return exe


def write_loo_data(path: Path, n_shapes: int) -> None:
    """The LASA features of bench_hmm.py section B (100 frames per demo) of the first n_shapes shapes."""
    import numpy as np

    from hmmotion.datasets import lasa_features, lasa_shape_names, load_lasa

    names = list(lasa_shape_names())[:n_shapes]
    data = load_lasa(names)
    feats = [lasa_features(data[n], n_frames=100) for n in names]
    with open(path, "wb") as f:
        f.write(struct.pack("4i", len(names), len(feats[0]), 100, feats[0][0].shape[1]))
        for demos in feats:
            for x in demos:
                f.write(np.ascontiguousarray(x, dtype=np.float64).tobytes())


def _run_timed(cmd: list[str]) -> tuple[str, float]:
    """(stdout, CPU seconds user + system of the child) of one run."""
    with tempfile.TemporaryFile("w+") as out:
        p = subprocess.Popen(cmd, stdout=out, stderr=subprocess.DEVNULL, cwd="/tmp")
        _, status, ru = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        if p.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode})")
        out.seek(0)
        return out.read(), ru.ru_utime + ru.ru_stime


def parse_cpp(name: str, text: str) -> dict:
    """The numbers a bench binary printed: times (compared as ratios) and results (prefixed '_', must be equal)."""
    res: dict = {}
    for line in text.splitlines():
        f = line.split()
        if name == "mlpg" and len(f) == 3:
            res[f"mlpg T={f[0]} D={f[1]} (us, wall)"] = float(f[2])
        elif name == "control" and f[:1] == ["step"]:
            kv = dict(zip(f[1::2], f[2::2]))
            res[f"control {kv['dynamics']} {kv['particles']} particles {kv['threads']} thr (us, wall)"] = float(
                kv["us"]
            )
        elif name == "ik" and len(f) == 8:
            res[f"ik {f[0]} {f[1]} median (us, wall)"] = float(f[4])
            res[f"_ik {f[0]} {f[1]} solved %"] = f[3]
        elif name.startswith("loo") and "total" in line:
            res[f"{name} total (s, thread CPU)"] = float(re.search(r"total ([0-9.]+)", line).group(1))
            res[f"_{name} checksum"] = re.search(r"checksum ([-0-9.e+]+)", line).group(1)
    return res


def run_cpp(repo: Path, loo: Path, data: Path) -> dict:
    """One round of the C++ benches of one build: child CPU seconds of each, and the numbers each printed."""
    build = repo / "build" / "release"
    res: dict = {}
    for name, cmd in CPP_RUNS.items():
        text, cpu = _run_timed([str(build / cmd[0]), *cmd[1:]])
        res[f"{name} process (s CPU)"] = cpu
        res.update(parse_cpp(name, text))
    for cov in ("diag", "full"):
        text, cpu = _run_timed([str(loo), str(data), cov, "5"])
        res[f"loo {cov} process (s CPU)"] = cpu
        res.update(parse_cpp(f"loo {cov}", text))
    return res


def callgrind_ir(cmd: list[str], collect: str | None = None, env: dict | None = None) -> int:
    """Instructions executed (Ir) by one run of cmd under callgrind (inside `collect` only, when given)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cg.out"
        only = [f"--toggle-collect={collect}"] if collect else []
        subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *only, *cmd],
            check=True,
            cwd="/tmp",
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=env,
        )
        for line in out.read_text().splitlines():
            if line.startswith(("summary:", "totals:")):
                return int(line.split()[1])
    raise SystemExit(f"no instruction count from {cmd}")


def run_callgrind(repos: dict, tmp: Path, progress, only: list[str]) -> list[str]:
    data = tmp / "lasa_loo.bin"
    loo = {}
    if "loo" in only:
        write_loo_data(data, n_shapes=3)
        for side, repo in repos.items():
            d = tmp / side
            d.mkdir()
            loo[side] = build_profile_loo(repo, d)
    cases = [
        (k, lambda side, v=v: [str(repos[side] / "build" / "release" / v[0]), *v[1:]])
        for k, v in CALLGRIND_RUNS.items()
        if k in only
    ]
    if "loo" in only:
        cases += [
            (f"loo {cov}", lambda side, cov=cov: [str(loo[side]), str(data), cov, "1"]) for cov in ("diag", "full")
        ]
    lines = [
        f"A: {repos['A']}, B: {repos['B']}; instructions executed (Ir, whole process, valgrind --tool=callgrind), "
        "one run each (deterministic inputs)\n",
        "| run | command (B) | A Ir | B Ir | B / A |",
        "|---|---|---|---|---|",
    ]
    worst = 0.0
    for name, cmd in progress(cases):
        ir = {side: callgrind_ir(cmd(side), CALLGRIND_COLLECT.get(name)) for side in ("A", "B")}
        ratio = ir["B"] / ir["A"]
        worst = max(worst, ratio)
        shown = "`" + " ".join(Path(c).name if c.startswith("/") else c for c in cmd("B")) + "`"
        if name in CALLGRIND_COLLECT:
            shown += f" (inside `{CALLGRIND_COLLECT[name]}` only)"
        lines.append(f"| {name} | {shown} | {ir['A']:,} | {ir['B']:,} | {ratio:.4f} |")
    if "loo" in only:
        lines.append(
            "\nloo = bench/profile_loo.cpp (bench_hmm.py section B in C++: HTK init, Baum-Welch of every label's model "
            "together, durations, scoring) on the first 3 LASA shapes x 7 demos x 100 frames, 1 repeat."
        )
    lines.append(f"\nLargest B / A: {worst:.4f} ({'within' if worst <= 1.03 else 'ABOVE'} 3%).")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a_python", nargs="?")
    ap.add_argument("b_python", nargs="?")
    ap.add_argument("--rounds", type=int, default=3, help="alternations A, B (at least 3)")
    ap.add_argument("--out", default=None, help="also write the markdown table here")
    ap.add_argument("--bench-hmm", nargs=2, metavar=("A_REPO", "B_REPO"), help="also run bench/bench_hmm.py --quick")
    ap.add_argument("--cpp", nargs=2, metavar=("A_REPO", "B_REPO"), help="also time the C++ bench binaries")
    ap.add_argument(
        "--callgrind", nargs=2, metavar=("A_REPO", "B_REPO"), help="instruction counts of the C++ benches only"
    )
    ap.add_argument(
        "--runs",
        nargs="+",
        default=["mlpg", "control", "ik", "loo"],
        choices=["mlpg", "control", "ik", "loo"],
        help="with --callgrind: which benches (control takes ~7 min per build under callgrind)",
    )
    ap.add_argument(
        "--callgrind-py",
        nargs=2,
        metavar=("A_PYTHON", "B_PYTHON"),
        help="instructions per Python call (score, posteriors, score_many) under callgrind",
    )
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--call-worker", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker()
        return
    if args.call_worker:
        call_worker(args.call_worker[0], args.call_worker[1], int(args.call_worker[2]))
        return
    from tqdm.auto import tqdm

    if args.callgrind_py:
        pys = {"A": os.path.abspath(args.callgrind_py[0]), "B": os.path.abspath(args.callgrind_py[1])}
        text = "\n".join(
            run_callgrind_py(pys, 2000, lambda xs, total: tqdm(xs, total=total, desc="callgrind python (A, B)"))
        )
        print(text)
        if args.out:
            Path(args.out).write_text(text + "\n")
        return
    if args.callgrind:
        with tempfile.TemporaryDirectory() as tmp:
            repos = {"A": Path(args.callgrind[0]).resolve(), "B": Path(args.callgrind[1]).resolve()}
            lines = run_callgrind(repos, Path(tmp), lambda xs: tqdm(xs, desc="callgrind (A, B)"), args.runs)
        text = "\n".join(lines)
        print(text)
        if args.out:
            Path(args.out).write_text(text + "\n")
        return
    if (not args.a_python or not args.b_python) and not args.cpp:
        ap.error("give the two pythons (A: baseline, B: candidate), or --cpp / --callgrind")
    import numpy as np

    # absolute (the workers run in /tmp), not resolved: a venv's python is a symlink to the base interpreter
    args.a_python = os.path.abspath(args.a_python) if args.a_python else None
    args.b_python = os.path.abspath(args.b_python) if args.b_python else None
    tmp_dir = tempfile.TemporaryDirectory()
    if args.cpp:
        cpp_repos = {"A": Path(args.cpp[0]).resolve(), "B": Path(args.cpp[1]).resolve()}
        loo_data = Path(tmp_dir.name) / "lasa_loo.bin"
        write_loo_data(loo_data, n_shapes=6)
        loo_exe = {}
        for side, repo in cpp_repos.items():
            (Path(tmp_dir.name) / side).mkdir()
            loo_exe[side] = build_profile_loo(repo, Path(tmp_dir.name) / side)

    runs: dict = {"A": [], "B": []}
    for _ in tqdm(range(args.rounds), desc="rounds (A, B)"):
        for side, python in (("A", args.a_python), ("B", args.b_python)):
            r = {"version": "?"} if not python else run_worker(python)
            if args.cpp:
                r.update(run_cpp(cpp_repos[side], loo_exe[side], loo_data))
            if args.bench_hmm:
                r.update(run_bench_hmm(python, args.bench_hmm[0 if side == "A" else 1]))
            runs[side].append(r)
    keys = [k for k in runs["A"][0] if not k.startswith("_") and k != "version"]
    lines = [
        f"A: {args.a_python or args.cpp[0]} (hmmotion {runs['A'][0]['version']}), B: {args.b_python or args.cpp[1]} "
        f"(hmmotion {runs['B'][0]['version']}); {args.rounds} alternations, medians of per-call CPU time "
        "(each the best of its batches; the C++ rows: the child's CPU time, or the binary's own wall-clock median)\n",
        "| call | A | B | B / A |",
        "|---|---|---|---|",
    ]
    for k in keys:
        a = float(np.median([r[k] for r in runs["A"]]))
        b = float(np.median([r[k] for r in runs["B"]]))
        lines.append(f"| {k} | {a:.4g} | {b:.4g} | {b / a:.3f} |")
    same = True
    for k in (k for k in runs["A"][0] if k.startswith("_")):
        va, vb = np.atleast_1d(runs["A"][0][k]), np.atleast_1d(runs["B"][0][k])
        exact = "accuracy" in k or va.dtype.kind not in "fc"
        ok = bool(np.all(va == vb)) if exact else np.allclose(va, vb, rtol=1e-9, atol=0)
        same = same and ok
        lines.append(f"\n{k[1:]}: {'identical' if ok else 'DIFFERENT'} (A {va.tolist()}, B {vb.tolist()})")
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    lines.append(f"\nResults identical: {same}. Load average (1, 5, 15 min) at the end: {load}.")
    text = "\n".join(lines)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
