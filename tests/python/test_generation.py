"""MotionGenerator (issue 20): the LASA generation recipe of bench/bench_lasa_generation.py as one estimator."""

import numpy as np
import pytest

import hmmotion
from hmmotion import InvalidArgumentError
from hmmotion.datasets import load_lasa
from hmmotion.generation import MotionGenerator, branches
from hmmotion.metrics import generation_error

FAST = dict(n_states=(6, 10), n_frames=100, n_iter=15)


@pytest.fixture(scope="module")
def lasa():
    return load_lasa(["Angle", "Multi_Models_1"])


def test_generates_a_held_out_demonstration_from_its_start(lasa):
    s = lasa["Angle"]
    demos = [np.asarray(p, float) for p in s.pos]
    gen = MotionGenerator(**FAST).fit(demos[:6], dt=s.dt)
    y = demos[6]
    g = gen.generate(y[0])
    assert g.shape == (100, 2)
    np.testing.assert_allclose(g[0], y[0], atol=1e-6)
    err = generation_error(y, g)
    plain = hmmotion.GaussianHMM(10, n_iter=15).fit(
        [hmmotion.dynamic_features(d, gen.dt_) for d in hmmotion.time_normalize(demos[:6], 100)],
        feature_layout=hmmotion.feature_layout(2, gen.dt_),
    )
    assert err < generation_error(y, plain.generate(n_frames=100, start=y[0]))  # the start adaptation pays
    assert err < 5.0  # mm
    assert gen.configs_[0][1] == "cond"  # six demonstrations: the start-conditioned HMM


def test_branches_of_a_multi_route_motion(lasa):
    s = lasa["Multi_Models_1"]
    demos = [np.asarray(p, float) for p in s.pos]
    groups = branches(hmmotion.time_normalize(demos, 50))
    assert len(groups) == 3 and sorted(i for g in groups for i in g) == list(range(7))
    gen = MotionGenerator(**FAST).fit(demos, dt=s.dt)
    assert gen.branches_ == groups
    for b, g in enumerate(groups):
        start = demos[g[0]][0]
        assert gen.branch_of(start) == b
        out = gen.generate(start, n_frames=50)
        assert out.shape == (50, 2) and np.allclose(out[0], start, atol=1e-6)
    assert len(branches(demos[:2])) == 1


def test_estimator_protocol_and_bad_input(lasa):
    from sklearn.base import clone

    g = MotionGenerator(n_states=(4,), n_frames=50)
    assert clone(g).get_params() == g.get_params()
    with pytest.raises(hmmotion.NotFittedError):
        g.generate([0.0, 0.0])
    with pytest.raises(InvalidArgumentError, match="X: expected at least one"):
        g.fit([])
    with pytest.raises(InvalidArgumentError, match=r"X\[1\]"):
        g.fit([np.zeros((10, 2)), np.zeros((10, 3))])
    with pytest.raises(InvalidArgumentError, match="dt"):
        g.fit([np.zeros((10, 2))], dt=0.0)
    with pytest.raises(InvalidArgumentError, match="n_frames"):
        MotionGenerator(n_states=(40,), n_frames=50).fit([np.zeros((10, 2))])
    s = lasa["Angle"]
    fitted = MotionGenerator(n_states=(4,), n_frames=50, n_iter=5).fit([np.asarray(p) for p in s.pos[:2]], dt=s.dt)
    with pytest.raises(InvalidArgumentError, match="start: expected 2"):
        fitted.generate([0.0, 0.0, 0.0])


def _numpy_branches(paths, gap=4.0):
    """The former numpy implementation of the branch clustering (average linkage, cut at the largest jump)."""
    n = len(paths)
    X = np.stack([d.ravel() for d in hmmotion.time_normalize(list(paths), 50)]) / np.sqrt(50)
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
    hs = np.asarray(heights)
    ratios = hs[1:] / np.maximum(hs[:-1], 1e-12)
    m = int(np.argmax(ratios))
    return ([list(range(n))] if ratios[m] <= gap else history[m + 1]), hs


def test_cpp_branches_and_start_conditioning_match_numpy():
    """issue 20: the generator's clustering and start conditioning are C++ (learning/motion_generator.hpp); on
    every LASA shape's 7 demonstrations and each leave-one-out training set of the Multi_Models shapes they give the
    former numpy results: the same branches in the same order, heights and conditionals to rounding."""
    from hmmotion._core import generation as _gen
    from hmmotion.datasets import lasa_shape_names
    from hmmotion.generation import _Conditioned

    data = load_lasa(list(lasa_shape_names()))
    for name, s in data.items():
        demos = [np.asarray(p, float) for p in s.pos]
        sets = [demos] + ([[d for j, d in enumerate(demos) if j != i] for i in range(7)] if "Multi" in name else [])
        for train in sets:
            expected, hs = _numpy_branches(train)
            assert branches(train) == expected, name
            X = np.stack([d.ravel() for d in hmmotion.time_normalize(train, 50)]) / np.sqrt(50)
            np.testing.assert_allclose(_gen.split_branches(X)["heights"], hs, rtol=1e-12)
    s = data["Angle"]
    small = hmmotion.time_normalize([np.asarray(p, float) for p in s.pos], 100)
    cond = _Conditioned(small[:6], 0.01, 6, 10)
    m, D, start = cond.model, 2, small[6][0]
    mu, cov = np.asarray(m.means_), np.asarray(m.covars_)
    a, b = slice(0, 3 * D), slice(3 * D, 4 * D)
    gain = cov[:, a, b] @ np.linalg.inv(cov[:, b, b] + cond.ridge * np.eye(D))
    cmu = mu[:, a] + np.einsum("kij,kj->ki", gain, start - mu[:, b])
    ccov = cov[:, a, a] - gain @ np.transpose(cov[:, a, b], (0, 2, 1))
    got_mu, got_cov = _gen.condition_on_start(m._require(), D, start, cond.ridge)
    np.testing.assert_allclose(got_mu, cmu, rtol=1e-9, atol=1e-9 * np.abs(cmu).max())
    np.testing.assert_allclose(got_cov, ccov, rtol=1e-9, atol=1e-9 * np.abs(ccov).max())
    with pytest.raises(InvalidArgumentError, match="settings.ridge"):
        _gen.condition_on_start(m._require(), D, start, -1.0)
    with pytest.raises(InvalidArgumentError, match="paths"):
        _gen.split_branches(np.full((3, 4), np.nan))
