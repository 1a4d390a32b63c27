"""Constrained IK from Python: PoseIK against forward kinematics and against TRAC-IK (pytracik), statuses for
unreachable targets, DifferentialIK on Talos with both feet fixed, trajectory IK, the task API's errors, and a
hypothesis property over random reachable poses."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hmmotion import InvalidArgumentError, ik, robots


@pytest.fixture(scope="module")
def panda():
    return robots.load("panda")


@pytest.fixture(scope="module")
def panda_ik(panda):
    return ik.PoseIK(panda, "panda_hand_tcp", budget_s=0.05)


@pytest.fixture(scope="module")
def talos():
    return ik.load_talos()


def random_q(robot, rng):
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    return lo + rng.random(robot.nq) * (hi - lo)


def test_random_reachable_poses_are_solved_inside_the_limits(panda, panda_ik):
    rng = np.random.default_rng(0)
    solved = 0
    for _ in range(100):
        target = panda.frame_pose(random_q(panda, rng), "panda_hand_tcp")
        r = panda_ik.solve(target)
        assert np.all(r.q >= panda.lower_position_limit) and np.all(r.q <= panda.upper_position_limit)
        p, R = panda.frame_pose(r.q, "panda_hand_tcp")
        if r.status == "solved":
            solved += 1
            assert np.abs(p - target[0]).max() <= 1e-5
            assert r.residual <= 1e-5
            # the rotation error is the rotation vector of R_target R^T: small angle ~ |skew part|
            assert np.abs(R - target[1]).max() <= 3e-5
    assert solved >= 99


def test_homogeneous_matrix_input_and_batch(panda, panda_ik):
    rng = np.random.default_rng(1)
    qs = np.array([random_q(panda, rng) for _ in range(20)])
    poses = [panda.frame_pose(q, "panda_hand_tcp") for q in qs]
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = poses[0][1], poses[0][0]
    assert panda_ik.solve(T).status == "solved"
    out = panda_ik.solve_batch(np.array([p for p, _ in poses]), np.array([R for _, R in poses]))
    assert out["q"].shape == (20, 7)
    assert sum(s == "solved" for s in out["status"]) >= 19
    assert np.all(out["residual"][[s == "solved" for s in out["status"]]] <= 1e-5)


def test_statuses_not_exceptions(panda, panda_ik):
    far = (np.array([3.0, 0.0, 0.5]), np.eye(3))
    r = panda_ik.solve(far)
    assert r.status == "infeasible" and r.iterations == 0 and not r.solved
    centre, radius = panda_ik.reach
    hard = (centre + (radius - 0.02) * np.ones(3) / np.sqrt(3), np.eye(3))
    small = ik.PoseIK(panda, "panda_hand_tcp", budget_s=0.003)
    r = small.solve(hard)
    assert r.status == "budget_exhausted" and 0.003 <= r.time_s < 0.03 and np.all(np.isfinite(r.q))


def test_bad_input_raises_value_errors_naming_the_argument(panda, panda_ik):
    good = panda.frame_pose(np.zeros(7), "panda_hand_tcp")
    with pytest.raises(InvalidArgumentError, match="q0"):
        panda_ik.solve(good, q0=np.zeros(3))
    with pytest.raises(InvalidArgumentError, match="target"):
        panda_ik.solve((np.array([np.nan, 0, 0]), np.eye(3)))
    with pytest.raises(InvalidArgumentError, match="target"):
        panda_ik.solve((np.zeros(3), 2 * np.eye(3)))
    with pytest.raises(InvalidArgumentError, match="target"):
        panda_ik.solve("not a pose")
    with pytest.raises(InvalidArgumentError, match="frame"):
        ik.PoseIK(panda, "no_such_frame")
    with pytest.raises(InvalidArgumentError, match="settings.tolerance"):
        ik.PoseIK(panda, "panda_hand_tcp", tolerance=0.0)
    with pytest.raises(ValueError, match="robot"):
        ik.PoseIK(robots.load("g1"), "right_rubber_hand")


@settings(max_examples=25, deadline=None)
@given(u=st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7), position_only=st.booleans())
def test_property_any_reachable_pose_is_solved(panda, panda_ik, u, position_only):
    q = panda.lower_position_limit + np.array(u) * (panda.upper_position_limit - panda.lower_position_limit)
    target = panda.frame_pose(q, "panda_hand_tcp")
    solver = (
        ik.PoseIK(panda, "panda_hand_tcp", budget_s=0.05, weights=[1, 1, 1, 0, 0, 0]) if position_only else panda_ik
    )
    r = solver.solve(target)
    assert r.status == "solved"
    assert np.all(r.q >= panda.lower_position_limit) and np.all(r.q <= panda.upper_position_limit)
    p, _ = panda.frame_pose(r.q, "panda_hand_tcp")
    assert np.abs(p - target[0]).max() <= 1e-5


def test_agrees_with_trac_ik(panda, panda_ik):
    trac_ik = pytest.importorskip("trac_ik")
    # the agreement test, not the speed one (bench/bench_ik.py times both at TRAC-IK's 5 ms default): a 50 ms budget
    # so a loaded machine cannot starve TRAC-IK below the count (at 5 ms it solved 24 of 30 under a load of 10)
    solver = trac_ik.TracIK("panda_link0", "panda_hand_tcp", robots.urdf_path("panda"), timeout=0.05, epsilon=1e-5)
    # pytracik 0.0.3 reads this URDF's limits as 0 (only panda_joint4's upper survives): give it the URDF's
    solver.joint_limits = (panda_ik.lower, panda_ik.upper)
    rng = np.random.default_rng(2)
    both = 0
    for _ in range(30):
        target = panda.frame_pose(random_q(panda, rng), "panda_hand_tcp")
        ours = panda_ik.solve(target)
        theirs = solver.ik(target[0], target[1], seed_jnt_values=panda_ik.midpoint)
        assert ours.status == "solved"
        if theirs is not None:
            both += 1
            # both reach the same pose (the joint vectors may differ: the arm is redundant)
            for q in (ours.q, theirs):
                p, R = panda.frame_pose(np.asarray(q), "panda_hand_tcp")
                assert np.abs(p - target[0]).max() < 1e-4 and np.abs(R - target[1]).max() < 1e-3
    assert both >= 25


def test_trajectory_ik_is_continuous(panda, panda_ik):
    q0 = np.array([0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7])
    p0, R0 = panda.frame_pose(q0, "panda_hand_tcp")
    t = np.linspace(0, 1, 50)
    positions = p0 + 0.1 * np.stack([np.sin(2 * np.pi * t), np.cos(2 * np.pi * t) - 1, 0 * t], axis=1)
    rotations = np.repeat(R0[None], len(t), axis=0)
    out = ik.track_path(panda_ik, (positions, rotations), q0)
    assert out["q"].shape == (50, 7)
    assert np.all(out["status"] == 0)
    assert out["position_error"].max() <= 1e-5 * np.sqrt(3)
    assert out["max_joint_jump"] < 0.1  # a 0.63 m circle in 50 frames moves no joint by more than this


def test_whole_body_hand_path_with_feet_fixed(talos):
    q0 = ik.talos_half_sitting(talos)
    dik = ik.DifferentialIK(talos, dt=0.01)
    for foot in ("left_sole_link", "right_sole_link"):
        dik.add(ik.FrameConstraint(foot, talos.frame_pose(q0, foot)))
    p0, R0 = talos.frame_pose(q0, "arm_right_7_link")
    hand = dik.add(ik.FrameTask("arm_right_7_link", (p0, R0), priority=0))
    posture = dik.add(ik.PostureTask(q0, weight=1e-2, priority=1))
    dik.set_support_polygon(ik.feet_support_polygon(talos, q0), margin=0.02)
    assert dik.support_polygon.shape == (4, 2)
    r = dik.step(q0)
    assert r.status == "solved" and r.equality_residual < 1e-9
    t = np.linspace(0, 1, 30)
    positions = p0 + np.stack([0.15 * t, -0.1 * np.sin(np.pi * t), 0.1 * t], axis=1)
    rotations = np.repeat(R0[None], len(t), axis=0)
    out = ik.track_path(
        dik,
        (positions, rotations),
        q0,
        task=hand,
        max_steps=30,
        tol=1e-6,
        postures=np.repeat(q0[None], len(t), axis=0),
        posture_task=posture,
    )
    assert out["position_error"].max() < 1e-6
    assert out["constraint_error"].max() < 1e-8
    assert out["com_margin"].min() > -1e-6
    assert np.all(out["status"] != 2)
    # joint limits of the actuated joints
    assert np.all(out["q"][:, 7:] >= talos.lower_position_limit[7:] - 1e-9)
    assert np.all(out["q"][:, 7:] <= talos.upper_position_limit[7:] + 1e-9)


def test_task_api_errors(talos):
    dik = ik.DifferentialIK(talos)
    with pytest.raises(InvalidArgumentError, match="item"):
        dik.add("a task")
    with pytest.raises(InvalidArgumentError, match="weights"):
        dik.add(ik.ComTask([0, 0, 1], weights=[1, 1]))
    with pytest.raises(InvalidArgumentError, match="frame"):
        dik.add(ik.FrameTask("no_such_frame", (np.zeros(3), np.eye(3))))
    with pytest.raises(InvalidArgumentError, match="q"):
        dik.step(np.zeros(5))
    with pytest.raises(InvalidArgumentError, match="settings.dt"):
        ik.DifferentialIK(talos, dt=0.0)


def test_settings_objects_and_the_renamed_arguments(panda, panda_ik):
    s = ik.PoseIKSettings()
    s.tolerance, s.seed = 1e-6, 3
    assert "PoseIKSettings(tolerance=1e-06" in repr(s) and "seed=3" in repr(s)
    assert panda_ik.settings.budget_s == 0.05 and panda_ik.random_state == 0
    d = ik.DifferentialIKSettings()
    assert repr(d).startswith("DifferentialIKSettings(dt=0.01, position_limits=True")
    target = panda.frame_pose(np.full(7, 0.1), "panda_hand_tcp")
    solver = ik.PoseIK(panda, "panda_hand_tcp", budget_s=0.0, max_iterations=500, random_state=2)
    with pytest.warns(DeprecationWarning, match="random_state"):
        old = ik.PoseIK(panda, "panda_hand_tcp", budget_s=0.0, max_iterations=500, seed=2)
    q0 = solver.midpoint + 0.05
    r = solver.solve(target, q0=q0)
    with pytest.warns(DeprecationWarning, match="q0"):
        r_old = old.solve(target, seed=q0)
    np.testing.assert_array_equal(r.q, r_old.q)
    dik = ik.DifferentialIK(panda, dt=0.02, qp_max_iter=50)
    assert dik.settings.dt == 0.02 and dik.settings.qp_max_iter == 50


# --- continuous joints (issue 20): Kinova Jaco2, joints 1, 4 and 6 continuous, (cos, sin) in q ------------------

JACO_TIP = "j2s6s200_end_effector"


@pytest.fixture(scope="module")
def jaco():
    import os

    return robots.Robot(os.path.join(robots.robots_dir(), "kinova_description", "robots", "kinova.urdf"))


@pytest.fixture(scope="module")
def jaco_ik(jaco):
    return ik.PoseIK(jaco, JACO_TIP, budget_s=0.05)


def jaco_q(robot, angles):
    """The configuration (nq 9) of the 6 joint angles: continuous joints as (cos, sin)."""
    q = np.empty(robot.nq)
    qi = list(robot.joint_q_index) + [robot.nq]
    for k, a in enumerate(angles):
        i = qi[k]
        if qi[k + 1] - i == 2:
            q[i], q[i + 1] = np.cos(a), np.sin(a)
        else:
            q[i] = a
    return q


def jaco_angles(robot, rng):
    """6 angles uniform in the limits, [-pi, pi] for the continuous joints."""
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    qi = list(robot.joint_q_index) + [robot.nq]
    out = []
    for k in range(len(robot.joint_names)):
        i = qi[k]
        lo_k, hi_k = (-np.pi, np.pi) if qi[k + 1] - i == 2 else (lo[i], hi[i])
        out.append(lo_k + rng.random() * (hi_k - lo_k))
    return out


def check_jaco_q(robot, q):
    """Bounded joints inside their limits, continuous (cos, sin) pairs on the unit circle."""
    qi = list(robot.joint_q_index) + [robot.nq]
    for k in range(len(robot.joint_names)):
        i = qi[k]
        if qi[k + 1] - i == 2:
            assert abs(np.hypot(q[i], q[i + 1]) - 1.0) < 1e-12
        else:
            assert robot.lower_position_limit[i] <= q[i] <= robot.upper_position_limit[i]


def test_continuous_joints_random_reachable_poses_jaco2(jaco, jaco_ik):
    """PoseIK on a robot with nq != nv: every returned q is valid, a solved one is at the target by an
    independent forward kinematics call (success rate and worst error in the message)."""
    assert (jaco.nq, jaco.nv) == (9, 6)
    np.testing.assert_array_equal(jaco_ik.midpoint[[0, 1]], [1.0, 0.0])  # a continuous joint at angle 0
    assert np.all(np.isinf(jaco_ik.lower[[0, 1, 4, 5, 7, 8]]))
    rng = np.random.default_rng(0)
    solved, worst, n = 0, 0.0, 100
    for _ in range(n):
        target = jaco.frame_pose(jaco_q(jaco, jaco_angles(jaco, rng)), JACO_TIP)
        r = jaco_ik.solve(target)
        check_jaco_q(jaco, r.q)
        p, R = jaco.frame_pose(r.q, JACO_TIP)
        if r.status == "solved":
            solved += 1
            worst = max(worst, np.abs(p - target[0]).max())
            assert np.abs(p - target[0]).max() <= 1e-5
            assert np.abs(R - target[1]).max() <= 3e-5
    print(f"jaco2: {solved}/{n} solved, worst position error {worst:.2e} m")
    assert solved >= n - 2
    out = jaco_ik.solve_batch(np.array([target[0]]), np.array([target[1]]))
    assert out["q"].shape == (1, 9)


@settings(max_examples=25, deadline=None)
@given(u=st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6), position_only=st.booleans())
def test_property_continuous_joints_any_reachable_pose_is_solved(jaco, jaco_ik, u, position_only):
    lo, hi = jaco_ik.lower, jaco_ik.upper
    qi = list(jaco.joint_q_index) + [jaco.nq]
    angles = [
        -np.pi + 2 * np.pi * x if qi[k + 1] - qi[k] == 2 else lo[qi[k]] + x * (hi[qi[k]] - lo[qi[k]])
        for k, x in enumerate(u)
    ]
    target = jaco.frame_pose(jaco_q(jaco, angles), JACO_TIP)
    solver = ik.PoseIK(jaco, JACO_TIP, budget_s=0.05, weights=[1, 1, 1, 0, 0, 0]) if position_only else jaco_ik
    r = solver.solve(target)
    assert r.status == "solved"
    check_jaco_q(jaco, r.q)
    p, _ = jaco.frame_pose(r.q, JACO_TIP)
    assert np.abs(p - target[0]).max() <= 1e-5
    # a start off the unit circle is projected onto it: from the target's own configuration with every (cos, sin)
    # pair scaled, the solve needs no iteration
    q0 = jaco_q(jaco, angles)
    for k in range(len(angles)):
        if qi[k + 1] - qi[k] == 2:
            q0[qi[k] : qi[k] + 2] *= 1.0 + 2.0 * u[k]
    r0 = solver.solve(target, q0=q0)
    assert r0.status == "solved" and r0.iterations == 0


def test_continuous_joints_trajectory_and_cli(jaco, jaco_ik, capsys):
    from hmmotion import cli

    q0 = jaco_q(jaco, [3.0, 2.5, 2.0, 3.1, 3.0, -3.1])  # continuous joints near the ±pi seam
    p0, R0 = jaco.frame_pose(q0, JACO_TIP)
    t = np.linspace(0, 1, 30)
    positions = p0 + 0.05 * np.stack([np.sin(2 * np.pi * t), np.cos(2 * np.pi * t) - 1, 0 * t], axis=1)
    out = ik.track_path(jaco_ik, (positions, np.repeat(R0[None], len(t), axis=0)), q0)
    assert out["q"].shape == (30, 9) and np.all(out["status"] == 0)
    # the joint-space jump is measured on the manifold: a continuous joint's angle difference wrapped into
    # [-pi, pi] (so crossing the seam is the small step it is), recomputed here from the (cos, sin) pairs
    qi = list(jaco.joint_q_index) + [jaco.nq]
    angles = np.stack(
        [np.arctan2(out["q"][:, i + 1], out["q"][:, i]) if j - i == 2 else out["q"][:, i] for i, j in zip(qi, qi[1:])],
        axis=1,
    )
    steps = np.diff(angles, axis=0)
    steps = (steps + np.pi) % (2 * np.pi) - np.pi
    assert out["max_joint_jump"] == pytest.approx(np.abs(steps).max(), abs=1e-9)
    assert out["max_joint_jump"] < 1.0
    urdf = jaco.urdf_path
    assert cli.main(["ik", urdf, "--frame", JACO_TIP, "--position=" + ",".join(f"{v:.6f}" for v in p0)]) == 0
    text = capsys.readouterr().out
    assert "solved" in text
    q = np.array([float(v) for v in text.splitlines()[1].split("=")[1].split(",")])
    assert q.shape == (9,)
    np.testing.assert_allclose(jaco.frame_pose(q, JACO_TIP)[0], p0, atol=1e-4)
