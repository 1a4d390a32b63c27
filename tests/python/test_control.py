"""The particle controller of seed 001 from Python: the bindings against the robot layer (seed 001 eq. 4) and
against numpy (seed 001 eqs. 7-9 and 11), seeded reproducibility, typed errors, hypothesis properties of
seed 001 eq. 11, the controller closing the loop in MuJoCo, and a smoke run of the experiment's --quick mode."""

import os
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hmmotion import GaussianHMM, InvalidArgumentError, robots
from hmmotion.control import (
    ContactSelection,
    ParticleController,
    ReferenceController,
    command_torque,
    monte_carlo_references,
)

Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785])
F = np.array([-10.0, 0, 0, 0, 0, 0])
TIP = "panda_hand_tcp"


@pytest.fixture(scope="module")
def panda():
    return robots.load("panda")


def make_hmm(panda, k=4, var_theta=1e-4, var_tau=4.0, tau_shift=0.0):
    """K left-to-right states over [angles, torques] around Q0 with torques from seed 001 eq. 4 at rest."""
    m = GaussianHMM(n_states=k, covariance_type="full")
    means = []
    for s in range(k):
        th = Q0 + 0.02 * s
        tau = panda.inverse_dynamics(th, np.zeros(7), np.zeros(7), frame=TIP, wrench=F) + tau_shift
        means.append(np.concatenate([th, tau]))
    m.means_ = np.array(means)
    cov = np.diag(np.concatenate([np.full(7, var_theta), np.full(7, var_tau)]))
    m.covars_ = np.repeat(cov[None], k, axis=0)
    return m


def test_one_particle_gives_the_inverse_dynamics_torque(panda):
    hmm = make_hmm(panda, k=1, var_theta=1e-16, var_tau=1.0)
    ctl = ParticleController(hmm, "panda", frame=TIP, wrench=F, n_particles=1, kp_acc=4.0, kd_acc=2.0)
    th1, th2, v1 = Q0 - 0.01, Q0 - 0.03, np.full(7, 0.15)
    th_ref, tau_ref = ctl.step(th1, th2, v1)
    th = ctl.particle_angles[0]
    np.testing.assert_allclose(th_ref, Q0, atol=1e-6)
    vel = (th - th1) / 0.1
    acc = (vel - (th1 - th2) / 0.1) / 0.1 + 4.0 * (th - th1) + 2.0 * (vel - v1)
    np.testing.assert_allclose(tau_ref, panda.inverse_dynamics(th, vel, acc, frame=TIP, wrench=F), atol=1e-9)
    assert ctl.weights[0] == 1.0 and ctl.ess == 1.0


def test_any_robot_a_loaded_robot_or_a_urdf_gives_the_named_robots_controller(panda, tmp_path):
    """issue 20: ParticleController takes a loaded Robot (its locked joints kept) or a URDF path, not only a name;
    the same filter and references as the name gives."""
    hmm = make_hmm(panda)

    def refs(robot, **kw):
        ctl = ParticleController(hmm, robot, frame=TIP, wrench=F, n_particles=200, random_state=5, **kw)
        out = [ctl.step(Q0 + 0.01 * i, Q0, np.zeros(7)) for i in range(3)]
        return np.concatenate([np.concatenate(o) for o in out]), ctl

    by_name, _ = refs("panda")
    by_robot, ctl = refs(panda)
    np.testing.assert_array_equal(by_robot, by_name)
    assert ctl.robot_name == "panda" and ctl.frame == TIP
    # a URDF file with the fingers as fixed joints (a user's own file): the same 7-joint arm
    text = open(robots.urdf_path("panda")).read()
    for finger in ("panda_finger_joint1", "panda_finger_joint2"):
        head, rest = text.split(f'<joint name="{finger}"', 1)
        tag, tail = rest.split(">", 1)
        tag = tag.replace('type="prismatic"', 'type="fixed"')
        text = head + f'<joint name="{finger}"' + tag + ">" + tail
    urdf = tmp_path / "panda_fixed_fingers.urdf"
    urdf.write_text(text)
    by_path, _ = refs(str(urdf))
    np.testing.assert_allclose(by_path, by_name, rtol=1e-12, atol=1e-9)
    with pytest.raises(InvalidArgumentError, match="frame: a robot given as str needs"):
        ParticleController(hmm, str(urdf), wrench=F, n_particles=10)
    with pytest.raises(InvalidArgumentError, match="robot: expected one of panda"):
        ParticleController(hmm, str(tmp_path / "missing.urdf"), frame=TIP, wrench=F, n_particles=10)
    with pytest.raises(InvalidArgumentError, match="robot: expected a robot name"):
        ParticleController(hmm, 3.5, frame=TIP, wrench=F, n_particles=10)


