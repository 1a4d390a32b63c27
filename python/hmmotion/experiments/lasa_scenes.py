"""Seed 000 on real human motion: LASA shapes in scenes, learned as reference-point-dependent motions.

Data: hmmotion.datasets.lasa_scenes: each of the 30 LASA shapes' 7 demonstrations (resampled at 20 frames/s)
in its own random scene, the
shape's end on a landmark (C1 kind: translated, randomly mirrored; C2 kind: rotated about the landmark) or
translated to a random start (C3 kind), with 1-3 distractors (see that module for the fixed kind of each shape).

Protocol: 7 leave-one-out folds; fold j trains on demonstrations i != j of every shape and tests on demo j.
- ours: one ReferencePointHMM per shape (C1-C4 by seed 000 eq. 9, state count by leave-one-out over the grid), through
  MotionRecognizer; measured: frame-type accuracy (chosen type = the shape's kind, per shape and fold), landmark
  accuracy (weight argmax = the true landmark, over the training demos of C1/C2 shapes), (label, landmark)
  recognition of the held-out demo (seed 000 eqs. 12-13; C3 shapes need the label only) and label-only recognition;
- hmmlearn: one GaussianHMM per shape (diag, left-to-right, the same state count ours chose for that shape and
  fold) on [x, x', x''] in the fixed scene frame; label by the highest score (it has no notion of a landmark). Two
  recipes (hmmotion.experiments._peers): its best documented one for a left-to-right model (init_params="", means
  and covariances from a uniform segmentation, startprob and a bidiagonal transmat set by hand, params="stmc") and
  the naive one (the same template, k-means init, init_params="mc"), labelled;
- DTW-1NN: dtaidistance's multi-dimensional DTW on the scene-frame positions, label of the nearest training demo.

    python -m hmmotion.experiments.lasa_scenes --out bench/results --seed 0 [--quick]

writes OUT/reference_lasa.md and OUT/reference_figures/lasa_*.png. Target: >= 98% for ours. The peers come with
the experiments extra (pip install "hmmotion[experiments]": hmmlearn, dtaidistance), checked before it starts.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any, List

import numpy as np

from hmmotion.datasets.lasa_scenes import SHAPE_KINDS, lasa_scene_dataset
from hmmotion.datasets.verbs import _random_state
from hmmotion.experiments._report import module_argv, provenance, require_optional, table

# the peers this experiment compares with (pip install "hmmotion[experiments]"), checked before it starts
PEERS = ("hmmlearn", "dtaidistance")

QUICK_SHAPES = ("Angle", "CShape", "RShape")


def _config(quick: bool) -> dict:
    """The experiment's size: the full protocol, or the small one of ``--quick``."""
    if quick:
        return dict(shapes=QUICK_SHAPES, folds=(0, 3), n_states=(4, 6), n_iter=10, dt=0.1)
    return dict(shapes=tuple(SHAPE_KINDS), folds=tuple(range(7)), n_states=(6, 10, 14, 18), n_iter=30, dt=0.05)


