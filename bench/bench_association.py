"""CPU time per frame of seed 003's association and online recognition at a whole-body size.

A B-HMM over 31 static dims (3 effector + 28 joint angles, as experiments/mocap_association.py) with velocity features
(62 model dims), K = 10 left-to-right states, full covariance, trained on smooth synthetic data; the observation is the
3 effector dims. Measured with time.process_time (the machine is shared: CPU time, not wall time).

    python bench/bench_association.py [--frames 300] [--repeats 5]

prints: association (Viterbi + conditioning + MLPG) per frame of a whole observation, and OnlineRecognizer.push per
frame for 3 models (the forward recursion over the observed dims).

    python bench/bench_association.py --catching [--repeats 5]

adds the ball-catching pipeline of hmmotion.experiments.ball_catching on Talos, per 5 ms frame of the plan: the
online recognition push, the TE-HMM association of the catching point, the B-HMM association of the posture, the
whole-body constrained IK (reshape_whole_body, up to 20 QP steps per frame), and their sum against the 5 ms frame.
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
    ap.add_argument("--catching", action="store_true", help="also time the ball-catching pipeline per 5 ms frame")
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
    if args.catching:
        catching(args.repeats)


def catching(repeats):
    """CPU time per 5 ms frame of the ball-catching plan (the reshaped+prediction method of the experiment)."""
    from hmmotion.experiments import _catching_sim as S
    from hmmotion.experiments import ball_catching as B

    human = S.Humanoid()
    paper = S.make_demonstrations(S.PAPER_SET, 0, human)
    train = {k: (v[1:] if k == "under" else v) for k, v in paper.items()}
    c = B.Catcher(human, train, [d for v in paper.values() for d in v], "std", 0)
    obs = S.make_demonstrations({"under": 8}, 200, human)["under"]
    st = A.NACSettings()
    st.context_baseline = True
    c.policies["under"], _ = c.learn_policy("under", obs, 600, st, 0)
    d = S.make_demonstrations({"under": 1}, 500, human)["under"][0]
    n_total = d.flight_frames + 15
    n_dec, kind, path = c.decision_frame(d.ball)
    feats = trajectory.dynamic_features(d.ball[:n_dec], S.DT, windows=B.WINDOWS)
    models = [c.te[k] for k in B.CATCH_TYPES]
    dims = A.observed_feature_dims(B.BALL, 6, len(B.WINDOWS))

    def best_of(f):
        b = np.inf
        for _ in range(repeats):
            t0 = time.process_time()
            out = f()
            b = min(b, time.process_time() - t0)
        return b, out

    def push_all():
        on = A.OnlineRecognizer(models, dims)
        for f in feats:
            on.push(f)

    t_push, _ = best_of(push_all)
    t_hand, (hand, _) = best_of(lambda: c.plan_hand_predicted(kind, d.ball, n_dec, path, n_total))
    hand = B._blend(hand, human.hand_rest, n_dec, n_total)
    t_body, post = best_of(lambda: c.postures(kind, hand))
    t_ik, r = best_of(lambda: A.reshape_whole_body(human.robot, S.HAND, hand, post, human.q_rest, velocity_scale=2.0))
    n = len(hand)
    rows = [
        ("online recognition push (3 TE-HMMs)", t_push / len(feats)),
        ("TE-HMM association of the catching point", t_hand / n),
        ("B-HMM association of the posture", t_body / n),
        ("whole-body IK (reshape_whole_body)", t_ik / n),
    ]
    for name, t in rows:
        print(f"catching, {name}: {1e3 * t:.3f} ms CPU per frame")
    total = sum(t for _, t in rows)
    print(
        f"catching, sum: {1e3 * total:.3f} ms CPU per 5 ms frame ({n} frames planned; IK steps mean "
        f"{np.mean(r['steps']):.1f})"
    )


if __name__ == "__main__":
    main()
