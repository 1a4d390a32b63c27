"""Generation error on LASA, leave-one-out (issue 3; seed 000 eq. 14).

For each of the 30 LASA shapes and each of its 7 demonstrations: train on the other 6, generate from the
held-out demonstration's start point, and compare with the held-out demonstration by seed 000 eq. 14 (mean Euclidean
distance in mm after resampling to its 1000 frames). Methods, all in this one run:

- mean: the mean of the time-normalised training demonstrations (ignores the start point);
- promp: movement_primitives' ProMP, 20 weights per dimension, conditioned on the start point at t = 0;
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

    python bench/bench_lasa_generation.py [--shapes Angle,Sine] [--frames 200] [--out bench/results/lasa_generation.md]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

import hmmotion
from hmmotion import trajectory
from hmmotion.datasets import lasa_shape_names, load_lasa
from hmmotion.metrics import generation_error

sys.path.insert(0, str(Path(__file__).parent))
from _common import write_markdown  # noqa: E402

RESULTS = Path(__file__).parent / "results"
N_ITER = 30  # EM iterations (set from --n-iter)


# ---- baselines ----------------------------------------------------------------------------------------


def mean_demo(train, n):
    return np.mean(hmmotion.time_normalize(train, n), axis=0)


def promp_generate(train, start, n, n_weights=20):
    from movement_primitives.promp import ProMP

    Ys = np.stack(hmmotion.time_normalize(train, n))
    Ts = np.tile(np.linspace(0.0, 1.0, n), (len(train), 1))
    p = ProMP(n_dims=Ys.shape[2], n_weights_per_dim=n_weights)
    p.imitate(Ts, Ys)
    c = p.condition_position(np.asarray(start), t=0.0, t_max=1.0)
    return c.mean_trajectory(np.linspace(0.0, 1.0, n))


# ---- hmmotion -----------------------------------------------------------------------------------------


def features(demo, dt):
    return hmmotion.dynamic_features(demo, dt, return_layout=True)


def fit_plain(train, dt, K):
    feats = [features(d, dt)[0] for d in train]
    layout = hmmotion.feature_layout(2, dt)
    return hmmotion.GaussianHMM(n_states=K, n_iter=N_ITER, random_state=0).fit(feats, feature_layout=layout)


class StartConditionedHMM:
    """A full-covariance HMM over [x, x', x'', x(0)]: every state learns how its features co-vary with the
    demonstration's start point. Generation conditions each state's Gaussian on the given start point
    (Gaussian conditioning, as seed 000 eq. 10 conditions on x^{r_traj}) and runs MLPG on the conditional
    means and covariances, with the start point also imposed exactly on frame 0."""

    def __init__(self, train, dt, K, ridge=None):
        self.dt = dt
        self.layout = hmmotion.feature_layout(2, dt)
        feats = [np.hstack([features(d, dt)[0], np.tile(d[0], (len(d), 1))]) for d in train]
        self.model = hmmotion.GaussianHMM(n_states=K, covariance_type="full", n_iter=N_ITER, random_state=0).fit(feats)
        self.n_frames = len(train[0])
        # with only a few demonstrations (2-3 in a Multi_Models branch) the start points' covariance is
        # (nearly) singular and the gain explodes: a ridge of the start points' own spread (at least 1 mm^2)
        # keeps the conditioning well posed and shrinks it towards the unconditioned model
        starts = np.array([d[0] for d in train])
        self.ridge = max(1.0, float(starts.var(axis=0).sum())) if ridge is None else ridge

    def generate(self, start, n_frames=None, *_):
        m = self.model
        mu, cov = np.asarray(m.means_), np.asarray(m.covars_)
        a, b = slice(0, 6), slice(6, 8)
        gain = cov[:, a, b] @ np.linalg.inv(cov[:, b, b] + self.ridge * np.eye(2))  # (K, 6, 2)
        cmu = mu[:, a] + np.einsum("kij,kj->ki", gain, np.asarray(start) - mu[:, b])
        ccov = cov[:, a, a] - gain @ np.transpose(cov[:, a, b], (0, 2, 1))
        stand_in = _Stand(cmu, ccov, m, self.layout)
        return trajectory.generate(stand_in, n_frames=n_frames or self.n_frames, start=start)


class _Stand:
    def __init__(self, means, covars, model, layout):
        self.means_, self.covars_ = means, covars
        self.transmat_, self.startprob_ = model.transmat_, model.startprob_
        self.durations_, self.feature_layout_ = model.durations_, layout
        self.expected_durations = model.expected_state_durations


def branches(train, gap=4.0):
    """Split multi-modal demonstrations into branches: average-linkage clustering of the time-normalised paths
    (RMS distance), cut at the largest jump in merge height when that merge is more than `gap` times the one
    before it (a branch may hold a single demonstration). Returns lists of indices."""
    n = len(train)
    if n < 3:
        return [list(range(n))]
    X = np.stack([d.ravel() for d in hmmotion.time_normalize(train, 50)]) / np.sqrt(50)
    clusters = [[i] for i in range(n)]
    dist = np.sqrt(((X[:, None] - X[None]) ** 2).sum(-1))
    heights, history = [], []
    while len(clusters) > 1:
        best = None
        for a in range(len(clusters)):
            for b in range(a + 1, len(clusters)):
                h = dist[np.ix_(clusters[a], clusters[b])].mean()
                if best is None or h < best[0]:
                    best = (h, a, b)
        h, a, b = best
        history.append([list(c) for c in clusters])
        heights.append(h)
        clusters[a] = clusters[a] + clusters[b]
        del clusters[b]
    heights = np.asarray(heights)
    ratios = heights[1:] / np.maximum(heights[:-1], 1e-12)  # ratio m: merge m + 1 against merge m
    m = int(np.argmax(ratios))
    if ratios[m] <= gap:
        return [list(range(n))]
    return history[m + 1]  # the clusters just before the big merge


def choose_branch(train, start, gap=4.0):
    """The training demonstrations of the branch whose start points are nearest `start` (all of them for a
    single-motion shape)."""
    groups = branches(train, gap)
    if len(groups) == 1:
        return train
    dist = [np.min([np.linalg.norm(train[i][0] - start) for i in g]) for g in groups]
    return [train[i] for i in groups[int(np.argmin(dist))]]


MIN_CONDITIONED = 5  # branches with at least this many demos use StartConditionedHMM
RIDGES = (0.25, 1.0, 4.0, np.inf)  # start-adaptation ridges (relative to the starts' variance) tried
DURATIONS = (False, True)  # start-adapted durations off / on


class Adapted:
    """A left-to-right HMM with start-adapted means and durations (hmmotion.trajectory.StartAdaptedGenerator)."""

    def __init__(self, train, dt, K):
        self.model = fit_plain(train, dt, K)
        self.gen = trajectory.StartAdaptedGenerator(self.model).fit([features(d, dt)[0] for d in train])
        self.n_frames = len(train[0])

    def generate(self, start, n_frames=None, ridge=np.inf, durations=False):
        return self.gen.generate(start, n_frames=n_frames or self.n_frames, ridge=ridge, durations=durations)


def hmmotion_fit(train, start, dt, Ks, gap=4.0):
    """Branch choice, then (K, ridge, adapted durations) by leave-one-out over the branch; returns the model
    fitted on the branch with that K and the chosen generation settings."""
    train = choose_branch(train, start, gap)
    if len(train) < 3:
        return Adapted(train, dt, min(Ks)), (min(Ks), np.inf, False)
    configs = [(K, r, dur) for K in Ks for r in RIDGES for dur in (DURATIONS if np.isfinite(r) else (False,))]
    errs = {c: [] for c in configs}
    for K in Ks:
        for i in range(len(train)):
            rest = [d for j, d in enumerate(train) if j != i]
            try:
                m = Adapted(rest, dt, K)
            except (ValueError, ArithmeticError):
                m = None
            for c in configs:
                if c[0] != K:
                    continue
                try:
                    errs[c].append(generation_error(train[i], m.generate(train[i][0], len(train[i]), c[1], c[2])))
                except (ValueError, ArithmeticError, AttributeError):
                    errs[c].append(np.inf)
    if len(train) >= MIN_CONDITIONED:
        # a full branch: K by the plain model's inner error, then the start-conditioned full-covariance model
        K = min(Ks, key=lambda K: np.mean(errs[(K, np.inf, False)]))
        return StartConditionedHMM(train, dt, K), (K, "cond", False)
    best = min(configs, key=lambda c: np.mean(errs[c]))
    return Adapted(train, dt, best[0]), best


class PlainHMM:
    """fit_plain() with generate(start, n_frames): the plain HMM column."""

    def __init__(self, train, dt, K):
        self.model = fit_plain(train, dt, K)
        self.n_frames = len(train[0])

    def generate(self, start, n_frames=None):
        return self.model.generate(n_frames=n_frames or self.n_frames, start=start)


# ---- run ----------------------------------------------------------------------------------------------


def main() -> None:
    global N_ITER
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--shapes", default=None, help="comma-separated shape names (default: all 30)")
    ap.add_argument("--frames", type=int, default=200, help="frames per demonstration for every model")
    ap.add_argument("--n-iter", type=int, default=30, help="EM iterations at most")
    ap.add_argument("--K-plain", type=int, default=10, help="states of the plain HMM")
    ap.add_argument("--K", default="6,10,14", help="state counts hmmotion chooses from")
    ap.add_argument("--start-conditioned", action="store_true", help="add the StartConditionedHMM column")
    ap.add_argument("--out", default=str(RESULTS / "lasa_generation.md"))
    ap.add_argument("--figures", default=str(RESULTS / "lasa_figures"), help="PNG folder ('' for none)")
    args = ap.parse_args()
    N_ITER = args.n_iter
    names = args.shapes.split(",") if args.shapes else list(lasa_shape_names())
    Ks = [int(k) for k in args.K.split(",")]
    data = load_lasa(names)
    methods = ["mean", "promp", "hmm", "hmmotion"] + (["start-cond"] if args.start_conditioned else [])
    errors = {m: {} for m in methods}
    chosen = {}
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
        for i in range(len(full)):
            train = [d for j, d in enumerate(small) if j != i]
            y, start = full[i], full[i][0]
            gens = {
                "mean": mean_demo(train, args.frames),
                "promp": promp_generate(train, start, args.frames),
                "hmm": PlainHMM(train, dt, args.K_plain).generate(start, args.frames),
            }
            model, cfg = hmmotion_fit(train, start, dt, Ks)
            K = cfg[0]
            gens["hmmotion"] = model.generate(start, args.frames, cfg[1], cfg[2])
            if args.start_conditioned:
                gens["start-cond"] = StartConditionedHMM(choose_branch(train, start), dt, K).generate(
                    start, args.frames
                )
            for m in methods:
                errors[m][name].append(generation_error(y, gens[m]))
            chosen[name].append(f"{K}c" if cfg[1] == "cond" else f"{K}/{cfg[1]:g}{'d' if cfg[2] else ''}")
            if i == 0 and args.figures:
                plot_shape(Path(args.figures), name, train, y, gens, model.model)
            bar.update(1)
        bar.set_postfix_str(name)
        tqdm.write(f"{name:18s} " + "  ".join(f"{m} {np.mean(errors[m][name]):6.2f}" for m in methods))
    bar.close()
    elapsed = time.perf_counter() - t0
    write_results(args, names, methods, errors, chosen, elapsed)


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


def write_results(args, names, methods, errors, chosen, elapsed):
    multi = [n for n in names if n.startswith("Multi_Models")]
    single = [n for n in names if n not in multi]
    rows = [[n] + [f"{np.mean(errors[m][n]):.2f}" for m in methods] + [",".join(map(str, chosen[n]))] for n in names]

    def agg(group):
        return [f"**{np.mean([np.mean(errors[m][n]) for n in group]):.2f}**" for m in methods]

    rows.append([f"**mean, all {len(names)}**"] + agg(names) + [""])
    if single and multi:
        rows.append([f"**mean, {len(single)} single-motion**"] + agg(single) + [""])
        rows.append([f"**mean, {len(multi)} Multi_Models**"] + agg(multi) + [""])
    cmd = (
        f"python bench/bench_lasa_generation.py --frames {args.frames} --n-iter {args.n_iter} "
        f"--K-plain {args.K_plain} --K {args.K}" + (" --start-conditioned" if args.start_conditioned else "")
    )
    intro = (
        f"`{cmd}` — {len(names)} shapes x 7 demonstrations, train on 6, generate from the held-out start point; "
        f"{elapsed / 60:.1f} min. Every model sees the demonstrations time-normalised to {args.frames} frames; "
        "errors are against the held-out 1000-frame demonstration. Columns: mean of the time-normalised training "
        "demos; movement_primitives ProMP (20 weights/dim) conditioned on the start; plain HMM+MLPG "
        f"(left-to-right, diag, K={args.K_plain}, Viterbi durations, start constraint); hmmotion (branch by a "
        "4x merge-height gap of average-linkage clustering, the one nearest the start; then an inner "
        f"leave-one-out on the branch's training demos over K in {{{args.K}}} and the start adaptation; "
        "branches of >= 5 demos use the start-conditioned full-covariance HMM with the K the plain model "
        "scored best, smaller ones the best (K, ridge, durations) of StartAdaptedGenerator; see the script's "
        'docstring). "chosen": per fold, Kc = start-conditioned with K states, K/r = StartAdaptedGenerator '
        "with ridge r (inf: unadapted), d = start-adapted durations"
        + (
            "; start-cond: the experimental start-conditioned full-covariance HMM on the chosen branch."
            if args.start_conditioned
            else "."
        )
    )
    mean_all = {m: np.mean([np.mean(errors[m][n]) for n in names]) for m in methods}
    footer = (
        "Issue 3 reference numbers measured elsewhere: ProMP 2.97 mm, plain HMM+MLPG 3.65 mm (2.69 single, "
        f"9.9 Multi_Models). Target: hmmotion <= 2.5 mm over all 30: "
        f"{'met' if mean_all['hmmotion'] <= 2.5 else 'not met'} here ({mean_all['hmmotion']:.2f} mm)."
    )
    text = write_markdown(
        Path(args.out),
        "LASA generation error, leave-one-out (seed 000 eq. 14, mm)",
        intro,
        ["shape"] + methods + ["chosen"],
        rows,
        footer,
        align=["---"] + ["---:"] * len(methods) + ["---"],
    )
    print(text)


if __name__ == "__main__":
    main()