def test_weights_and_references_match_numpy(panda):
    hmm = make_hmm(panda)
    ctl = ParticleController(hmm, "panda", frame=TIP, wrench=F, n_particles=300, random_state=3)
    for _ in range(3):
        th_ref, tau_ref = ctl.step(Q0, Q0, np.zeros(7))
    p = ctl.weights
    np.testing.assert_allclose(p.sum(), 1.0, atol=1e-12)
    lw = ctl.log_weights
    np.testing.assert_allclose(p, np.exp(lw - lw.max()) / np.exp(lw - lw.max()).sum(), atol=1e-12)
    np.testing.assert_allclose(th_ref, p @ ctl.particle_angles, atol=1e-12)
    np.testing.assert_allclose(tau_ref, p @ ctl.particle_torques, atol=1e-10)
    assert 1.0 <= ctl.ess <= 300.0
    states = ctl.particle_states
    assert states.min() >= 0 and states.max() <= 3 and states.shape == (300,)


def test_unlikely_particles_stay_finite_and_normalised(panda):
    hmm = make_hmm(panda, var_tau=1e-2, tau_shift=1e5)
    ctl = ParticleController(hmm, "panda", frame=TIP, wrench=F, n_particles=100)
    th_ref, tau_ref = ctl.step(Q0, Q0, np.zeros(7))
    assert ctl.log_weights.max() < -1e8
    assert np.isfinite(th_ref).all() and np.isfinite(tau_ref).all() and not ctl.collapsed
    np.testing.assert_allclose(ctl.weights.sum(), 1.0, atol=1e-12)


@pytest.mark.parametrize("threads", [1, 2])
def test_same_seed_same_result(panda, threads):
    hmm = make_hmm(panda)

    def run(seed):
        ctl = ParticleController(
            hmm, "panda", frame=TIP, wrench=F, n_particles=150, n_threads=threads, random_state=seed
        )
        ctl.reset(Q0)
        return np.array([ctl(t * 0.01, Q0, np.zeros(7)) for t in range(35)])

    a, b, c = run(4), run(4), run(5)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_bad_input_names_the_argument(panda):
    hmm = make_hmm(panda)
    with pytest.raises(InvalidArgumentError, match="settings.n_particles"):
        ParticleController(hmm, "panda", n_particles=0)
    with pytest.raises(InvalidArgumentError, match="wrench"):
        ParticleController(hmm, "panda", wrench=[1, 2, 3])
    with pytest.raises(InvalidArgumentError, match="gains.w_theta"):
        ParticleController(hmm, "panda", w_theta=1.5)
    with pytest.raises(InvalidArgumentError, match="frame"):
        ParticleController(hmm, "panda", frame="no_such_frame")
    with pytest.raises(InvalidArgumentError, match="floating"):
        ParticleController(hmm, "g1")
    with pytest.raises(InvalidArgumentError, match="weighting"):
        ParticleController(hmm, "panda", weighting="both")
    with pytest.raises(InvalidArgumentError, match="wrench_profile"):
        ParticleController(hmm, "panda", wrench_profile=[0.5, 1.0])
    with pytest.raises(InvalidArgumentError, match="torque_noise"):
        ParticleController(hmm, "panda", torque_noise=-1.0)
    small = GaussianHMM(n_states=2, covariance_type="full")
    small.means_ = np.zeros((2, 6))
    with pytest.raises(InvalidArgumentError, match="hmm"):
        ParticleController(small, "panda")
    ctl = ParticleController(hmm, "panda")
    with pytest.raises(InvalidArgumentError, match="theta_prev"):
        ctl.step(np.full(7, np.nan), Q0, np.zeros(7))
    with pytest.raises(InvalidArgumentError, match="q"):
        ctl(0.0, Q0[:5], np.zeros(7))
    with pytest.raises(ValueError):
        command_torque(Q0, Q0, Q0, Q0, 1.0, 1.0, -0.1, 0.1)


