"""Experiment 1 of seed 000: the seven verbs (sections 4-6): learning, generation and recognition.

Data: hmmotion.datasets.verbs (image-plane demonstrations by three simulated subjects, see its docstring).
TA-n = n demonstrations per verb by subject A; RA-5, RB-5, RC-5 = 5 per verb by A, B and C in fresh scenes.

What it measures, each beside the paper's result:
- Table 2: the frame type seed 000 eq. 9 chooses for each verb, learned from TA-9 (all of C1-C4 tried, the state count
  by leave-one-out over the grid), and how often the landmark weight's argmax is the true object (target >= 99%
  of the training demos of the C1/C2 verbs).
- Fig. 8: the seed 000 eq. 9 objective (average log-likelihood per frame) of each frame type, per verb.
- Fig. 9: the weights of one C2 (move-closer) training demo over the EM iterations and the average
  log-likelihood per iteration.
- Fig. 6 (not with --quick): held-out (leave-one-out) log-likelihood per frame of each state count against the
  training-set size, place-on in C1.
- Fig. 12: generation error D (seed 000 eq. 14, px) against the training-set size TA-2..TA-9: for each RA-5 demo,
  the model generates the motion of its trajector relative to its true landmark in its scene; D against A's demo.
- Table 3: (verb, landmark) recognition (seed 000 eqs. 12-13) on RA-5, RB-5 and RC-5 with the TA-9 models
  (target >= 97% on each; paper 34, 31, 30 of 35).
- Not in the paper: Tables 2 and 3 again over --repeats further data seeds (new training and test sets each), to
  show how much one seed's 35 test demos per subject can be trusted.

    python -m hmmotion.experiments.verbs --out bench/results --seed 0 [--quick]

writes OUT/reference_verbs.md (the printed tables) and OUT/reference_figures/verbs_*.png.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Dict

import numpy as np

from hmmotion.datasets.verbs import VERB_FRAMES, VERBS, _random_state, test_set, training_set
from hmmotion.experiments._report import module_argv, provenance, table
from hmmotion.metrics import generation_error

FRAME_TYPES = ("C1", "C2", "C3", "C4")
PAPER_TABLE3 = {
    "place-on": (5, 5, 5),
    "jump-over": (5, 5, 4),
    "move-closer": (5, 4, 3),
    "move-away": (5, 5, 5),
    "raise": (5, 5, 5),
    "put-down": (4, 3, 3),
    "rotate": (5, 4, 5),
}
QUICK_VERBS = ("jump-over", "move-closer", "raise")  # one verb of each frame type


def _config(quick: bool) -> dict:
    """The experiment's size: the paper's protocol, or the small one of ``--quick``."""
    if quick:
        return dict(
            verbs=QUICK_VERBS,
            n_train=7,
            sizes=(3, 7),
            n_test=2,
            subjects=("A", "C"),
            n_states=(6, 10),
            n_iter=15,
            fig6=False,
            repeats=0,
        )
    return dict(
        verbs=VERBS,
        n_train=9,
        sizes=tuple(range(2, 10)),
        n_test=5,
        subjects=("A", "B", "C"),
        n_states=(6, 10, 14, 18),
        n_iter=30,
        fig6=True,
        repeats=10,
    )


def _model_kwargs(cfg, frame_types=FRAME_TYPES, n_states=None):
    """The ReferencePointHMM parameters of every verb's model."""
    # the learner is deterministic (HTK-style initialisation): random_state only draws the data
    return dict(
        frame_types=frame_types,
        n_states=n_states or cfg["n_states"],
        covariance_type="diag",
        n_iter=cfg["n_iter"],
        tol=1e-4,
        n_jobs=cfg.get("n_jobs", 1),
        scheduler=cfg.get("scheduler"),
    )


def _needs_reference(frame_type) -> bool:
    """Whether a frame type's motion is relative to a landmark (C1, C2)."""
    return frame_type in ("C1", "C2")


