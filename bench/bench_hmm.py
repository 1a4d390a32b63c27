"""Gaussian HMM benchmark against hmmlearn and DTW 1-NN on LASA (issue 2), peers in the same process.

Features [x, y, vx, vy, ax, ay] from the dataset, 18-state left-to-right, exactly 20 EM iterations, one thread
(BLAS limited to one thread for every method).

A. Fit time per EM iteration, diag and full, 7 demos x 100 frames (resampled) and 7 demos x 1000 frames (raw):
   both libraries start from the same parameters (hmmotion's HTK initialisation) and run 20 iterations with
   tolerance -inf; the time of a whole fit() is divided by 20. Median over shapes and repeats.
B. Leave-one-out recognition over all 30 shapes: train on 6 demos of every shape, test the 7th, 7 folds, 210
   tests, diag and full; demos resampled to --frames frames. Each peer runs at its best documented recipe, with
   its naive recipe as a second row labelled "naive":
   - hmmlearn, best: its documented way to keep a left-to-right model (hmmlearn's tutorial, "Fixing
     parameters": parameters set by hand, letters left out of init_params are not initialised): init_params="",
     means and covariances from a uniform segmentation of each training sequence into K parts (covariances
     plus hmmlearn's min_covar on the diagonal, as its own initialisation), startprob on state 0 and a
     bidiagonal transmat (0.5 stay / 0.5 move on) set by hand, params="stmc", its default priors.
   - hmmlearn, naive: the same banded template, but k-means initialisation of means and covariances
     (init_params="mc").
   - DTW 1-NN (dtaidistance, C implementation), best: on the positions [x, y] only; naive: on all six features.
   A fit fails if it raises, or leaves NaN/inf parameters or scores.

Times are CPU time of this process (time.process_time; every method runs on one thread), because the 2-core
machine is shared and wall-clock times swing with its load; section B also gives the wall-clock time.

    python bench/bench_hmm.py [--out bench/results/hmm.md] [--frames 100] [--repeats 3] [--quick]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits
from tqdm.auto import tqdm

sys.path.insert(0, str(Path(__file__).parent))
from _common import cpu_name, write_table  # noqa: E402

import hmmotion  # noqa: E402
from hmmotion.datasets import lasa_features, lasa_shape_names, load_lasa  # noqa: E402
from hmmotion.experiments._peers import left_to_right_template, uniform_segmentation_init  # noqa: E402

K = 18
N_ITER = 20


def hmmlearn_model(cov, n_iter=N_ITER, tol=-np.inf, init_params="", seed=0):
    from hmmlearn import hmm as hl

    return hl.GaussianHMM(
        K,
        covariance_type=cov,
        n_iter=n_iter,
        tol=tol,
        init_params=init_params,
        params="stmc",
        implementation="scaling",
        random_state=seed,
    )


def lr_template():
    return left_to_right_template(K)


# ---- A. time per EM iteration -----------------------------------------------------------------------
def time_per_iteration(shapes, frames, cov, repeats):
    ours_t, ref_t = [], []
    for name in shapes:
        X = lasa_features(load_lasa(name)[name], n_frames=frames)
        start = hmmotion.GaussianHMM(K, covariance_type=cov, n_iter=0).fit(X)  # HTK init only
        for _ in range(repeats):
            m = hmmotion.GaussianHMM(K, covariance_type=cov, init="given", n_iter=N_ITER, tol=float("-inf"))
            m.means_ = start.means_
            m.startprob_, m.transmat_, m.covars_ = start.startprob_, start.transmat_, start.covars_
            t0 = time.process_time()
            m.fit(X)
            ours_t.append((time.process_time() - t0) / N_ITER)
            assert m.monitor_.iter == N_ITER
            h = hmmlearn_model(cov)
            h.startprob_, h.transmat_, h.means_, h.covars_ = (
                start.startprob_,
                start.transmat_,
                start.means_,
                start.covars_,
            )
            Xc, L = np.concatenate(X), [len(x) for x in X]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                t0 = time.process_time()
                h.fit(Xc, L)
                ref_t.append((time.process_time() - t0) / N_ITER)
    return float(np.median(ours_t)), float(np.median(ref_t))


# ---- B. leave-one-out recognition -----------------------------------------------------------------
def loo_folds(frames):
    data = load_lasa()
    names = list(lasa_shape_names())
    feats = {n: lasa_features(data[n], n_frames=frames) for n in names}
    return names, feats


def loo_hmmotion(names, feats, cov):
    """As users classify: an HMMClassifier per fold (all 30 labels' models trained in one compiled call, their
    demos sharing the lockstep E-step's lanes), then its scores of the 30 held-out demos (one compiled call)."""
    correct = failed = 0
    t_score = 0.0  # CPU time of the scoring alone (a detail of the whole run)
    t0, c0 = time.perf_counter(), time.process_time()
    for fold in range(7):
        train = [x for n in names for i, x in enumerate(feats[n]) if i != fold]
        labels = [n for n in names for i in range(len(feats[n])) if i != fold]
        clf = hmmotion.HMMClassifier(n_states=K, covariance_type=cov, n_iter=N_ITER, tol=float("-inf"))
        try:
            clf.fit(train, labels)
        except Exception:  # noqa: BLE001 - counting failures is the point (one failure fails the fold's fit)
            failed += len(names)
            continue
        for m in clf.models_.values():
            if not (np.isfinite(m.means_).all() and np.isfinite(m.covars_).all()):
                failed += 1
        s0 = time.process_time()
        tests = [feats[n][fold] for n in names]
        ll = clf.score_per_label(tests)
        t_score += time.process_time() - s0
        ll[~np.isfinite(ll)] = -np.inf
        classes = list(clf.classes_)
        correct += sum(classes[int(np.argmax(row))] == n for row, n in zip(ll, names))
    return correct, failed, time.process_time() - c0, time.perf_counter() - t0, t_score


def loo_hmmlearn(names, feats, cov, bar, recipe="best"):
    """recipe "best": init_params="" with the uniform segmentation set by hand; "naive": k-means init."""
    correct = failed = 0
    pi, a = lr_template()
    t0, c0 = time.perf_counter(), time.process_time()
    for fold in range(7):
        models = {}
        for n in names:
            train = [x for i, x in enumerate(feats[n]) if i != fold]
            h = hmmlearn_model(cov, tol=-np.inf, init_params="" if recipe == "best" else "mc", seed=fold)
            h.startprob_, h.transmat_ = pi.copy(), a.copy()
            try:
                if recipe == "best":
                    uniform_segmentation_init(h, train)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    h.fit(np.concatenate(train), [len(x) for x in train])
                    ok = np.isfinite(h.means_).all() and np.isfinite(h.covars_).all() and np.isfinite(h.transmat_).all()
                    ok = ok and np.isfinite(h.score(train[0]))
                if not ok:
                    raise ArithmeticError("non-finite parameters or score")
                models[n] = h
            except Exception:  # noqa: BLE001
                failed += 1
            bar.update(1)
        for n in names:
            x = feats[n][fold]
            scores = {}
            for c, h in models.items():
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        scores[c] = h.score(x)
                except Exception:  # noqa: BLE001
                    pass
            finite = {c: s for c, s in scores.items() if np.isfinite(s)}
            if finite and max(finite, key=finite.get) == n:
                correct += 1
    return correct, failed, time.process_time() - c0, time.perf_counter() - t0


def loo_dtw(names, feats, columns=None):
    """DTW 1-NN; `columns`: the feature columns it compares (None: all)."""
    from dtaidistance import dtw_ndim

    def sel(x):
        return np.ascontiguousarray(x if columns is None else x[:, columns])

    correct = 0
    t0, c0 = time.perf_counter(), time.process_time()
    for fold in range(7):
        train = [(n, sel(x)) for n in names for i, x in enumerate(feats[n]) if i != fold]
        for n in names:
            x = sel(feats[n][fold])
            d = [dtw_ndim.distance_fast(x, y) for _, y in train]
            if train[int(np.argmin(d))][0] == n:
                correct += 1
    return correct, time.process_time() - c0, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "hmm.md"))
    ap.add_argument("--frames", type=int, default=100, help="frames per demo in the recognition run")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--quick", action="store_true", help="3 shapes for timing, skip hmmlearn's full-covariance LOO rows"
    )
    args = ap.parse_args()
    timing_shapes = ["Angle", "GShape", "Sshape"] if args.quick else ["Angle", "CShape", "GShape", "Sshape", "WShape"]
    lines = []
    # load every peer's BLAS/OpenMP library first: threadpool_limits only limits the libraries already loaded
    # (scipy's own OpenBLAS, which hmmlearn's full-covariance densities use, would otherwise run two threads)
    import dtaidistance.dtw_ndim  # noqa: F401
    import hmmlearn.hmm  # noqa: F401
    import scipy.linalg  # noqa: F401

    with threadpool_limits(1):
        rows = []
        jobs = [(f, c) for f in (100, 1000) for c in ("diag", "full")]
        for frames, cov in tqdm(jobs, desc="A: time per EM iteration"):
            ours, ref = time_per_iteration(timing_shapes, frames, cov, args.repeats)
            rows.append([f"7 x {frames}", cov, f"{ours * 1e3:.3f}", f"{ref * 1e3:.3f}", f"{ref / ours:.1f}x"])
        lines.append("### A. Fit time per EM iteration (18-state left-to-right, 20 iterations, one thread)\n")
        lines.append(write_table(["demos", "covariance", "hmmotion ms/iter", "hmmlearn ms/iter", "speed-up"], rows))
        lines.append(
            f"\nMedian over shapes {', '.join(timing_shapes)} x {args.repeats} repeats of the CPU time of a "
            'whole fit() / 20; same initial parameters for both; hmmlearn implementation="scaling".\n'
        )

        names, feats = loo_folds(args.frames)
        rows = []
        score_cpu = {}
        run_cpu = {}
        for cov in ("diag", "full"):
            # the median of 5 runs (the accuracy and failures are the same in every run: deterministic); every
            # run's CPU time is printed under the table
            runs = [loo_hmmotion(names, feats, cov) for _ in range(5)]
            run_cpu[cov] = [r[2] for r in runs]
            c, f = runs[0][0], runs[0][1]
            t, w = float(np.median([r[2] for r in runs])), float(np.median([r[3] for r in runs]))
            rows.append(["hmmotion", cov, f"{100 * c / 210:.1f}% ({c}/210)", f"{f}/210", f"{t:.2f}", f"{w:.2f}"])
            score_cpu[cov] = float(np.median([r[4] for r in runs]))
        for recipe in ("best", "naive"):
            for cov in ("diag",) if args.quick else ("diag", "full"):
                with tqdm(total=210, desc=f"B: hmmlearn {recipe} {cov} fits") as bar:
                    c, f, t, w = loo_hmmlearn(names, feats, cov, bar, recipe)
                label = (
                    'hmmlearn, best: init_params="", uniform segmentation, bidiagonal transmat'
                    if recipe == "best"
                    else 'hmmlearn, naive: k-means init (init_params="mc"), bidiagonal transmat'
                )
                rows.append([label, cov, f"{100 * c / 210:.1f}% ({c}/210)", f"{f}/210", f"{t:.2f}", f"{w:.2f}"])
        for label, columns in (
            ("DTW 1-NN (dtaidistance), best: positions [x, y]", [0, 1]),
            ("DTW 1-NN (dtaidistance), naive: all 6 features", None),
        ):
            c, t, w = loo_dtw(names, feats, columns)
            rows.append([label, "-", f"{100 * c / 210:.1f}% ({c}/210)", "-", f"{t:.2f}", f"{w:.2f}"])
        lines.append(
            f"\n### B. Leave-one-out recognition, 30 LASA shapes x 7 folds = 210 tests, {args.frames} frames per demo\n"
        )
        lines.append(
            write_table(
                ["method", "covariance", "accuracy", "failed fits", "whole run, CPU (s)", "whole run, wall (s)"], rows
            )
        )
        lines.append(
            "\nhmmotion: median of 5 runs (CPU s of each: "
            + "; ".join(f"{c} " + ", ".join(f"{v:.3f}" for v in run_cpu[c]) for c in run_cpu)
            + "). "
            "CPU time is the process's (one thread); wall-clock time includes "
            "waiting for the CPU on the shared machine (load average printed below). Of hmmotion's CPU time, "
            "the 7 x 30 x 30 scorings take "
            + " / ".join(f"{score_cpu[c]:.2f} s ({c})" for c in score_cpu)
            + ", the 210 fits (HTK initialisation, 20 EM iterations, durations) the rest.\n"
        )
        lines.append(
            "Recipes: hmmotion `HMMClassifier(n_states=18, covariance_type=cov, n_iter=20, tol=-inf)` (its "
            "defaults: left-to-right, HTK initialisation). hmmlearn 'best' is its documented way to keep a "
            'left-to-right model: `init_params=""`, means and covariances from a uniform segmentation of each '
            "training sequence (plus min_covar on the diagonal), startprob on state 0 and a bidiagonal transmat "
            'set by hand, `params="stmc"`, 20 iterations, default priors; "naive" is the same template with '
            'k-means initialisation (`init_params="mc"`). DTW 1-NN "best" compares the positions [x, y] only, '
            '"naive" all six features [x, y, vx, vy, ax, ay]. Every method in the same run, one thread.\n'
        )
    header = (
        f"# Gaussian HMM benchmark (bench/bench_hmm.py)\n\nMachine: {cpu_name()}, hmmotion {hmmotion.__version__}. "
        f"Command: `python bench/bench_hmm.py{' --quick' if args.quick else ''} --frames {args.frames}`\n\n"
    )
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    text = header + "\n".join(lines) + f"\nLoad average (1, 5, 15 min) at the end of the run: {load} on 2 cores.\n"
    Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
