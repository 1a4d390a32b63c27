"""Generation error on LASA, leave-one-out (issue 3; seed 000, eq. 14).

For each of the 30 LASA shapes and each of its 7 demonstrations: train on the other 6, generate from the
held-out demonstration's start point, and compare with the held-out demonstration by eq. 14 (mean Euclidean
distance in mm after resampling to its 1000 frames). Methods, all in this one run:

- mean: the mean of the time-normalised training demonstrations (ignores the start point);
- promp: movement_primitives' ProMP, 20 weights per dimension, conditioned on the start point at t = 0;
- hmm: a plain left-to-right GaussianHMM on [x, x', x''] (diag), MLPG from the start point with the mean
  Viterbi durations (seed 000 as published), K states;
- hmmotion: start-conditioned states (see `StartConditionedHMM`), K chosen per fold by leave-one-out over the
  6 training demonstrations, and for multi-modal shapes the branch whose start points are nearest.

    python bench/bench_lasa_generation.py [--shapes Angle,Sine] [--frames 200] [--out bench/results/lasa_generation.md]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

import hmmotion
from hmmotion import trajectory
from hmmotion.datasets import load_lasa, lasa_shape_names
from hmmotion.metrics import generation_error

RESULTS = Path(__file__).parent / "results"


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
    return hmmotion.GaussianHMM(n_states=K, random_state=0).fit(feats, feature_layout=layout)


class StartConditionedHMM:
    """A full-covariance HMM over [x, x', x'', x(0)]: every state learns how its features co-vary with the
    demonstration's start point. Generation conditions each state's Gaussian on the given start point
    (Gaussian conditioning, as seed 000 eq. 10 conditions on x^{r_traj}) and runs MLPG on the conditional
    means and covariances, with the start point also imposed exactly on frame 0."""

    def __init__(self, train, dt, K):
        self.dt = dt
        self.layout = hmmotion.feature_layout(2, dt)
        feats = [np.hstack([features(d, dt)[0], np.tile(d[0], (len(d), 1))]) for d in train]
        self.model = hmmotion.GaussianHMM(n_states=K, covariance_type="full", random_state=0).fit(feats)
        self.n_frames = len(train[0])

    def generate(self, start, n_frames=None):
        m = self.model
        mu, cov = np.asarray(m.means_), np.asarray(m.covars_)
        a, b = slice(0, 6), slice(6, 8)
        gain = cov[:, a, b] @ np.linalg.inv(cov[:, b, b])  # (K, 6, 2)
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


def hmmotion_generate(train, start, dt, Ks, n):
    groups = branches(train)
    if len(groups) > 1:
        # the branch whose training start points are closest to the given start
        dist = [np.min([np.linalg.norm(train[i][0] - start) for i in g]) for g in groups]
        train = [train[i] for i in groups[int(np.argmin(dist))]]
    K = choose_K(train, dt, Ks) if len(Ks) > 1 else Ks[0]
    return StartConditionedHMM(train, dt, K).generate(start, n), K


def choose_K(train, dt, Ks):
    """K with the lowest leave-one-out generation error over the training demonstrations."""
    if len(train) < 3:
        return Ks[len(Ks) // 2]
    errs = []
    for K in Ks:
        e = []
        for i in range(len(train)):
            rest = [d for j, d in enumerate(train) if j != i]
            try:
                e.append(generation_error(train[i], StartConditionedHMM(rest, dt, K).generate(train[i][0])))
            except (ValueError, ArithmeticError):
                e.append(np.inf)
        errs.append(np.mean(e))
    return Ks[int(np.argmin(errs))]


# ---- run ----------------------------------------------------------------------------------------------

def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--shapes", default=None, help="comma-separated shape names (default: all 30)")
    ap.add_argument("--frames", type=int, default=200, help="frames per demonstration for the HMMs")
    ap.add_argument("--K-plain", type=int, default=10, help="states of the plain HMM")
    ap.add_argument("--K", default="6,10,14", help="state counts hmmotion chooses from")
    ap.add_argument("--out", default=str(RESULTS / "lasa_generation.md"))
    ap.add_argument("--figures", default=str(RESULTS / "lasa_figures"))
    args = ap.parse_args()
    names = args.shapes.split(",") if args.shapes else list(lasa_shape_names())
    Ks = [int(k) for k in args.K.split(",")]
    data = load_lasa(names)
    methods = ["mean", "promp", "hmm", "hmmotion"]
    errors = {m: {} for m in methods}
    chosen = {}
    t0 = time.perf_counter()
    for name in tqdm(names, desc="LASA shapes"):
        s = data[name]
        full = [np.asarray(p) for p in s.pos]
        n_full = full[0].shape[0]
        step = (n_full - 1) / (args.frames - 1)
        dt = s.dt * step
        small = hmmotion.time_normalize(full, args.frames)
        for m in methods:
            errors[m][name] = []
        chosen[name] = []
        for i in range(len(full)):
            train_full = [d for j, d in enumerate(full) if j != i]
            train = [d for j, d in enumerate(small) if j != i]
            y, start = full[i], full[i][0]
            errors["mean"][name].append(generation_error(y, mean_demo(train_full, n_full)))
            errors["promp"][name].append(generation_error(y, promp_generate(train_full, start, n_full)))
            plain = fit_plain(train, dt, args.K_plain).generate(n_frames=args.frames, start=start)
            errors["hmm"][name].append(generation_error(y, plain))
            gen, K = hmmotion_generate(train, start, dt, Ks, args.frames)
            errors["hmmotion"][name].append(generation_error(y, gen))
            chosen[name].append(K)
        tqdm.write(f"{name:18s} " + "  ".join(f"{m} {np.mean(errors[m][name]):6.2f}" for m in methods))
    elapsed = time.perf_counter() - t0
    write_table(args, names, methods, errors, chosen, elapsed)


def write_table(args, names, methods, errors, chosen, elapsed):
    multi = [n for n in names if n.startswith("Multi_Models")]
    single = [n for n in names if n not in multi]
    lines = [
        "# LASA generation error, leave-one-out (seed 000, eq. 14, mm)",
        "",
        f"`python bench/bench_lasa_generation.py --frames {args.frames} --K-plain {args.K_plain} --K {args.K}` "
        f"— {len(names)} shapes x 7 demonstrations, train on 6, generate from the held-out start point; "
        f"{elapsed / 60:.1f} min. Columns: mean of the time-normalised training demos; movement_primitives "
        "ProMP (20 weights/dim) conditioned on the start; plain HMM+MLPG (left-to-right, diag, "
        f"K={args.K_plain}, Viterbi durations); hmmotion (start-conditioned full-covariance states over "
        "[x, x', x'', x(0)], K by inner leave-one-out, branch choice for multi-modal shapes).",
        "",
        "| shape | " + " | ".join(methods) + " | K chosen |",
        "| --- | " + " | ".join("---:" for _ in methods) + " | --- |",
    ]
    for n in names:
        lines.append(f"| {n} | " + " | ".join(f"{np.mean(errors[m][n]):.2f}" for m in methods)
                     + f" | {','.join(map(str, chosen[n]))} |")

    def agg(group):
        return " | ".join(f"**{np.mean([np.mean(errors[m][n]) for n in group]):.2f}**" for m in methods)
    lines.append(f"| **mean, all {len(names)}** | {agg(names)} | |")
    if single and multi:
        lines.append(f"| **mean, {len(single)} single-motion** | {agg(single)} | |")
        lines.append(f"| **mean, {len(multi)} Multi_Models** | {agg(multi)} | |")
    lines += ["", "Issue 3 reference numbers measured elsewhere: ProMP 2.97 mm, plain HMM+MLPG 3.65 mm (2.69 single, "
              "9.9 Multi_Models). Target: hmmotion <= 2.5 mm over all 30.", ""]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
