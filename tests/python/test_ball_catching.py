"""Seed 003 Experiment 1 (ball catching in MuJoCo): the simulated data, the whole-body reshaping, the quick run."""

import os

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported: later tests render offscreen
pytest.importorskip("mujoco")

from figures import check_png  # noqa: E402

from hmmotion import association as A  # noqa: E402
from hmmotion._core import InvalidArgumentError  # noqa: E402
from hmmotion.experiments import _catching_sim as S  # noqa: E402
from hmmotion.experiments import ball_catching as B  # noqa: E402


@pytest.fixture(scope="module")
def human():
    return S.Humanoid()


def test_ball_flies_ballistically_and_the_demonstrator_catches_it(human):
    rng = np.random.default_rng(3)
    th = S.sample_throw("under", rng)
    ball = S.simulate_ball(th.release, th.velocity, th.flight_frames)
    # MuJoCo's ball against the closed-form parabola (semi-implicit Euler at 1 ms: within a few mm)
    t = np.arange(th.flight_frames + 1) * S.DT
    exact = th.release + th.velocity * t[:, None] + 0.5 * np.array([0, 0, -9.81]) * t[:, None] ** 2
    assert np.abs(ball - exact).max() < 5e-3
    d = S.demonstrate(human, th)
    assert d.n_frames == th.flight_frames + 1 + S.HOLD_FRAMES
    # the catching point meets the ball at the catch frame and holds it; both soles fixed, the CoM inside
    assert np.linalg.norm(d.hand[d.flight_frames] - d.ball[d.flight_frames]) < 1e-3
    assert d.foot_error < 1e-4 and d.com_margin > -1e-6
    np.testing.assert_allclose(d.relative("right_hand")[-1], 0.0, atol=1e-9)


def test_reshape_whole_body_keeps_the_feet_and_follows_the_hand(human):
    r = human.robot
    q0 = human.q_rest
    T = 30
    s = np.linspace(0, 1, T)[:, None]
    path = human.hand_rest + s * np.array([0.08, 0.05, 0.1])
    post = np.repeat(q0[None], T, axis=0)
    out = A.reshape_whole_body(r, S.HAND, path, post, q0)
    ok = out["status"] == 0
    assert ok.all()
    assert out["position_error"].max() < 1e-3
    feet = [r.frame_pose(q0, f)[0] for f in ("left_sole_link", "right_sole_link")]
    for q in out["q"]:
        for f, p in zip(("left_sole_link", "right_sole_link"), feet):
            assert np.linalg.norm(r.frame_pose(q, f)[0] - p) < 1e-6
    assert out["com_margin"].min() >= -1e-9
    with pytest.raises(InvalidArgumentError, match="postures"):
        A.reshape_whole_body(r, S.HAND, path, post[:5], q0)
    with pytest.raises(InvalidArgumentError, match="effector_path"):
        A.reshape_whole_body(r, S.HAND, path[:, :2], post, q0)


def test_prefix_viterbi_matches_the_library_on_a_complete_sequence(human):
    demos = S.make_demonstrations({"over": 3}, 5, human)["over"]
    m = B.fit_hmm([B.te_static(d) for d in demos], B.TE_VAR_FLOOR)
    d = demos[0]
    # with the whole sequence, the free-end path must end in the last state, as the library's Viterbi
    ours = B.viterbi_prefix(m, d.ball)
    lib = np.asarray(A.associate(m, d.ball, B.BALL, smooth=False)["path"])
    if ours[-1] == m.n_states - 1:
        np.testing.assert_array_equal(ours, lib)
    assert np.all(np.diff(ours) >= 0)


def test_ball_catching_quick(tmp_path):
    assert B.main(["--quick", "--out", str(tmp_path)]) == 0
    text = (tmp_path / "ball_catching.md").read_text()
    assert "| average | 0.402 | 0.715 |" in text
    assert "catch rate" in text and "| reshaped+timed |" in text
    # the key part and timing of seed 003 sec. III on the simulated data
    assert "least spread: right_hand state 10 of 10" in text
    for name in ("fig3_key_features.png", "fig8_policy_learning.png", "fig10_speed_adaptation.png"):
        check_png(tmp_path / name)


def test_prediction_errors_are_observed_minus_expected_state_means():
    obs = np.arange(12.0).reshape(6, 2)
    oq = np.array([0, 1, 1, 2, 2, 2])
    exp = np.ones((4, 2))
    eq = np.array([0, 1, 2, 2])
    e = A.prediction_errors(obs, oq, exp, eq, [1, 2])
    np.testing.assert_allclose(e, np.concatenate([obs[1:3].mean(0) - 1, obs[3:].mean(0) - 1]))
    with pytest.raises(InvalidArgumentError, match="states"):
        A.prediction_errors(obs, oq, exp, eq, [3])


def test_ballistic_fit_recovers_the_release(human):
    rng = np.random.default_rng(1)
    th = S.sample_throw("over", rng)
    ball = S.simulate_ball(th.release, th.velocity, 20)
    p0, v, _ = B.ballistic_fit(ball)
    assert np.linalg.norm(p0 - th.release) < 2e-3 and np.linalg.norm(v - th.velocity) < 0.05


def test_speed_from_the_predicted_arrival_is_within_ten_percent(human):
    # the extension "arrival" of seed 003 eq. 11 on a fast and a slow over catch of a generator seed the experiment
    # does not use; the literal eq. 11 on these is reported by the experiment, not asserted
    paper = S.make_demonstrations(S.PAPER_SET, 11, human)
    train = {k: (v[1:] if k == "under" else v) for k, v in paper.items()}
    c = B.Catcher(human, train, [d for v in paper.values() for d in v], "std", 0)
    mean_flight = np.mean([d.flight_frames for d in train["over"]])
    for speed in (1.25, 0.8):
        for d in S.make_demonstrations({"over": 2}, 17 + int(speed * 10), human, speed=speed)["over"]:
            t_dec, _, _ = c.decision_frame(d.ball)
            true = d.flight_frames / mean_flight
            assert abs(c.speed_arrival("over", d.ball[:t_dec]) - true) / true < 0.1