SETTINGS = settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(0.0, 1.0), st.floats(1e-3, 1.0))
def test_eq11_is_the_weighted_blend_of_pd_and_torque(seed, w, dt):
    rng = np.random.default_rng(seed)
    th_ref, tau_ref, th, v = (rng.normal(size=7) for _ in range(4))
    kp, kd = rng.uniform(0, 500, 7), rng.uniform(0, 50, 7)
    pd = kp * (th_ref - th) + kd * ((th_ref - th) / dt - v)
    out = command_torque(th_ref, tau_ref, th, v, kp, kd, w, dt)
    np.testing.assert_allclose(out, w * pd + (1 - w) * tau_ref, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(command_torque(th_ref, tau_ref, th, v, kp, kd, 1.0, dt), pd, rtol=1e-12, atol=1e-9)
    np.testing.assert_array_equal(command_torque(th_ref, tau_ref, th, v, kp, kd, 0.0, dt), tau_ref)


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.integers(1, 64), st.floats(-8, 2))
def test_references_are_convex_combinations_of_the_particles(panda, seed, n, log_var):
    hmm = make_hmm(panda, k=3, var_theta=10.0**log_var * 1e-3, var_tau=10.0**log_var)
    ctl = ParticleController(hmm, "panda", frame=TIP, wrench=F, n_particles=n, random_state=seed)
    th_ref, tau_ref = ctl.step(Q0, Q0 + 0.01, np.zeros(7))
    A, T = ctl.particle_angles, ctl.particle_torques
    assert np.isfinite(th_ref).all() and np.isfinite(tau_ref).all()
    assert np.all(th_ref >= A.min(0) - 1e-9) and np.all(th_ref <= A.max(0) + 1e-9)
    assert np.all(tau_ref >= T.min(0) - 1e-9) and np.all(tau_ref <= T.max(0) + 1e-9)
    assert 1.0 - 1e-9 <= ctl.ess <= n + 1e-9


def test_monte_carlo_baseline_and_reference_controller(panda):
    hmm = make_hmm(panda)
    th, tau = monte_carlo_references(hmm, 12, n_sequences=5, random_state=1)
    assert th.shape == (12, 7) and tau.shape == (12, 7)
    ctl = ReferenceController(th, tau, dt=0.1, kp=100.0, kd=10.0, w_theta=0.0)
    np.testing.assert_array_equal(ctl(0.05, Q0, np.zeros(7)), tau[1])  # W_theta = 0: the torque reference of period 1
    with pytest.raises(InvalidArgumentError, match="tau_ref"):
        ReferenceController(th, tau[:, :3])


def test_controller_closes_the_loop_in_mujoco(panda):
    pytest.importorskip("mujoco")
    from hmmotion.sim import SceneOptions, robot_scene, run

    hmm = make_hmm(panda, k=3, var_theta=1e-5, var_tau=1.0)
    # no board: the reference torques press against nothing, so ask for no force; the arm must hold its pose
    ctl = ParticleController(
        hmm, "panda", frame=TIP, wrench=np.zeros(6), n_particles=100, kp=200.0, kd=5.0, w_theta=0.5, random_state=2
    )
    ctl.reset(Q0)
    robot, scene = robot_scene("panda", SceneOptions(timestep=0.001))
    rec = run(scene, ctl, duration=0.6, control_rate=1000.0, q0=Q0)
    assert ctl.n_updates == 6
    assert np.isfinite(rec.tau).all()
    assert np.abs(rec.q[-1] - Q0).max() < 0.1


