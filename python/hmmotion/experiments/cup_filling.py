"""Seed 002 sec. 4.3.2's cup filling in MuJoCo: affordance and success models learned by exploration.

Cups of several shapes and colours stand on a table in front of a Panda (hmmotion.sim.cups). Some afford filling
(open and upright) and some do not (turned over, closed by a lid, a flat plate). The arm holds a container of
small spheres above a cup and pours it: PoseIK places the TCP, then the last joint rolls the container over its
lip (a scripted motion, followed kinematically); the spheres and their contacts with container, cup and table are
simulated. Per seed 002 sec. 4.3.2:

- invariant features F(P), measured from offscreen renders (EGL, after mj_forward) of the cup alone, segmented by
  MuJoCo's segmentation render: ``colour`` (the saturation-weighted mean hue vector of the side view),
  ``aspect`` (the side silhouette's height / width) and ``opening`` (the share of the top view's inner pixels
  deeper than the silhouette's outline, from the depth render: "an opening visible from above");
- the varying feature G(P): ``fill``, the fraction of the spheres inside the cup (counted from the simulation
  every 40 ms from the start of the roll).

Exploration: the arm pours into every training cup; a pour succeeded if at least --success-fill of the spheres
end inside (the assistant's judgement of seed 002 sec. 4.3.2). hmmotion.affordance.AffordanceModel learns from the
invariant features of the cups it succeeded on (seed 002 eqs. 4.2-4.7) and SuccessModel from the fill courses of
the successful pours (d_n(t) = g_n(t + lag) - g_n(t) on a common time basis, seed 002 eqs. 4.8-4.9). On unseen cups (new
shapes, colours, sizes and poses, drawn with another seed) the experiment reports afford_A(X) and its decision
before any pour, then pours (also beside some affording cups: a pour that misses) and reports the success
decision from the fill course alone, both against the truth (affords = open and upright; success = the fill
criterion). Two readings: "literal" (alpha = 1, min_radius = 0: seed 002 eq. 4.5 as written) and
"widened": the affordance model with the named option min_radius (a floor on the cluster radii d of seed 002 eq. 4.5,
--feature-floor) and the success model with seed 002 eq. 4.5's alpha = --course-alpha.

    python -m hmmotion.experiments.cup_filling --out bench/results [--quick] [--seed 0]

writes OUT/cup_filling.md and OUT/cup_filling_figures/*.png.
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace
from pathlib import Path
from typing import Dict, List, Tuple

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from hmmotion._progress import bar  # noqa: E402
from hmmotion.affordance import AffordanceModel, SuccessModel  # noqa: E402
from hmmotion.experiments._report import module_argv, provenance, table  # noqa: E402
from hmmotion.sim.cups import Cup, CupWorld, PourSettings, invariant_features  # noqa: E402

#: name -> rgba
TRAIN_COLOURS = {
    "red": (0.85, 0.15, 0.15, 1.0),
    "blue": (0.15, 0.3, 0.85, 1.0),
    "green": (0.2, 0.7, 0.25, 1.0),
    "yellow": (0.9, 0.8, 0.1, 1.0),
}
TEST_COLOURS = {
    "purple": (0.6, 0.2, 0.8, 1.0),
    "orange": (0.95, 0.5, 0.1, 1.0),
    "cyan": (0.1, 0.75, 0.8, 1.0),
    "pink": (0.95, 0.4, 0.65, 1.0),
}
#: name -> (shape, radius m, height m, flare m)
TRAIN_SHAPES = {
    "mug": ("round", 0.045, 0.08, 0.0),
    "box": ("square", 0.04, 0.08, 0.0),
    "beaker": ("tapered", 0.04, 0.09, 0.02),
    "pot": ("round", 0.055, 0.055, 0.0),
    "vase": ("round", 0.045, 0.12, 0.0),
}
TEST_SHAPES = {
    "hexagon": ("hexagon", 0.045, 0.09, 0.0),
    "bowl": ("round", 0.065, 0.045, 0.0),
    "tall": ("square", 0.045, 0.13, 0.0),
    "wide-beaker": ("tapered", 0.045, 0.07, 0.025),
}
PLATE = ("plate", 0.08, 0.0, 0.0)
SNAPSHOTS = (0.0, 1.75, 1.9, 3.4)  # s from the start of the roll: the scene figure
CLUSTER_DISTANCE = {"colour": 0.3, "aspect": 0.2, "opening": 0.3}


def _cup(rng, name, shape_spec, colour, pose="upright", jitter=True) -> Cup:
    shape, r, h, flare = shape_spec
    k_r, k_h = (rng.uniform(0.92, 1.08), rng.uniform(0.9, 1.1)) if jitter else (1.0, 1.0)
    return Cup(
        name=name,
        shape=shape,
        radius=r * k_r,
        height=max(h * k_h, 0.01),
        rgba=colour,
        upside_down=pose == "upside-down",
        lid=pose == "lidded",
        yaw=float(rng.uniform(0.0, np.pi / 2)),
        xy=(float(rng.uniform(0.47, 0.6)), float(rng.uniform(-0.12, 0.12))),
        flare=flare * k_r,
    )


def cup_sets(seed: int, quick: bool) -> Tuple[List[Cup], List[Cup]]:
    """(training cups, unseen test cups): the test cups have other shapes, colours, sizes and poses (another
    random stream), each set with the affording and the non-affording kinds."""
    rng = np.random.default_rng([seed, 0])
    tr_colours = list(TRAIN_COLOURS.items())[: 2 if quick else 4]
    train: List[Cup] = []
    for sn, spec in TRAIN_SHAPES.items():
        for cn, rgba in tr_colours:
            train.append(_cup(rng, f"{cn}-{sn}", spec, rgba))
    poses = ("upside-down", "lidded") if not quick else ("upside-down",)
    for i, (sn, spec) in enumerate(TRAIN_SHAPES.items()):
        for j, pose in enumerate(poses):
            cn, rgba = tr_colours[(i + j) % len(tr_colours)]
            train.append(_cup(rng, f"{cn}-{sn}-{pose}", spec, rgba, pose))
    for cn, rgba in tr_colours[: 1 if quick else 2]:
        train.append(_cup(rng, f"{cn}-plate", PLATE, rgba))
    rng = np.random.default_rng([seed, 1])
    te_colours = list(TEST_COLOURS.items())
    shapes = list(TEST_SHAPES.items())[: 2 if quick else 4]
    test: List[Cup] = []
    for sn, spec in shapes:
        for cn, rgba in te_colours[: 2 if quick else 4]:
            test.append(_cup(rng, f"{cn}-{sn}", spec, rgba))
    if not quick:  # known shapes in new colours and poses
        for k, (sn, spec) in enumerate(TRAIN_SHAPES.items()):
            cn, rgba = te_colours[k % 4]
            test.append(_cup(rng, f"{cn}-{sn}", spec, rgba))
    for i, (sn, spec) in enumerate(shapes + ([] if quick else list(TRAIN_SHAPES.items())[:1])):
        for j, pose in enumerate(("upside-down", "lidded")):
            cn, rgba = te_colours[(i + j) % 4]
            test.append(_cup(rng, f"{cn}-{sn}-{pose}", spec, rgba, pose))
    for cn, rgba in te_colours[: 1 if quick else 3]:
        test.append(_cup(rng, f"{cn}-plate", PLATE, rgba))
    return train, test


def trial(cup: Cup, settings: PourSettings, offset=(0.0, 0.0)) -> Dict:
    """One cup in its own world: its invariant features from the renders, then one pour and its fill course."""
    world = CupWorld([cup], settings)
    try:
        views = world.views(cup.name)
        feats = invariant_features(views)
        res = world.pour(cup.name, offset=offset)
    finally:
        world.close()
    return {
        "cup": cup,
        "offset": tuple(offset),
        "features": feats,
        "views": views,
        "t": res.t,
        "fill": res.fill,
        "ik_ok": res.ik_ok,
    }


def run(a) -> Dict:
    """Explore the training cups, learn both models, decide on the unseen cups."""
    settings = PourSettings()
    train, test = cup_sets(a.seed, a.quick)
    rng = np.random.default_rng([a.seed, 2])
    misses = [c for c in test if c.affords_filling][:: 2 if not a.quick else 4]
    jobs = [("train", c, (0.0, 0.0)) for c in train] + [("test", c, (0.0, 0.0)) for c in test]
    for c in misses:  # pour off the centre: the lip 3-12 cm off in a random direction
        ang = rng.uniform(0, 2 * np.pi)
        dist = rng.uniform(0.03, 0.12)
        jobs.append(("miss", c, (dist * np.cos(ang), dist * np.sin(ang))))
    out: Dict[str, List[Dict]] = {"train": [], "test": [], "miss": []}
    with bar(True, len(jobs), "pours", unit="pour") as pb:
        for kind, cup, off in jobs:
            out[kind].append(trial(cup, settings, off))
            pb.update(1)
    for rows in out.values():
        for r in rows:
            r["success"] = bool(r["fill"][-1] >= a.success_fill)
    good = [r for r in out["train"] if r["success"]]
    if not good:
        raise SystemExit("cup_filling: no training pour succeeded; nothing to learn from")
    models: Dict[str, Tuple[AffordanceModel, SuccessModel]] = {}
    results = {"rows": out, "settings": settings, "models": models}
    for reading, literal in (("literal", True), ("widened", False)):
        kw = dict(min_relevance=a.min_relevance, threshold=a.threshold)
        aff = AffordanceModel(
            cluster_distance=dict(CLUSTER_DISTANCE), alpha=1.0, min_radius=0.0 if literal else a.feature_floor, **kw
        ).fit([r["features"] for r in good])
        suc = SuccessModel(
            cluster_distance=a.course_distance,
            lag=a.lag,
            n_samples=a.n_samples,
            alpha=1.0 if literal else a.course_alpha,
            **kw,
        ).fit([{"fill": r["fill"]} for r in good])
        models[reading] = (aff, suc)
    return results


def evaluate(results: Dict) -> Dict:
    rows = results["rows"]
    ev = {}
    for reading, (aff, suc) in results["models"].items():
        afford = [(r["cup"].name, aff.afford(r["features"]), r["cup"].affords_filling) for r in rows["test"]]
        execs = rows["test"] + rows["miss"]
        succ = [
            (
                r["cup"].name + (" (beside)" if r["offset"] != (0.0, 0.0) else ""),
                suc.success_score({"fill": r["fill"]}),
                r["success"],
            )
            for r in execs
        ]
        thr_a, thr_s = aff.threshold, suc.threshold
        ev[reading] = {
            "afford": afford,
            "success": succ,
            "afford_right": float(np.mean([(s >= thr_a) == t for _, s, t in afford])),
            "success_right": float(np.mean([(s >= thr_s) == t for _, s, t in succ])),
        }
    return ev


def _fmt(v) -> str:
    v = np.atleast_1d(v)
    return ", ".join(f"{x:.2f}" for x in v)


def _pose(c: Cup) -> str:
    if c.shape == "plate":
        return "flat"
    return "upside down" if c.upside_down else ("lidded" if c.lid else "upright")


def _cup_cells(r: Dict) -> List[str]:
    """A cup's name, shape, pose and invariant features, as table cells."""
    c, f = r["cup"], r["features"]
    return [c.name, c.shape, _pose(c), _fmt(f["colour"]), _fmt(f["aspect"]), _fmt(f["opening"])]


