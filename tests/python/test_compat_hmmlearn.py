"""hmmotion.compat.hmmlearn.GaussianHMM against hmmlearn's GaussianHMM, in the same process.

These tests measure the conditions under which the two agree (README, docs/notes/compat.md): from the same
parameters, or the same integer random_state, on the same data, every parameter, the monitor's history,
score, decode, aic/bic and the stationary distribution agree to 1e-6 relative (1e-8 absolute) after EM, diag
and full, both implementations, with the default priors (numpy M-step) and with neutral ones (the core's
Baum-Welch).
"""

import logging

import numpy as np
import pytest

from hmmotion.compat.hmmlearn import ConvergenceMonitor, GaussianHMM

hl = pytest.importorskip("hmmlearn.hmm")
pytest.importorskip("sklearn")

RTOL, ATOL = 1e-6, 1e-8


def _data(seed=0, lengths=(60, 45, 70)):
    """Three well-separated 3-D Gaussian states visited in runs (an ergodic chain)."""
    rs = np.random.RandomState(seed)
    means = np.array([[0.0, 0.0, 0.0], [4.0, 1.0, -2.0], [-3.0, 5.0, 2.0]])
    X = []
    for T in lengths:
        s = rs.randint(3)
        for _ in range(T):
            if rs.rand() < 0.1:
                s = rs.randint(3)
            X.append(means[s] + rs.normal(size=3) * (0.5 + 0.3 * s))
    return np.array(X), list(lengths)


def _start(cov, K=3, D=3, seed=1):
    rs = np.random.RandomState(seed)
    start = rs.dirichlet(np.ones(K))
    trans = rs.dirichlet(np.ones(K), size=K)
    means = rs.normal(size=(K, D)) * 3
    if cov == "diag":
        covars = 0.5 + rs.rand(K, D)
    else:
        A = rs.normal(size=(K, D, D))
        covars = np.einsum("kij,klj->kil", A, A) + np.eye(D)
    return start, trans, means, covars


def _pair(cov, impl, **kw):
    out = []
    for cls in (GaussianHMM, hl.GaussianHMM):
        h = cls(3, covariance_type=cov, init_params="", implementation=impl, **kw)
        h.startprob_, h.transmat_, h.means_, h.covars_ = _start(cov)
        out.append(h)
    return out


def _assert_same(ours, ref):
    for name in ("startprob_", "transmat_", "means_", "covars_", "_covars_"):
        np.testing.assert_allclose(getattr(ours, name), getattr(ref, name), rtol=RTOL, atol=ATOL, err_msg=name)
    np.testing.assert_allclose(list(ours.monitor_.history), list(ref.monitor_.history), rtol=RTOL, atol=ATOL)
    assert ours.monitor_.iter == ref.monitor_.iter
    assert ours.monitor_.converged == ref.monitor_.converged


@pytest.mark.parametrize("impl", ["scaling", "log"])
@pytest.mark.parametrize("cov", ["diag", "full"])
@pytest.mark.parametrize(
    "priors",
    [
        {},  # hmmlearn's defaults: covars_prior=1e-2 (the numpy M-step)
        {"covars_prior": 0.0},  # neutral: the core's Baum-Welch
        {
            "startprob_prior": 2.0,
            "transmat_prior": 1.5,
            "means_prior": 0.5,
            "means_weight": 2.0,
            "covars_prior": 0.3,
            "covars_weight": 5.0,
        },
    ],
    ids=["default-priors", "neutral-priors", "all-priors"],
)
def test_fit_agrees_from_the_same_start(cov, impl, priors):
    X, lengths = _data()
    ours, ref = _pair(cov, impl, n_iter=15, tol=1e-4, **priors)
    ours.fit(X, lengths)
    ref.fit(X, lengths)
    _assert_same(ours, ref)
    assert ours.score(X, lengths) == pytest.approx(ref.score(X, lengths), rel=1e-9)
    for algo in ("viterbi", "map"):
        lp, path = ours.decode(X, lengths, algorithm=algo)
        lp_ref, path_ref = ref.decode(X, lengths, algorithm=algo)
        assert lp == pytest.approx(lp_ref, rel=1e-9)
        np.testing.assert_array_equal(path, path_ref)
    np.testing.assert_allclose(ours.predict_proba(X, lengths), ref.predict_proba(X, lengths), atol=1e-9)
    assert ours.aic(X, lengths) == pytest.approx(ref.aic(X, lengths), rel=1e-9)
    assert ours.bic(X, lengths) == pytest.approx(ref.bic(X, lengths), rel=1e-9)
    np.testing.assert_allclose(ours.get_stationary_distribution(), ref.get_stationary_distribution(), atol=1e-9)


@pytest.mark.parametrize("cov", ["diag", "full"])
def test_default_initialisation_agrees_with_the_same_integer_seed(cov):
    """init_params="stmc" (Dirichlet startprob / transmat, k-means means, data covariance): the same start as
    hmmlearn for the same integer random_state, then the same EM."""
    X, lengths = _data(3)
    ours = GaussianHMM(3, covariance_type=cov, random_state=7, n_iter=10).fit(X, lengths)
    ref = hl.GaussianHMM(3, covariance_type=cov, random_state=7, n_iter=10).fit(X, lengths)
    _assert_same(ours, ref)