def correct(result, demo) -> bool:
    """Whether a recognition result is right for a demonstration.

    It is right when the label is the demo's verb and, for a landmark verb (C1/C2 in seed 000 Table 2), the
    reference is the demo's true landmark.

    Parameters
    ----------
    result : (str, int or None, float)
        (label, reference, log-likelihood), an entry of ``MotionRecognizer.recognize``.
    demo : Demonstration
        The recognised demonstration, with its true ``label`` and ``landmark``.

    Returns
    -------
    bool
    """
    label, reference, _ = result
    if label != demo.label:
        return False
    return reference == demo.landmark if _needs_reference(VERB_FRAMES[demo.label]) else True


def _save_curves(fig, ax, ylabel, title, path):
    """Label a plot against the number of training samples, save it as a small PNG and close it."""
    import matplotlib.pyplot as plt

    ax.set_xlabel("number of training samples")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def _learn_and_recognise(cfg, random_state):
    """Table 2 and Table 3 for one data seed: (frame types right, landmarks right, landmarks, {subject: right},
    per test set)."""
    from hmmotion import MotionRecognizer

    verbs = cfg["verbs"]
    ta = training_set(cfg["n_train"], random_state=random_state, verbs=verbs)
    demos = [d for v in verbs for d in ta[v]]
    rec = MotionRecognizer(**_model_kwargs(cfg)).fit(demos, [d.label for d in demos])
    types_ok = sum(int(rec.models_[v].frame_type_ == VERB_FRAMES[v]) for v in verbs)
    land = [
        (a, d.landmark)
        for v in verbs
        if _needs_reference(VERB_FRAMES[v])
        for a, d in zip(rec.models_[v].landmarks_, ta[v])
    ]
    rec_ok = {}
    for s in cfg["subjects"]:
        ts = test_set(s, cfg["n_test"], random_state=random_state, verbs=verbs)
        rec_ok[s] = sum(int(correct(rec.recognize(d, top_k=1)[0], d)) for v in verbs for d in ts[v])
    return types_ok, sum(int(a == b) for a, b in land), len(land), rec_ok


def _repeats(cfg, random_state, progress):
    """The learning and recognition results over cfg["repeats"] further data seeds (robustness, not in the paper)."""
    from tqdm.auto import tqdm

    seeds = [random_state + 1 + i for i in range(cfg["repeats"])]
    rows, tot = [], {"types": 0, "land": 0, "land_n": 0, **{s: 0 for s in cfg["subjects"]}}
    n_per = cfg["n_test"] * len(cfg["verbs"])
    if cfg.get("scheduler") is not None:
        # one grid cell per data seed (hmmotion.parallel); inside a cell the learner runs in its worker
        from hmmotion.parallel import Cell, run_grid

        inner = {k: v for k, v in cfg.items() if k != "scheduler"}
        cells = [Cell(("data_seed", sd), _learn_and_recognise, (inner, sd)) for sd in seeds]
        outs = run_grid(cells, cfg["scheduler"], desc="other data seeds", progress=progress)
    else:
        outs = [_learn_and_recognise(cfg, sd) for sd in tqdm(seeds, desc="other data seeds", disable=not progress)]
    for sd, (t, lo, ln, r) in zip(seeds, outs):
        rows.append([sd, f"{t}/{len(cfg['verbs'])}", f"{lo}/{ln}"] + [f"{r[s]}/{n_per}" for s in cfg["subjects"]])
        tot["types"] += t
        tot["land"] += lo
        tot["land_n"] += ln
        for s in cfg["subjects"]:
            tot[s] += r[s]
    nt = len(seeds) * len(cfg["verbs"])
    rows.append(
        ["all", f"{tot['types']}/{nt}", f"{tot['land']}/{tot['land_n']} = {100 * tot['land'] / tot['land_n']:.1f}%"]
        + [f"{tot[s]}/{n_per * len(seeds)} = {100 * tot[s] / (n_per * len(seeds)):.1f}%" for s in cfg["subjects"]]
    )
    return [
        f"## The same over {len(seeds)} other data seeds (new TA-{cfg['n_train']} and test sets each)",
        "",
        "Frame types as the paper's Table 2, landmark argmax on the true object (training demos), "
        "(verb, landmark) recognition per test set:",
        "",
        table(["seed", "frame types", "landmarks"] + [f"R{s}-{cfg['n_test']}" for s in cfg["subjects"]], rows),
        "",
    ]


