"""CPU time per frame of seed 003's association and online recognition at a whole-body size.

A B-HMM over 31 static dims (3 effector + 28 joint angles, as experiments/mocap_association.py) with velocity features
(62 model dims), K = 10 left-to-right states, full covariance, trained on smooth synthetic data; the observation is the
3 effector dims. Measured with time.process_time (the machine is shared: CPU time, not wall time).

    python bench/bench_association.py [--frames 300] [--repeats 5]

prints: association (Viterbi + conditioning + MLPG) per frame of a whole observation, and OnlineRecognizer.push per
frame for 3 models (the forward recursion over the observed dims).
"""

import argparse
import time

import numpy as np

from hmmotion import GaussianHMM, trajectory
from hmmotion import association as A


def smooth_data(n, T, D, rng):
    out = []
    for _ in range(n):
        t = np.linspace(0, 1, T)[:, None]
        f = rng.normal(size=(1, D)) * 0.2 + np.arange(1, D + 1)[None, :] * 0.1
        out.append(np.sin(2 * np.pi * (t * f + rng.normal(size=(1, D)) * 0.05)) + 0.01 * rng.normal(size=(T, D)))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    dt = 1 / 60
    windows = trajectory.feature_layout(31, dt)["windows"][:2]
    layout = {"static_dim": 31, "windows": windows, "dt": dt}
    models = []
    for _ in range(3):
        seqs = smooth_data(6, args.frames, 31, rng)
        feats = [trajectory.dynamic_features(x, dt, windows=windows) for x in seqs]
        models.append(GaussianHMM(n_states=10, covariance_type="full", n_iter=10).fit(feats, feature_layout=layout))
    x = smooth_data(1, args.frames, 31, rng)[0][:, :3]
    A.associate(models[0], x, [0, 1, 2])
    best = np.inf
    for _ in range(args.repeats):
        t0 = time.process_time()
        A.associate(models[0], x, [0, 1, 2])
        best = min(best, time.process_time() - t0)
    print(f"association, {args.frames} frames, 62 model dims, K = 10: {1e3 * best / args.frames:.3f} ms CPU per frame")
    dims, feats = A._features(models, x, [0, 1, 2])
    best = np.inf
    for _ in range(args.repeats):
        on = A.OnlineRecognizer(models, dims)
        t0 = time.process_time()
        for f in feats:
            on.push(f)
        best = min(best, time.process_time() - t0)
    print(f"online recognition, 3 models, 6 observed dims: {1e3 * best / len(feats):.4f} ms CPU per frame (push)")


if __name__ == "__main__":
    main()
