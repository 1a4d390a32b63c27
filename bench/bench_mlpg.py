"""MLPG time: hmmotion.mlpg against nnmnkwii.paramgen.mlpg in the same process (issue 3).

Both solve the same problems (random means and variances of [x, x', x''] per frame, windows [1],
[-0.5, 0, 0.5], [1, -2, 1]) for T = 100, 1000, 10000 frames and static dimension 2 and 7. hmmotion is given
nnmnkwii's boundary convention (dynamic-feature variances infinite at the first and last frame) so the two
answers can be compared; the table shows their largest difference. Each time is the median over repeats of
the mean time per call, measured with enough calls per repeat to last >= 0.2 s.

    python bench/bench_mlpg.py [--out bench/results/mlpg.md] [--repeats 7]
"""
from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

import hmmotion
from hmmotion import trajectory
from nnmnkwii.paramgen import mlpg as nnmnkwii_mlpg
import nnmnkwii

WINDOWS = trajectory.STANDARD_WINDOWS
NN_WINDOWS = [(0, 0, np.array([1.0])), (1, 1, np.array([-0.5, 0.0, 0.5])), (1, 1, np.array([1.0, -2.0, 1.0]))]


def per_call(fn, repeats: int, min_time: float = 0.2) -> float:
    """Median over `repeats` of the mean seconds per call (calls per repeat chosen to last >= min_time)."""
    fn()  # warm up
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-7)
    n = max(1, int(min_time / one))
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        times.append((time.perf_counter() - t0) / n)
    return float(np.median(times))


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "mlpg.md"))
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    rng = np.random.default_rng(args.seed)
    cases = [(T, D) for D in (2, 7) for T in (100, 1000, 10000)]
    rows = []
    ws = trajectory.MlpgWorkspace()
    for T, D in tqdm(cases, desc="MLPG cases"):
        means = rng.normal(size=(T, 3 * D))
        var = rng.uniform(0.1, 2.0, size=(T, 3 * D))
        var_edge = var.copy()
        var_edge[[0, -1], D:] = np.inf  # nnmnkwii's boundary convention
        ours = hmmotion.mlpg(means, var_edge, WINDOWS, workspace=ws)
        theirs = nnmnkwii_mlpg(means, var, NN_WINDOWS)
        diff = float(np.abs(ours - theirs).max())
        t_ours = per_call(lambda: hmmotion.mlpg(means, var_edge, WINDOWS, workspace=ws), args.repeats)
        full_prec = np.eye(3 * D)[None] / var_edge[:, None, :]  # (T, 3D, 3D) diagonal precisions
        full_diff = float(np.abs(hmmotion.mlpg(means, precisions=full_prec, windows=WINDOWS) - ours).max())
        assert full_diff < 1e-8, full_diff
        t_full = per_call(lambda: hmmotion.mlpg(means, precisions=full_prec, windows=WINDOWS, workspace=ws),
                          max(3, args.repeats // 2))
        t_theirs = per_call(lambda: nnmnkwii_mlpg(means, var, NN_WINDOWS), args.repeats)
        rows.append((T, D, t_ours, t_theirs, t_theirs / t_ours, diff, t_full))

    lines = [
        "# MLPG: hmmotion against nnmnkwii",
        "",
        f"`python bench/bench_mlpg.py` — {cpu_name()}, Python {platform.python_version()}, numpy {np.__version__}, "
        f"nnmnkwii {nnmnkwii.__version__}, hmmotion {hmmotion.__version__}. Same process, same inputs; median of "
        f"{args.repeats} repeats of the mean time per call (each repeat >= 0.2 s). Windows [1], [-0.5, 0, 0.5], "
        "[1, -2, 1]; random means, variances U(0.1, 2). hmmotion uses nnmnkwii's boundary convention (no "
        "dynamic features at the first and last frame) so that the answers agree (last column but one).",
        "",
        "| T | static dim | hmmotion diag (ms) | nnmnkwii (ms) | speed-up | max abs diff | hmmotion full-cov (ms) |",
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for T, D, a, b, s, diff, f in rows:
        lines.append(f"| {T} | {D} | {a * 1e3:.3f} | {b * 1e3:.3f} | {s:.1f}x | {diff:.1e} | {f * 1e3:.3f} |")
    lines += [
        "",
        f"Target (issue 3): at least 5x faster at every size. Slowest speed-up here: {min(r[4] for r in rows):.1f}x.",
        "The full-covariance column solves the joint (T D) system with (3 D) x (3 D) per-frame precisions "
        "(here diagonal ones, so the answer is the same); nnmnkwii has no full-covariance MLPG.",
        "",
    ]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