def _setup(out: Path, random_state: int, quick: bool, jobs: int, repeats, scheduler=None) -> tuple:
    """Stage 0, data: the configuration, the output folders, TA-n and the test sets of every subject."""
    cfg = _config(quick)
    cfg["n_jobs"] = int(jobs)
    if scheduler is not None:
        from hmmotion.parallel import get_executor

        cfg["scheduler"] = get_executor(scheduler)  # one pool or client for the whole run (run() closes it)
    if repeats is not None:
        cfg["repeats"] = int(repeats)
    verbs = cfg["verbs"]
    out = Path(out)
    figs = out / "reference_figures"
    figs.mkdir(parents=True, exist_ok=True)
    ta = training_set(cfg["n_train"], random_state=random_state, verbs=verbs)
    tests = {s: test_set(s, cfg["n_test"], random_state=random_state, verbs=verbs) for s in cfg["subjects"]}
    return cfg, out, figs, ta, tests


def _train(cfg, ta) -> tuple:
    """Stage 1, training: one MotionRecognizer over TA-n (every verb, C1-C4, the state count by CV) and its
    wall time (s)."""
    from hmmotion import MotionRecognizer

    demos = [d for v in cfg["verbs"] for d in ta[v]]
    t0 = time.perf_counter()
    rec = MotionRecognizer(**_model_kwargs(cfg)).fit(demos, [d.label for d in demos])
    return rec, time.perf_counter() - t0


def _table2(cfg, ta, models, fit_all: float, results: dict) -> list:
    """Table 2: the chosen frame type and the landmark argmax per verb; fills results["frame_types"] and
    results["landmark_accuracy"] and returns the report lines."""
    verbs = cfg["verbs"]
    rows, n_land, n_land_ok, type_ok = [], 0, 0, 0
    for v in verbs:
        m = models[v]
        truth = [d.landmark for d in ta[v]]
        ok = sum(int(a == b) for a, b in zip(m.landmarks_, truth)) if _needs_reference(VERB_FRAMES[v]) else None
        if ok is not None:
            n_land += len(truth)
            n_land_ok += ok
        type_ok += int(m.frame_type_ == VERB_FRAMES[v])
        scores = " / ".join(f"{m.type_scores_[k]:.2f}" if k in m.type_scores_ else "-" for k in FRAME_TYPES)
        rows.append(
            [
                v,
                VERB_FRAMES[v],
                m.frame_type_,
                "yes" if m.frame_type_ == VERB_FRAMES[v] else "NO",
                m.n_states_,
                scores,
                "-" if ok is None else f"{ok}/{len(truth)}",
            ]
        )
    results["frame_types"] = {v: models[v].frame_type_ for v in verbs}
    results["landmark_accuracy"] = n_land_ok / n_land if n_land else float("nan")
    return [
        f"## Table 2: chosen frame type per verb (TA-{cfg['n_train']})",
        "",
        f"Seed 000 eq. 9 over C1-C4, states by leave-one-out over {list(cfg['n_states'])}; {len(verbs)} verbs "
        f"fitted in {fit_all:.1f} s ({fit_all / len(verbs):.2f} s per verb, all types and the CV).",
        "",
        table(
            [
                "verb",
                "paper",
                "ours",
                "match",
                "states",
                "seed 000 eq. 9 per frame C1 / C2 / C3 / C4",
                "landmark = truth",
            ],
            rows,
            numeric_from=4,
        ),
        "",
        f"Frame type as the paper: {type_ok}/{len(verbs)}. Landmark weight's argmax on the true object: "
        f"{n_land_ok}/{n_land} = {100 * results['landmark_accuracy']:.1f}% of the C1/C2 training demos "
        f"(target >= 99%).",
        "",
    ]