def test_experiment_quick_mode(tmp_path):
    pytest.importorskip("mujoco")
    from hmmotion.experiments import smc_drawing

    t0 = time.perf_counter()
    res = smc_drawing.main(["--quick", "--out", str(tmp_path), "--seed", "0"])
    wall = time.perf_counter() - t0
    print(f"--quick took {wall:.0f} s")  # ~12 s on an idle 2-core machine, ~50 s with other builds running
    assert "proposed" in res["table"] and "baseline" in res["table"]
    from figures import check_png  # tests/python/figures.py: PNG, >= 150 dpi (issue 20)

    for f in res["figures"]:
        assert os.path.getsize(f) > 1000
        check_png(f)
    assert (tmp_path / "table.md").exists() and (tmp_path / "hmm_horizontal.json").exists()
    m = res["summary"]["horizontal/demos/training"]["metrics"][0]
    assert m["contact_time"] > 1.0, "the demonstrator must draw in contact"
    # the offset sweep reads the files the run wrote
    sweep = smc_drawing.main(["--out", str(tmp_path), "--offsets", "0.0"])
    n_kinds = len(smc_drawing.Settings().kinds)
    assert sweep["table"].count("| +0.0 |") == n_kinds and (tmp_path / "normal_offsets_horizontal.md").exists()
    # issue 21's contact quality: the impact-aware approach on the board 10 cm along the normal
    gentle = res["summary"]["horizontal/proposed+gentle/normal +10.0 cm"]["metrics"][0]
    assert gentle["impact_peak"] <= 15.0 and gentle["contact_time"] > 1.0, gentle
    # the moved board (5 cm further along its normal): the selection presses, seed 001 eq. 11 as printed does
    # not reach it
    sel = res["summary"]["horizontal/proposed+selection/moved"]["metrics"][0]
    lit = res["summary"]["horizontal/proposed/moved"]["metrics"][0]
    assert sel["contact_time"] > 1.0 and abs(sel["force_mean"] - 10.0) < 1.5, sel
    assert lit["contact_time"] < 0.5, lit


def _board_scene(panda, depth):
    """The Panda at Q0 with a board facing it `depth` m beyond the tool tip along +x (its normal -x)."""
    from hmmotion.sim import Board, SceneOptions, robot_scene

    tip, _ = panda.frame_pose(Q0, TIP)
    board = Board(
        position=tip + np.array([depth + 0.01, 0.0, 0.0]),
        normal=(-1.0, 0.0, 0.0),
        size=(0.3, 0.3),
        friction=(0.2, 0.005, 0.0001),
    )
    return robot_scene("panda", SceneOptions(board=board, tip_radius=0.01, timestep=0.001))


@pytest.mark.parametrize("depth", [0.0, 0.04])
def test_contact_selection_presses_with_f_des_where_the_model_never_was(panda, depth):
    """The HMM holds the pen at Q0 (tip at the board for depth 0, 4 cm short of it for depth 0.04). With the
    selection the pen moves to the board and presses with |F_des| = 10 N; seed 001 eq. 11 as printed holds it at Q0."""
    pytest.importorskip("mujoco")
    from hmmotion.sim import run

    hmm = make_hmm(panda, k=2, var_theta=1e-5, var_tau=4.0)
    forces = {}
    for sel in (False, True):
        ctl = ParticleController(
            hmm,
            "panda",
            frame=TIP,
            wrench=F,
            n_particles=100,
            kp=300.0,
            kd=20.0,
            w_theta=0.2,
            random_state=1,
            torque_noise=10.0,
            weighting="conditional",
            contact_selection=sel,
            normal_damping=100.0,
            switch_time=0.05,
        )
        ctl.reset(Q0)
        robot, scene = _board_scene(panda, depth)
        rec = run(scene, ctl, duration=1.5, control_rate=1000.0, q0=Q0)
        assert np.isfinite(rec.tau).all()
        forces[sel] = -rec.contact_force[-300:, 0].mean()  # the board pushes the tip along -x
        if sel:
            assert ctl.selection_weight == 1.0 and ctl.contact_phase == pytest.approx(1.0)
    # within the 1 N band: with friction 0.2 the PD's tangential push (up to 6 N here) leaks into the normal
    # through the tangential motion of the dynamically consistent normal direction (measured 10.7 N at depth 0,
    # 10.0 N at 4 cm)
    assert abs(forces[True] - 10.0) < 1.0, forces
    if depth > 0:
        assert forces[False] < 1.0, forces  # the PD holds the pen 4 cm short of the board


def _first_contact_peak(force, window=300):
    """The largest force (N) in the first ``window`` ticks of contact (> 0.5 N); NaN without contact."""
    c = force > 0.5
    if not c.any():
        return float("nan")
    i0 = int(np.argmax(c))
    return float(force[i0 : i0 + window].max())


