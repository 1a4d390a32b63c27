"""Seed 003 eqs. 4-10 on the linear-Gaussian toy of tests/cpp/learning/test_reshaping.cpp: a sweep of the NAC settings,
literal (regression on phi alone) and with the baseline (a constant regressor).

    python bench/nac_toy_sweep.py   # one line per setting: max |Theta - G|, updates, penalty first/last 100
"""

import itertools

import numpy as np

from hmmotion import association as A

G = np.array([[0.8, -0.3], [0.2, 0.5]])
MU = np.array([1.0, 2.0])


def run(alpha, window, tol, beta, w_max, var, baseline, seed=5, n=3000, min_episodes=20, squared=False, context=False):
    st = A.NACSettings()
    st.alpha, st.window, st.angle_tol, st.beta, st.w_max, st.baseline, st.seed = (
        alpha,
        window,
        tol,
        beta,
        w_max,
        baseline,
        seed,
    )
    st.min_episodes = min_episodes
    st.context_baseline = context
    nac = A.NaturalActorCritic(2, MU, np.full(2, var), st)
    rng = np.random.default_rng(seed + 1000)
    pens, ups = [], 0
    for _ in range(n):
        e = rng.normal(size=2)
        target = MU + G.T @ e
        x = nac.sample(e, 10)
        d = np.linalg.norm(x - target, axis=1)
        pen = float(np.mean(d * d if squared else d))
        pens.append(pen)
        ups = nac.observe(e, x, pen)["n_updates"]
    return np.abs(nac.theta - G).max(), ups, np.mean(pens[:100]), np.mean(pens[-100:])


def main():
    print("alpha window angle_tol beta w_max var baseline | max|Theta-G| updates penalty_first100 penalty_last100")
    for alpha, window, tol, beta, w_max in itertools.product([5, 20], [3, 5], [0.2, 0.5], [0.0, 0.5], [0.01, 1.0]):
        for baseline in (False, True):
            r = run(alpha, window, tol, beta, w_max, 0.01, baseline)
            print(alpha, window, tol, beta, w_max, 0.01, baseline, "|", " ".join(f"{v:.3g}" for v in r), flush=True)


if __name__ == "__main__":
    main()