def _fig8(cfg, models, figs: Path) -> None:
    """Fig. 8: the seed 000 eq. 9 objective of each frame type, per verb (bars, the chosen one red)."""
    import matplotlib.pyplot as plt

    verbs = cfg["verbs"]
    cols = min(len(verbs), 4)
    nrow = int(np.ceil(len(verbs) / cols))
    fig, axes = plt.subplots(nrow, cols, figsize=(3.0 * cols, 2.4 * nrow), squeeze=False)
    for ax, v in zip(axes.ravel(), verbs):
        sc = models[v].type_scores_
        ks = [k for k in FRAME_TYPES if k in sc and np.isfinite(sc[k])]
        vals = np.array([sc[k] for k in ks])
        colors = ["tab:red" if k == models[v].frame_type_ else "tab:gray" for k in ks]
        ax.bar(
            ks,
            vals - vals.min() + 0.1 * (np.ptp(vals) + 1e-9),
            bottom=vals.min() - 0.1 * (np.ptp(vals) + 1e-9),
            color=colors,
        )
        ax.set_title(v, fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[len(verbs) :]:
        ax.axis("off")
    fig.suptitle(
        f"Fig. 8: average log-likelihood per frame of each frame type (TA-{cfg['n_train']}; red: chosen)", fontsize=9
    )
    fig.tight_layout()
    fig.savefig(figs / "verbs_fig8_type_likelihood.png", dpi=150)
    plt.close(fig)


def _fig9(cfg, ta, models, figs: Path) -> list:
    """Fig. 9: one C2 training demo's landmark weights and the average log-likelihood per EM iteration; returns
    the report lines (none without a C2 verb)."""
    import matplotlib.pyplot as plt

    verbs = cfg["verbs"]
    v2 = "move-closer" if "move-closer" in verbs else next((v for v in verbs if VERB_FRAMES[v] == "C2"), None)
    if v2 is None:
        return []
    m = models[v2]
    hist = m.histories_.get("C2", m.history_)
    l_pick = int(np.argmax([len(c) for c in models[v2].candidates_]))
    w = np.array([np.asarray(it[l_pick]) for it in hist["weights"]])
    cands = m.candidates_[l_pick]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8, 3))
    for j, obj in enumerate(cands):
        lab = f"object {obj}" + (" (true landmark)" if obj == ta[v2][l_pick].landmark else "")
        a1.plot(np.arange(len(w)), w[:, j], marker="o", label=lab)
    a1.set_xlabel("iteration")
    a1.set_ylabel("weight $w_{l,r}$")
    a1.set_title(f"(a) {v2}, training demo {l_pick}, C2", fontsize=9)
    a1.legend(fontsize=7)
    ll = np.asarray(hist["log_likelihood"], dtype=float)
    a2.plot(np.arange(len(ll)), ll, marker="o")
    a2.set_xlabel("iteration")
    a2.set_ylabel("average log-likelihood")
    a2.set_title("(b) C2 training-set log-likelihood", fontsize=9)
    fig.tight_layout()
    fig.savefig(figs / "verbs_fig9_weights.png", dpi=150)
    plt.close(fig)
    settle = next((i for i in range(len(w)) if np.allclose(w[i:], w[-1], atol=1e-3)), len(w))
    return [
        f"Fig. 9: {v2} training demo {l_pick} has {len(cands)} candidate landmarks; its weights "
        f"{np.round(w[0], 3).tolist()} -> {np.round(w[-1], 3).tolist()} settle (to 1e-3) after {settle} "
        f"iterations (paper: three); average log-likelihood {ll[0]:.3f} -> {ll[-1]:.3f} over {len(ll)} "
        f"iterations.",
        "",
    ]