def test_lasa_left_to_right_agrees():
    """Real data: LASA Sshape, 6 demos at 100 frames, hmmlearn's left-to-right recipe (init_params="", a
    uniform segmentation, bidiagonal transmat), 8 states, 10 iterations, diag and full."""
    from hmmotion.datasets import lasa_features, load_lasa

    demos = lasa_features(load_lasa("Sshape")["Sshape"], n_frames=100)[:6]
    X, lengths = np.concatenate(demos), [len(d) for d in demos]
    K = 8
    for cov in ("diag", "full"):
        parts = [np.concatenate([np.array_split(d, K)[k] for d in demos]) for k in range(K)]
        means = np.array([p.mean(axis=0) for p in parts])
        covs = np.array([np.cov(p.T) + 1e-3 * np.eye(6) for p in parts])
        trans = np.diag(np.r_[np.full(K - 1, 0.5), 1.0]) + np.diag(np.full(K - 1, 0.5), 1)
        models = []
        for cls in (GaussianHMM, hl.GaussianHMM):
            h = cls(K, covariance_type=cov, init_params="", params="stmc", n_iter=10, implementation="scaling")
            h.startprob_, h.transmat_, h.means_ = np.eye(K)[0], trans.copy(), means.copy()
            h.covars_ = covs.copy() if cov == "full" else np.array([np.diag(c) for c in covs])
            models.append(h.fit(X, lengths))
        _assert_same(*models)
        assert (models[0].transmat_[trans == 0] == 0).all()


def test_shapes_and_meanings():
    X, lengths = _data()
    h = GaussianHMM(3, covariance_type="diag", n_iter=3, random_state=0).fit(X, lengths)
    assert h.startprob_.shape == (3,) and h.transmat_.shape == (3, 3) and h.means_.shape == (3, 3)
    assert h.covars_.shape == (3, 3, 3) and h._covars_.shape == (3, 3)
    np.testing.assert_array_equal(h.covars_[1], np.diag(h._covars_[1]))
    assert h.n_features == 3
    f = GaussianHMM(3, covariance_type="full", n_iter=3, random_state=0).fit(X, lengths)
    assert f.covars_.shape == (3, 3, 3) and f._covars_.shape == (3, 3, 3)


def test_parameters_settable_before_fit_and_kept_unless_in_init_params(caplog):
    X, lengths = _data()
    start = np.array([1.0, 0.0, 0.0])
    h = GaussianHMM(3, init_params="mc", params="mc", n_iter=2, random_state=0)
    h.startprob_, h.transmat_ = start, np.full((3, 3), 1 / 3)
    h.fit(X, lengths)
    np.testing.assert_array_equal(h.startprob_, start)  # neither initialised nor updated
    np.testing.assert_array_equal(h.transmat_, np.full((3, 3), 1 / 3))
    g = GaussianHMM(3, n_iter=1, random_state=0)
    g.startprob_ = start
    with caplog.at_level(logging.WARNING):
        g.fit(X, lengths)
    assert any("will be overwritten" in r.getMessage() for r in caplog.records)


def test_monitor_converged_when_n_iter_is_reached():
    X, lengths = _data()
    h = GaussianHMM(3, n_iter=2, tol=-np.inf, random_state=0).fit(X, lengths)
    assert h.monitor_.iter == 2 and h.monitor_.converged
    assert isinstance(h.monitor_, ConvergenceMonitor)
    r = hl.GaussianHMM(3, n_iter=2, tol=-np.inf, random_state=0).fit(X, lengths)
    assert r.monitor_.converged


def test_decode_map_is_the_sum_of_the_maximum_posteriors():
    X, lengths = _data()
    h = GaussianHMM(3, n_iter=3, random_state=0).fit(X, lengths)
    value, states = h.decode(X, lengths, algorithm="map")
    post = h.predict_proba(X, lengths)
    assert value == pytest.approx(post.max(axis=1).sum(), rel=1e-12)
    np.testing.assert_array_equal(states, post.argmax(axis=1))


def test_sample_from_currstate_is_hmmlearns_draw():
    ours, ref = _pair("full", "log")
    a = ours.sample(50, random_state=np.random.RandomState(3), currstate=2)
    b = ref.sample(50, random_state=np.random.RandomState(3), currstate=2)
    np.testing.assert_allclose(a[0], b[0], rtol=1e-12)
    np.testing.assert_array_equal(a[1], b[1])
    assert a[1][0] == 2
    X, Z = ours.sample(200, random_state=0)  # on the core
    assert X.shape == (200, 3) and Z.shape == (200,)
    np.testing.assert_array_equal(X, ours.sample(200, random_state=0)[0])


def test_covariance_types_the_core_lacks_are_refused():
    for cov in ("spherical", "tied"):
        h = GaussianHMM(2, covariance_type=cov)
        with pytest.raises(ValueError, match="covariance_type"):
            h.fit(np.random.RandomState(0).normal(size=(30, 2)))


def test_get_params_clone():
    from sklearn.base import clone

    h = GaussianHMM(4, covariance_type="full", covars_prior=0.5, implementation="scaling")
    c = clone(h)
    assert c.get_params() == h.get_params()
    assert set(h.get_params()) == set(hl.GaussianHMM().get_params())