def report(results: Dict, ev: Dict, a, seconds: float) -> str:
    rows = results["rows"]
    s = results["settings"]
    lines = [
        "# Experiment 4: cup filling in MuJoCo (seed 002 sec. 4.3.2, eqs. 4.2-4.9)",
        "",
        provenance(module_argv("hmmotion.experiments.cup_filling")),
        "",
        f"{len(rows['train'])} training cups explored (one pour each), {len(rows['test'])} unseen cups, "
        f"{len(rows['miss'])} extra pours with the lip off the cup's centre; {s.n_spheres} spheres of "
        f"{s.sphere_radius * 1000:.0f} mm, time step {s.timestep * 1000:.0f} ms, roll {s.roll:.1f} rad in "
        f"{s.roll_time:.1f} s, hold {s.hold:.1f} s. Success = at least {a.success_fill:.0%} of the spheres end in "
        f"the cup. {seconds:.0f} s wall.",
        "",
        "Invariant features F(P), from the renders (see the module docstring): colour (2), aspect (1), opening (1). "
        "Varying feature G(P): fill.",
        "",
        "## Summary (unseen cups)",
        "",
    ]
    summ = []
    for reading, e in ev.items():
        aff, suc = results["models"][reading]
        summ.append(
            [
                reading,
                f"alpha {aff.alpha} / {suc.alpha}, min_radius {aff.min_radius} / {suc.min_radius}",
                f"{e['afford_right']:.1%} ({len(e['afford'])})",
                f"{e['success_right']:.1%} ({len(e['success'])})",
            ]
        )
    lines += [
        table(["reading", "seed 002 eq. 4.5 options (affordance / success)", "afford_A right", "success right"], summ)
    ]
    lines += ["", "Target: >= 95% right on unseen cups for both.", "", "## Exploration (training cups)", ""]
    tr = []
    for r in rows["train"]:
        tr.append(_cup_cells(r) + [f"{r['fill'][-1]:.2f}", "yes" if r["success"] else "no"])
    lines += [
        table(["cup", "shape", "pose", "colour", "aspect", "opening", "final fill", "success"], tr, numeric_from=3)
    ]
    lines += ["", "## Learned signatures (seed 002 eqs. 4.2-4.4) and inner models (seed 002 eqs. 4.7, 4.9)", ""]
    sig = []
    for reading, (aff, suc) in results["models"].items():
        if reading != "literal":
            continue
        for n, sg in list(aff.signatures_.items()) + list(suc.signatures_.items()):
            inner = n in aff.inner_model_ or n in suc.inner_model_
            cents = "; ".join(_fmt(c) for c in sg.centroids) if n != "fill" else f"{len(sg.counts)} course(s)"
            sig.append(
                [
                    n,
                    len(sg.counts),
                    ", ".join(str(w) for w in sg.counts),
                    _fmt(sg.radii),
                    cents,
                    f"{sg.relevance:.2f}",
                    "yes" if inner else "no",
                ]
            )
    lines += [table(["channel", "clusters", "w", "d", "centroids", "R_n", "in inner model"], sig, numeric_from=1)]
    lines += [
        "",
        f"min_relevance {a.min_relevance}; cluster distances {CLUSTER_DISTANCE} (features), {a.course_distance} "
        f"(fill courses: lag {a.lag} samples, {a.n_samples} points); decision threshold {a.threshold}.",
        "",
        "## Unseen cups: afford_A(X) (seed 002 eq. 4.6) before pouring",
        "",
    ]
    te = []
    for i, r in enumerate(rows["test"]):
        row = _cup_cells(r) + ["yes" if r["cup"].affords_filling else "no"]
        for reading, e in ev.items():
            _, sc, truth = e["afford"][i]
            ok = (sc >= results["models"][reading][0].threshold) == truth
            row.append(f"{sc:.2f} {'ok' if ok else 'WRONG'}")
        te.append(row)
    lines += [
        table(
            ["cup", "shape", "pose", "colour", "aspect", "opening", "affords (truth)"] + [f"afford_A {k}" for k in ev],
            te,
            numeric_from=3,
        )
    ]
    lines += ["", "## Unseen executions: success decision from the fill course", ""]
    ex = []
    execs = rows["test"] + rows["miss"]
    for i, r in enumerate(execs):
        row = [
            ev["literal"]["success"][i][0],
            _fmt(np.hypot(*r["offset"])),
            f"{r['fill'][-1]:.2f}",
            "yes" if r["success"] else "no",
        ]
        for reading, e in ev.items():
            _, sc, truth = e["success"][i]
            ok = (sc >= results["models"][reading][1].threshold) == truth
            row.append(f"{sc:.2f} {'ok' if ok else 'WRONG'}")
        ex.append(row)
    lines += [
        table(["execution", "lip off centre (m)", "final fill", "success (truth)"] + [f"score {k}" for k in ev], ex)
    ]
    return "\n".join(lines)