def _fig6(cfg, ta, figs: Path, progress: bool, results: dict) -> list:
    """Fig. 6: the leave-one-out log-likelihood per frame of each state count against the training-set size
    (place-on in C1); fills results["fig6"] and returns the report lines (none in quick mode)."""
    if not (cfg["fig6"] and "place-on" in cfg["verbs"]):
        return []
    import matplotlib.pyplot as plt
    from tqdm.auto import tqdm

    from hmmotion import ReferencePointHMM

    cv = {}
    for n in tqdm(range(2, cfg["n_train"] + 1), desc="Fig. 6 place-on CV", disable=not progress):
        m = ReferencePointHMM(**_model_kwargs(cfg, frame_types=("C1",))).fit(ta["place-on"][:n])
        cv[n] = dict(m.cv_scores_)
    fig, ax = plt.subplots(figsize=(5, 3.2))
    rows6 = []
    for k in cfg["n_states"]:
        ys = [cv[n].get(k, np.nan) for n in cv]
        ax.plot(list(cv), ys, marker="o", label=f"{k} states")
    for n in cv:
        best = max(cv[n], key=lambda k: cv[n][k] if np.isfinite(cv[n][k]) else -np.inf)
        rows6.append([f"TA-{n}"] + [f"{cv[n].get(k, np.nan):.2f}" for k in cfg["n_states"]] + [best])
    _save_curves(
        fig,
        ax,
        "held-out log-likelihood per frame",
        "Fig. 6: place-on in C1, leave-one-out",
        figs / "verbs_fig6_states_cv.png",
    )
    results["fig6"] = cv
    return [
        "## Fig. 6: leave-one-out log-likelihood per frame of n-state HMMs, place-on in C1",
        "",
        "Paper: 6 states best below five samples, 18 states from then on (18 chosen at TA-9).",
        "",
        table(["set"] + [f"{k} states" for k in cfg["n_states"]] + ["best"], rows6),
        "",
    ]


def _fig12(cfg, ta, ra, figs: Path, progress: bool, results: dict) -> list:
    """Fig. 12: the generation error D (seed 000 eq. 14, px) against the training-set size, on RA-5's scenes;
    fills results["generation_error"] and results["generation_types"] and returns the report lines."""
    import matplotlib.pyplot as plt
    from tqdm.auto import tqdm

    from hmmotion import ReferencePointHMM

    verbs = cfg["verbs"]
    err: Dict[str, list] = {v: [] for v in verbs}
    types_n: Dict[str, list] = {v: [] for v in verbs}
    for n in tqdm(cfg["sizes"], desc="Fig. 12 TA-n", disable=not progress):
        for v in verbs:
            m = ReferencePointHMM(**_model_kwargs(cfg)).fit(ta[v][:n])
            types_n[v].append(m.frame_type_)
            ds = []
            for d in ra[v]:
                ref = d.landmark if _needs_reference(m.frame_type_) else None
                if ref is None and _needs_reference(m.frame_type_):
                    ref = int(d.scene.landmarks(d.trajector)[0])  # a C3 verb learned as C1/C2: any object
                y = m.generate(d.scene, d.trajector, reference=ref)
                ds.append(generation_error(d.positions, y))
            err[v].append(float(np.mean(ds)))
    results["generation_error"] = err
    results["generation_types"] = types_n
    fig, ax = plt.subplots(figsize=(5.5, 3.5))
    for v in verbs:
        ax.plot(cfg["sizes"], err[v], marker="o", label=v)
    _save_curves(
        fig,
        ax,
        "D (seed 000 eq. 14), px",
        "Fig. 12: generation error on RA scenes",
        figs / "verbs_fig12_generation_error.png",
    )
    return [
        "## Fig. 12: generation error D (seed 000 eq. 14, px) against the training-set size",
        "",
        f"Each TA-n model generates, for each of the {cfg['n_test']} RA demos of its verb, the trajector's "
        "motion relative to the true landmark in that demo's scene (the model's own mean state durations); "
        "D against subject A's demo after resampling to its length. Paper (place-on, Fig. 10): 26.6, 23.5, "
        "5.41, 7.44 px for TA-2/4/6/8; all landmark verbs' D decrease and converge after seven samples.",
        "",
        "In brackets: the frame type seed 000 eq. 9 chose from that training set.",
        "",
        table(
            ["verb"] + [f"TA-{n}" for n in cfg["sizes"]],
            [[v] + [f"{e:.1f} ({k})" for e, k in zip(err[v], types_n[v])] for v in verbs],
        ),
        "",
    ]