@pytest.fixture(scope="module")
def stiffness():
    """N/m: the pen-board contact stiffness in MuJoCo, measured as the experiment measures it."""
    pytest.importorskip("mujoco")
    from hmmotion.experiments import smc_drawing

    q_home = smc_drawing.q_home_pose(robots.load("panda"))
    return smc_drawing.measure_contact_stiffness(q_home, forces=(10.0, 20.0), duration=3.0)["stiffness"]


@pytest.mark.parametrize("distance", [0.0, 0.05, 0.10])
def test_impact_aware_approach_meets_the_mujoco_board_under_15_n(panda, stiffness, distance):
    """Issue 21 in MuJoCo, in the experiment's scene (frictionless pen on the board): a two-state HMM holds the pen
    at the experiment's start pose, the board `distance` m beyond the pen tip. The impact-aware approach (told the
    stiffness the experiment measures, with the experiment's damping ratio, which its scripted sweep chose:
    `smc_drawing --zeta-sweep`, bench/results/smc_drawing/zeta_sweep.md) stays under 15 N at first contact and
    settles at 10 N; the selection alone hits the far boards harder."""
    pytest.importorskip("mujoco")
    from hmmotion.experiments import smc_drawing
    from hmmotion.sim import run

    q_home = smc_drawing.q_home_pose(panda)
    wrench = np.concatenate([10.0 * smc_drawing.NORMAL, np.zeros(3)])
    tau = panda.inverse_dynamics(q_home, np.zeros(7), np.zeros(7), frame=TIP, wrench=wrench)
    hmm = GaussianHMM(n_states=2, covariance_type="full")
    hmm.means_ = np.array([np.concatenate([q_home, tau])] * 2)
    hmm.covars_ = np.repeat(np.diag(np.concatenate([np.full(7, 1e-5), np.full(7, 4.0)]))[None], 2, axis=0)
    tip, _ = panda.frame_pose(q_home, TIP)
    center = np.array([tip[0] + smc_drawing.TIP_RADIUS + distance, tip[1], tip[2]])
    peaks, settled = {}, {}
    for gentle in (False, True):
        ctl = ParticleController(
            hmm,
            "panda",
            frame=TIP,
            wrench=wrench,
            n_particles=100,
            kp=300.0,
            kd=20.0,
            w_theta=0.2,
            random_state=1,
            torque_noise=10.0,
            weighting="conditional",
            contact_selection=True,
            pd_gravity=True,
            contact_stiffness=stiffness if gentle else 0.0,
            damping_ratio=smc_drawing.Settings().damping_ratio,
        )
        ctl.reset(q_home)
        _, scene = smc_drawing.make_scene(center)
        rec = run(scene, ctl, duration=1.0 + 12.0 * distance / 0.1, control_rate=1000.0, q0=q_home)
        force = smc_drawing.board_force(rec)
        peaks[gentle], settled[gentle] = _first_contact_peak(force), force[-200:].mean()
    assert peaks[True] <= 15.0, peaks
    assert abs(settled[True] - 10.0) < 1.0, settled
    if distance >= 0.05:
        assert peaks[False] > 15.0, peaks  # the behaviour issue 21 reported, unchanged without the extension


