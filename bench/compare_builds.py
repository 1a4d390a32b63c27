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

e.g. ``python bench/compare_builds.py /work/main/.venv/bin/python .venv/bin/python`` from the repository root.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a_python", nargs="?")
    ap.add_argument("b_python", nargs="?")
    ap.add_argument("--rounds", type=int, default=3, help="alternations A, B (at least 3)")
    ap.add_argument("--out", default=None, help="also write the markdown table here")
    ap.add_argument("--bench-hmm", nargs=2, metavar=("A_REPO", "B_REPO"), help="also run bench/bench_hmm.py --quick")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker()
        return
    if not args.a_python or not args.b_python:
        ap.error("give the two pythons (A: baseline, B: candidate)")
    import numpy as np
    from tqdm.auto import tqdm

    runs: dict = {"A": [], "B": []}
    for _ in tqdm(range(args.rounds), desc="rounds (A, B)"):
        for side, python in (("A", args.a_python), ("B", args.b_python)):
            r = run_worker(python)
            if args.bench_hmm:
                r.update(run_bench_hmm(python, args.bench_hmm[0 if side == "A" else 1]))
            runs[side].append(r)
    keys = [k for k in runs["A"][0] if not k.startswith("_") and k != "version"]
    lines = [
        f"A: {args.a_python} (hmmotion {runs['A'][0]['version']}), B: {args.b_python} "
        f"(hmmotion {runs['B'][0]['version']}); {args.rounds} alternations, medians of per-call CPU time "
        "(each the best of its batches)\n",
        "| call | A | B | B / A |",
        "|---|---|---|---|",
    ]
    for k in keys:
        a = float(np.median([r[k] for r in runs["A"]]))
        b = float(np.median([r[k] for r in runs["B"]]))
        lines.append(f"| {k} | {a:.2f} | {b:.2f} | {b / a:.3f} |")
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
