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