def test_impact_aware_settings_are_off_by_default_and_checked(panda):
    hmm = make_hmm(panda, k=2)
    kw = dict(frame=TIP, wrench=F, n_particles=20, random_state=3, contact_selection=True)
    a = ParticleController(hmm, "panda", **kw).reset(Q0)
    b = ParticleController(hmm, "panda", contact_stiffness=0.0, damping_ratio=1.0, release_force_time=0.0, **kw).reset(
        Q0
    )
    v = np.full(7, 0.05)
    for t in (0.0, 0.001, 0.1):
        np.testing.assert_array_equal(a(t, Q0, v), b(t, Q0, v))
    for name in ("contact_stiffness", "damping_ratio", "release_force_time"):
        with pytest.raises(InvalidArgumentError, match=name):
            ParticleController(hmm, "panda", **{**kw, name: -1.0})
    # the exact depth correction and the depth-corrected gravity: off by default (the same commands), checked
    c = ParticleController(hmm, "panda", correction_iterations=0, depth_gravity=False, **kw).reset(Q0)
    d = ParticleController(hmm, "panda", **kw).reset(Q0)
    for t in (0.0, 0.001, 0.1):
        np.testing.assert_array_equal(d(t, Q0, v), c(t, Q0, v))
    for value in (-1, 11, 2.0):
        with pytest.raises(InvalidArgumentError, match="correction_iterations"):
            ParticleController(hmm, "panda", correction_iterations=value, **kw)
    with pytest.raises(InvalidArgumentError, match="depth_gravity"):
        ParticleController(hmm, "panda", depth_gravity=1, **kw)
    state = ParticleController(hmm, "panda", **kw).reset(Q0)
    state(0.0, Q0, v)
    assert set(state.selection_state) == {
        "sigma",
        "correction_weight",
        "press_weight",
        "normal_damping",
        "contact_estimate",
        "touched",
        "holding",
    }
    assert ParticleController(hmm, "panda", frame=TIP, wrench=F, n_particles=20).selection_state == {}
    sel = ContactSelection(
        robots.urdf_path("panda"),
        list(robots.spec("panda").locked_joints),
        TIP,
        (1.0, 0, 0),
        switch_time=0.0,
        contact_stiffness=2e4,
        release_force_time=0.2,
    )
    sel.correct(0.0, 1.0, Q0, np.zeros(7))
    sel.apply(Q0, np.zeros(7), np.zeros(7), 10.0)
    assert sel.normal_damping >= 2.0 * np.sqrt(2e4 * sel.effective_mass) - 1e-9
    sel.correct(0.1, 0.0, Q0, np.zeros(7))
    assert sel.sigma == 1.0 and sel.press_weight == pytest.approx(0.5)


def test_reference_controller_selection_and_bad_input(panda):
    hmm = make_hmm(panda)
    th, tau, phase = monte_carlo_references(hmm, 12, n_sequences=3, random_state=1, state_profile=np.ones(4))
    np.testing.assert_array_equal(phase, np.ones(12))
    ctl = ReferenceController(
        th,
        tau,
        dt=0.1,
        kp=100.0,
        kd=10.0,
        w_theta=0.2,
        robot="panda",
        contact_selection=True,
        frame=TIP,
        normal=(1.0, 0, 0),
        phase=phase,
        switch_time=0.0,
    )
    out = ctl(0.0, Q0, np.zeros(7))
    assert np.isfinite(out).all() and ctl.selection_weight == 1.0
    # pd_gravity adds W_theta G(theta) at the measured angles
    plain = ReferenceController(th, tau, dt=0.1, kp=100.0, kd=10.0, w_theta=0.3)
    grav = ReferenceController(th, tau, dt=0.1, kp=100.0, kd=10.0, w_theta=0.3, robot="panda", pd_gravity=True)
    q = Q0 + 0.05
    np.testing.assert_allclose(
        grav(0.05, q, np.zeros(7)) - plain(0.05, q, np.zeros(7)), 0.3 * panda.gravity_torques(q), atol=1e-10
    )
    with pytest.raises(InvalidArgumentError, match="selection"), pytest.warns(DeprecationWarning):
        ReferenceController(th, tau, selection=dict(robot="panda", normal=(1, 0, 0), phase=phase, gain=3))
    with pytest.raises(InvalidArgumentError, match="phase"):
        ReferenceController(th, tau, robot="panda", contact_selection=True, normal=(1, 0, 0), phase=phase[:5])
    with pytest.raises(InvalidArgumentError, match="state_profile"):
        monte_carlo_references(hmm, 12, state_profile=np.ones(3))
    with pytest.raises(InvalidArgumentError, match="normal"):
        ContactSelection(robots.urdf_path("panda"), list(robots.spec("panda").locked_joints), TIP, np.zeros(3))


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(0.0, 1.0), st.floats(0.0, 0.2), st.floats(-50.0, 50.0))
def test_contact_selection_binding_properties(seed, phase, switch_time, force):
    """Finite out for finite in; sigma in [0, 1]; sigma = 0 leaves tau_11 and the measurement untouched."""
    rng = np.random.default_rng(seed)
    spec = robots.spec("panda")
    sel = ContactSelection(
        robots.urdf_path("panda"),
        list(spec.locked_joints),
        TIP,
        rng.normal(size=3) + 1e-3,
        damping=float(rng.uniform(0, 200)),
        switch_time=switch_time,
    )
    q, v, tau = Q0 + rng.normal(0, 0.2, 7), rng.normal(0, 0.5, 7), rng.normal(0, 10, 7)
    sel.set_anchor(Q0)
    for k in range(3):
        qc, vc = sel.correct(0.01 * k, phase, q, v)
        out = sel.apply(q, v, tau, force)
        assert 0.0 <= sel.sigma <= 1.0
        assert np.isfinite(qc).all() and np.isfinite(vc).all() and np.isfinite(out).all()
        if sel.sigma == 0.0:
            np.testing.assert_array_equal(out, tau)
            np.testing.assert_array_equal(qc, q)
    if phase < 0.5:
        assert sel.sigma == 0.0