def _table3(cfg, rec, tests, results: dict) -> list:
    """Table 3: (verb, landmark) recognition (seed 000 eqs. 12-13) of every test set with the TA-n models; fills
    results["recognition"] and results["recognition_counts"] and returns the report lines."""
    verbs = cfg["verbs"]
    counts = {s: {v: 0 for v in verbs} for s in tests}
    label_counts = {s: {v: 0 for v in verbs} for s in tests}
    mistakes = []
    t_rec = []
    for s, ts in tests.items():
        for v in verbs:
            for d in ts[v]:
                t1 = time.perf_counter()
                ranked = rec.recognize(d)
                t_rec.append(time.perf_counter() - t1)
                counts[s][v] += int(correct(ranked[0], d))
                label_counts[s][v] += int(ranked[0][0] == v)
                if not correct(ranked[0], d):
                    mistakes.append(
                        f"R{s}: {v} (landmark {d.landmark}) recognised as {ranked[0][0]} (reference {ranked[0][1]})"
                    )
    subj = list(tests)
    rows3 = []
    for v in verbs:
        paper = PAPER_TABLE3[v]
        rows3.append([v] + [f"{counts[s][v]} ({paper['ABC'.index(s)]})" for s in subj])
    n_per = cfg["n_test"] * len(verbs)
    tot = {s: sum(counts[s].values()) for s in subj}
    paper_tot = {"A": 34, "B": 31, "C": 30}
    rows3.append(
        ["total"]
        + [
            f"{tot[s]}/{n_per} = {100 * tot[s] / n_per:.0f}% (paper {paper_tot[s]}/35 = {100 * paper_tot[s] / 35:.0f}%)"
            for s in subj
        ]
    )
    rows3.append(["verb only"] + [f"{sum(label_counts[s].values())}/{n_per}" for s in subj])
    results["recognition"] = {s: tot[s] / n_per for s in subj}
    results["recognition_counts"] = counts
    n_obj = np.mean([d.scene.n_objects for s in tests for v in verbs for d in tests[s][v]])
    report = [
        f"## Table 3: (verb, landmark) recognition with the TA-{cfg['n_train']} models",
        "",
        f"Ours (paper's in brackets, of 5). Mean objects per test scene {n_obj:.2f}; recognition takes "
        f"{1e3 * np.median(t_rec):.1f} ms per demo (median over {len(t_rec)}: every verb x candidate).",
        "",
        table(["verb"] + [f"R{s}-{cfg['n_test']}" for s in subj], rows3),
        "",
    ]
    if mistakes:
        report += ["Mistakes:", ""] + [f"- {m}" for m in mistakes] + [""]
    return report


