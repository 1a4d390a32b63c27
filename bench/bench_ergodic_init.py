"""Initialising ergodic HMMs on real periodic gesture data (issue 20): hmmotion's inits against hmmlearn's best.

Data: seglearn's watch dataset (hmmotion.datasets.watch): 7 shoulder exercises x 20 recordings of a wrist IMU
(3-axis accelerometer and gyroscope, 50 Hz), moving-averaged and downsampled to 10 Hz (every 5th frame), each
channel standardised with the training folds' statistics. The exercises repeat a movement several times per
recording, so a model of one exercise is ergodic (the cycle returns to its first states).

Protocol: 5-fold stratified cross-validation (fold f tests recordings 4f..4f+3 of every exercise, in file
order); one ergodic diagonal-covariance GaussianHMM of K states per exercise, trained on the other 16
recordings of it; a test recording goes to the exercise whose model gives it the largest log-likelihood.
Every method runs the same folds, K and iteration budget in this process:

- hmmotion init="htk": uniform segmentation + Viterbi re-segmentation (its old default for every topology);
- hmmotion init="random": random frames as means;
- hmmotion init="kmeans": k-means++ and Lloyd's iterations (hmmotion._kmeans), n_init 1 and 5;
- hmmlearn best: its default GaussianHMM initialisation (scikit-learn's k-means for the means, init_params
  "stmc") with 5 restarts (random_state 0..4), the restart with the largest training log-likelihood kept: the
  restarts with k-means initialisation the issue names as hmmlearn's recipe for ergodic models;
- hmmlearn naive: the same, one run (random_state 0).

    python bench/bench_ergodic_init.py                      # K = 6, writes bench/results/ergodic_init.md
    python bench/bench_ergodic_init.py --states 4 8 --out /tmp/e.md
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
import warnings
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import hmmotion  # noqa: E402
from hmmotion.datasets.watch import load_watch  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from _common import cpu_name, write_markdown  # noqa: E402

N_FOLDS = 5
N_ITER = 30
TOL = 1e-2
RESTARTS = 5


def folds(y: np.ndarray):
    """(train indices, test indices) of 5-fold stratified CV in file order: fold f tests the f-th fifth of
    every class's recordings."""
    per = {c: np.flatnonzero(y == c) for c in np.unique(y)}
    for f in range(N_FOLDS):
        test = np.concatenate([idx[f * len(idx) // N_FOLDS : (f + 1) * len(idx) // N_FOLDS] for idx in per.values()])
        train = np.setdiff1d(np.arange(len(y)), test)
        yield train, test


def hmmotion_fit(seqs, K, init, n_init, seed):
    return hmmotion.GaussianHMM(
        K,
        topology="ergodic",
        covariance_type="diag",
        n_iter=N_ITER,
        tol=TOL,
        init=init,
        n_init=n_init,
        random_state=seed,
    ).fit(seqs)


def hmmlearn_fit(seqs, K, restarts, seed):
    from hmmlearn import hmm as hl

    X, lengths = np.concatenate(seqs), [len(s) for s in seqs]
    best, best_ll = None, -np.inf
    for r in range(restarts):
        m = hl.GaussianHMM(K, covariance_type="diag", n_iter=N_ITER, tol=TOL, random_state=seed + r)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # hmmlearn's "model is not converging" chatter
            m.fit(X, lengths)
        ll = m.score(X, lengths)
        if np.isfinite(ll) and ll > best_ll:
            best, best_ll = m, ll
    return best


METHODS = {
    "hmmotion htk": lambda s, K, seed: hmmotion_fit(s, K, "htk", 1, seed),
    "hmmotion random (5 runs)": lambda s, K, seed: hmmotion_fit(s, K, "random", RESTARTS, seed),
    "hmmotion kmeans": lambda s, K, seed: hmmotion_fit(s, K, "kmeans", 1, seed),
    "hmmotion kmeans (5 runs)": lambda s, K, seed: hmmotion_fit(s, K, "kmeans", RESTARTS, seed),
    "hmmlearn best (k-means, 5 restarts)": lambda s, K, seed: hmmlearn_fit(s, K, RESTARTS, seed),
    "hmmlearn naive (k-means, 1 run)": lambda s, K, seed: hmmlearn_fit(s, K, 1, seed),
}


def score(model, x) -> float:
    try:
        return float(model.score(x))
    except Exception:  # noqa: BLE001 - a failed model scores -inf (counted as a failure below)
        return -np.inf


def run(K: int, data, methods):
    y = data.y
    classes = np.unique(y)
    out = {m: {"right": 0, "total": 0, "fit_s": 0.0, "failed": 0} for m in methods}
    for f, (train, test) in enumerate(folds(y)):
        X_all = np.concatenate([data.X[i] for i in train])
        mu, sd = X_all.mean(axis=0), X_all.std(axis=0)
        z = [(x - mu) / sd for x in data.X]
        for name in methods:
            models = {}
            t0 = time.process_time()
            for c in classes:
                seqs = [z[i] for i in train if y[i] == c]
                try:
                    models[c] = METHODS[name](seqs, K, 1000 * f + int(c))
                except Exception:  # noqa: BLE001 - a failed fit is counted, never hidden
                    models[c] = None
                    out[name]["failed"] += 1
            out[name]["fit_s"] += time.process_time() - t0
            for i in test:
                lls = [score(models[c], z[i]) if models[c] is not None else -np.inf for c in classes]
                out[name]["right"] += int(classes[int(np.argmax(lls))] == y[i])
                out[name]["total"] += 1
        print(f"K={K} fold {f + 1}/{N_FOLDS}: " + ", ".join(f"{m} {out[m]['right']}" for m in methods), flush=True)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, nargs="+", default=[6], help="K of every model")
    ap.add_argument("--downsample", type=int, default=5, help="keep every n-th frame (50 Hz / 5 = 10 Hz)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "ergodic_init.md"))
    args = ap.parse_args(argv)
    import hmmlearn

    data = load_watch(args.downsample)
    rows = []
    for K in args.states:
        res = run(K, data, list(METHODS))
        for m, r in res.items():
            rows.append(
                [
                    str(K),
                    m,
                    f"{r['right']}/{r['total']} = {100.0 * r['right'] / r['total']:.1f}%",
                    str(r["failed"]),
                    f"{r['fit_s']:.1f}",
                ]
            )
    frames = sum(len(x) for x in data.X)
    text = write_markdown(
        Path(args.out),
        "Ergodic HMM initialisation on real wrist-IMU gestures (seglearn's watch dataset)",
        f"{len(data.X)} recordings of {len(data.labels)} shoulder exercises ({', '.join(data.labels)}), 6 IMU "
        f"channels at {50 / args.downsample:g} Hz ({frames} frames), {N_FOLDS}-fold stratified CV, one ergodic "
        f"diagonal GaussianHMM per exercise, {N_ITER} EM iterations at most (tol {TOL}). Every method in the "
        f"same run and process (see the script's docstring for each recipe).",
        ["K", "method", "CV accuracy", "failed fits", "training CPU time (s)"],
        rows,
        f"Machine: {cpu_name()}, Python {platform.python_version()}, hmmotion {hmmotion.__version__}, "
        f"hmmlearn {hmmlearn.__version__}, numpy {np.__version__}. Command: `python bench/bench_ergodic_init.py "
        f"{' '.join(argv if argv is not None else sys.argv[1:])}`.",
    )
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
