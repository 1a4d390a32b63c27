"""Affordance and success models of seed 002 sec. 4.3.2 (eqs. 4.2-4.9), checked on hand-computed examples."""

import numpy as np
import pytest

from hmmotion import InvalidArgumentError
from hmmotion._base import NotFittedError
from hmmotion.affordance import AffordanceModel, SuccessModel, cluster_channel

# five percepts an action succeeded on: two dark and three light cups, four of one shape and one odd one
PERCEPTS = [
    {"colour": 0.0, "shape": 5.0},
    {"colour": 0.1, "shape": 5.2},
    {"colour": 1.0, "shape": 4.9},
    {"colour": 1.1, "shape": 5.1},
    {"colour": 1.05, "shape": 9.0},
]


def test_clusters_signatures_probabilities_and_relevance_by_hand():
    c, w, d = cluster_channel([0.0, 0.1, 1.0, 1.1, 1.05], 0.3)
    np.testing.assert_allclose(c.ravel(), [0.05, 1.05])
    assert w.tolist() == [2, 3]
    np.testing.assert_allclose(d, [0.05, 0.05])
    m = AffordanceModel(cluster_distance={"colour": 0.3, "shape": 0.5}, min_relevance=0.5).fit(PERCEPTS)
    sc, ss = m.signatures_["colour"], m.signatures_["shape"]
    np.testing.assert_allclose(sc.probabilities, [0.4, 0.6])  # eq. 4.3: w / N
    np.testing.assert_allclose(ss.centroids.ravel(), [5.05, 9.0])
    np.testing.assert_allclose(ss.radii, [0.15, 0.0])
    np.testing.assert_allclose(ss.probabilities, [0.8, 0.2])
    assert m.relevance_ == pytest.approx({"colour": 0.6, "shape": 0.8})  # eq. 4.4
    assert m.inner_model_ == ["colour", "shape"]  # eq. 4.7 at 0.5


def test_afford_by_hand_and_the_inner_model():
    m = AffordanceModel(cluster_distance={"colour": 0.3, "shape": 0.5}, min_relevance=0.5).fit(PERCEPTS)
    # colour 1.02 is 0.03 from 1.05 (< 1 x 0.05): k = 1, p = 0.6; shape 5.1 is 0.05 from 5.05 (< 0.15): p = 0.8
    assert m.afford({"colour": 1.02, "shape": 5.1}) == pytest.approx((0.6 + 0.8) / (0.6 + 0.8))
    # colour 0.5: closest 0.05 at 0.45 > 0.05, k = 0; only the shape counts: 0.8 / 1.4 (eq. 4.6)
    assert m.afford({"colour": 0.5, "shape": 5.1}) == pytest.approx(0.8 / 1.4)
    # far from every cluster in both channels
    assert m.afford({"colour": 3.0, "shape": 2.0}) == 0.0
    assert m.predict([{"colour": 1.02, "shape": 5.1}, {"colour": 3.0, "shape": 2.0}]).tolist() == [True, False]
    # min_relevance 0.7 drops the colour channel (R = 0.6): the shape alone decides
    m7 = AffordanceModel(cluster_distance={"colour": 0.3, "shape": 0.5}, min_relevance=0.7).fit(PERCEPTS)
    assert m7.inner_model_ == ["shape"]
    assert m7.afford({"colour": 0.5, "shape": 5.1}) == pytest.approx(1.0)
    # alpha scales the significance radius (eq. 4.5): at alpha 10 colour 0.5 is 0.45 < 0.5 from 0.05
    m10 = AffordanceModel(cluster_distance={"colour": 0.3, "shape": 0.5}, min_relevance=0.5, alpha=10).fit(PERCEPTS)
    assert m10.afford({"colour": 0.5, "shape": 5.1}) == pytest.approx((0.4 + 0.8) / 1.4)
    # the literal eq. 4.5: a one-member cluster (shape 9.0, d = 0) never matches; min_radius lets it
    assert m.signatures_["shape"].closest(np.array([9.0]))[0] == 1
    assert m.afford({"colour": 1.05, "shape": 9.0}) == pytest.approx(0.6 / 1.4)
    mr = AffordanceModel(cluster_distance={"colour": 0.3, "shape": 0.5}, min_relevance=0.5, min_radius=0.1)
    assert mr.fit(PERCEPTS).afford({"colour": 1.05, "shape": 9.0}) == pytest.approx((0.6 + 0.2) / 1.4)


