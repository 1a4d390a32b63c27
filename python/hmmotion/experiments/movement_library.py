"""LASA as a movement library (seed 002 sec. 4.5.2): leave-one-out generation against ProMP, DMP, GMR, HMM+MLPG.

For each LASA shape and each of its 7 demonstrations: build a library of the other 6 and generate the held-out
demonstration from its query q = [x_start, x_end, T] (seed 002 eq. 4.11); compare with the held-out
demonstration by seed 000 eq. 14's D (mean Euclidean distance in mm after resampling to its 1000 frames) and by
the start and end errors. All methods in the same run, on the same folds; every model sees the demonstrations
time-normalised to --frames frames and is told the held-out start and end:

- library: hmmotion.MovementLibrary (N = --n-basis uniform cubic B-splines, tricube LWR with seed 002 eqs.
  4.16/4.18, start and end imposed by seed 002 eq. 4.14). Literal (support_widening = 0): a held-out query outside
  every example's support has no answer (counted, and left out of that column's mean); "library-w": the named
  extension support_widening = --widening, which answers every query; "library-x": the named extensions of
  docs/notes/movement.md together, support_widening = --widening, bandwidth_neighbours = "loo" (a_i = the distance
  to the k-th nearest example, k chosen by leave-one-out over the 6 training examples, inside the fold) and
  end_correction = "linear" (eq. 4.14 imposed by the straight-line blend of the end residuals); the ablations
  "library-k" (widening + k by leave-one-out, the literal projection) and "library-l" (widening + the linear end
  correction, the literal k = 1); "library-e": library-x with residual_correction = "exact" (the k = 1 tricube
  interpolation of the k-th-neighbour residuals at the examples, so that every example reproduces itself: the
  configuration meant to meet both of issue 16's targets). The 'M(q_i) = M_i' table gives, per library column,
  the largest |b(q_i) - b_i| over every fold's training examples (spline coefficients in mm; the B-splines sum
  to 1, so it bounds the sampled difference).
- promp: movement_primitives' ProMP (20 weights per dimension, its default recipe: imitate all demonstrations),
  conditioned on the start at t = 0 and on the end at t = 1 (condition_position twice, as its documentation does
  for via-points).
- dmp: movement_primitives' DMP (50 weights per dimension, imitating one demonstration as it is meant to), configured
  with the held-out start and goal: "dmp-near" imitates the training demonstration whose start is nearest the
  query's, "dmp-mean" the mean of the time-normalised training demonstrations.
- gmr: the gmr package's Gaussian mixture regression over [query; spline coefficients] (the same N), one full
  component with oracle-approximating shrinkage (6 examples of dimension 5 + 2 N: more components cannot be
  estimated), predicting the coefficients from the query; the ends are not imposed (GMR has no constraints).
- hmm: hmmotion's GaussianHMM (left-to-right, diag, K = --K states on [x, x', x'']) and MLPG generation with the
  start and end frames imposed (hmmotion.trajectory.generate(start=, end=)), the mean Viterbi durations.

    python -m hmmotion.experiments.movement_library --out bench/results [--quick] [--shapes Angle,Sine]

writes OUT/movement_library.md and OUT/movement_library_figures/*.png. The peers come with the experiments extra
(pip install "hmmotion[experiments]": movement_primitives, gmr).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import hmmotion
from hmmotion.experiments._report import module_argv, provenance, require_optional, table
from hmmotion.metrics import generation_error
from hmmotion.movement import MovementLibrary

PEERS = ("movement_primitives", "gmr")
QUICK_SHAPES = ("Angle", "CShape", "Sine")
METHODS = (
    "library",
    "library-w",
    "library-k",
    "library-l",
    "library-x",
    "library-e",
    "promp",
    "dmp-near",
    "dmp-mean",
    "gmr",
    "hmm",
)
PEER_METHODS = ("promp", "dmp-near", "dmp-mean", "gmr")
LIBRARY_METHODS = ("library", "library-w", "library-k", "library-l", "library-x", "library-e")
#: the extension columns: (column, bandwidth_neighbours, end_correction, residual_correction)
EXTENSIONS = (
    ("library-k", "loo", "projection", "none"),
    ("library-l", 1, "linear", "none"),
    ("library-x", "loo", "linear", "none"),
    ("library-e", "loo", "linear", "exact"),
)


def _config(quick: bool) -> dict:
    if quick:
        return dict(shapes=QUICK_SHAPES, folds=(0, 3), frames=100, n_iter=10)
    return dict(shapes=None, folds=tuple(range(7)), frames=200, n_iter=30)


# ---- the peers ---------------------------------------------------------------------------------------------


def promp_generate(train, start, end, n):
    from movement_primitives.promp import ProMP

    Ys = np.stack(train)
    Ts = np.tile(np.linspace(0.0, 1.0, n), (len(train), 1))
    p = ProMP(n_dims=Ys.shape[2], n_weights_per_dim=20)
    p.imitate(Ts, Ys)
    p = p.condition_position(np.asarray(start), t=0.0, t_max=1.0)
    p = p.condition_position(np.asarray(end), t=1.0, t_max=1.0)
    return p.mean_trajectory(np.linspace(0.0, 1.0, n))


def dmp_generate(demo, start, end, n):
    from movement_primitives.dmp import DMP

    dt = 1.0 / (n - 1)
    d = DMP(n_dims=demo.shape[1], execution_time=1.0, dt=dt, n_weights_per_dim=50)
    d.imitate(np.linspace(0.0, 1.0, n), demo)
    d.configure(start_y=np.asarray(start), goal_y=np.asarray(end))
    _, Y = d.open_loop()
    return hmmotion.resample(np.asarray(Y), n)


def gmr_generate(train, queries, query, n_basis, n, seed):
    from gmr import GMM

    from hmmotion import _core

    fit = _core.trajectory.fit_bsplines(train, _bspline_settings(n_basis))
    C = np.stack([c.ravel() for c in fit["coef"]])
    X = np.hstack([queries, C])
    g = GMM(n_components=1, random_state=seed)
    g.from_samples(X, oracle_approximating_shrinkage=True)
    coef = g.predict(np.arange(queries.shape[1]), query[None, :])[0].reshape(n_basis, -1)
    return _core.trajectory.bspline_evaluate(coef, np.linspace(0.0, 1.0, n))


def _bspline_settings(n_basis):
    from hmmotion import _core

    st = _core.trajectory.BSplineFitSettings()
    st.n_basis = n_basis
    return st


def hmm_generate(train, start, end, n, dt, K, n_iter, seed):
    feats = [hmmotion.dynamic_features(d, dt) for d in train]
    layout = hmmotion.feature_layout(train[0].shape[1], dt)
    m = hmmotion.GaussianHMM(n_states=K, n_iter=n_iter, random_state=seed).fit(feats, feature_layout=layout)
    return m.generate(n_frames=n, start=start, end=end)


def extended_library(
    n_basis, widening, bandwidth_neighbours="loo", end_correction="linear", residual_correction="none"
):
    """The library with the named extensions (the "library-x" column by default): widened support, k by
    leave-one-out, linear end correction (and, "library-e", the exact residual correction)."""
    return MovementLibrary(
        n_basis=n_basis,
        support_widening=widening,
        bandwidth_neighbours=bandwidth_neighbours,
        end_correction=end_correction,
        residual_correction=residual_correction,
    )


def self_error(lib) -> float:
    """max_i max |b(q_i) - b_i| of a fitted library (M(q_i) = M_i of issue 16's first target, in the data's unit)."""
    core = lib.library_
    return max(float(np.abs(core.query(q)["coef"] - b).max()) for q, b in zip(core.queries, core.coefficients))


# ---- run ---------------------------------------------------------------------------------------------------


def library_columns(train, durations, start, end, T, n, n_basis, widening):
    """Every library column's generation for the query [start, end, T] from the examples ``train`` (durations
    ``durations``): the literal library (for its query points), {column: (n, D)}, literal failed (no kernel
    support), {column: :func:`self_error`}."""
    gens = {}
    lib = MovementLibrary(n_basis=n_basis).fit(train, durations=durations)
    selfe = {"library": self_error(lib)}
    q = lib.make_query(start, end, T)
    failed = False
    try:
        gens["library"] = lib.generate_query(q, n)
    except hmmotion.InvalidArgumentError:
        failed = True
    libw = MovementLibrary(n_basis=n_basis, support_widening=widening).fit(train, durations=durations)
    gens["library-w"] = libw.generate_query(q, n)
    selfe["library-w"] = self_error(libw)
    for m, k, corr, res in EXTENSIONS:
        lib_m = extended_library(n_basis, widening, k, corr, res).fit(train, durations=durations)
        gens[m] = lib_m.generate_query(q, n)
        selfe[m] = self_error(lib_m)
    return lib, q, gens, failed, selfe


def fold_cell(train, y, T, dt, n, n_basis, widening, K, n_iter, seed):
    """Grid cell ("shape", name, "fold", i): every method's generation of the held-out demonstration ``y`` from
    the library of ``train``, as plain data ({method: (n, 2) array}, library failed, {library column:
    :func:`self_error`}). Pure: the seeds are fixed arguments, so where and in which order the cells run cannot
    change a result."""
    start, end = y[0], y[-1]
    lib, q, gens, failed, selfe = library_columns(train, np.full(len(train), T), start, end, T, n, n_basis, widening)
    gens["promp"] = promp_generate(train, start, end, n)
    starts = np.array([d[0] for d in train])
    near = train[int(np.argmin(np.linalg.norm(starts - start, axis=1)))]
    gens["dmp-near"] = dmp_generate(near, start, end, n)
    gens["dmp-mean"] = dmp_generate(np.mean(train, axis=0), start, end, n)
    gens["gmr"] = gmr_generate(train, lib.queries_, q, n_basis, n, seed)
    gens["hmm"] = hmm_generate(train, start, end, n, dt, K, n_iter, seed)
    return {k: np.asarray(v, dtype=float) for k, v in gens.items()}, failed, selfe


def self_rows(selfe):
    """The 'M(q_i) = M_i' table rows from {library column: [self_error per fold]}."""
    return [[m, f"{max(selfe[m]):.2e}", "yes" if max(selfe[m]) <= 1e-9 else "no"] for m in LIBRARY_METHODS]


def run(cfg, args, scheduler=None):
    """Every shape x held-out fold as a grid cell (:func:`fold_cell`) on the executor ``scheduler`` names
    (hmmotion.parallel: None/"serial", "processes[:N]", "dask-local[:N]", a Dask address or Client); the
    results are combined in grid order, so they do not depend on it."""
    from hmmotion.datasets import lasa_shape_names, load_lasa
    from hmmotion.parallel import Cell, run_grid

    names = list(cfg["shapes"] or lasa_shape_names())
    data = load_lasa(names)
    n = cfg["frames"]
    err = {m: {s: [] for s in names} for m in METHODS}
    ends = {m: [] for m in METHODS}
    failed = {s: 0 for s in names}
    selfe = {m: [] for m in LIBRARY_METHODS}
    examples = {}
    cells, held = [], []
    for name in names:
        s = data[name]
        full = [np.asarray(p, dtype=float) for p in s.pos]
        T = s.dt * (full[0].shape[0] - 1)
        dt = T / (n - 1)
        small = hmmotion.time_normalize(full, n)
        for i in cfg["folds"]:
            train = [d for j, d in enumerate(small) if j != i]
            args_i = (train, full[i], T, dt, n, args.n_basis, args.widening, args.K, cfg["n_iter"], args.seed)
            cells.append(Cell(("shape", name, "fold", i), fold_cell, args_i))
            held.append((name, i, train, full[i]))
    outs = run_grid(cells, scheduler, desc="LASA folds", progress=True)
    for (name, i, train, y), (gens, lib_failed, self_i) in zip(held, outs):
        start, end = y[0], y[-1]
        failed[name] += int(lib_failed)
        for m, v in self_i.items():
            selfe[m].append(v)
        for m, g in gens.items():
            err[m][name].append(generation_error(y, g))
            ends[m].append((np.linalg.norm(g[0] - start), np.linalg.norm(g[-1] - end)))
        if i == cfg["folds"][0]:
            examples[name] = (train, y, gens)
    return names, err, ends, failed, examples, selfe


def report(cfg, args, names, err, ends, failed, elapsed, selfe):
    def mean_of(m, s):
        return float(np.mean(err[m][s])) if err[m][s] else float("nan")

    rows = []
    for s in names:
        rows.append([s] + [f"{mean_of(m, s):.2f}" for m in METHODS] + [f"{failed[s]}/{len(cfg['folds'])}"])
    shape_means = {m: np.array([mean_of(m, s) for s in names]) for m in METHODS}
    overall = {m: float(np.nanmean(shape_means[m])) for m in METHODS}
    rows.append(["**mean over shapes**"] + [f"**{overall[m]:.2f}**" for m in METHODS] + [f"{sum(failed.values())}"])
    # the literal library's mean covers only the folds it answered; on exactly those folds, every method:
    answered = [(s, k) for s in names for k in range(len(err["library"][s]))]
    best_peer = min(PEER_METHODS, key=lambda m: overall[m])
    ratio_rows = []
    for m in LIBRARY_METHODS:
        ratio_rows.append(
            [m]
            + [f"{overall[m] / overall[p]:.3f}" for p in PEER_METHODS]
            + [f"{overall[m] / overall['hmm']:.3f}", best_peer]
        )
    end_rows = []
    for m in METHODS:
        e = np.array(ends[m]) if ends[m] else np.full((1, 2), np.nan)
        end_rows.append(
            [m, f"{e[:, 0].max():.2e}", f"{e[:, 1].max():.2e}", f"{e[:, 0].mean():.2e}", f"{e[:, 1].mean():.2e}"]
        )
    n_folds = len(names) * len(cfg["folds"])
    text = "\n\n".join(
        [
            "# LASA as a movement library, leave-one-out (seed 002 sec. 4.5.2; error: seed 000 eq. 14, mm)",
            provenance(module_argv("hmmotion.experiments.movement_library")),
            f"{len(names)} shapes x {len(cfg['folds'])} folds ({n_folds}); train on 6 demos, generate the held-out "
            f"one from its [start, end, T]; every model sees {cfg['frames']} frames per demo; N = {args.n_basis} "
            f"splines; widening rho = {args.widening}; HMM K = {args.K}; {elapsed / 60:.1f} min. Methods: see the "
            "module docstring. 'library' is the literal seed 002 (no answer outside every kernel support: "
            "'no support' counts those folds, left out of its mean; the literal library answered "
            f"{len(answered)} of {n_folds} folds).",
            table(["shape", *METHODS, "no support"], rows),
            "Ratio of the library's mean error to each peer's (below 1: the library is better); best peer: "
            f"{best_peer}.",
            table(["library", *PEER_METHODS, "hmm", "best peer"], ratio_rows),
            "Start and end errors (mm): max and mean over folds.",
            table(["method", "start max", "end max", "start mean", "end mean"], end_rows),
            "M(q_i) = M_i: max over every fold's training examples of max |b(q_i) - b_i| (mm, spline coefficients); "
            "issue 16's target is 1e-9.",
            table(["library", "max abs", "<= 1e-9"], self_rows(selfe)),
        ]
    )
    return text, overall, best_peer


def plot(examples, folder: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    names = list(examples)[:6]
    cols = min(3, len(names))
    rows = (len(names) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 4.4 * rows), squeeze=False)
    styles = {
        "library-w": ("r", "-", 2),
        "library-x": ("orange", "-", 2),
        "library-e": ("brown", "--", 1.5),
        "promp": ("g", "--", 1),
        "dmp-near": ("c", "--", 1),
        "gmr": ("m", ":", 1.5),
        "hmm": ("b", "-.", 1),
    }
    for ax, name in zip(axes.ravel(), names):
        train, y, gens = examples[name]
        for j, d in enumerate(train):
            ax.plot(d[:, 0], d[:, 1], color="0.75", lw=1, label="library examples" if j == 0 else None)
        ax.plot(y[:, 0], y[:, 1], "k", lw=2, label="held-out demo")
        for m, (c, ls, lw) in styles.items():
            if m in gens:
                ax.plot(
                    gens[m][:, 0],
                    gens[m][:, 1],
                    color=c,
                    ls=ls,
                    lw=lw,
                    label=f"{m} ({generation_error(y, gens[m]):.2f} mm)",
                )
        ax.plot(*y[0], "ko")
        ax.set_title(f"LASA {name}, fold 0")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
    for ax in axes.ravel()[len(names) :]:
        ax.set_visible(False)
    fig.suptitle("Movement library (seed 002 sec. 4.5.2) against ProMP, DMP, GMR and HMM+MLPG: leave-one-out")
    fig.tight_layout()
    fig.savefig(folder / "lasa_movement_library.png", dpi=150)
    plt.close(fig)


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
        prog="python -m hmmotion.experiments.movement_library",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--out", default="bench/results", help="folder for movement_library.md and the figures")
    ap.add_argument("--quick", action="store_true", help="3 shapes, 2 folds, 100 frames (CI)")
    ap.add_argument("--shapes", default=None, help="comma-separated shape names (default: all 30)")
    ap.add_argument("--n-basis", type=int, default=20, help="B-spline basis functions N")
    ap.add_argument("--widening", type=float, default=2.0, help="support_widening of the library-w column")
    ap.add_argument("--K", type=int, default=10, help="states of the HMM column")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--scheduler",
        default=None,
        help="where the shape x fold cells run: serial, processes[:N], dask-local[:N] or a Dask scheduler address "
        "(hmmotion.parallel); the results do not depend on it",
    )
    a = ap.parse_args(argv)
    require_optional(PEERS, "python -m hmmotion.experiments.movement_library")
    from hmmotion.parallel import check_scheduler

    check_scheduler(a.scheduler)
    cfg = _config(a.quick)
    if a.shapes:
        cfg["shapes"] = tuple(a.shapes.split(","))
    t0 = time.perf_counter()
    names, err, ends, failed, examples, selfe = run(cfg, a, a.scheduler)
    text, overall, best = report(cfg, a, names, err, ends, failed, time.perf_counter() - t0, selfe)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "movement_library.md").write_text(text + "\n")
    plot(examples, out / "movement_library_figures")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