def plot(results: Dict, ev: Dict, a, folder: Path) -> List[Path]:
    """The scene, the fill courses with the expected course, the decisions, the features."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    rows = results["rows"]
    paths = []
    # 1. the scene: some unseen cups on the table, the arm pouring into one of them
    gallery = [r["cup"] for r in rows["test"]][:8]
    spots = [(0.48 + 0.13 * (i // 4), -0.21 + 0.14 * (i % 4)) for i in range(len(gallery))]
    gallery = [replace(c, xy=p) for c, p in zip(gallery, spots)]
    world = CupWorld(gallery, results["settings"])
    try:
        target = next(c.name for c in gallery if c.affords_filling)
        res = world.pour(target, snapshots=SNAPSHOTS)
    finally:
        world.close()
    fig, ax = plt.subplots(1, 4, figsize=(16, 3.6))
    for axi, img, t in zip(ax, res.snapshots, SNAPSHOTS):
        axi.imshow(img)
        axi.set_title(f"t = {t:.1f} s after the roll starts")
        axi.axis("off")
    fig.suptitle(f"The Panda pours {results['settings'].n_spheres} spheres into {target!r} (MuJoCo, unseen cups)")
    fig.tight_layout()
    p = folder / "cup_filling_scene.png"
    fig.savefig(p, dpi=150)
    plt.close(fig)
    paths.append(p)
    # 2. the fill courses and the changes d(t) with the expected course E(t)
    aff, suc = results["models"]["literal"]
    fig, ax = plt.subplots(1, 3, figsize=(16, 4.5))
    for r in rows["train"]:
        ax[0].plot(r["t"], r["fill"], color="tab:blue" if r["success"] else "tab:red", alpha=0.6, lw=1)
    ax[0].plot([], [], color="tab:blue", label="success (training)")
    ax[0].plot([], [], color="tab:red", label="failure (training)")
    ax[0].axhline(a.success_fill, color="k", ls=":", lw=1, label="success criterion")
    ax[0].set(
        title="Exploration: fill level g_fill(t)",
        xlabel="time from the start of the roll (s)",
        ylabel="fill (fraction of spheres)",
    )
    ax[0].legend(loc="upper left", fontsize=8)
    u = np.linspace(0, 1, a.n_samples)
    from hmmotion.affordance import _changes

    for r in rows["train"]:
        if r["success"]:
            ax[1].plot(u, _changes(r["fill"][:, None], a.lag, a.n_samples), color="0.6", lw=1)
    for k in range(len(suc.signatures_["fill"].counts)):
        ax[1].plot(
            u,
            suc.expected_course("fill", k)[:, 0],
            color="k",
            lw=2.5,
            label=f"E_fill(t), cluster {k} (w = {suc.signatures_['fill'].counts[k]})",
        )
    ax[1].plot([], [], color="0.6", label="d_fill(t) of successful pours")
    ax[1].set(
        title="Success model: d(t) = g(t + lag) - g(t), E(t)",
        xlabel="normalised time",
        ylabel="change of fill over the lag",
    )
    ax[1].set_ylim(-0.1, 1.35)  # room for the legend above the courses
    ax[1].legend(loc="upper left", fontsize=8)
    thr = suc.threshold
    execs = rows["test"] + rows["miss"]
    for i, r in enumerate(execs):
        sc = ev["literal"]["success"][i][1]
        ax[2].plot(
            u,
            _changes(r["fill"][:, None], a.lag, a.n_samples),
            color="tab:green" if sc >= thr else "tab:red",
            alpha=0.7,
            lw=1,
        )
    ax[2].plot(u, suc.expected_course("fill", 0)[:, 0], color="k", lw=2.5, label="E_fill(t)")
    ax[2].plot([], [], color="tab:green", label="decided: success")
    ax[2].plot([], [], color="tab:red", label="decided: failure")
    ax[2].set(
        title="Unseen executions (literal reading)", xlabel="normalised time", ylabel="change of fill over the lag"
    )
    ax[2].set_ylim(-0.1, 1.35)
    ax[2].legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    p = folder / "cup_filling_courses.png"
    fig.savefig(p, dpi=150)
    plt.close(fig)
    paths.append(p)
    # 3. the decisions
    fig, ax = plt.subplots(2, 1, figsize=(14, 8))
    for axi, key, title in (
        (ax[0], "afford", "afford_A(X) on unseen cups"),
        (ax[1], "success", "success score of unseen executions"),
    ):
        items = ev["literal"][key]
        items_f = ev["widened"][key]
        x = np.arange(len(items))
        truth = np.array([t for _, _, t in items])
        axi.bar(
            x - 0.2,
            [s for _, s, _ in items],
            0.4,
            color=np.where(truth, "tab:green", "tab:red"),
            label="literal (bar colour: truth)",
        )
        axi.bar(
            x + 0.2,
            [s for _, s, _ in items_f],
            0.4,
            color=np.where(truth, "tab:green", "tab:red"),
            alpha=0.45,
            label="widened",
        )
        axi.axhline(a.threshold, color="k", ls="--", lw=1, label="threshold")
        axi.set_xticks(x)
        axi.set_xticklabels([n for n, _, _ in items], rotation=60, ha="right", fontsize=7)
        axi.set(title=title + " (green: truth yes, red: truth no)", ylabel="score", ylim=(0, 1.25))
        axi.legend(loc="upper right", fontsize=8, ncol=3)  # above the bars (ylim 1.25)
    fig.tight_layout()
    p = folder / "cup_filling_decisions.png"
    fig.savefig(p, dpi=150)
    plt.close(fig)
    paths.append(p)
    # 4. the features and what the renders look like
    fig = plt.figure(figsize=(15, 7.5))
    ax1 = fig.add_subplot(2, 3, 1)
    ax2 = fig.add_subplot(2, 3, 2)
    for group, marker in (("train", "o"), ("test", "^")):
        for r in rows[group]:
            f = r["features"]
            col = "tab:green" if r["cup"].affords_filling else "tab:red"
            ax1.scatter(f["aspect"][0], f["opening"][0], marker=marker, color=col, alpha=0.7)
            ax2.scatter(f["colour"][0], f["colour"][1], marker=marker, color=col, alpha=0.7)
    for axi in (ax1, ax2):
        axi.scatter([], [], marker="o", color="0.4", label="training")
        axi.scatter([], [], marker="^", color="0.4", label="unseen")
        axi.scatter([], [], marker="s", color="tab:green", label="affords (truth)")
        axi.scatter([], [], marker="s", color="tab:red", label="does not")
    ax1.legend(loc="center right", fontsize=8)  # where the panels have no points
    ax2.legend(loc="center", fontsize=8)
    ax1.set(
        title="Shape channels", xlabel="aspect: silhouette height / width (1)", ylabel="opening: recessed share (1)"
    )
    ax2.set(title="Colour channel", xlabel="s cos(2 pi h) (1)", ylabel="s sin(2 pi h) (1)")
    picks = [r for r in rows["test"]][:: max(1, len(rows["test"]) // 4)][:4]
    for k, r in enumerate(picks[:2]):
        v = r["views"]
        axi = fig.add_subplot(2, 3, 3 + k * 3) if k == 0 else fig.add_subplot(2, 3, 6)
        d = np.where(v["top_mask"], v["top_depth"], np.nan)
        im = axi.imshow(d * 1000, cmap="viridis")
        fig.colorbar(im, ax=axi, label="depth (mm)")
        axi.set(title=f"top depth: {r['cup'].name}", xlabel="pixel", ylabel="pixel")
    for k, r in enumerate(picks[:2]):
        axi = fig.add_subplot(2, 3, 4 + k)
        axi.imshow(r["views"]["side_rgb"])
        axi.set(title=f"side view: {r['cup'].name}", xlabel="pixel", ylabel="pixel")
    fig.tight_layout()
    p = folder / "cup_filling_features.png"
    fig.savefig(p, dpi=150)
    plt.close(fig)
    paths.append(p)
    return paths


def main(argv=None) -> int:
    """Run the experiment; see the module docstring.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0.
    """
    ap = argparse.ArgumentParser(
        prog="python -m hmmotion.experiments.cup_filling",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--out", default="bench/results", help="folder for cup_filling.md and the figures")
    ap.add_argument("--quick", action="store_true", help="fewer cups and colours (CI)")
    ap.add_argument("--seed", type=int, default=0, help="draws the cups' sizes, poses and the off-centre pours")
    ap.add_argument(
        "--success-fill", type=float, default=0.4, help="a pour succeeded if this share of spheres ends in the cup"
    )
    ap.add_argument(
        "--min-relevance", type=float, default=0.5, help="seed 002 eqs. 4.7/4.9: channels with R_n above this are kept"
    )
    ap.add_argument("--threshold", type=float, default=0.5, help="afford_A / success score at or above this: yes")
    ap.add_argument("--course-distance", type=float, default=1.0, help="cluster distance of the fill courses")
    ap.add_argument("--lag", type=int, default=25, help="d(t) = g(t + lag) - g(t), in samples of 40 ms (25: 1 s)")
    ap.add_argument("--n-samples", type=int, default=20, help="the common time basis of d(t)")
    ap.add_argument("--feature-floor", type=float, default=0.15, help="min_radius of the widened affordance model")
    ap.add_argument(
        "--course-alpha", type=float, default=1.5, help="alpha (seed 002 eq. 4.5) of the widened success model"
    )
    a = ap.parse_args(argv)
    from hmmotion.sim import rendering_available

    ok, why = rendering_available()
    if not ok:
        raise SystemExit(f"python -m hmmotion.experiments.cup_filling: error: {why}")
    t0 = time.perf_counter()
    results = run(a)
    ev = evaluate(results)
    text = report(results, ev, a, time.perf_counter() - t0)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "cup_filling.md").write_text(text + "\n")
    plot(results, ev, a, out / "cup_filling_figures")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