def test_vector_channels_and_save_load(tmp_path):
    rng = np.random.default_rng(0)
    red, blue = np.array([0.9, 0.1, 0.1]), np.array([0.1, 0.1, 0.9])
    train = [{"rgb": red + 0.02 * rng.normal(size=3), "height": 0.1 + 0.005 * rng.normal()} for _ in range(8)]
    m = AffordanceModel(cluster_distance={"rgb": 0.2, "height": 0.03}).fit(train)
    assert m.afford({"rgb": red, "height": 0.1}) == 1.0
    assert m.afford({"rgb": blue, "height": 0.1}) == 0.5  # the height channel alone (R = 1 each)
    assert m.afford({"rgb": blue, "height": 0.3}) == 0.0
    m.save(tmp_path / "a.json")
    back = AffordanceModel.load(tmp_path / "a.json")
    assert back.get_params() == m.get_params() and back.inner_model_ == m.inner_model_
    for x in ({"rgb": red, "height": 0.1}, {"rgb": blue, "height": 0.3}):
        assert back.afford(x) == m.afford(x)


def test_success_model_learns_the_expected_course():
    # fill level over an execution: successful pours rise steadily (any length), failures stay flat or spill
    def pour(T, rate, rng):
        return {"fill": np.clip(rate * np.arange(T) + 0.002 * rng.normal(size=T), 0, None)}

    rng = np.random.default_rng(1)
    good = [pour(int(T), 0.01, rng) for T in rng.integers(40, 80, size=6)]
    m = SuccessModel(cluster_distance=0.05, n_samples=10, alpha=3.0).fit(good)
    assert m.inner_model_ == ["fill"] and m.relevance_["fill"] == 1.0
    E = m.expected_course("fill")
    assert E.shape == (10, 1) and np.allclose(E, 0.01, atol=0.003)  # d(t) = g(t + 1) - g(t) = the rate
    new = [pour(60, 0.01, rng), {"fill": np.zeros(60)}, pour(60, 0.03, rng)]
    assert m.predict(new).tolist() == [True, False, False]


def test_bad_input_gives_typed_errors():
    with pytest.raises(NotFittedError):
        AffordanceModel().afford({"a": 1.0})
    with pytest.raises(InvalidArgumentError, match="percepts: expected at least one"):
        AffordanceModel().fit([])
    with pytest.raises(InvalidArgumentError, match=r"percepts\[1\]: the channel 'b'"):
        AffordanceModel().fit([{"a": 1, "b": 2}, {"a": 1}])
    with pytest.raises(InvalidArgumentError, match=r"percepts\[1\]\['a'\]: expected finite"):
        AffordanceModel().fit([{"a": 1}, {"a": np.nan}])
    with pytest.raises(InvalidArgumentError, match="min_relevance"):
        AffordanceModel(min_relevance=1.0).fit(PERCEPTS)
    with pytest.raises(InvalidArgumentError, match="cluster_distance: no value for the channel 'shape'"):
        AffordanceModel(cluster_distance={"colour": 0.3}).fit(PERCEPTS)
    m = AffordanceModel().fit(PERCEPTS)
    with pytest.raises(InvalidArgumentError, match="the channel 'shape' of the inner model is missing"):
        m.afford({"colour": 1.0})
    with pytest.raises(InvalidArgumentError, match="too short for lag 3"):
        SuccessModel(lag=3).fit([{"fill": [0.0, 0.1, 0.2]}])