def _hmmlearn_classify(train, tests, n_states, n_iter, random_state, recipe="best"):
    """{label: fitted GaussianHMM} on scene-frame features at one of hmmlearn's recipes ("best" or "naive",
    hmmotion.experiments._peers), then the best-scoring label of every test demo; also the number of labels whose
    fit failed (they score -inf)."""
    import logging
    import warnings

    from hmmotion.experiments._peers import hmmlearn_left_to_right

    logging.getLogger("hmmlearn").setLevel(logging.ERROR)  # "rows of transmat_ have zero sum": counted below
    models = {}
    for label, demos in train.items():
        x = [d.features() for d in demos]
        m = hmmlearn_left_to_right(
            n_states[label], x, recipe, "diag", n_iter=n_iter, tol=1e-3, random_state=random_state
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                m.fit(np.concatenate(x), [len(s) for s in x])
            except ValueError:
                m = None  # a failed fit (e.g. degenerate covariances) scores -inf
        models[label] = m
    out = []
    for d in tests:
        f = d.features()
        scores = {}
        for label, m in models.items():
            try:
                scores[label] = m.score(f) if m is not None else -np.inf
            except ValueError:
                scores[label] = -np.inf
            if not np.isfinite(scores[label]):
                scores[label] = -np.inf
        out.append(max(scores, key=scores.get))
    return out, sum(int(m is None) for m in models.values())


def _dtw_classify(train, tests):
    """The label of every test demo's nearest training demo by multi-dimensional DTW (dtaidistance)."""
    from dtaidistance import dtw_ndim

    refs = [(label, np.ascontiguousarray(d.positions)) for label, demos in train.items() for d in demos]
    out = []
    for d in tests:
        q = np.ascontiguousarray(d.positions)
        dist = [dtw_ndim.distance(q, r, use_c=True) for _, r in refs]
        out.append(refs[int(np.argmin(dist))][0])
    return out


def _model_kwargs(cfg, jobs: int, scheduler=None) -> dict:
    """The ReferencePointHMM parameters of every shape's model (through MotionRecognizer)."""
    return dict(
        frame_types=("C1", "C2", "C3", "C4"),
        n_states=cfg["n_states"],
        covariance_type="diag",
        n_iter=cfg["n_iter"],
        tol=1e-4,
        n_jobs=int(jobs),
        scheduler=scheduler,
    )


def _fold(j: int, cfg, data, kw: dict, random_state: int, per_shape: dict, fit_times: list, mistakes: list) -> dict:
    """One leave-one-out fold (train on the demos != j, test demo j): training, then evaluation of ours,
    hmmlearn (best and naive recipes) and DTW-1NN. Adds to ``per_shape``, ``fit_times`` and ``mistakes``; returns
    the failed hmmlearn fits per recipe."""
    from hmmotion import MotionRecognizer

    shapes = cfg["shapes"]
    train = {s: [d for d in data[s] if d.meta["demo"] != j] for s in shapes}
    tests = [d for s in shapes for d in data[s] if d.meta["demo"] == j]
    demos = [d for s in shapes for d in train[s]]
    t0 = time.perf_counter()
    rec = MotionRecognizer(**kw).fit(demos, [d.label for d in demos])
    fit_times.append((time.perf_counter() - t0) / len(shapes))
    for s in shapes:
        m = rec.models_[s]
        r = per_shape[s]
        r["types"].append(m.frame_type_)
        r["type_ok"] += int(m.frame_type_ == SHAPE_KINDS[s])
        if SHAPE_KINDS[s] in ("C1", "C2"):
            r["land_n"] += len(train[s])
            r["land_ok"] += sum(int(a == d.landmark) for a, d in zip(m.landmarks_, train[s]))
    n_states = {s: rec.models_[s].n_states_ for s in shapes}
    failed = {}
    labels = {}
    for recipe in ("best", "naive"):
        labels[recipe], failed[recipe] = _hmmlearn_classify(train, tests, n_states, cfg["n_iter"], random_state, recipe)
    dtw_labels = _dtw_classify(train, tests)
    for d, hb, hl, dl in zip(tests, labels["best"], labels["naive"], dtw_labels):
        label, ref, _ = rec.recognize(d, top_k=1)[0]
        r = per_shape[d.label]
        r["n"] += 1
        ok_label = label == d.label
        ok = ok_label and (ref == d.landmark if SHAPE_KINDS[d.label] in ("C1", "C2") else True)
        r["rec_ok"] += int(ok)
        r["label_ok"] += int(ok_label)
        r["hmm_best_ok"] += int(hb == d.label)
        r["hmm_ok"] += int(hl == d.label)
        r["dtw_ok"] += int(dl == d.label)
        if not ok:
            mistakes.append(
                f"fold {j}: {d.label} (kind {SHAPE_KINDS[d.label]}, landmark {d.landmark}) -> {label} (reference {ref})"
            )
    return failed


def _table(cfg, data, per_shape: dict, fit_times: list, mistakes: list, hmm_failed: dict, quick: bool) -> tuple:
    """The per-shape table and totals: (results dict without "report", report lines)."""
    shapes = cfg["shapes"]
    nf = len(cfg["folds"])
    lens = [d.n_frames for s in shapes for d in data[s]]
    rows = []
    for s in shapes:
        r = per_shape[s]
        rows.append(
            [
                s,
                SHAPE_KINDS[s],
                ",".join(r["types"]),
                f"{r['type_ok']}/{nf}",
                "-" if not r["land_n"] else f"{r['land_ok']}/{r['land_n']}",
                f"{r['rec_ok']}/{r['n']}",
                f"{r['label_ok']}/{r['n']}",
                f"{r['hmm_best_ok']}/{r['n']}",
                f"{r['hmm_ok']}/{r['n']}",
                f"{r['dtw_ok']}/{r['n']}",
            ]
        )
    tot = {
        k: sum(per_shape[s][k] for s in shapes)
        for k in ("type_ok", "land_ok", "land_n", "rec_ok", "label_ok", "hmm_best_ok", "hmm_ok", "dtw_ok", "n")
    }
    n_models = nf * len(shapes)

    def pct(a, b):
        return f"{a}/{b} = {100 * a / b:.1f}%" if b else "-"

    rows.append(
        [
            "**total**",
            "",
            "",
            pct(tot["type_ok"], n_models),
            pct(tot["land_ok"], tot["land_n"]),
            pct(tot["rec_ok"], tot["n"]),
            pct(tot["label_ok"], tot["n"]),
            pct(tot["hmm_best_ok"], tot["n"]),
            pct(tot["hmm_ok"], tot["n"]),
            pct(tot["dtw_ok"], tot["n"]),
        ]
    )
    results = {
        "config": cfg,
        "frame_type_accuracy": tot["type_ok"] / n_models,
        "landmark_accuracy": tot["land_ok"] / tot["land_n"] if tot["land_n"] else float("nan"),
        "recognition": tot["rec_ok"] / tot["n"],
        "label_recognition": tot["label_ok"] / tot["n"],
        "hmmlearn": tot["hmm_best_ok"] / tot["n"],
        "hmmlearn_naive": tot["hmm_ok"] / tot["n"],
        "dtw": tot["dtw_ok"] / tot["n"],
        "per_shape": per_shape,
    }
    report = [
        f"# Reference-point-dependent HMMs, experiment 2: LASA shapes in scenes{' (quick)' if quick else ''}",
        "",
        provenance(module_argv("hmmotion.experiments.lasa_scenes")),
        "",
        f"{len(shapes)} shapes x 7 real demonstrations, each resampled at {cfg['dt']} s per frame "
        f"({min(lens)}-{max(lens)} frames) and placed "
        f"in its own random scene (hmmotion.datasets.lasa_scenes); {nf} leave-one-out folds (train on 6 "
        f"demos per shape, test the held-out one). Ours: ReferencePointHMM per shape over C1-C4, states by "
        f"leave-one-out over {list(cfg['n_states'])}, {cfg['n_iter']} EM iterations at most; "
        f"{np.median(fit_times):.2f} s per shape (median over folds; all types and the CV). hmmlearn "
        f'(GaussianHMM, left-to-right, diag, our state count; best recipe: init_params="", means and '
        f"covariances from a uniform segmentation, startprob and a bidiagonal transmat set by hand, "
        f'params="stmc"; naive: the same template, k-means init, init_params="mc") and DTW-1NN '
        f"(dtaidistance) work in the fixed "
        f"scene frame and give a label only. Target: >= 98% for ours. The issue reports hmmlearn and DTW "
        f"at about 5% on a plain rotate+translate version.",
        "",
        table(
            [
                "shape",
                "kind",
                "chosen per fold",
                "type ok",
                "landmark ok (train)",
                "(label, landmark) ok",
                "label ok",
                "hmmlearn best label",
                "hmmlearn naive label",
                "DTW-1NN label",
            ],
            rows,
            numeric_from=3,
        ),
        "",
    ]
    report += [
        f"hmmlearn fits that raised (scored -inf): best recipe {hmm_failed['best']}, naive recipe "
        f"{hmm_failed['naive']} of {len(shapes) * nf} each.",
        "",
    ]
    if mistakes:
        report += ["Recognition mistakes:", ""] + [f"- {m}" for m in mistakes] + [""]
    return results, report


def _figures(cfg, data, results: dict, figs: Path) -> None:
    """Figures: one example scene per kind (lasa_scenes_examples.png) and the accuracies
    (lasa_scenes_accuracy.png)."""
    import matplotlib.pyplot as plt

    shapes = cfg["shapes"]
    kinds = [k for k in ("C1", "C2", "C3") if any(SHAPE_KINDS[s] == k for s in shapes)]
    fig, axes = plt.subplots(1, len(kinds), figsize=(3.6 * len(kinds), 3.0), squeeze=False)
    for ax, k in zip(axes[0], kinds):
        s = next(s for s in shapes if SHAPE_KINDS[s] == k)
        for d in data[s][:3]:
            (line,) = ax.plot(d.positions[:, 0], d.positions[:, 1], lw=1)
            ax.plot(*d.scene.objects.T, "s", ms=5, color=line.get_color(), mfc="none")
            ax.plot(*d.positions[0], "o", color=line.get_color())
            if d.landmark is not None:
                ax.plot(*d.scene.objects[d.landmark], "s", ms=7, color=line.get_color())
        ax.set_title(f"{s} ({k}): 3 demos, their scenes", fontsize=8)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(figs / "lasa_scenes_examples.png", dpi=150)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(5, 3))
    names = ["frame type", "landmark", "(label, landmark)", "label", "hmmlearn", "hmmlearn\n(naive)", "DTW-1NN"]
    vals = [
        results["frame_type_accuracy"],
        results["landmark_accuracy"],
        results["recognition"],
        results["label_recognition"],
        results["hmmlearn"],
        results["hmmlearn_naive"],
        results["dtw"],
    ]
    ax.bar(names, 100 * np.nan_to_num(np.array(vals)), color=["tab:red"] * 4 + ["tab:gray"] * 3)
    ax.axhline(98, ls="--", color="k", lw=0.8)
    ax.set_ylabel("accuracy (%)")
    ax.tick_params(axis="x", labelsize=7, rotation=20)
    ax.set_title("LASA in scenes, leave-one-out", fontsize=9)
    fig.tight_layout()
    fig.savefig(figs / "lasa_scenes_accuracy.png", dpi=150)
    plt.close(fig)


