"""Seed 003: association, recognition from partial observation, key features, speed adaptation, NAC (Python API)."""

import threading

import numpy as np
import pytest

from hmmotion import GaussianHMM, trajectory
from hmmotion import association as A
from hmmotion._core import InvalidArgumentError, ModelFileError


def _data(n=6, T=60, seed=0, phase=0.0):
    """n demonstrations of a 3-D static motion whose dims 1, 2 are functions of dim 0 plus noise."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        t = np.linspace(0, 1, T + int(rng.integers(-5, 6)))
        a = np.sin(np.pi * t + phase) + 0.01 * rng.normal(size=t.size)
        b = 0.5 * np.cos(2 * np.pi * t) + 0.3 * a + 0.01 * rng.normal(size=t.size)
        c = t * t + 0.01 * rng.normal(size=t.size)
        out.append(np.column_stack([a, b, c]))
    return out


def _fit(seqs, dt=0.01, J=3, K=6):
    feats, layout = [], None
    for x in seqs:
        f, layout = trajectory.dynamic_features(
            x, dt, windows=trajectory.feature_layout(3, dt)["windows"][:J], return_layout=True
        )
        feats.append(f)
    return GaussianHMM(n_states=K, covariance_type="full", n_iter=20, random_state=0).fit(feats, feature_layout=layout)


@pytest.fixture(scope="module")
def model():
    return _fit(_data())


def test_conditioning_matches_numpy(model):
    obs = [0, 3]
    sc = A.condition_states(model, obs)
    for k in range(model.n_states):
        S = model.covars_[k]
        u = sc["unobserved"]
        Suu, Suo, Soo = S[np.ix_(u, u)], S[np.ix_(u, obs)], S[np.ix_(obs, obs)]
        gain = Suo @ np.linalg.inv(Soo)
        np.testing.assert_allclose(sc["gain"][k], gain, rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(sc["cov"][k], Suu - gain @ Suo.T, rtol=1e-8, atol=1e-12)


def test_all_observed_returns_the_observation(model):
    x = _data(1, seed=5)[0]
    r = A.associate(model, x, [0, 1, 2])
    np.testing.assert_array_equal(r["trajectory"], x)


def test_association_of_held_out_is_close(model):
    x = _data(1, seed=7)[0]
    for states in ("viterbi", "posterior"):
        r = A.associate(model, x[:, :1], [0], states=states)
        err = np.sqrt(np.mean((r["trajectory"][:, 1:] - x[:, 1:]) ** 2))
        mean_err = np.sqrt(np.mean((x[:, 1:] - x[:, 1:].mean(axis=0)) ** 2))
        assert err < 0.5 * mean_err, (states, err, mean_err)
        np.testing.assert_array_equal(r["trajectory"][:, 0], x[:, 0])


def test_chain(model):
    x = _data(1, seed=8)[0]
    eff, body = A.associate_chain(model, model, x[:, :1], [0], [1], [1])
    np.testing.assert_array_equal(body["trajectory"][:, 1], eff["trajectory"][:, 1])
    assert body["trajectory"].shape == x.shape


def test_typed_errors(model):
    x = _data(1, seed=9)[0]
    diag = GaussianHMM(n_states=3, n_iter=2).fit([x])
    with pytest.raises(InvalidArgumentError, match="model"):
        A.associate(diag, x[:, :1], [0])
    with pytest.raises(InvalidArgumentError, match="observed_static"):
        A.associate(model, x[:, :1], [7])
    with pytest.raises(InvalidArgumentError, match="x_observed"):
        A.associate(model, x[:2, :1], [0])
    with pytest.raises(InvalidArgumentError, match="states"):
        A.associate(model, x[:, :1], [0], states="nope")


def test_online_equals_offline():
    models = [_fit(_data(seed=1)), _fit(_data(seed=2, phase=1.0))]
    x = _data(1, seed=11)[0]
    off = A.recognise(models, x[:, :1], [0])
    dims, feats = A._features(models, x[:, :1], [0])
    on = A.OnlineRecognizer(models, dims)
    for f in feats:
        step = on.push(f)
    np.testing.assert_allclose(step["log_complete"], off["log_likelihoods"], rtol=1e-9, atol=1e-9)
    assert off["best"] == 0
    assert step["n_frames"] == len(x)
    assert abs(sum(step["posterior"]) - 1) < 1e-12


def test_recognition_threads():
    models = [_fit(_data(seed=1)), _fit(_data(seed=2, phase=1.0))]
    x = _data(1, seed=12)[0]
    ref = A.recognise(models, x[:, :1], [0])["log_likelihoods"]
    out = [None] * 4

    def run(i):
        out[i] = A.recognise(models, x[:, :1], [0])["log_likelihoods"]

    th = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in th:
        t.start()
    for t in th:
        t.join()
    for o in out:
        np.testing.assert_array_equal(o, ref)


def test_speed_adaptation(model):
    e = model.expected_state_durations()
    s = A.speed_scale(model, 1.7 * e, 1)
    assert abs(s - 1.7) < 1e-12
    fast = A.adapt_speed(model, s)
    np.testing.assert_allclose(fast.expected_state_durations()[:-1], 1.7 * e[:-1], rtol=1e-9)
    y0, y1 = model.generate(), fast.generate()
    assert abs(len(y1) / len(y0) - 1.7) < 0.1
    path = [0, 0, 1, 1, 1, 2]
    np.testing.assert_array_equal(A.observed_state_durations(path, 4), [2, 3, 1, 0])
    with pytest.raises(InvalidArgumentError, match="s"):
        A.adapt_speed(model, 1e-3)


def _fit_key_features():
    rng = np.random.default_rng(3)
    rel = {"head": [], "right_hand": []}
    for _ in range(6):
        T = 50 + int(rng.integers(-4, 5))
        t = np.linspace(0, 1, T)[:, None]
        obj = np.hstack([2 - 2 * t, 0.3 * t, 1 + 0.5 * t]) + 0.05 * rng.normal(size=(1, 3))
        hand = obj.copy()
        hand[: T // 2] = obj[: T // 2] + (1 - t[: T // 2] * 2) * (0.5 + 0.2 * rng.normal(size=(1, 3)))
        head = np.array([[0.0, 0.0, 1.6]]) + 0.3 * rng.normal(size=(1, 3)) * t
        rel["right_hand"].append(obj - hand + 0.002 * rng.normal(size=(T, 3)))
        rel["head"].append(obj - head + 0.002 * rng.normal(size=(T, 3)))
    return A.KeyFeatures(n_states=5, measure="std", threshold=0.02).fit(rel)


def test_key_features_find_the_part_that_holds_the_object():
    kf = _fit_key_features()
    assert kf.key_parts_ == ["right_hand"]
    assert kf.best_part_ == "right_hand"
    assert kf.key_states_["right_hand"][-1] == 4
    assert set(kf.get_params()) >= {"n_states", "threshold", "measure"}


def test_key_features_save_load(tmp_path):
    kf = _fit_key_features()
    kf.save(tmp_path / "kf.json")
    back = A.KeyFeatures.load(tmp_path / "kf.json")
    assert back.key_parts_ == kf.key_parts_ and back.key_states_ == kf.key_states_
    np.testing.assert_array_equal(back.spread_["right_hand"], kf.spread_["right_hand"])
    (tmp_path / "bad.json").write_text('{"format": "hmmotion", "type": "key_features", "version": 1}')
    with pytest.raises(ModelFileError):
        A.KeyFeatures.load(tmp_path / "bad.json")


def test_nac_toy_optimum():
    G = np.array([[0.8, -0.3], [0.2, 0.5]])
    mu, var = np.array([1.0, 2.0]), np.array([0.01, 0.01])
    st = A.NACSettings()
    st.context_baseline, st.seed = True, 3
    nac = A.NaturalActorCritic(2, mu, var, st)
    rng = np.random.default_rng(4)
    for _ in range(3000):
        e = rng.normal(size=2)
        target = mu + G.T @ e
        x = nac.sample(e, 10)
        nac.observe(e, x, float(np.mean(np.linalg.norm(x - target, axis=1))))
    assert np.abs(nac.theta - G).max() < 0.05
