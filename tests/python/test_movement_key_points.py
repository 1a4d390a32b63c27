"""Key points, common key points and the per-arm channels of seed 002 sec. 4.4 (python/hmmotion/movement.py), the
movement library's named extensions, and the smoke runs of Experiments 2 and 5."""

import numpy as np
import pytest

import hmmotion
from hmmotion.movement import ArmActionModel, KeyPointHMM, MovementLibrary, detect_key_points, orientation_angles


def l_path(n=101, corner=(1.0, 0.0), noise=0.0, rng=None):
    """An L: along x to the corner, then along y, with a speed dip at the corner (minimum-jerk per leg)."""
    u = np.linspace(0, 1, n // 2 + 1)
    s = u * u * u * (10 - 15 * u + 6 * u * u)
    a = np.stack([corner[0] * s, np.zeros_like(s)], 1)
    b = np.stack([np.full_like(s, corner[0]), corner[1] + s], 1)
    y = np.vstack([a, b[1:]])
    if noise:
        y = y + noise * rng.standard_normal(y.shape)
    return y


def test_key_points_of_an_l_are_its_start_corner_and_end():
    y = l_path()
    idx, kind = detect_key_points(y, dt=0.01)
    assert idx[0] == 0 and idx[-1] == len(y) - 1
    assert kind[0] & 1 and kind[-1] & 2
    inner = idx[1:-1]
    assert len(inner) == 1 and abs(inner[0] - 50) <= 2  # the corner: a velocity minimum and a direction change
    assert kind[1] & 4 and kind[1] & 8
    # a straight uniform line has only its ends
    idx, kind = detect_key_points(np.linspace(0, 1, 60)[:, None] * np.array([[1.0, 2.0]]), dt=0.1)
    assert list(idx) == [0, 59]


def test_common_key_points_of_hand_made_demonstrations():
    rng = np.random.default_rng(0)
    demos = [l_path(noise=0.0005, rng=rng) for _ in range(5)]
    m = KeyPointHMM(n_states=3, skip=1).fit(demos, dt=0.01)
    assert m.means_.shape == (3, 3) and m.transmat_.shape == (3, 3)
    assert all(len(k) == 3 for k in m.key_points_)  # start, corner, end in every demonstration
    assert list(m.common_states_) == [0, 1, 2]
    np.testing.assert_allclose(m.common_points_, [[0, 0], [1, 0], [1, 1]], atol=0.02)
    np.testing.assert_allclose(m.common_times_, [0.0, 0.5, 1.0], atol=0.02)
    assert all(list(p) == [0, 1, 2] for p in m.paths_)
    assert np.all(np.diff(m.history_) > -1e-6)  # Baum-Welch does not decrease the likelihood
    r = m.reproduce(41)
    np.testing.assert_allclose(r[0], m.common_points_[0], atol=1e-12)
    np.testing.assert_allclose(r[-1], m.common_points_[-1], atol=1e-12)
    # a state that only some demonstrations visit: common for "almost every" but not for "every"
    extra = [l_path(noise=0.0005, rng=rng) for _ in range(4)]
    odd = extra[0].copy()
    odd[20:31, 1] += np.sin(np.linspace(0, np.pi, 11)) * 0.3  # a detour on the first leg of one demonstration
    every = KeyPointHMM(skip=2).fit([odd] + extra[1:], dt=0.01)
    assert len(every.common_states_) < every.means_.shape[0]


def test_arm_action_model_trains_one_hmm_per_channel():
    rng = np.random.default_rng(1)
    pos = [np.hstack([l_path(noise=0.001, rng=rng), np.zeros((101, 1))]) for _ in range(4)]
    joints = [np.hstack([p[:, :2], -p[:, :2], p[:, :1]]) for p in pos]  # 5 "joint angles"
    ang = np.linspace(0, 1.0, 101)
    quats = np.stack([np.cos(ang / 2), np.zeros(101), np.zeros(101), np.sin(ang / 2)], 1)  # yaw 0 -> 1 rad
    rpy = orientation_angles(quats)
    np.testing.assert_allclose(rpy[:, 2], ang, atol=1e-12)
    np.testing.assert_allclose(rpy[:, :2], 0, atol=1e-12)
    m = ArmActionModel(channel=KeyPointHMM(skip=1)).fit(position=pos, orientation=[rpy] * 4, joints=joints, dt=0.01)
    assert set(m.channels_) == {"position", "orientation", "joints"}
    assert m.channels_["joints"].means_.shape[1] == 6 and m.channels_["position"].means_.shape[1] == 4
    out = m.reproduce(50)
    assert out["position"].shape == (50, 3) and out["orientation"].shape == (50, 3) and out["joints"].shape == (50, 5)
    with pytest.raises(hmmotion.InvalidArgumentError, match="position"):
        ArmActionModel().fit()
    with pytest.raises(hmmotion.InvalidArgumentError, match="joints"):
        ArmActionModel().fit(position=pos, joints=[np.full((10, 2), np.nan)])


def test_key_point_bad_arguments():
    with pytest.raises(hmmotion.InvalidArgumentError, match="min_fraction"):
        KeyPointHMM(min_fraction=0.0).fit([l_path()])
    with pytest.raises(hmmotion.InvalidArgumentError, match="n_states"):
        KeyPointHMM(n_states=1).fit([l_path()])
    with pytest.raises(hmmotion.InvalidArgumentError, match="window"):
        detect_key_points(l_path(), window=0)
    with pytest.raises(hmmotion.InvalidArgumentError, match="rotations"):
        orientation_angles(np.zeros((5, 2)))
    with pytest.raises(hmmotion.NotFittedError):
        KeyPointHMM().reproduce(10)


def reaches(n, rng):
    out = []
    for _ in range(n):
        s, e = rng.normal(size=3), 2 + rng.normal(size=3)
        u = np.linspace(0, 1, 80)[:, None]
        y = s + (u * u * (3 - 2 * u)) * (e - s)
        y[:, 2] += (0.5 + rng.uniform()) * np.sin(np.pi * u[:, 0])
        out.append(y)
    return out


def test_library_extensions_meet_the_ends_and_report_the_bandwidth_choice(tmp_path):
    rng = np.random.default_rng(3)
    ys = reaches(12, rng)
    lib = MovementLibrary(n_basis=10, support_widening=2.0, bandwidth_neighbours="loo", end_correction="linear")
    lib.fit(ys)
    assert set(lib.bandwidth_cv_error_) == set(range(1, 11))
    assert lib.bandwidth_neighbours_ == min(lib.bandwidth_cv_error_, key=lib.bandwidth_cv_error_.get)
    for _ in range(5):
        a, b = rng.normal(size=3), 2 + rng.normal(size=3)
        g = lib.generate(a, b, 79.0, n_samples=60)
        np.testing.assert_allclose(g[0], a, atol=1e-9)
        np.testing.assert_allclose(g[-1], b, atol=1e-9)
    lib.save(tmp_path / "lib.json")
    back = MovementLibrary.load(tmp_path / "lib.json")
    q = lib.make_query(ys[0][0] + 0.1, ys[0][-1], 79.0)
    np.testing.assert_array_equal(back.query(q)["coef"], lib.query(q)["coef"])
    # the literal k = 1 with the linear correction still reproduces every example
    lin = MovementLibrary(n_basis=10, end_correction="linear").fit(ys)
    for i in range(12):
        np.testing.assert_allclose(lin.query(lin.queries_[i])["coef"], lin.library_.coefficients[i], atol=1e-9)
    with pytest.raises(hmmotion.InvalidArgumentError, match="end_correction"):
        MovementLibrary(end_correction="cubic").fit(ys)
    with pytest.raises(hmmotion.InvalidArgumentError, match="bandwidth_neighbours"):
        MovementLibrary(bandwidth_neighbours="all").fit(ys)
    with pytest.raises(hmmotion.InvalidArgumentError, match="bandwidth_neighbours"):
        MovementLibrary(bandwidth_neighbours=0).fit(ys)


def test_exact_residual_correction_reproduces_every_example_with_k_by_leave_one_out(tmp_path):
    rng = np.random.default_rng(4)
    ys = reaches(12, rng)
    kw = dict(n_basis=10, support_widening=2.0, bandwidth_neighbours=4, end_correction="linear")
    plain = MovementLibrary(**kw).fit(ys)
    lib = MovementLibrary(**kw, residual_correction="exact").fit(ys)
    worst_plain = 0.0
    for i in range(12):
        b = lib.library_.coefficients[i]
        worst_plain = max(worst_plain, np.abs(plain.query(plain.queries_[i])["coef"] - b).max())
        np.testing.assert_allclose(lib.query(lib.queries_[i])["coef"], b, rtol=0, atol=1e-9)
    assert worst_plain > 1e-3  # k = 4 alone does not reproduce the examples
    # the residuals are r_i = b_i - (the uncorrected k = 4 weighted mean at q_i), that of constrain_ends=False
    raw = MovementLibrary(**kw, constrain_ends=False).fit(ys)
    for i in range(12):
        np.testing.assert_allclose(
            lib.library_.residuals[i], lib.library_.coefficients[i] - raw.query(raw.queries_[i])["coef"], atol=1e-12
        )
    for _ in range(5):
        a, b = rng.normal(size=3), 2 + rng.normal(size=3)
        g = lib.generate(a, b, 79.0, n_samples=60)
        np.testing.assert_allclose(g[0], a, atol=1e-9)
        np.testing.assert_allclose(g[-1], b, atol=1e-9)
    lib.save(tmp_path / "lib.json")
    back = MovementLibrary.load(tmp_path / "lib.json")
    assert back.residual_correction == "exact"
    q = lib.make_query(ys[0][0] + 0.1, ys[0][-1], 79.0)
    np.testing.assert_array_equal(back.query(q)["coef"], lib.query(q)["coef"])
    with pytest.raises(hmmotion.InvalidArgumentError, match="residual_correction"):
        MovementLibrary(residual_correction="approximate").fit(ys)


def test_key_points_experiment_quick(tmp_path):
    from hmmotion.experiments import key_points

    assert key_points.main(["--out", str(tmp_path), "--quick"]) == 0
    text = (tmp_path / "key_points.md").read_text()
    assert "Angle" in text and "Sine" in text
    from figures import check_png

    check_png(tmp_path / "key_points_figures" / "lasa_key_points.png")


def test_climbing_segmentation_and_experiment_quick(tmp_path):
    pytest.importorskip("movement_primitives")
    pytest.importorskip("gmr")
    from hmmotion.experiments import climbing_library as cl

    if cl.climb_root() is None:
        pytest.skip("holosoma-retargeting is not installed")
    # the segmentation on a synthetic hand path: rest, move 0.5 m, rest, a slow 5 cm shift (below the rest speed), rest
    u = np.linspace(0, 1, 40)[:, None]
    leg = (u * u * (3 - 2 * u)) * np.array([[0.5, 0.0, 0.0]])
    p = np.vstack(
        [np.zeros((30, 3)), leg, np.tile(leg[-1], (30, 1)), leg[-1] + 0.1 * leg, np.tile(1.1 * leg[-1], (30, 1))]
    )
    segs = cl.segment_transports(p)
    assert len(segs) == 1 and abs(segs[0][0] - 30) <= 3 and abs(segs[0][1] - 69) <= 3
    items = cl.transports(cl.load_climbs())
    assert len(items) >= 50
    assert cl.main(["--out", str(tmp_path), "--quick"]) == 0
    text = (tmp_path / "climbing_library.md").read_text()
    assert "library-x" in text and "gmr" in text
    from figures import check_png

    check_png(tmp_path / "climbing_library_figures" / "climbing_library.png")


def test_reaching_experiment_quick(tmp_path):
    pytest.importorskip("mujoco")
    from hmmotion.experiments import reaching

    assert reaching.main(["--out", str(tmp_path), "--quick"]) == 0
    text = (tmp_path / "reaching.md").read_text()
    rows = {line.split("|")[1].strip(): line for line in text.splitlines() if line.startswith("| h")}
    assert set(rows) == {"hmm", "home"}

    def mean(row, col):
        return float(row.split("|")[col].split()[0])

    # the goal is reached in MuJoCo, and the HMM posture is closer to the demonstrator's joints than the held start
    assert mean(rows["hmm"], 2) < 1.0 and mean(rows["home"], 2) < 1.0
    assert mean(rows["hmm"], 4) < mean(rows["home"], 4)
    from figures import check_png

    check_png(tmp_path / "reaching_figures" / "reaching.png")
