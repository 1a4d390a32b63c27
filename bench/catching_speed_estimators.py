"""Speed-ratio estimators for seed 003 sec. IV-C on the simulated ball catching (issue 15), over many throws.

    python bench/catching_speed_estimators.py [--per 4] [--seed 0]

For each catch type and ball speed (x0.8, x1, x1.25), `--per` throws (generator seeds 300 + 100 x speed, as the
experiment's Fig. 10 throws), the models of ``python -m hmmotion.experiments.ball_catching`` (the paper set of
`--seed`), at the experiment's decision frame: the true ratio (flight frames over the training mean) against

* ``eq11``: seed 003 eq. 11 as written from the prefix's Viterbi durations of states 1-2 (at the decision frame);
* ``occupancy``: the expected frames in the states before the j-th (j = 2, 3) from the prefix's forward-backward
  posteriors (ending in any state) over sum_{i<j} 1/(1 - a_ii);
* ``arrival``: ``Catcher.speed_arrival`` (the ball's predicted time to the key state over the expected one).

Prints one row per throw and, per estimator, the fraction within 10% and the largest error.
"""

import argparse

import numpy as np

from hmmotion.experiments import _catching_sim as S
from hmmotion.experiments import ball_catching as B


def posteriors_prefix(model, x):
    """State posteriors of a ball prefix under the model's ball marginal, the sequence ending in any state."""
    logb = B.marginal_log_densities(model, x)
    T, K = logb.shape
    b = np.exp(logb - logb.max(1, keepdims=True))
    al, be = np.empty((T, K)), np.ones((T, K))
    a = model.startprob_ * b[0]
    al[0] = a / a.sum()
    for t in range(1, T):
        a = (al[t - 1] @ model.transmat_) * b[t]
        al[t] = a / a.sum()
    for t in range(T - 2, -1, -1):
        v = model.transmat_ @ (b[t + 1] * be[t + 1])
        be[t] = v / v.sum()
    g = al * be
    return g / g.sum(1, keepdims=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per", type=int, default=4, help="throws per catch type and speed")
    ap.add_argument("--seed", type=int, default=0, help="generator seed of the paper set")
    args = ap.parse_args(argv)
    human = S.Humanoid()
    paper = S.make_demonstrations(S.PAPER_SET, args.seed, human)
    train = {k: (v[1:] if k == "under" else v) for k, v in paper.items()}
    c = B.Catcher(human, train, [d for v in paper.values() for d in v], "std", args.seed)
    flight = {k: np.mean([d.flight_frames for d in v]) for k, v in train.items()}
    errs: dict = {}
    print("| type | speed | flight | true | eq11 | occupancy j=2 | occupancy j=3 | arrival |")
    print("|---|---|---|---|---|---|---|---|")
    for kind in S.CATCH_TYPES:
        for speed in (1.25, 0.8, 1.0):
            for d in S.make_demonstrations({kind: args.per}, 300 + int(speed * 100), human, speed=speed)[kind]:
                m = c.te[kind]
                t_dec, _, path = c.decision_frame(d.ball)
                true = d.flight_frames / flight[kind]
                g = posteriors_prefix(m, d.ball[:t_dec])
                E = 1.0 / (1.0 - np.minimum(np.diag(m.transmat_), 1 - 1e-12))
                est = {
                    "eq11": c.speed(kind, path),
                    "occupancy j=2": g[:, :2].sum() / E[:2].sum(),
                    "occupancy j=3": g[:, :3].sum() / E[:3].sum(),
                    "arrival": c.speed_arrival(kind, d.ball[:t_dec]),
                }
                cells = []
                for n, x in est.items():
                    e = abs(x - true) / true
                    errs.setdefault(n, []).append(e)
                    cells.append(f"{x:.3f} ({e * 100:.0f}%)")
                print(f"| {kind} | {speed} | {d.flight_frames} | {true:.3f} | " + " | ".join(cells) + " |")
    print()
    for n, e in errs.items():
        e = np.array(e)
        print(f"- {n}: within 10% on {np.mean(e <= 0.1):.3f} of {len(e)} throws, largest error {e.max() * 100:.1f}%")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