def run(
    out: Path,
    random_state: int = 0,
    quick: bool = False,
    progress: bool = True,
    jobs: int = 1,
    *,
    seed=None,
    scheduler=None,
) -> dict:
    """Run experiment 2 (LASA shapes in scenes, leave-one-out) and write its report and figures.

    Parameters
    ----------
    out : path-like
        Output folder: ``reference_lasa.md`` and ``reference_figures/lasa_*.png`` are written there.
    random_state : int, default 0
        Draws the scenes; also hmmlearn's initialisation.
    quick : bool, default False
        The small version the smoke tests run: 3 shapes (one per kind), 2 folds, 2 state counts, 0.1 s frames.
    progress : bool, default True
        Show a tqdm progress bar over the folds.
    jobs : int, default 1
        Threads for the cross-validation folds.
    seed : int, optional
        Deprecated alias of ``random_state``.
    scheduler : optional
        Where each fold's per-shape model selections run (MotionRecognizer's ``scheduler``, hmmotion.parallel);
        the results do not depend on it.

    Returns
    -------
    dict
        "config", "frame_type_accuracy", "landmark_accuracy", "recognition", "label_recognition", "hmmlearn"
        (its best recipe), "hmmlearn_naive", "dtw", "per_shape" and "report" (the markdown text, also printed).

    Raises
    ------
    SystemExit
        If hmmlearn or dtaidistance (the experiments extra) is missing.
    """
    random_state = _random_state(random_state, seed, "lasa_scenes.run")
    require_optional(PEERS, "python -m hmmotion.experiments.lasa_scenes")
    import matplotlib

    matplotlib.use("Agg")
    from tqdm.auto import tqdm

    cfg = _config(quick)
    shapes = cfg["shapes"]
    out = Path(out)
    figs = out / "reference_figures"
    figs.mkdir(parents=True, exist_ok=True)
    data = lasa_scene_dataset(shapes, random_state=random_state, dt=cfg["dt"])
    executor = None
    if scheduler is not None:  # one pool or client for every fold, closed at the end
        from hmmotion.parallel import get_executor

        executor = get_executor(scheduler)
    kw = _model_kwargs(cfg, jobs, executor)
    per_shape = {
        s: dict(type_ok=0, land_ok=0, land_n=0, rec_ok=0, label_ok=0, hmm_best_ok=0, hmm_ok=0, dtw_ok=0, n=0, types=[])
        for s in shapes
    }
    fit_times: List[float] = []
    mistakes: List[Any] = []
    hmm_failed = {"best": 0, "naive": 0}
    try:
        for j in tqdm(cfg["folds"], desc="LASA scene folds", disable=not progress):
            for recipe, k in _fold(j, cfg, data, kw, random_state, per_shape, fit_times, mistakes).items():
                hmm_failed[recipe] += k
    finally:
        if executor is not None and executor is not scheduler:
            executor.close()
    results, report = _table(cfg, data, per_shape, fit_times, mistakes, hmm_failed, quick)
    _figures(cfg, data, results, figs)
    text = "\n".join(report)
    (out / "reference_lasa.md").write_text(text)
    print(text)
    results["report"] = text
    return results


def main(argv=None) -> int:
    """The command line: ``python -m hmmotion.experiments.lasa_scenes --out DIR [--seed N] [--quick]``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status, 0.
    """
    ap = argparse.ArgumentParser(prog="python -m hmmotion.experiments.lasa_scenes", description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="output folder (reference_lasa.md, reference_figures/)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="3 shapes (one per kind), 2 folds, 2 state counts")
    ap.add_argument("--jobs", type=int, default=1, help="threads for the cross-validation folds")
    ap.add_argument(
        "--scheduler",
        default=None,
        help="where the model selections run: serial, processes[:N], dask-local[:N] or a Dask scheduler address "
        "(hmmotion.parallel)",
    )
    a = ap.parse_args(argv)
    require_optional(PEERS, ap.prog)
    run(Path(a.out), a.seed, a.quick, jobs=a.jobs, scheduler=a.scheduler)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
