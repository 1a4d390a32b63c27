"""The C++ core caches what it derives from a model's parameters (hmm::PreparedModel, stamped with the model's
version): changing a parameter from Python between calls must give the answers of the new parameters, never the
cached ones. Each answer is compared with a model built fresh from the same parameters and with the reference
kernels (no cache at all)."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from hmmotion import GaussianHMM


def _fresh(m: GaussianHMM, kernels: str = "auto") -> GaussianHMM:
    """A new model (a new C++ object, nothing cached) with m's parameters, through its JSON."""
    f = GaussianHMM.from_json(m.to_json())
    f.set_params(kernels=kernels)
    return f


def _answers(m: GaussianHMM, x: np.ndarray, xs: list) -> tuple:
    ll, gamma, xi = m.posteriors(x)[:3]
    return m.score(x), m.score_many(xs), ll, gamma, xi, m.decode(x)[0]


def _same(a: tuple, b: tuple, rtol: float) -> None:
    for u, v in zip(a, b):
        np.testing.assert_allclose(u, v, rtol=rtol, atol=1e-9)


@pytest.mark.parametrize("cov", ["diag", "full"])
def test_changing_parameters_between_calls_gives_fresh_answers(cov):
    rng = np.random.default_rng(3)
    demos = [np.cumsum(rng.normal(size=(80, 3)), axis=0) * 0.1 + np.linspace(0, 4, 80)[:, None] for _ in range(4)]
    m = GaussianHMM(8, covariance_type=cov, n_iter=5, random_state=0).fit(demos)
    x, xs = demos[0], demos[1:]
    before = _answers(m, x, xs)  # prepares and caches the derived values
    changes = [
        ("means_", lambda: m.means_ + 0.3),
        ("covars_", lambda: m.covars_ * 1.7),
        ("transmat_", lambda: _tilted(m.transmat_)),
        ("startprob_", lambda: m.startprob_),
    ]
    for name, value in changes:
        setattr(m, name, value())
        now = _answers(m, x, xs)
        _same(now, _answers(_fresh(m), x, xs), rtol=0)  # bit for bit what a model without a cache says
        _same(now, _answers(_fresh(m, "reference"), x, xs), rtol=1e-9)
        if name != "startprob_":  # (left-to-right: one start state, the same value)
            assert not np.isclose(now[0], before[0], rtol=1e-12), name
        before = now


def _tilted(a: np.ndarray) -> np.ndarray:
    """The same mask, rows moved towards staying."""
    b = a.copy()
    for i in range(len(b)):
        b[i, i] = 0.5 * (1 + b[i, i]) if b[i, i] > 0 and np.count_nonzero(b[i]) > 1 else b[i, i]
        rest = b[i].sum() - b[i, i]
        if rest > 0:
            b[i, [j for j in range(len(b)) if j != i]] *= (1 - b[i, i]) / rest
    return b


def test_changes_racing_with_readers_never_mix_parameters():
    """Readers in threads while the main thread switches the means between two sets: every score is one of the
    two sets' scores (a reader never sees a half-prepared or stale cache)."""
    rng = np.random.default_rng(5)
    demos = [np.cumsum(rng.normal(size=(60, 2)), axis=0) * 0.1 + np.linspace(0, 3, 60)[:, None] for _ in range(3)]
    m = GaussianHMM(6, n_iter=3, random_state=0).fit(demos)
    x = demos[0]
    sets = [m.means_.copy(), m.means_ + 0.2]
    want = []
    for s in sets:
        m.means_ = s
        want.append(m.score(x))
    assert want[0] != want[1]
    bad, stop = [], threading.Event()

    def read():
        while not stop.is_set():
            v = m.score(x)
            if v not in want:
                bad.append(v)

    threads = [threading.Thread(target=read) for _ in range(3)]
    for t in threads:
        t.start()
    for i in range(200):
        m.means_ = sets[i % 2]
    stop.set()
    for t in threads:
        t.join()
    assert not bad
