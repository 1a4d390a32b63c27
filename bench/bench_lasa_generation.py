"""Generation error on LASA, leave-one-out (issue 3; seed 000 eq. 14).

For each of the 30 LASA shapes and each of its 7 demonstrations: train on the other 6, generate from the
held-out demonstration's start point, and compare with the held-out demonstration by seed 000 eq. 14 (mean Euclidean
distance in mm after resampling to its 1000 frames). Methods, all in this one run:

- mean: the mean of the time-normalised training demonstrations (ignores the start point);
- promp: movement_primitives' ProMP conditioned on the start point at t = 0, with model selection by the same
  inner leave-one-out the generator uses (each training demonstration generated from its own start point by a
  ProMP fitted on the others, scored by seed 000 eq. 14): the number of basis functions per dimension
  (--promp-weights) and the start observation's variance in `condition_position` (y_cov, --promp-ycov, mm^2;
  0: exact conditioning), the regularisation of the conditioning (ProMP's `imitate` has none to set);
- promp-20: the naive recipe, 20 weights per dimension and exact conditioning (labelled; issue 3's column);
- hmm: a plain left-to-right GaussianHMM on [x, x', x''] (diag), MLPG from the start point with the mean
  Viterbi durations (seed 000 as published), K states;
- hmmotion: first the branch: average-linkage clustering of the training paths, cut where one merge is more
  than 4x higher than the one before (so Multi_Models_1 splits into its three branches, single-motion shapes
  stay whole), keeping the branch whose training start points are nearest the given start. Then, on that
  branch, an inner leave-one-out over its training demonstrations (each left-out demo generated from its own
  start point; seed 000 sec. 3.1, uses leave-one-out for K too, by likelihood) scores left-to-right
  HMMs with K states and `StartAdaptedGenerator` settings (ridge, start-adapted durations). A branch of at
  least 5 demonstrations (every single-motion shape) then uses the start-conditioned full-covariance HMM
  (`StartConditionedHMM`, states over [x, x', x'', x(0)], Gaussian conditioning on the start) with the K the
  plain model scored best; a smaller branch (the Multi_Models shapes: 1-4 demos, too few to estimate a 2-D
  start covariance per state) uses the best-scoring (K, ridge, durations) directly; a branch of 1-2
  demonstrations uses the smallest K, unadapted. Nothing is tuned on the held-out demonstration.
  `--start-conditioned` adds a column with `StartConditionedHMM` on every chosen branch.

To keep the run to minutes on 2 shared cores: demonstrations are time-normalised to --frames frames (default
200) for every model (the ProMP too), EM runs at most --n-iter iterations (default 30), and errors are measured
against the full 1000-frame held-out demonstration (the generated trajectory is resampled to it, seed 000 eq. 14).
`--figures DIR` writes one PNG per shape (fold 0: training demos, held-out demo, generated trajectories, the
hmmotion model's state Gaussians as 1-sigma ellipses of x, x', x'' like seed 000's Fig. 5).

    python bench/bench_lasa_generation.py [--shapes Angle,Sine | --quick] [--frames 200]
        [--out bench/results/lasa_generation.md]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

import hmmotion
from hmmotion.datasets import lasa_shape_names, load_lasa
from hmmotion.generation import MotionGenerator, _Conditioned
from hmmotion.metrics import generation_error

sys.path.insert(0, str(Path(__file__).parent))
from _common import write_markdown  # noqa: E402

RESULTS = Path(__file__).parent / "results"
N_ITER = 30  # EM iterations (set from --n-iter)
QUICK_SHAPES = ("Angle", "CShape", "Sine", "Multi_Models_1", "Multi_Models_2")  # --quick


# ---- baselines ----------------------------------------------------------------------------------------


def mean_demo(train, n):
    return np.mean(hmmotion.time_normalize(train, n), axis=0)


PROMP_WEIGHTS = (5, 10, 20)  # basis functions per dimension compared (set from --promp-weights)
PROMP_YCOV = (0.0, 1.0, 4.0, 16.0)  # start observation variances compared, mm^2 (set from --promp-ycov)


def promp_fit(train, n, n_weights):
    from movement_primitives.promp import ProMP

    Ys = np.stack(hmmotion.time_normalize(train, n))
    Ts = np.tile(np.linspace(0.0, 1.0, n), (len(train), 1))
    p = ProMP(n_dims=Ys.shape[2], n_weights_per_dim=n_weights)
    p.imitate(Ts, Ys)
    return p


def promp_condition(p, start, n, y_cov=0.0):
    start = np.asarray(start, dtype=float)
    cov = None if y_cov == 0 else y_cov * np.eye(start.size)
    c = p.condition_position(start, y_cov=cov, t=0.0, t_max=1.0)
    return c.mean_trajectory(np.linspace(0.0, 1.0, n))


def promp_generate(train, start, n, n_weights=20):
    """The naive recipe: a fixed number of weights, exact conditioning on the start."""
    return promp_condition(promp_fit(train, n, n_weights), start, n)


def promp_select(train, start, n, weights=None, y_covs=None):
    """ProMP at its best: (n_weights, y_cov) chosen by the generator's inner leave-one-out over ``train`` (each
    left-out demonstration generated from its own start by a ProMP fitted on the others, scored by seed 000
    eq. 14), then fitted on all of ``train`` and conditioned on ``start``. Returns (trajectory, (n_weights, y_cov))."""
    weights = PROMP_WEIGHTS if weights is None else weights
    y_covs = PROMP_YCOV if y_covs is None else y_covs
    errs = {(w, y): [] for w in weights for y in y_covs}
    for w in weights:
        for i in range(len(train)):
            p = promp_fit([d for j, d in enumerate(train) if j != i], n, w)
            for y in y_covs:
                errs[(w, y)].append(generation_error(train[i], promp_condition(p, train[i][0], n, y)))
    best = min(errs, key=lambda c: np.mean(errs[c]))
    return promp_condition(promp_fit(train, n, best[0]), start, n, best[1]), best


# ---- hmmotion -----------------------------------------------------------------------------------------


def features(demo, dt):
    return hmmotion.dynamic_features(demo, dt, return_layout=True)


def fit_plain(train, dt, K):
    feats = [features(d, dt)[0] for d in train]
    layout = hmmotion.feature_layout(2, dt)
    return hmmotion.GaussianHMM(n_states=K, n_iter=N_ITER, random_state=0).fit(feats, feature_layout=layout)


class PlainHMM:
    """fit_plain() with generate(start, n_frames): the plain HMM column."""

    def __init__(self, train, dt, K):
        self.model = fit_plain(train, dt, K)
        self.n_frames = len(train[0])

    def generate(self, start, n_frames=None):
        return self.model.generate(n_frames=n_frames or self.n_frames, start=start)


# ---- run ----------------------------------------------------------------------------------------------


def main() -> None:
    global N_ITER, PROMP_WEIGHTS, PROMP_YCOV
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--shapes", default=None, help="comma-separated shape names (default: all 30)")
    ap.add_argument(
        "--quick",
        action="store_true",
        help=f"only the shapes {','.join(QUICK_SHAPES)} (single-motion and Multi_Models), for a loaded machine",
    )
    ap.add_argument("--frames", type=int, default=200, help="frames per demonstration for every model")
    ap.add_argument("--n-iter", type=int, default=30, help="EM iterations at most")
    ap.add_argument("--K-plain", type=int, default=10, help="states of the plain HMM")
    ap.add_argument("--K", default="6,10,14", help="state counts hmmotion chooses from")
    ap.add_argument("--start-conditioned", action="store_true", help="add the StartConditionedHMM column")
    ap.add_argument("--promp-weights", default="5,10,20", help="ProMP basis functions per dimension compared")
    ap.add_argument("--promp-ycov", default="0,1,4,16", help="ProMP start observation variances compared (mm^2)")
    ap.add_argument("--out", default=str(RESULTS / "lasa_generation.md"))
    ap.add_argument("--figures", default=str(RESULTS / "lasa_figures"), help="PNG folder ('' for none)")
    args = ap.parse_args()
    N_ITER = args.n_iter
    PROMP_WEIGHTS = tuple(int(w) for w in args.promp_weights.split(","))
    PROMP_YCOV = tuple(float(y) for y in args.promp_ycov.split(","))
    names = args.shapes.split(",") if args.shapes else list(QUICK_SHAPES if args.quick else lasa_shape_names())
    Ks = [int(k) for k in args.K.split(",")]
    data = load_lasa(names)
    methods = ["mean", "promp", "promp-20", "hmm", "hmmotion"] + (["start-cond"] if args.start_conditioned else [])
    errors = {m: {} for m in methods}
    chosen = {}
    promp_chosen = {}
    cpu = {m: 0.0 for m in methods}  # CPU seconds (time.process_time) per method, fit and generation
    t0 = time.perf_counter()
    bar = tqdm(total=len(names) * 7, desc="LASA folds", unit="fold")
    for name in names:
        s = data[name]
        full = [np.asarray(p) for p in s.pos]
        n_full = full[0].shape[0]
        dt = s.dt * (n_full - 1) / (args.frames - 1)
        small = hmmotion.time_normalize(full, args.frames)
        for m in methods:
            errors[m][name] = []
        chosen[name] = []
        promp_chosen[name] = []
        for i in range(len(full)):
            train = [d for j, d in enumerate(small) if j != i]
            y, start = full[i], full[i][0]
            c0 = time.process_time()
            promp_best, promp_cfg = promp_select(train, start, args.frames)
            cpu["promp"] += time.process_time() - c0
            promp_chosen[name].append(f"{promp_cfg[0]}/{promp_cfg[1]:g}")
            gens = {"promp": promp_best}
            for m, make in (
                ("mean", lambda: mean_demo(train, args.frames)),
                ("promp-20", lambda: promp_generate(train, start, args.frames)),
                ("hmm", lambda: PlainHMM(train, dt, args.K_plain).generate(start, args.frames)),
            ):
                c0 = time.process_time()
                gens[m] = make()
                cpu[m] += time.process_time() - c0
            # the library's estimator, its model selection built in (hmmotion.generation.MotionGenerator)
            c0 = time.process_time()
            gen = MotionGenerator(n_states=Ks, n_frames=args.frames, n_iter=args.n_iter)
            gen.fit([d for j, d in enumerate(full) if j != i], dt=s.dt)
            b = gen.branch_of(start)
            cfg = gen.configs_[b]
            K = cfg[0]
            gens["hmmotion"] = gen.generate(start, args.frames)
            cpu["hmmotion"] += time.process_time() - c0
            if args.start_conditioned:
                branch = [gen.train_[k] for k in gen.branches_[b]]
                gens["start-cond"] = _Conditioned(branch, gen.dt_, K, args.n_iter).generate(start, args.frames)
            for m in methods:
                errors[m][name].append(generation_error(y, gens[m]))
            chosen[name].append(f"{K}c" if cfg[1] == "cond" else f"{K}/{cfg[1]:g}{'d' if cfg[2] else ''}")
            if i == 0 and args.figures:
                plot_shape(Path(args.figures), name, train, y, gens, gen.model_for(start))
            bar.update(1)
        bar.set_postfix_str(name)
        tqdm.write(f"{name:18s} " + "  ".join(f"{m} {np.mean(errors[m][name]):6.2f}" for m in methods))
    bar.close()
    elapsed = time.perf_counter() - t0
    write_results(args, names, methods, errors, chosen, elapsed, promp_chosen, cpu)


def plot_shape(folder, name, train, held_out, gens, model):
    """One PNG per shape: demos and generated trajectories over the hmmotion model's position Gaussians, and
    its velocity and acceleration Gaussians (1-sigma ellipses, shaded by state order as in seed 000 Fig. 5)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse

    folder.mkdir(parents=True, exist_ok=True)
    mu, cov = np.asarray(model.means_), np.asarray(model.covars_)
    K = mu.shape[0]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.3))
    titles = ["position x (mm)", "velocity x' (mm/s)", "acceleration x'' (mm/s^2)"]
    for p, ax in enumerate(axes):
        for k in range(K):
            c = cov[k, 2 * p : 2 * p + 2] if cov.ndim == 2 else np.diag(cov[k])[2 * p : 2 * p + 2]
            shade = 0.25 + 0.6 * k / max(K - 1, 1)
            ax.add_patch(
                Ellipse(
                    mu[k, 2 * p : 2 * p + 2],
                    2 * np.sqrt(c[0]),
                    2 * np.sqrt(c[1]),
                    facecolor=(0, 0, 1, 0.15),
                    edgecolor=(0, 0, shade, 0.9),
                )
            )
            ax.plot(*mu[k, 2 * p : 2 * p + 2], ".", color=(0, 0, shade))
        ax.set_title(titles[p])
        ax.set_aspect("equal", adjustable="datalim")
        ax.autoscale_view()
    ax = axes[0]
    for j, d in enumerate(train):
        ax.plot(d[:, 0], d[:, 1], color="0.6", lw=1, label="training demos" if j == 0 else None)
    ax.plot(held_out[:, 0], held_out[:, 1], "k", lw=2, label="held-out demo")
    styles = {"hmmotion": ("r", 2), "promp": ("g", 1), "hmm": ("m", 1)}
    for m, (c, lw) in styles.items():
        if m in gens:
            ax.plot(
                gens[m][:, 0],
                gens[m][:, 1],
                color=c,
                lw=lw,
                ls="-" if m == "hmmotion" else "--",
                label=f"{m} ({generation_error(held_out, gens[m]):.2f} mm)",
            )
    ax.plot(*held_out[0], "ko")
    ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"LASA {name}: leave-one-out fold 0, K = {K}")
    fig.tight_layout()
    fig.savefig(folder / f"{name}.png", dpi=150)
    plt.close(fig)


