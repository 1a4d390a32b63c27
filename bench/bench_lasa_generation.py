"""Generation error on LASA, leave-one-out (issue 3; seed 000, eq. 14).

For each of the 30 LASA shapes and each of its 7 demonstrations: train on the other 6, generate from the
held-out demonstration's start point, and compare with the held-out demonstration by eq. 14 (mean Euclidean
distance in mm after resampling to its 1000 frames). Methods, all in this one run:

- mean: the mean of the time-normalised training demonstrations (ignores the start point);
- promp: movement_primitives' ProMP, 20 weights per dimension, conditioned on the start point at t = 0;
- hmm: a plain left-to-right GaussianHMM on [x, x', x''] (diag), MLPG from the start point with the mean
  Viterbi durations (seed 000 as published), K states;
- hmmotion: for multi-modal shapes the branch (2-means on the time-normalised paths) whose training start
  points are nearest the given start, then a left-to-right HMM + MLPG whose state count K is chosen per fold
  by leave-one-out generation error over that branch's training demonstrations (seed 000, section 3.1, uses
  leave-one-out for K too, by likelihood). `--start-conditioned` adds the experimental `StartConditionedHMM`
  (full-covariance states over [x, x', x'', x(0)], regularised conditioning) as a fifth column.

To keep the run to minutes on 2 shared cores: demonstrations are time-normalised to --frames frames (default
200) for every model (the ProMP too), EM runs at most --n-iter iterations (default 30), and errors are measured
against the full 1000-frame held-out demonstration (the generated trajectory is resampled to it, eq. 14).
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
from hmmotion.datasets import load_lasa, lasa_shape_names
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
        self.model = hmmotion.GaussianHMM(n_states=K, covariance_type="full", n_iter=N_ITER,
                                          random_state=0).fit(feats)
        self.n_frames = len(train[0])
        # with only a few demonstrations (2-3 in a Multi_Models branch) the start points' covariance is
        # (nearly) singular and the gain explodes: a ridge of the start points' own spread (at least 1 mm^2)
        # keeps the conditioning well posed and shrinks it towards the unconditioned model
        starts = np.array([d[0] for d in train])
        self.ridge = max(1.0, float(starts.var(axis=0).sum())) if ridge is None else ridge

    def generate(self, start, n_frames=None):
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
        self.expected_durations = model.expected_durations


def branches(train, max_branches=2):
    """Split multi-modal demonstrations into branches: 2-means on the time-normalised paths, kept only when
    the split is clear (between-branch distance > 3x the within-branch spread). Returns lists of indices."""
    n = len(train)
    X = np.stack([d.ravel() for d in hmmotion.time_normalize(train, 50)])
    best = None
    for i in range(n):
        for j in range(i + 1, n):
            c = X[[i, j]]
            for _ in range(10):
                lab = np.argmin(((X[:, None] - c[None]) ** 2).sum(-1), axis=1)
                if lab.min() == lab.max():
                    break
                c = np.stack([X[lab == k].mean(0) for k in range(2)])
            if lab.min() == lab.max() or min((lab == 0).sum(), (lab == 1).sum()) < 2:
                continue
            within = sum(((X[lab == k] - c[k]) ** 2).sum() for k in range(2))
            if best is None or within < best[0]:
                best = (within, lab, c)
    if best is None:
        return [list(range(n))]
    within, lab, c = best
    spread = np.sqrt(within / n)
    if np.sqrt(((c[0] - c[1]) ** 2).sum()) < 3 * spread:
        return [list(range(n))]
    return [list(np.flatnonzero(lab == k)) for k in range(2)]


def choose_branch(train, start):
    """The training demonstrations of the branch whose start points are nearest `start` (all of them for a
    single-motion shape)."""
    groups = branches(train)
    if len(groups) == 1:
        return train
    dist = [np.min([np.linalg.norm(train[i][0] - start) for i in g]) for g in groups]
    return [train[i] for i in groups[int(np.argmin(dist))]]


def hmmotion_fit(train, start, dt, Ks, make):
    """Branch choice, then K by leave-one-out; returns the model fitted on the branch with that K."""
    train = choose_branch(train, start)
    K = choose_K(train, dt, Ks, make) if len(Ks) > 1 else Ks[0]
    return make(train, dt, K), K


def choose_K(train, dt, Ks, make):
    """K with the lowest leave-one-out generation error over the training demonstrations (each left-out demo
    generated from its own start point). With fewer than 3 demonstrations, the smallest K."""
    if len(train) < 3:
        return min(Ks)
    errs = []
    for K in Ks:
        e = []
        for i in range(len(train)):
            rest = [d for j, d in enumerate(train) if j != i]
            try:
                e.append(generation_error(train[i], make(rest, dt, K).generate(start=train[i][0],
                                                                             n_frames=len(train[i]))))
            except (ValueError, ArithmeticError):
                e.append(np.inf)
        errs.append(np.mean(e))
    return Ks[int(np.argmin(errs))]


class PlainHMM:
    """fit_plain() behind the interface choose_K expects."""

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
            gens = {"mean": mean_demo(train, args.frames),
                    "promp": promp_generate(train, start, args.frames),
                    "hmm": PlainHMM(train, dt, args.K_plain).generate(start, args.frames)}
            model, K = hmmotion_fit(train, start, dt, Ks, PlainHMM)
            gens["hmmotion"] = model.generate(start, args.frames)
            if args.start_conditioned:
                gens["start-cond"] = StartConditionedHMM(choose_branch(train, start), dt, K).generate(start, args.frames)
            for m in methods:
                errors[m][name].append(generation_error(y, gens[m]))
            chosen[name].append(K)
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
            c = cov[k, 2 * p:2 * p + 2] if cov.ndim == 2 else np.diag(cov[k])[2 * p:2 * p + 2]
            shade = 0.25 + 0.6 * k / max(K - 1, 1)
            ax.add_patch(Ellipse(mu[k, 2 * p:2 * p + 2], 2 * np.sqrt(c[0]), 2 * np.sqrt(c[1]),
                                 facecolor=(0, 0, 1, 0.15), edgecolor=(0, 0, shade, 0.9)))
            ax.plot(*mu[k, 2 * p:2 * p + 2], ".", color=(0, 0, shade))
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
            ax.plot(gens[m][:, 0], gens[m][:, 1], color=c, lw=lw, ls="-" if m == "hmmotion" else "--",
                    label=f"{m} ({generation_error(held_out, gens[m]):.2f} mm)")
    ax.plot(*held_out[0], "ko")
    ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"LASA {name}: leave-one-out fold 0, K = {K}")
    fig.tight_layout()
    fig.savefig(folder / f"{name}.png", dpi=80)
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
    cmd = (f"python bench/bench_lasa_generation.py --frames {args.frames} --n-iter {args.n_iter} "
           f"--K-plain {args.K_plain} --K {args.K}" + (" --start-conditioned" if args.start_conditioned else ""))
    intro = (f"`{cmd}` — {len(names)} shapes x 7 demonstrations, train on 6, generate from the held-out start point; "
             f"{elapsed / 60:.1f} min. Every model sees the demonstrations time-normalised to {args.frames} frames; "
             "errors are against the held-out 1000-frame demonstration. Columns: mean of the time-normalised training "
             "demos; movement_primitives ProMP (20 weights/dim) conditioned on the start; plain HMM+MLPG "
             f"(left-to-right, diag, K={args.K_plain}, Viterbi durations, start constraint); hmmotion (branch nearest "
             f"the start for multi-modal shapes, then left-to-right HMM+MLPG with K from {{{args.K}}} by inner "
             "leave-one-out generation error)"
             + ("; start-cond: the experimental start-conditioned full-covariance HMM on the chosen branch."
                if args.start_conditioned else "."))
    mean_all = {m: np.mean([np.mean(errors[m][n]) for n in names]) for m in methods}
    footer = ("Issue 3 reference numbers measured elsewhere: ProMP 2.97 mm, plain HMM+MLPG 3.65 mm (2.69 single, "
              f"9.9 Multi_Models). Target: hmmotion <= 2.5 mm over all 30: "
              f"{'met' if mean_all['hmmotion'] <= 2.5 else 'not met'} here ({mean_all['hmmotion']:.2f} mm).")
    text = write_markdown(Path(args.out), "LASA generation error, leave-one-out (seed 000, eq. 14, mm)", intro,
                          ["shape"] + methods + ["K chosen"], rows, footer,
                          align=["---"] + ["---:"] * len(methods) + ["---"])
    print(text)


if __name__ == "__main__":
    main()