def test_standalone_demo_presses_on_the_moved_board():
    """cpp/demos/particle_control.cpp on the experiment's committed model files, closing the loop around
    Pinocchio's forward dynamics: the extended seed 001 eq. 11 presses within 1 N most of the contact time, as
    printed it never reaches the board."""
    import re
    import subprocess
    from pathlib import Path

    build = os.environ.get("HMMOTION_BUILD_DIR")
    if not build:
        pytest.skip("HMMOTION_BUILD_DIR not set (tools/test.sh sets it to the CMake build with the demos)")
    exe = Path(build) / "hmmotion_particle_control"
    assert exe.exists(), f"{exe} was not built"
    res = Path(__file__).resolve().parents[2] / "bench" / "results" / "smc_drawing"
    out = {}
    for mode in ("selection", "literal"):
        text = subprocess.run(
            [
                str(exe),
                str(res / "hmm_horizontal.json"),
                str(res / "controller_horizontal.json"),
                "0.71",
                "6",
                "300",
                mode,
            ],
            capture_output=True,
            text=True,
            timeout=300,
            check=True,
        ).stdout
        m = re.search(r"contact time ([0-9.]+) s.*within 1 N of 10 N ([0-9]+)%", text)
        assert m, text
        out[mode] = (float(m.group(1)), int(m.group(2)))
    assert out["selection"][0] > 1.0 and out["selection"][1] >= 80, out
    assert out["literal"][0] == 0.0, out


def test_settings_objects_are_bound_with_fields_and_repr():
    from hmmotion.control import CommandGains, ContactSelectionSettings, ParticleSettings, command_gains

    s = ParticleSettings()
    assert s.n_particles == 200 and s.dt == 0.1 and s.weighting == "joint" and s.dynamics == "auto"
    s.n_particles, s.kp, s.wrench, s.weighting = 5, 2.0, F, "conditional"
    np.testing.assert_array_equal(s.kp, [2.0])
    np.testing.assert_array_equal(s.wrench, F)
    assert "ParticleSettings(n_particles=5" in repr(s) and "weighting='conditional'" in repr(s)
    with pytest.raises(InvalidArgumentError, match="^weighting:"):
        s.weighting = "both"
    with pytest.raises(InvalidArgumentError, match="^wrench:"):
        s.wrench = [1.0, 2.0]
    g = command_gains(kp=[1.0] * 7, kd=2.0, w_theta=0.25, dt=0.05)
    assert isinstance(g, CommandGains) and g.dt == 0.05 and repr(g).startswith("CommandGains(kp=[1, 1")
    c = ContactSelectionSettings()
    c.release_time = 1.5
    assert repr(c) == (
        "ContactSelectionSettings(damping=100, switch_time=0.05, release_time=1.5, contact_stiffness=0, "
        "damping_ratio=1, release_force_time=0, hold_until_contact=False, hold_timeout=5, correction_iterations=0, "
        "depth_gravity=False)"
    )