def run(
    out: Path,
    random_state: int = 0,
    quick: bool = False,
    progress: bool = True,
    jobs: int = 1,
    repeats=None,
    *,
    seed=None,
    scheduler=None,
) -> dict:
    """Run experiment 1 of seed 000 and write its report and figures.

    Parameters
    ----------
    out : path-like
        Output folder: ``reference_verbs.md`` and ``reference_figures/verbs_*.png`` are written there.
    random_state : int, default 0
        Draws the data (the learner is deterministic); the repeats use random_state + 1, + 2, ...
    quick : bool, default False
        The small version the smoke tests run: 3 verbs (one per frame type), TA-7, 2 state counts, no Fig. 6.
    progress : bool, default True
        Show tqdm progress bars.
    jobs : int, default 1
        Threads for the cross-validation folds.
    repeats : int, optional
        Further data seeds to repeat Tables 2-3 on (default 10, 0 with ``quick``).
    seed : int, optional
        Deprecated alias of ``random_state``.
    scheduler : optional
        Where the model-selection grids and the repeats' data seeds run (hmmotion.parallel: None, "serial",
        "processes[:N]", "dask-local[:N]" (a local Dask cluster), a Dask scheduler address or Client); the results do
        not depend on it.

    Returns
    -------
    dict
        "config", "frame_types", "landmark_accuracy", "fig6" (not with ``quick``), "generation_error",
        "generation_types", "recognition" ({subject: accuracy}), "recognition_counts" and "report" (the
        markdown text, also printed).
    """
    random_state = _random_state(random_state, seed, "verbs.run")
    import matplotlib

    matplotlib.use("Agg")

    cfg, out, figs, ta, tests = _setup(out, random_state, quick, jobs, repeats, scheduler)
    try:
        return _run(cfg, out, figs, ta, tests, random_state, quick, progress)
    finally:
        if cfg.get("scheduler") is not None and cfg["scheduler"] is not scheduler:
            cfg["scheduler"].close()


def _run(cfg, out, figs, ta, tests, random_state, quick, progress) -> dict:
    """run() after the setup (stages 1-4 and the report)."""
    results: dict = {"config": {k: v for k, v in cfg.items() if k != "scheduler"}}
    report = [
        f"# Reference-point-dependent HMMs, experiment 1: the seven verbs (seed 000){' (quick)' if quick else ''}",
        "",
        provenance(module_argv("hmmotion.experiments.verbs")),
        "",
    ]
    rec, fit_all = _train(cfg, ta)
    models = rec.models_
    report += _table2(cfg, ta, models, fit_all, results)
    _fig8(cfg, models, figs)
    report += _fig9(cfg, ta, models, figs)
    report += _fig6(cfg, ta, figs, progress, results)
    report += _fig12(cfg, ta, tests["A"], figs, progress, results)
    report += _table3(cfg, rec, tests, results)
    if cfg["repeats"]:
        report += _repeats(cfg, random_state, progress)
    text = "\n".join(report)
    (out / "reference_verbs.md").write_text(text)
    print(text)
    results["report"] = text
    return results


def main(argv=None) -> int:
    """The command line: ``python -m hmmotion.experiments.verbs --out DIR [--seed N] [--quick]``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status, 0.
    """
    ap = argparse.ArgumentParser(prog="python -m hmmotion.experiments.verbs", description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="output folder (reference_verbs.md, reference_figures/)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--quick", action="store_true", help="3 verbs (one per frame type), 7 training demos, 2 state counts"
    )
    ap.add_argument("--jobs", type=int, default=1, help="threads for the cross-validation folds")
    ap.add_argument(
        "--repeats",
        type=int,
        default=None,
        help="further data seeds to repeat Tables 2-3 on (default 10, 0 with --quick)",
    )
    ap.add_argument(
        "--scheduler",
        default=None,
        help="where the grids run: serial, processes[:N], dask-local[:N] or a Dask scheduler address "
        "(hmmotion.parallel)",
    )
    a = ap.parse_args(argv)
    run(Path(a.out), a.seed, a.quick, jobs=a.jobs, repeats=a.repeats, scheduler=a.scheduler)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