def write_results(args, names, methods, errors, chosen, elapsed, promp_chosen, cpu):
    multi = [n for n in names if n.startswith("Multi_Models")]
    single = [n for n in names if n not in multi]
    rows = [
        [n]
        + [f"{np.mean(errors[m][n]):.2f}" for m in methods]
        + [",".join(map(str, chosen[n])), ",".join(promp_chosen[n])]
        for n in names
    ]

    def agg(group):
        return [f"**{np.mean([np.mean(errors[m][n]) for n in group]):.2f}**" for m in methods]

    rows.append([f"**mean, all {len(names)}**"] + agg(names) + ["", ""])
    if single and multi:
        rows.append([f"**mean, {len(single)} single-motion**"] + agg(single) + ["", ""])
        rows.append([f"**mean, {len(multi)} Multi_Models**"] + agg(multi) + ["", ""])
    cmd = (
        "python bench/bench_lasa_generation.py "
        + (f"--shapes {args.shapes} " if args.shapes else "--quick " if args.quick else "")
        + f"--frames {args.frames} --n-iter {args.n_iter} "
        f"--K-plain {args.K_plain} --K {args.K} --promp-weights {args.promp_weights} --promp-ycov {args.promp_ycov}"
        + (" --start-conditioned" if args.start_conditioned else "")
    )
    intro = (
        f"`{cmd}` — {len(names)} shapes x 7 demonstrations, train on 6, generate from the held-out start point; "
        f"{elapsed / 60:.1f} min. Every model sees the demonstrations time-normalised to {args.frames} frames; "
        "errors are against the held-out 1000-frame demonstration. Columns: mean of the time-normalised training "
        "demos; promp: movement_primitives ProMP conditioned on the start, at its best: basis functions per dimension "
        f"in {{{args.promp_weights}}} and the start observation variance y_cov in {{{args.promp_ycov}}} mm^2 chosen by "
        "the generator's inner leave-one-out on the training demos; promp-20: the naive recipe (20 weights/dim, "
        "exact conditioning); plain HMM+MLPG "
        f"(left-to-right, diag, K={args.K_plain}, Viterbi durations, start constraint); hmmotion (branch by a "
        "4x merge-height gap of average-linkage clustering, the one nearest the start; then an inner "
        f"leave-one-out on the branch's training demos over K in {{{args.K}}} and the start adaptation; "
        "branches of >= 5 demos use the start-conditioned full-covariance HMM with the K the plain model "
        "scored best, smaller ones the best (K, ridge, durations) of StartAdaptedGenerator; see the script's "
        'docstring). "chosen": per fold, Kc = start-conditioned with K states, K/r = StartAdaptedGenerator '
        'with ridge r (inf: unadapted), d = start-adapted durations; "promp chosen": per fold, n_weights/y_cov'
        + (
            "; start-cond: the experimental start-conditioned full-covariance HMM on the chosen branch."
            if args.start_conditioned
            else "."
        )
    )
    mean_all = {m: np.mean([np.mean(errors[m][n]) for n in names]) for m in methods}
    footer = (
        "Issue 3 reference numbers measured elsewhere: ProMP (20 weights, the promp-20 recipe) 2.97 mm, plain HMM+MLPG "
        "3.65 mm (2.69 single, "
        f"9.9 Multi_Models). Target: hmmotion <= 2.5 mm over all 30: "
        f"{'met' if mean_all['hmmotion'] <= 2.5 else 'not met'} here ({mean_all['hmmotion']:.2f} mm). CPU time "
        "(time.process_time, fit and generation over every fold): "
        + ", ".join(f"{m} {cpu[m]:.1f} s" for m in methods)
        + "."
    )
    text = write_markdown(
        Path(args.out),
        "LASA generation error, leave-one-out (seed 000 eq. 14, mm)",
        intro,
        ["shape"] + methods + ["chosen", "promp chosen"],
        rows,
        footer,
        align=["---"] + ["---:"] * len(methods) + ["---", "---"],
    )
    print(text)


if __name__ == "__main__":
    main()