def test_the_python_classes_expose_their_attributes_and_deprecate_seed(panda):
    hmm = make_hmm(panda)
    assert not hasattr(ParticleController, "__getattr__")
    with pytest.warns(DeprecationWarning, match="random_state"):
        ctl = ParticleController(hmm, "panda", frame=TIP, wrench=F, n_particles=10, seed=7)
    assert ctl.random_state == 7
    ref = ParticleController(hmm, "panda", frame=TIP, wrench=F, n_particles=10, random_state=7)
    with pytest.warns(DeprecationWarning):
        ctl.reset(Q0, seed=3)
    ref.reset(Q0, random_state=3)
    np.testing.assert_array_equal(ctl(0.0, Q0, np.zeros(7)), ref(0.0, Q0, np.zeros(7)))
    for name in (
        "theta_ref",
        "tau_ref",
        "ess",
        "collapsed",
        "max_log_weight",
        "map_state",
        "contact_phase",
        "selection_weight",
        "n_updates",
        "torque_limits",
        "torque_limited",
        "effort_limits",
        "particle_states",
        "particle_angles",
        "particle_torques",
        "weights",
        "log_weights",
        "nv",
        "n_particles",
        "n_threads",
        "dt",
    ):
        assert isinstance(getattr(type(ctl), name), property), name
        getattr(ctl, name)
    th, tau = monte_carlo_references(hmm, 12, n_sequences=2, random_state=1)
    with pytest.warns(DeprecationWarning):
        old = monte_carlo_references(hmm, 12, n_sequences=2, seed=1)
    np.testing.assert_array_equal(old[0], th)
    # the former forms of ReferenceController's options still work, with a warning
    with pytest.warns(DeprecationWarning, match="pd_gravity"):
        grav = ReferenceController(th, tau, pd_gravity="panda")
    assert grav.pd_gravity is True and grav.robot_name == "panda"
    with pytest.raises(InvalidArgumentError, match="^robot:"):
        ReferenceController(th, tau, pd_gravity=True)


def test_reference_controller_takes_a_robot_its_name_or_its_urdf(panda, tmp_path):
    """issue 20: ReferenceController's robot= accepts a name, a URDF path (with frame=) or a loaded Robot, resolved
    as ParticleController resolves it; the same commands from each, with gravity and the contact selection on."""
    hmm = make_hmm(panda)
    th, tau, phase = monte_carlo_references(hmm, 12, n_sequences=3, random_state=2, state_profile=np.ones(4))

    def commands(robot, **kw):
        ctl = ReferenceController(
            th,
            tau,
            dt=0.1,
            w_theta=0.3,
            robot=robot,
            pd_gravity=True,
            contact_selection=True,
            normal=(1.0, 0, 0),
            phase=phase,
            switch_time=0.0,
            **kw,
        )
        out = [ctl(0.1 * i, Q0 + 0.01 * i, np.full(7, 0.05)) for i in range(4)]
        return np.concatenate(out), ctl

    by_name, ctl = commands("panda")
    assert ctl.robot_name == "panda" and ctl.selection_weight == 1.0
    by_robot, ctl = commands(panda)
    np.testing.assert_array_equal(by_robot, by_name)
    assert ctl.robot_name == "panda"
    # a URDF path: the fingers are joints there, so lock them as the name does through a Robot of the path
    locked = robots.Robot(robots.urdf_path("panda"), list(robots.spec("panda").locked_joints))
    by_loaded_path, _ = commands(locked, frame=TIP)
    np.testing.assert_array_equal(by_loaded_path, by_name)
    # a user's URDF file with the fingers as fixed joints: the same 7-joint arm
    text = open(robots.urdf_path("panda")).read()
    for finger in ("panda_finger_joint1", "panda_finger_joint2"):
        head, rest = text.split(f'<joint name="{finger}"', 1)
        tag, tail = rest.split(">", 1)
        text = head + f'<joint name="{finger}"' + tag.replace('type="prismatic"', 'type="fixed"') + ">" + tail
    urdf = tmp_path / "panda_fixed_fingers.urdf"
    urdf.write_text(text)
    by_path, _ = commands(str(urdf), frame=TIP)
    np.testing.assert_allclose(by_path, by_name, rtol=1e-12, atol=1e-9)
    with pytest.raises(InvalidArgumentError, match="frame: a robot given as str needs"):
        commands(str(urdf))
    with pytest.raises(InvalidArgumentError, match="robot: expected a robot name"):
        commands(3.5)
    # gravity alone through a loaded robot is that robot's gravity
    grav = ReferenceController(th, tau, dt=0.1, w_theta=0.3, robot=panda, pd_gravity=True)
    plain = ReferenceController(th, tau, dt=0.1, w_theta=0.3)
    q = Q0 + 0.05
    np.testing.assert_allclose(
        grav(0.05, q, np.zeros(7)) - plain(0.05, q, np.zeros(7)), 0.3 * panda.gravity_torques(q), atol=1e-10
    )
