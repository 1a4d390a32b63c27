"""Seed 001, section 4: the particle (sequential Monte Carlo) controller draws on a moved whiteboard.

A 7-DOF Panda holds a pen (its tip is the tool frame panda_hand_tcp) and draws a horizontal, a vertical and a
diagonal line and a circle on a whiteboard while pressing about 10 N. Demonstrations come from a scripted
teleoperation-like operator (an operational-space impedance and force controller with human-like variability in
speed, path offset, pen tilt and force), recorded at 1 ms; their angles and torques every 100 ms train one
left-to-right 30-state full-covariance HMM per motion over x = [angles (7), torques (7)]. The board is then moved
(along its normal and in its plane) and every motion is executed by

* the proposed controller: the particle filter of seed 001 section 3.2 (accelerations by seed 001 eq. 3, torques
  by seed 001 eq. 4 with the desired wrench F = [-10, 0, 0, 0, 0, 0] in the board frame, weights and references
  by seed 001 eqs. 5-9) and seed 001 eq. 11 at 1 kHz;
* the paper's baseline: Monte Carlo sampling from the HMM without the equation of motion (seed 001 section 3.1,
  sampled sequences averaged), then the same seed 001 eq. 11;
* both again with hmmotion's contact-normal selection of seed 001 eq. 11 (hybrid position/force control, see
  cpp/include/hmmotion/control/contact_selection.hpp and, for why, docs/notes/experiments.md): the selection
  frees the pen along the board normal while the filter's contact-phase estimate says "drawing" and presses there
  with the desired force (proposed) or with what the reference torque holds beyond gravity (baseline, which has no
  F_des).

Prints a table (contact force mean/std, fraction of contact time within 1 N of 10 N, time to first contact, path
deviation, repeatability) and writes figures like the paper's Figs. 11-13 plus force over time.

    python -m hmmotion.experiments.smc_drawing --out results/smc --seed 0 [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from hmmotion import GaussianHMM, robots  # noqa: E402
from hmmotion.control import ParticleController, ReferenceController, monte_carlo_references  # noqa: E402
from hmmotion.sim import Board, SceneOptions, robot_scene, run  # noqa: E402

MOTIONS = ("horizontal", "vertical", "diagonal", "circle")
TIP = "panda_hand_tcp"
TIP_RADIUS = 0.005
CONTROL_RATE = 1000.0  # Hz: demonstrations recorded at 1 ms, seed 001 eq. 11 applied at 1 ms
DT = 0.1  # s: training sampling interval and reference period (paper: 100 ms)
F_DES = 10.0  # N
COVER_RADIUS = 0.01  # m: a point of the intended shape counts as drawn if the contact path passed this close
# issue 21's contact quality: the peak force in the first IMPACT_WINDOW s of contact must stay <= IMPACT_BOUND, and
# the force's std in steady contact (from STEADY_AFTER s after the first contact) <= 0.5 N
IMPACT_WINDOW = 0.3  # s
IMPACT_BOUND = 15.0  # N
STEADY_AFTER = 0.5  # s

# the training board: vertical, its face 11 cm in front of the start pose's pen tip, normal towards the robot (-x)
NORMAL = np.array([-1.0, 0.0, 0.0])
U_AXIS = np.array([0.0, 1.0, 0.0])  # board plane axes: u horizontal (world y), w vertical (world z)
W_AXIS = np.array([0.0, 0.0, 1.0])
TIP_START = np.array([0.55, 0.0, 0.50])
BOARD_X = 0.66
PEN_PITCH = np.deg2rad(45.0)


@dataclass
class Settings:
    """The experiment's settings (the defaults are the full run; ``--quick`` shrinks them).

    Parameters
    ----------
    n_demos, n_trials : int
        Demonstrations per motion; trials per (motion, controller kind, board).
    n_states : int
        HMM states (capped by the shortest training sequence).
    n_particles, n_threads : int
        The particle controller's particles and threads.
    board_shift_normal : float
        m, the trial board moved away from the robot along its normal.
    board_shift_plane : (float, float)
        m, its (u, w) shift in its plane.
    motions : sequence of str
        From MOTIONS.
    mc_sequences : int
        Sequences the baseline samples and averages (seed 001 section 3.1).
    kp, kd : tuple of float, length 7
        The joint PD of seed 001 eq. 10 (the operator side's), reused by seed 001 eq. 11.
    w_theta : float
        W_theta of seed 001 eq. 11 (times the identity).
    kp_acc, kd_acc : float
        The gains of seed 001 eq. 3.
    weighting : str
        The particle weights of seed 001 eq. 5 ("conditional": importance-corrected, see hmmotion.control).
    torque_noise : float
        N^2 m^2, the model-error torque variance of those weights.
    boards : sequence of str
        Boards the trials run on: "moved" (the test) and "in-plane only" (the training pose shifted in its plane).
    kinds : sequence of str
        Controllers: "proposed", "baseline" (seed 001 eq. 11 as printed) and their "+selection" versions
        (hmmotion's contact-normal selection).
    normal_damping, switch_time, release_time : float
        The selection's damping (N s/m) and switch and release times (s).
    pd_gravity : bool
        Whether the extended seed 001 eq. 11 also compensates gravity in its PD term.
    duration_factor : float
        Trials run this multiple of the demonstrations' mean duration (plus 0.5 s).
    contact_stiffness, damping_ratio, release_force_time, hold_until_contact : float or bool
        The "+gentle" kinds' impact-aware approach (N/m, None: measured; zeta, chosen by ``--zeta-sweep``), gentle
        release (s) and hold until contact (ContactSelectionSettings).
    correction_iterations, depth_gravity : int, bool
        The "+gentle" kinds' exact depth correction (Newton steps) and depth-corrected gravity.
    ramp_references : bool
        The particle controller's references ramped between filter steps instead of held.
    normal_offsets, normal_kinds : sequence
        Boards moved along the normal only (m) and the controllers run on them.
    n_trials_reference : int, optional
        Trials per cell of every kind but "proposed+gentle" (None: n_trials).
    """

    n_demos: int = 5
    n_trials: int = 5
    n_states: int = 30
    n_particles: int = 1000
    n_threads: int = 1
    board_shift_normal: float = 0.05  # m, the board moved away from the robot along its normal
    board_shift_plane: Tuple[float, float] = (0.03, -0.02)  # m, (u, w) shift in its plane
    motions: Sequence[str] = MOTIONS
    mc_sequences: int = 20
    # seed 001 eq. 10 gains (a joint PD, the operator side's) reused by seed 001 eq. 11; W_theta; seed 001 eq. 3 gains
    kp: Tuple[float, ...] = (720.0, 720.0, 720.0, 720.0, 300.0, 180.0, 60.0)
    kd: Tuple[float, ...] = (48.0, 48.0, 48.0, 48.0, 18.0, 12.0, 4.2)
    w_theta: float = 0.3
    kp_acc: float = 0.0
    kd_acc: float = 0.0
    # seed 001 eq. 5: importance-corrected weights with a model-error torque variance (N^2 m^2); see control.py
    weighting: str = "conditional"
    torque_noise: float = 200.0
    # boards the trials run on: the moved one (the issue's test) and, for reference, the training pose shifted in
    # its plane only
    boards: Sequence[str] = ("moved",)
    # controllers: seed 001 eq. 11 as printed, and with the contact-normal selection (damping N s/m, switch time s)
    kinds: Sequence[str] = ("proposed", "baseline", "proposed+selection", "baseline+selection", "proposed+gentle")
    normal_damping: float = 100.0
    switch_time: float = 0.05
    release_time: float = 2.0
    # the extended seed 001 eq. 11 also compensates gravity in its PD term (see ParticleController::set_pd_gravity)
    pd_gravity: bool = True
    # trials run for this multiple of the demonstrations' mean duration (plus 0.5 s): the controllers set their own
    # pace, and a trial cut at the demonstrations' duration would stop a slower one mid-shape
    duration_factor: float = 1.5
    # issue 21, the impact-aware approach and the gentle release ("+gentle" kinds): the contact stiffness (N/m; None:
    # measured in MuJoCo by measure_contact_stiffness at the start of the run), the damping ratio of the approach
    # damping max(normal_damping, damping_ratio 2 sqrt(k Lambda_n)), and the release's force ramp (s)
    contact_stiffness: Optional[float] = None
    damping_ratio: float = 0.3
    release_force_time: float = 0.3
    hold_until_contact: bool = True
    # the exact depth correction of the "+gentle" kinds (ContactSelectionSettings.correction_iterations; 0: the
    # linear correction, which lets the arm run away on the +10 cm board, docs/notes/control.md)
    correction_iterations: int = 2
    # and the depth-corrected gravity (ContactSelectionSettings.depth_gravity: the reference torque's gravity at
    # the measured pose, not the training depth's)
    depth_gravity: bool = True
    # the particle controller's references between filter steps: held (False, the default) or ramped over the
    # period (ParticleController's ramp_references; docs/notes/control.md, "the 10 Hz ripple")
    ramp_references: bool = False
    # issue 21's grid: boards moved only along the normal by these offsets (m, away from the robot), each with these
    # controllers
    normal_offsets: Sequence[float] = (0.0, 0.025, 0.05, 0.075, 0.10)
    normal_kinds: Sequence[str] = ("proposed+selection", "proposed+gentle")
    # trials per cell of the kinds that are not issue 21's target (all but "proposed+gentle"); None: n_trials
    n_trials_reference: Optional[int] = None


# ---------------------------------------------------------------------------------------------------------------
# the scripted operator
# ---------------------------------------------------------------------------------------------------------------


def min_jerk(s):
    """The minimum-jerk profile 10 s^3 - 15 s^4 + 6 s^5.

    Parameters
    ----------
    s : array_like
        Path parameter, clipped to [0, 1].

    Returns
    -------
    ndarray
        Same shape as ``s``, in [0, 1].
    """
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s * s)


def shape_points(motion: str, s: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """The board-plane (u, w) points of a motion, around the board's centre.

    Parameters
    ----------
    motion : str
        One of MOTIONS.
    s : ndarray, shape (N,)
        Path parameter in [0, 1].
    scale : float, default 1.0
        Path length scale.

    Returns
    -------
    ndarray, shape (N, 2)
        m.

    Raises
    ------
    ValueError
        Naming ``motion`` if unknown.
    """
    L = 0.09 * scale
    if motion == "horizontal":
        return np.stack([-L + 2 * L * s, 0 * s], axis=1)
    if motion == "vertical":
        return np.stack([0 * s, L - 2 * L * s], axis=1)  # drawn downwards
    if motion == "diagonal":
        d = L / np.sqrt(2) * 1.2
        return np.stack([-d + 2 * d * s, -d + 2 * d * s], axis=1)
    if motion == "circle":
        r = 0.06 * scale
        a = 2 * np.pi * s
        return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    raise ValueError(f"motion: expected one of {MOTIONS}, got {motion!r}")


def rot_tool_forward(tilt: Tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """The tool rotation: the pen (its z axis) towards the board (-NORMAL, +x), pitched PEN_PITCH downwards.

    One holds a pen on a wall that way (the Panda's wrist cannot point it level at this height).

    Parameters
    ----------
    tilt : (float, float), default (0, 0)
        Small extra rotations about the tool's y and x axes, rad.

    Returns
    -------
    ndarray, shape (3, 3)
        Tool to world.
    """
    c, s = np.cos(PEN_PITCH), np.sin(PEN_PITCH)
    z = np.array([c, 0.0, -s])
    x = np.array([s, 0.0, c])  # the hand's x axis up and forward (the Panda's natural forward-pointing wrist)
    y = np.cross(z, x)
    R = np.stack([x, y, z], axis=1)
    a, b = tilt
    Ry = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    Rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    return R @ Ry @ Rx


def ik(robot, target_pos, target_rot, q0, iters: int = 200) -> np.ndarray:
    """Damped least-squares IK of the tool frame (start poses only).

    Parameters
    ----------
    robot : hmmotion.robots.Robot
        The robot-layer model.
    target_pos : ndarray, shape (3,)
        m, world.
    target_rot : ndarray, shape (3, 3)
        Tool to world.
    q0 : array_like, shape (nq,)
        The start joint vector.
    iters : int, default 200
        Iterations at most.

    Returns
    -------
    ndarray, shape (nq,)
        Kept 0.05 rad inside the position limits.
    """
    q = np.array(q0, dtype=float)
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    for _ in range(iters):
        p, R = robot.frame_pose(q, TIP)
        e = np.concatenate([target_pos - p, 0.5 * sum(np.cross(R[:, i], target_rot[:, i]) for i in range(3))])
        if np.linalg.norm(e) < 1e-10:
            break
        J = robot.frame_jacobian(q, TIP)
        q = q + J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), e)
        q = np.clip(q, lo + 0.05, hi - 0.05)
    return q


@dataclass
class DemoPlan:
    """One demonstration's human-like variability (drawn by :func:`make_plan`).

    Parameters
    ----------
    motion : str
        One of MOTIONS.
    speed : float
        Time scale (> 1 is slower).
    offset : ndarray, shape (2,)
        (u, w) path offset on the board, m.
    scale : float
        Path length scale.
    tilt : (float, float)
        Pen tilt, rad (see :func:`rot_tool_forward`).
    force : float
        Mean pressing force, N.
    fluct : (float, float, float)
        Force fluctuation amplitude (N), frequency (Hz) and phase.
    wobble : (float, float, float)
        Path wobble amplitude (m), frequency (Hz) and phase.
    phases : dict of str to float
        Duration (s) of each phase: approach, press, draw, lift, retract.
    """

    motion: str
    speed: float  # time scale (>1 is slower)
    offset: np.ndarray  # (u, w) path offset on the board, m
    scale: float  # path length scale
    tilt: Tuple[float, float]
    force: float  # mean pressing force, N
    fluct: Tuple[float, float, float]  # force fluctuation amplitude (N), frequency (Hz), phase
    wobble: Tuple[float, float, float]  # path wobble amplitude (m), frequency (Hz), phase
    phases: Dict[str, float] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """float: The demonstration's length, s (the sum of its phases)."""
        return sum(self.phases.values())


def make_plan(motion: str, rng: np.random.Generator) -> DemoPlan:
    """Draw one demonstration's variability.

    Parameters
    ----------
    motion : str
        One of MOTIONS.
    rng : numpy.random.Generator
        Advanced.

    Returns
    -------
    DemoPlan
    """
    speed = float(rng.uniform(0.85, 1.2))
    base = {"approach": 1.5, "press": 0.6, "draw": 3.0 if motion != "circle" else 3.6, "lift": 0.5, "retract": 1.4}
    phases = {k: v * speed * float(rng.uniform(0.93, 1.07)) for k, v in base.items()}
    return DemoPlan(
        motion=motion,
        speed=speed,
        offset=rng.normal(0.0, 0.006, 2),
        scale=float(rng.uniform(0.93, 1.07)),
        tilt=(float(rng.normal(0, 0.03)), float(rng.normal(0, 0.03))),
        force=float(F_DES + rng.normal(0, 0.3)),
        fluct=(float(rng.uniform(0.4, 0.9)), float(rng.uniform(0.5, 1.5)), float(rng.uniform(0, 2 * np.pi))),
        wobble=(float(rng.uniform(0.0005, 0.0015)), float(rng.uniform(0.7, 1.6)), float(rng.uniform(0, 2 * np.pi))),
        phases=phases,
    )


class Operator:
    """The scripted teleoperation-like demonstrator, a controller for :func:`hmmotion.sim.run`.

    An operational-space impedance controller on the pen tip (position and pen axis), pure force control along
    the board normal while pressing and drawing (the operator feels the board), a joint-space posture in the
    null space, gravity compensation from the robot layer.

    Parameters
    ----------
    robot : hmmotion.robots.Robot
        The robot-layer model.
    plan : DemoPlan
        The demonstration to perform.
    board_center : ndarray, shape (3,)
        The training board's centre, m, world.
    q_home : ndarray, shape (nq,)
        The posture the null-space term holds.
    """

    def __init__(self, robot, plan: DemoPlan, board_center: np.ndarray, q_home: np.ndarray):
        self.r, self.plan, self.c, self.q_home = robot, plan, board_center, q_home
        self.R_d = rot_tool_forward(plan.tilt)
        self.p_start = TIP_START.copy()
        self.P_n = np.outer(NORMAL, NORMAL)
        self.P_t = np.eye(3) - self.P_n
        self.k_pos, self.d_pos = 1500.0, 60.0
        self.k_rot, self.d_rot = 60.0, 4.0
        self.d_normal = 120.0
        # null-space posture: a human operator of a 7-DOF master keeps the elbow where it was (why 40 N m/rad:
        # docs/notes/experiments.md, "smc_drawing: the operator")
        self.k_null, self.d_null = 40.0, 4.0
        ends = np.cumsum(list(plan.phases.values()))
        self.t_end = dict(zip(plan.phases.keys(), ends))

    def board_point(self, s: float, depth: float) -> np.ndarray:
        """A point of the planned path on the board.

        Parameters
        ----------
        s : float
            Path parameter in [0, 1].
        depth : float
            m off the board face, along NORMAL.

        Returns
        -------
        ndarray, shape (3,)
            m, world.
        """
        uw = shape_points(self.plan.motion, np.array([s]), self.plan.scale)[0] + self.plan.offset
        return self.c + uw[0] * U_AXIS + uw[1] * W_AXIS + depth * NORMAL

    def target(self, t: float):
        """The operator's target at a time.

        Parameters
        ----------
        t : float
            s since the demonstration started.

        Returns
        -------
        position : ndarray, shape (3,)
            The tip position target, m, world.
        force : float or None
            The normal force (N) to press with, or None for position control along the normal.
        """
        P, te = self.plan, self.t_end
        a = P.wobble[0] * np.sin(2 * np.pi * P.wobble[1] * t + P.wobble[2])
        f = P.force + P.fluct[0] * np.sin(2 * np.pi * P.fluct[1] * t + P.fluct[2])
        pre = self.board_point(0.0, 0.015)
        if t < te["approach"]:
            s = min_jerk(t / P.phases["approach"])
            return self.p_start + s * (pre - self.p_start), None
        if t < te["press"]:
            s = (t - te["approach"]) / P.phases["press"]
            return self.board_point(0.0, 0.0), f * min(1.0, 2.0 * s)
        if t < te["draw"]:
            s = min_jerk((t - te["press"]) / P.phases["draw"])
            p = self.board_point(s, 0.0)
            wob = U_AXIS if P.motion == "vertical" else W_AXIS
            return p + a * wob, f
        end = self.board_point(1.0, 0.0)
        lifted = end + 0.02 * NORMAL
        if t < te["lift"]:
            s = (t - te["draw"]) / P.phases["lift"]
            return end + min_jerk(s) * (lifted - end), None if s > 0.5 else f * (1 - 2 * s)
        s = min_jerk((t - te["lift"]) / P.phases["retract"])
        return lifted + s * (self.p_start - lifted), None

    def __call__(self, t, q, v):
        """The torques (7) at time t (s) for measured q (7) and v (7)."""
        r = self.r
        p, R = r.frame_pose(q, TIP)
        J = r.frame_jacobian(q, TIP)
        xd = J @ v
        p_d, f_n = self.target(t)
        e_pos = p_d - p
        # a pen is symmetric about its axis: the operator aligns the pen axis (the tool z) and leaves its roll free
        z, z_d = R[:, 2], self.R_d[:, 2]
        e_rot = np.cross(z, z_d)
        if f_n is None:
            f_lin = self.k_pos * e_pos - self.d_pos * xd[:3]
        else:
            # position control in the board plane, force control along the normal
            f_lin = (
                self.P_t @ (self.k_pos * e_pos - self.d_pos * xd[:3])
                - self.P_n @ (self.d_normal * xd[:3])
                - f_n * NORMAL
            )
        P_axis = np.eye(3) - np.outer(z, z)
        f_ang = P_axis @ (self.k_rot * e_rot - self.d_rot * xd[3:])
        tau = r.gravity_torques(q) + J.T @ np.concatenate([f_lin, f_ang])
        # null-space posture and joint damping in the 2-D null space of the 5-D task (position, pen axis):
        # N = I - J5^T (J5 J5^T)^-1 J5 with J5 = [J_v; x^T J_w; y^T J_w]
        J5 = np.vstack([J[:3], R[:, 0] @ J[3:], R[:, 1] @ J[3:]])
        y = self.k_null * (self.q_home - q) - self.d_null * v
        tau += y - J5.T @ np.linalg.solve(J5 @ J5.T + 1e-9 * np.eye(5), J5 @ y) - 0.3 * v
        return tau


# ---------------------------------------------------------------------------------------------------------------
# scenes, runs, metrics
# ---------------------------------------------------------------------------------------------------------------


def make_scene(board_center: np.ndarray):
    """The Panda with its pen in front of a board.

    Parameters
    ----------
    board_center : ndarray, shape (3,)
        The board face's centre, m, world.

    Returns
    -------
    robot : hmmotion.robots.Robot
    scene : hmmotion.sim.MujocoScene
    """
    board = Board(
        position=board_center + TIP_RADIUS * 0 * NORMAL,
        normal=NORMAL,
        size=(0.5, 0.5),
        thickness=0.02,
        friction=(0.15, 0.005, 0.0001),
    )
    robot, scene = robot_scene(
        "panda", SceneOptions(board=board, tool_frame=TIP, tip_radius=TIP_RADIUS, timestep=0.001)
    )
    _add_pen_visual(scene)
    return robot, scene


def _add_pen_visual(scene) -> None:
    """A pen (visual capsule, no contact) from the flange to the tip sphere, and a frictionless pen-board contact
    (condim 1: a marker on a whiteboard slides almost freely; why: docs/notes/experiments.md)."""
    import mujoco

    body = scene.spec.body("panda_hand")
    for g in scene.spec.geoms:
        if g.name in ("tool_tip", "board"):
            g.condim = 1
    body.add_geom(
        name="pen",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0, 0, 0.02, 0, 0, 0.1034 - TIP_RADIUS],
        size=[0.006, 0, 0],
        rgba=[0.1, 0.1, 0.1, 1],
        contype=0,
        conaffinity=0,
        density=0.0,
    )
    scene.model = scene.spec.compile()
    scene.data = mujoco.MjData(scene.model)
    scene._geom = {
        n: mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_GEOM, n) for n in ("tool_tip", "board", "table")
    }
    scene._touch = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_SENSOR, "tool_touch")


def board_force(rec) -> np.ndarray:
    """The normal force the pen presses into the board with: -(board's force on the tip) . (-NORMAL).

    Parameters
    ----------
    rec : hmmotion.sim.Recording

    Returns
    -------
    ndarray, shape (T,)
        N, positive when pressing.
    """
    return rec.contact_force @ NORMAL  # board pushes the tip along +NORMAL; positive when pressing


class _StaticPress(Operator):
    """The scripted operator pressing a constant force at the board's centre from the start (for
    :func:`measure_contact_stiffness`): position control in the board plane, pure force control along the normal."""

    def __init__(self, robot, force: float, board_center: np.ndarray, q_home: np.ndarray):
        plan = DemoPlan("horizontal", 1.0, np.zeros(2), 1.0, (0.0, 0.0), force, (0.0, 1.0, 0.0), (0.0, 1.0, 0.0))
        plan.phases = {"press": 1.0}
        super().__init__(robot, plan, board_center, q_home)

    def target(self, t: float):
        """The board's centre and the constant force, whatever ``t``."""
        return self.board_point(0.0, 0.0), self.plan.force


def measure_contact_stiffness(
    q_home: np.ndarray, forces: Sequence[float] = (5.0, 10.0, 15.0, 20.0), duration: float = 5.0
) -> Dict[str, float]:
    """The pen-board contact's stiffness in MuJoCo, from static presses at known forces.

    The scripted operator presses each force at the training board's centre for ``duration`` s; the penetration is
    the tip sphere's depth past the board face over the last 0.5 s. The stiffness is the least-squares slope of
    force over penetration (MuJoCo's soft contact is not a linear spring: a secant value around these forces).
    Λ_n, the arm's effective mass along the normal at the contact pose (Khatib 1987), gives the critical damping
    2 sqrt(k Λ_n) of the contact and the approach speed F_DES / that damping (docs/notes/control.md, "The
    impact-aware approach").

    Parameters
    ----------
    q_home : ndarray, shape (7,)
        The start pose.
    forces : sequence of float, default (5, 10, 15, 20)
        N.
    duration : float, default 5.0
        s per press.

    Returns
    -------
    dict of str to float
        "stiffness" (N/m), "effective_mass" (kg), "critical_damping" (N s/m), "approach_speed" (m/s), and per
        force "penetration_<F>" (m).
    """
    center = np.array([BOARD_X, 0.0, TIP_START[2]])
    robot, scene = make_scene(center)
    pens, out = [], {}
    q_end = q_home
    for f in forces:
        rec = run(
            scene, _StaticPress(robot, f, center, q_home), duration=duration, control_rate=CONTROL_RATE, q0=q_home
        )
        tail = slice(-int(0.5 * CONTROL_RATE), None)
        tip = tip_positions(robot, type(rec)(**{k: getattr(rec, k)[tail] for k in rec.__dataclass_fields__}))
        pen = float(np.mean((tip - center) @ (-NORMAL)) + TIP_RADIUS)
        pens.append(pen)
        out[f"penetration_{f:g}"] = pen
        q_end = rec.q[-1]
    fa, pa = np.asarray(forces, float), np.asarray(pens)
    k = float(np.polyfit(pa, fa, 1)[0])
    jn = robot.frame_jacobian(q_end, TIP)[:3].T @ (-NORMAL)
    lam = float(1.0 / (jn @ np.linalg.solve(robot.mass_matrix(q_end), jn)))
    b = 2.0 * np.sqrt(k * lam)
    out.update(stiffness=k, effective_mass=lam, critical_damping=float(b), approach_speed=float(F_DES / b))
    return out


def tip_positions(robot, rec) -> np.ndarray:
    """The pen tip's positions over a recording, from the robot layer's kinematics.

    Parameters
    ----------
    robot : hmmotion.robots.Robot
    rec : hmmotion.sim.Recording

    Returns
    -------
    ndarray, shape (T, 3)
        m, world.
    """
    return np.array([robot.frame_pose(q, TIP)[0] for q in rec.q])


def path_metrics(motion: str, tip: np.ndarray, force: np.ndarray, center: np.ndarray) -> Dict[str, float]:
    """Contact force statistics, first contact, and deviation of the contact path from the intended shape.

    Parameters
    ----------
    motion : str
        The intended shape (MOTIONS).
    tip : ndarray, shape (T, 3)
        Pen tip positions, m.
    force : ndarray, shape (T,)
        Normal force, N (contact: > 0.5 N).
    center : ndarray, shape (3,)
        Where the intended shape is centred, m.

    Returns
    -------
    dict of str to float
        contact_fraction_of_run, force_mean, force_std (N), within_1N (fraction of contact time within 1 N of
        F_DES), first_contact, contact_time (s), path_dev_mean, path_dev_max (95th percentile, m), coverage
        (fraction of the shape passed within COVER_RADIUS); NaN (0 for fractions) without contact. The contact
        quality of issue 21: impact_peak (N, the largest force in the first IMPACT_WINDOW s of contact),
        time_above (s, force above IMPACT_BOUND), steady_std (N, the force's std in contact from STEADY_AFTER s
        after the first contact to STEADY_AFTER s before the last, i.e. without the impact and the release),
        recontacts (contacts that start after the first one ended: bounces and
        re-touches) and lift_speed (m/s, the pen's largest speed away from the board in the 0.3 s after the last
        contact ended: the release's tug).
    """
    contact = force > 0.5
    out = {"contact_fraction_of_run": float(contact.mean())}
    if not contact.any():
        out.update(
            force_mean=np.nan,
            force_std=np.nan,
            within_1N=0.0,
            first_contact=np.nan,
            path_dev_mean=np.nan,
            path_dev_max=np.nan,
            contact_time=0.0,
            coverage=0.0,
            impact_peak=np.nan,
            time_above=0.0,
            steady_std=np.nan,
            recontacts=0.0,
            lift_speed=np.nan,
        )
        return out
    f = force[contact]
    i0 = int(np.argmax(contact))
    onsets = np.flatnonzero(np.diff(contact.astype(np.int8)) == 1)
    i_end = len(contact) - int(np.argmax(contact[::-1]))  # the first tick after the last contact
    # steady contact: from STEADY_AFTER s after the first contact to STEADY_AFTER s before the last (the release)
    steady = force[i0 + int(STEADY_AFTER * CONTROL_RATE) : max(0, i_end - int(STEADY_AFTER * CONTROL_RATE))]
    steady = steady[steady > 0.5]
    vn = np.diff(tip @ NORMAL) * CONTROL_RATE  # the pen's speed away from the board, m/s
    lift = vn[i_end : i_end + int(0.3 * CONTROL_RATE)]
    out.update(
        force_mean=float(f.mean()),
        force_std=float(f.std()),
        within_1N=float(np.mean(np.abs(f - F_DES) <= 1.0)),
        first_contact=float(i0 / CONTROL_RATE),
        contact_time=float(contact.sum() / CONTROL_RATE),
        impact_peak=float(force[i0 : i0 + int(IMPACT_WINDOW * CONTROL_RATE)].max()),
        time_above=float(np.sum(force > IMPACT_BOUND) / CONTROL_RATE),
        steady_std=float(steady.std()) if len(steady) else np.nan,
        recontacts=float(np.sum(onsets >= i0)),
        lift_speed=float(lift.max()) if len(lift) else np.nan,
    )
    rel = tip[contact] - center
    uw = np.stack([rel @ U_AXIS, rel @ W_AXIS], axis=1)
    ref = shape_points(motion, np.linspace(0, 1, 400))
    d2 = ((uw[:, None, :] - ref[None, :, :]) ** 2).sum(-1)
    d = np.sqrt(d2.min(axis=1))
    # coverage: the fraction of the intended shape (400 points) that the contact path passed within 1 cm of; the
    # deviation alone cannot tell a pen that drew the shape from one that pressed on a single point of it
    cover = float(np.mean(np.sqrt(d2.min(axis=0)) <= COVER_RADIUS))
    out.update(path_dev_mean=float(d.mean()), path_dev_max=float(np.percentile(d, 95)), coverage=cover)
    return out


def repeatability(paths: List[np.ndarray]) -> float:
    """The mean distance of each trial's contact path to the trials' mean path.

    Parameters
    ----------
    paths : list of ndarray, shape (N_i, 2)
        Contact paths on the board plane, m; each is resampled by arc length to 50 points.

    Returns
    -------
    float
        m; NaN with fewer than two usable paths.
    """
    rs = []
    for p in paths:
        if len(p) < 2:
            continue
        s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        if s[-1] <= 0:
            continue
        g = np.linspace(0, s[-1], 50)
        rs.append(np.stack([np.interp(g, s, p[:, i]) for i in range(p.shape[1])], axis=1))
    if len(rs) < 2:
        return float("nan")
    arr = np.array(rs)
    return float(np.linalg.norm(arr - arr.mean(axis=0), axis=2).mean())


def record_demos(motion: str, n: int, rng: np.random.Generator, q_home: np.ndarray, progress=None):
    """Record ``n`` demonstrations of ``motion`` by the scripted operator on the training board.

    Parameters
    ----------
    motion : str
        One of MOTIONS.
    n : int
        How many.
    rng : numpy.random.Generator
        Draws the plans (advanced).
    q_home : ndarray, shape (7,)
        The start pose.
    progress : tqdm, optional
        Updated once per demonstration.

    Returns
    -------
    robot : hmmotion.robots.Robot
    demos : list of (DemoPlan, hmmotion.sim.Recording)
    """
    robot, scene = make_scene(np.array([BOARD_X, 0.0, TIP_START[2]]))
    demos = []
    for i in range(n):  # noqa: B007
        plan = make_plan(motion, rng)
        op = Operator(robot, plan, np.array([BOARD_X, 0.0, TIP_START[2]]), q_home)
        rec = run(scene, op, duration=round(plan.duration, 1), control_rate=CONTROL_RATE, q0=q_home)
        demos.append((plan, rec))
        if progress is not None:
            progress.update(1)
    return robot, demos


def training_sequences(demos) -> List[np.ndarray]:
    """The training sequences: [angles, torques] every DT (every 100th 1 ms sample).

    Parameters
    ----------
    demos : list of (DemoPlan, hmmotion.sim.Recording)

    Returns
    -------
    list of ndarray, shape (T_i, 14)
    """
    step = int(round(DT * CONTROL_RATE))
    return [np.ascontiguousarray(np.hstack([rec.q[::step], rec.tau[::step]])) for _, rec in demos]


def force_profile(hmm, seqs: List[np.ndarray], demos) -> np.ndarray:
    """The desired-force profile over the HMM's states.

    F_des of seed 001 eq. 4 is given by hand in the paper; here it is F_DES while drawing and zero while
    approaching or leaving, read off the demonstrations.

    Parameters
    ----------
    hmm : GaussianHMM
        The motion's model.
    seqs : list of ndarray
        Its training sequences (:func:`training_sequences`).
    demos : list of (DemoPlan, hmmotion.sim.Recording)
        The demonstrations they came from.

    Returns
    -------
    ndarray, shape (K,)
        The fraction of each state's (Viterbi-aligned) frames in which the pen touched the board (> 1 N).
    """
    step = int(round(DT * CONTROL_RATE))
    hit = np.zeros(hmm.n_states)
    count = np.zeros(hmm.n_states)
    for x, (_, rec) in zip(seqs, demos):
        _, states = hmm.decode(x)
        touch = board_force(rec)[::step] > 1.0
        np.add.at(hit, states, touch[: len(states)].astype(float))
        np.add.at(count, states, 1.0)
    return np.where(count > 0, hit / np.maximum(count, 1), 0.0)


def train(seqs: List[np.ndarray], n_states: int, random_state: int) -> GaussianHMM:
    """A left-to-right full-covariance GaussianHMM fitted to the training sequences (30 EM iterations at most).

    Parameters
    ----------
    seqs : list of ndarray, shape (T_i, 14)
        From :func:`training_sequences`.
    n_states : int
        States, capped by the shortest sequence.
    random_state : int
        The HMM's random_state.

    Returns
    -------
    GaussianHMM
    """
    n_states = min(n_states, min(len(s) for s in seqs))
    hmm = GaussianHMM(
        n_states=n_states,
        covariance_type="full",
        topology="left-to-right",
        n_iter=30,
        var_floor=1e-3,
        random_state=random_state,
    )
    return hmm.fit(seqs)


KIND_NAMES = {
    "demos": "demonstrations",
    "proposed": "proposed (SMC + seed 001 eq. 11)",
    "baseline": "baseline (MC sampling + seed 001 eq. 11)",
    "proposed+selection": "proposed, extended seed 001 eq. 11",
    "baseline+selection": "baseline, extended seed 001 eq. 11",
    "proposed+gentle": "proposed, extended seed 001 eq. 11 + impact-aware approach and gentle release",
}
KIND_STYLE = {
    "proposed": ("tab:blue", ":"),
    "baseline": ("tab:red", ":"),
    "proposed+selection": ("tab:blue", "-"),
    "baseline+selection": ("tab:red", "-"),
    "proposed+gentle": ("tab:green", "-"),
}


def run_trial(
    kind: str,
    hmm,
    q_home,
    duration: float,
    board_center,
    cfg: Settings,
    random_state: Optional[int] = None,
    dt_frames: int = 110,
    profile: Optional[np.ndarray] = None,
    *,
    seed: Optional[int] = None,
    probe: Optional[List[Dict[str, Any]]] = None,
):
    """One trial of a controller on a board centred at ``board_center``.

    Parameters
    ----------
    kind : str
        A key of KIND_STYLE: "proposed" (particle controller, seed 001 eqs. 3-9 and 11), "baseline" (Monte Carlo
        references, seed 001 section 3.1, then seed 001 eq. 11) or either with "+selection".
    hmm : GaussianHMM
        The motion's model.
    q_home : ndarray, shape (7,)
        The start pose.
    duration : float
        s.
    board_center : ndarray, shape (3,)
        m, world.
    cfg : Settings
    random_state : int
        The trial's random state (controller particles or Monte Carlo sequences).
    dt_frames : int, default 110
        Reference frames the baseline samples (plus 2).
    profile : ndarray, shape (K,), optional
        The desired-force profile over the states (:func:`force_profile`).
    seed : int, optional
        Deprecated alias of ``random_state`` (issue 14's name), with a DeprecationWarning.
    probe : list, optional
        If given, one dict per control tick of the particle controller's internals is appended to it (t, contact
        phase, selection state, filter updates; :func:`_probe_row`): the diagnosis of issue 21's re-contacts.

    Returns
    -------
    robot : hmmotion.robots.Robot
    rec : hmmotion.sim.Recording
    wall : float
        The trial's wall time, s.

    Raises
    ------
    ValueError
        Naming ``kind`` if unknown, or ``random_state`` if neither it nor ``seed`` is given.
    """
    if kind not in KIND_STYLE:
        raise ValueError(f"kind: expected one of {tuple(KIND_STYLE)}, got {kind!r}")
    if seed is not None:
        import warnings

        warnings.warn("run_trial: `seed` is deprecated, use `random_state`", DeprecationWarning, stacklevel=2)
        random_state = seed
    if random_state is None:
        raise ValueError("random_state: expected the trial's random state (an int), got None")
    seed = int(random_state)
    robot, scene = make_scene(board_center)
    gentle = kind.endswith("+gentle")
    selection = kind.endswith("+selection") or gentle
    # the impact-aware approach and the gentle release (issue 21), only in the "+gentle" kinds
    if gentle and cfg.contact_stiffness is None:
        raise ValueError("cfg.contact_stiffness: the +gentle controllers need the contact stiffness (N/m)")
    impact: Dict[str, Any] = {
        "contact_stiffness": cfg.contact_stiffness if gentle else 0.0,
        "damping_ratio": cfg.damping_ratio,
        "release_force_time": cfg.release_force_time if gentle else 0.0,
    }
    if gentle and kind.startswith("proposed"):
        impact["hold_until_contact"] = cfg.hold_until_contact
        impact["correction_iterations"] = cfg.correction_iterations
        impact["depth_gravity"] = cfg.depth_gravity
    if kind.startswith("proposed"):
        # F_des: the board pushes the pen back along its normal, [-10, 0, 0, 0, 0, 0] in the board frame
        ctl = ParticleController(
            hmm,
            "panda",
            frame=TIP,
            wrench=np.concatenate([F_DES * NORMAL, np.zeros(3)]),
            n_particles=cfg.n_particles,
            dt=DT,
            kp_acc=cfg.kp_acc,
            kd_acc=cfg.kd_acc,
            kp=np.array(cfg.kp),
            kd=np.array(cfg.kd),
            w_theta=cfg.w_theta,
            n_threads=cfg.n_threads,
            random_state=seed,
            wrench_profile=profile,
            torque_noise=cfg.torque_noise,
            weighting=cfg.weighting,
            contact_selection=selection,
            normal_damping=cfg.normal_damping,
            switch_time=cfg.switch_time,
            pd_gravity=selection and cfg.pd_gravity,
            release_time=cfg.release_time,
            ramp_references=cfg.ramp_references,
            **impact,
        )
        ctl.reset(q_home, random_state=seed)
    else:
        th, tau, phase = monte_carlo_references(
            hmm,
            dt_frames + 2,
            cfg.mc_sequences,
            random_state=seed,
            state_profile=np.zeros(hmm.n_states) if profile is None else profile,
        )
        ctl = ReferenceController(  # type: ignore[assignment]  # the same call interface as ParticleController
            th,
            tau,
            dt=DT,
            kp=np.array(cfg.kp),
            kd=np.array(cfg.kd),
            w_theta=cfg.w_theta,
            robot="panda",
            pd_gravity=selection and cfg.pd_gravity,
            contact_selection=selection,
            frame=TIP,
            normal=-NORMAL,
            phase=phase,
            normal_damping=cfg.normal_damping,
            switch_time=cfg.switch_time,
            release_time=cfg.release_time,
            **impact,
        )
    controller: Any = ctl
    if probe is not None and kind.startswith("proposed"):

        def controller(t, q, v):  # the same controller, its internals logged after every tick
            tau = ctl(t, q, v)
            probe.append(_probe_row(ctl, t))
            return tau

    t0 = time.perf_counter()
    rec = run(scene, controller, duration=duration, control_rate=CONTROL_RATE, q0=q_home)
    wall = time.perf_counter() - t0
    return robot, rec, wall


def _probe_row(ctl, t: float) -> Dict[str, Any]:
    """One tick of the particle controller's internals (see :func:`run_trial`'s ``probe``)."""
    row = {"t": float(t), "phase": ctl.contact_phase, "n_updates": ctl.n_updates, "map_state": ctl.map_state}
    state = getattr(ctl, "selection_state", None)
    if state is not None:
        row.update(state)
    else:
        row["sigma"] = ctl.selection_weight
    return row


#: the traces a trial cell returns besides its metrics: q and tau every TRACE_STEP ticks (figures 12-13), the
#: normal force and the pen tip at every tick (the force and path figures)
TRACE_STEP = 10


def trial_cell(spec: Dict[str, Any]) -> Dict[str, Any]:
    """One trial as a pure function of plain data: a cell of :mod:`hmmotion.parallel` (issue 18).

    Everything the trial needs comes by value (the model file's JSON text, arrays, the settings as a dict), so the
    cell runs the same in this process, in a worker process or on a Dask worker without a shared disk, and its
    randomness is ``spec["random_state"]`` alone (the caller derives it from the cell's coordinates with
    :func:`hmmotion.parallel.derived_seed`).

    Parameters
    ----------
    spec : dict
        "kind", "motion" (str); "hmm" (GaussianHMM JSON text, :meth:`GaussianHMM.to_json`); "profile" (K),
        "q_home" (7), "board_center" (3, m), "train_center" (3, m: where the shape is measured) arrays;
        "duration" (s); "settings" (``dataclasses.asdict`` of a :class:`Settings`); "random_state" (int);
        "n_frames" (int, the baseline's reference frames); optional "probe" (bool: also return the controller's
        per-tick internals, :func:`_probe_row`).

    Returns
    -------
    dict
        "metrics" (:func:`path_metrics` plus "max_joint_speed" (rad/s) and "ten_hz_amplitude" (N, the force's
        1 / DT component over the 2 s after the first STEADY_AFTER s of contact)); "force" (T, N) and "tip" (T, 3,
        m) at every tick; "t", "q", "tau" every TRACE_STEP ticks; "path" (N, 2, the contact path on the trial
        board's plane, m); "wall" (s, not part of the result's identity); "probe" if asked.
    """
    cfg = Settings(**spec["settings"])
    hmm = GaussianHMM.from_json(spec["hmm"])
    probe: Optional[List[Dict[str, Any]]] = [] if spec.get("probe") else None
    center = np.asarray(spec["board_center"], dtype=float)
    robot, rec, wall = run_trial(
        spec["kind"],
        hmm,
        np.asarray(spec["q_home"], dtype=float),
        float(spec["duration"]),
        center,
        cfg,
        int(spec["random_state"]),
        int(spec["n_frames"]),
        np.asarray(spec["profile"], dtype=float),
        probe=probe,
    )
    tip, force = tip_positions(robot, rec), board_force(rec)
    m = path_metrics(spec["motion"], tip, force, np.asarray(spec["train_center"], dtype=float))
    m["max_joint_speed"] = float(np.abs(rec.v).max())
    m["ten_hz_amplitude"] = ten_hz_amplitude(force)
    contact = force > 0.5
    rel = tip[contact] - center
    out = {
        "metrics": m,
        "force": force,
        "tip": tip,
        "t": rec.t[::TRACE_STEP].copy(),
        "q": rec.q[::TRACE_STEP].copy(),
        "tau": rec.tau[::TRACE_STEP].copy(),
        "path": np.stack([rel @ U_AXIS, rel @ W_AXIS], axis=1),
        "wall": wall,
    }
    if probe is not None:
        out["probe"] = {k: np.array([r[k] for r in probe], dtype=float) for k in (probe[0] if probe else {})}
    return out


def ten_hz_amplitude(force: np.ndarray) -> float:
    """The force's component at the filter rate 1 / DT over the 2 s after the first STEADY_AFTER s of contact.

    Parameters
    ----------
    force : ndarray, shape (T,)
        N at CONTROL_RATE.

    Returns
    -------
    float
        N (NaN without contact or with fewer than 0.2 s of it).
    """
    if not (force > 0.5).any():
        return float("nan")
    i0 = int(np.argmax(force > 0.5))
    seg = force[i0 + int(STEADY_AFTER * CONTROL_RATE) : i0 + int((STEADY_AFTER + 2.0) * CONTROL_RATE)]
    if len(seg) <= 200:
        return float("nan")
    spec = np.abs(np.fft.rfft(seg - seg.mean())) * 2 / len(seg)
    return float(spec[np.argmin(np.abs(np.fft.rfftfreq(len(seg), 1 / CONTROL_RATE) - 1 / DT))])


def trial_spec(
    kind: str,
    motion: str,
    hmm,
    profile: np.ndarray,
    q_home: np.ndarray,
    duration: float,
    board_center: np.ndarray,
    train_center: np.ndarray,
    cfg: Settings,
    random_state: int,
    n_frames: int,
    probe: bool = False,
) -> Dict[str, Any]:
    """The plain-data input of :func:`trial_cell` (the model as its JSON text, the settings as a dict)."""
    import dataclasses

    return {
        "kind": kind,
        "motion": motion,
        "hmm": hmm if isinstance(hmm, str) else hmm.to_json(),
        "profile": np.asarray(profile, dtype=float),
        "q_home": np.asarray(q_home, dtype=float),
        "duration": float(duration),
        "board_center": np.asarray(board_center, dtype=float),
        "train_center": np.asarray(train_center, dtype=float),
        "settings": dataclasses.asdict(cfg),
        "random_state": int(random_state),
        "n_frames": int(n_frames),
        "probe": bool(probe),
    }


# ---------------------------------------------------------------------------------------------------------------
# figures
# ---------------------------------------------------------------------------------------------------------------


def plot_paths(out: Path, results, centers, tag: str = "moved") -> str:
    """Fig. 11 of seed 001: each trial's pen path on the board plane and from the side, per motion.

    Parameters
    ----------
    out : Path
        Folder; writes fig11_paths_<tag>.png.
    results : dict
        {motion: {kind: trials}} of one board.
    centers : dict of str to ndarray
        "train" and "moved" board centres (3, m).
    tag : str, default "moved"
        File name tag.

    Returns
    -------
    str
        The PNG's path.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    motions = list(results)
    fig, axes = plt.subplots(2, len(motions), figsize=(3.2 * len(motions), 6.2), squeeze=False)
    for j, m in enumerate(motions):
        for kind, trials in results[m].items():
            color, ls = KIND_STYLE[kind]
            for k, tr in enumerate(trials):
                tip = tr["tip"]
                rel = tip - centers["train"]
                lab = KIND_NAMES[kind] if k == 0 else None
                axes[0, j].plot(
                    rel @ U_AXIS * 100, rel @ W_AXIS * 100, color=color, ls=ls, lw=0.8, alpha=0.8, label=lab
                )
                axes[1, j].plot(tip[:, 0] * 100, tip[:, 2] * 100, color=color, ls=ls, lw=0.8, alpha=0.8, label=lab)
        ref = shape_points(m, np.linspace(0, 1, 200))
        axes[0, j].plot(ref[:, 0] * 100, ref[:, 1] * 100, "k--", lw=1, label="intended")
        axes[0, j].set_title(f"{m}: pen tip on the board plane")
        axes[0, j].set_xlabel("u (world y), cm")
        axes[0, j].set_ylabel("w (world z), cm")
        axes[0, j].set_aspect("equal", "datalim")
        for name, c, ls in (("training board", centers["train"], ":"), ("trial board", centers["moved"], "-")):
            axes[1, j].axvline(c[0] * 100, color="gray", ls=ls, lw=1, label=name)
        axes[1, j].set_title("side view")
        axes[1, j].set_xlabel("x (towards the board), cm")
        axes[1, j].set_ylabel("z, cm")
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].legend(fontsize=7)
    fig.tight_layout()
    p = out / f"fig11_paths_{tag}.png"
    fig.savefig(p, dpi=150)
    plt.close(fig)
    return str(p)


def plot_profiles(out: Path, motion: str, demos, trials, which: str, label: str = "proposed (moved board)") -> str:
    """Figs. 12 and 13 of seed 001: the joint angles or torques of the demonstrations and the trials over time.

    Parameters
    ----------
    out : Path
        Folder; writes fig12_<motion>_angles.png or fig13_<motion>_torques.png.
    motion : str
        The motion, for the title and file name.
    demos : list of (DemoPlan, hmmotion.sim.Recording)
        The training demonstrations.
    trials : list of dict
        Trials (:func:`trial_cell` results: "t", "q", "tau").
    which : {"angles", "torques"}
    label : str
        The trials' legend entry.

    Returns
    -------
    str
        The PNG's path.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(7, 1, figsize=(7, 11), sharex=True)
    col = "q" if which == "angles" else "tau"
    for k, (_, rec) in enumerate(demos):
        for i in range(7):
            axes[i].plot(rec.t, getattr(rec, col)[:, i], color="gray", lw=0.8, label="training" if (k == 0) else None)
    for k, tr in enumerate(trials):
        for i in range(7):
            axes[i].plot(tr["t"], tr[col][:, i], color="tab:blue", lw=0.8, label=label if k == 0 else None)
    unit = "rad" if which == "angles" else "N m"
    sym = "theta" if which == "angles" else "tau"
    for i in range(7):
        axes[i].set_ylabel(f"{sym}{i + 1} ({unit})", fontsize=8)
    axes[0].legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(f"{motion}: joint {which}, training vs generated")
    fig.tight_layout()
    p = out / f"fig{12 if which == 'angles' else 13}_{motion}_{which}.png"
    fig.savefig(p, dpi=150)
    plt.close(fig)
    return str(p)


def plot_force(out: Path, results, tag: str = "moved") -> str:
    """The pen's normal force over time of every trial, per motion, with the 10 +- 1 N band.

    Parameters
    ----------
    out : Path
        Folder; writes force_<tag>.png.
    results : dict
        {motion: {kind: trials}} of one board.
    tag : str, default "moved"
        File name tag.

    Returns
    -------
    str
        The PNG's path.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    motions = list(results)
    fig, axes = plt.subplots(len(motions), 1, figsize=(7, 2.2 * len(motions)), sharex=True, squeeze=False)
    for j, m in enumerate(motions):
        ax = axes[j, 0]
        for kind, trials in results[m].items():
            color, ls = KIND_STYLE[kind]
            for k, tr in enumerate(trials):
                ax.plot(
                    np.arange(len(tr["force"])) / CONTROL_RATE,
                    tr["force"],
                    color=color,
                    ls=ls,
                    lw=0.6,
                    alpha=0.8,
                    label=KIND_NAMES[kind] if k == 0 else None,
                )
        ax.axhspan(F_DES - 1, F_DES + 1, color="green", alpha=0.15, label="10 +- 1 N")
        ax.set_ylabel(f"{m}\nforce (N)", fontsize=8)
        ax.set_ylim(-1, 36)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].set_title(f"pen force on the board ({tag})")
    fig.tight_layout()
    p = out / f"force_{tag}.png"
    fig.savefig(p, dpi=150)
    plt.close(fig)
    return str(p)


def plot_impact(out: Path, results) -> str:
    """The first second of contact on the boards moved along their normal: force against the time since the first
    contact, every trial, per motion (rows) and board (columns), with the 15 N bound and the 10 +- 1 N band.

    Parameters
    ----------
    out : Path
        Folder; writes force_first_contact.png.
    results : dict
        {board: {motion: {kind: trials}}} of the normal-offset boards.

    Returns
    -------
    str
        The PNG's path.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    boards = list(results)
    motions = list(results[boards[0]])
    fig, axes = plt.subplots(
        len(motions),
        len(boards),
        figsize=(2.6 * len(boards), 2.0 * len(motions) + 0.8),
        sharex=True,
        sharey=True,
        squeeze=False,
    )
    for j, board in enumerate(boards):
        for i, m in enumerate(motions):
            ax = axes[i, j]
            for kind, trials in results[board][m].items():
                color, ls = KIND_STYLE[kind]
                for k, tr in enumerate(trials):
                    f = tr["force"]
                    c = f > 0.5
                    if not c.any():
                        continue
                    i0 = int(np.argmax(c))
                    seg = f[i0 : i0 + int(CONTROL_RATE)]
                    lab = KIND_NAMES[kind] if (k == 0 and i == 0 and j == 0) else None
                    ax.plot(np.arange(len(seg)) / CONTROL_RATE, seg, color=color, ls=ls, lw=0.7, alpha=0.8, label=lab)
            ax.axhspan(F_DES - 1, F_DES + 1, color="green", alpha=0.15)
            ax.axhline(IMPACT_BOUND, color="k", ls="--", lw=0.8)
            ax.set_ylim(-1, 36)
            if i == 0:
                ax.set_title(board, fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{m}\nforce (N)", fontsize=8)
            if i == len(motions) - 1:
                ax.set_xlabel("time since first contact (s)", fontsize=8)
    fig.suptitle("first contact on boards moved along the normal (dashed: the 15 N bound)", fontsize=10)
    # the legend below the axes, in a band sized for its rows (one entry per row: the kinds' names are long), and
    # the saved area grown to whatever it covers, so that it is never cut off
    n_labels = len(axes[0, 0].get_legend_handles_labels()[1])
    height = fig.get_size_inches()[1]
    fig.legend(loc="lower center", ncol=1, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, min(0.4, (0.16 * n_labels + 0.15) / height), 1, 0.97))
    p = out / "force_first_contact.png"
    fig.savefig(p, dpi=150, bbox_inches="tight")
    plt.close(fig)
    return str(p)


# ---------------------------------------------------------------------------------------------------------------


def _load_trained(out: Path, motion: str):
    """A full run's trained model of ``motion``: (hmm, wrench profile, home joints, contact stiffness or None)."""
    hmm = GaussianHMM.load(out / f"hmm_{motion}.json")
    c = json.loads((out / f"controller_{motion}.json").read_text())
    k = c.get("impact_aware", {}).get("contact_stiffness")
    return hmm, np.array(c["wrench_profile"]), np.array(c["q_home"]), k


def offset_sweep(out: Path, motion: str, offsets: Sequence[float], random_state: int) -> str:
    """Run the trained model of ``motion`` on boards moved along their normal; one trial per controller kind.

    Parameters
    ----------
    out : Path
        The folder of a full run (hmm_<motion>.json, controller_<motion>.json); writes
        normal_offsets_<motion>.md there.
    motion : str
        One of MOTIONS.
    offsets : sequence of float
        m along the normal, positive away from the robot.
    random_state : int
        The trials' random state.

    Returns
    -------
    str
        The markdown table.
    """
    hmm, profile, q_home, k = _load_trained(out, motion)
    cfg = Settings(contact_stiffness=k)
    if cfg.contact_stiffness is None:
        cfg.kinds = tuple(k for k in cfg.kinds if not k.endswith("+gentle"))
    center = np.array([BOARD_X, 0.0, TIP_START[2]])
    lines = [
        "| normal offset (cm) | controller | contact (s) | force mean (N) | force std (N) | within 1 N of 10 N |",
        "|---:|---|---:|---:|---:|---:|",
    ]
    for off in offsets:
        for kind in cfg.kinds:
            robot, rec, _ = run_trial(
                kind, hmm, q_home, 11.0, center + off * (-NORMAL), cfg, random_state, 110, profile
            )
            m = path_metrics(motion, tip_positions(robot, rec), board_force(rec), center)
            fm = "n/a" if not np.isfinite(m["force_mean"]) else f"{m['force_mean']:.2f}"
            fs = "n/a" if not np.isfinite(m["force_std"]) else f"{m['force_std']:.2f}"
            lines.append(
                f"| {off * 100:+.1f} | {kind} | {m['contact_time']:.2f} | {fm} | {fs} | {100 * m['within_1N']:.0f}% |"
            )
    table = "\n".join(lines)
    (out / f"normal_offsets_{motion}.md").write_text(
        f"# {motion}: boards moved along their normal\n\n`python -m hmmotion.experiments.smc_drawing --out {out} "
        f"--offsets {' '.join(str(o) for o in offsets)} --seed {random_state}` (the models of the full run; one trial "
        f"of each controller per offset; positive = away from the robot)\n\n{table}\n"
    )
    return table


def ripple_study(out: Path, motion: str, offsets: Sequence[float], random_state: int) -> str:
    """The references held or ramped between filter steps (issue 21's 10 Hz ripple), on boards moved along the
    normal: one trial each of the selection and the "+gentle" controller, each with ``ramp_references`` off and on.

    Parameters
    ----------
    out : Path
        The folder of a full run (hmm_<motion>.json, controller_<motion>.json); writes ripple_<motion>.md there.
    motion : str
        One of MOTIONS.
    offsets : sequence of float
        m along the normal, positive away from the robot.
    random_state : int
        The trials' random state.

    Returns
    -------
    str
        The markdown table: steady-contact force std, the force's 10 Hz amplitude over the 2 s after the first
        0.5 s of contact, within 1 N, shape drawn, and the largest joint speed (the ramp's instability shows there).
    """
    hmm, profile, q_home, k = _load_trained(out, motion)
    center = np.array([BOARD_X, 0.0, TIP_START[2]])
    lines = [
        "| normal offset (cm) | controller | references | steady std (N) | 10 Hz amplitude (N) | within 1 N | "
        "shape drawn | max joint speed (rad/s) |",
        "|---:|---|---|---:|---:|---:|---:|---:|",
    ]
    kinds = ("proposed+selection", "proposed+gentle") if k is not None else ("proposed+selection",)
    for off in offsets:
        for kind in kinds:
            for ramp in (False, True):
                cfg = Settings(contact_stiffness=k, ramp_references=ramp)
                robot, rec, _ = run_trial(
                    kind, hmm, q_home, 11.0, center + off * (-NORMAL), cfg, random_state, 110, profile
                )
                f = board_force(rec)
                m = path_metrics(motion, tip_positions(robot, rec), f, center)
                amp = float("nan")
                if (f > 0.5).any():
                    i0 = int(np.argmax(f > 0.5))
                    seg = f[i0 + int(STEADY_AFTER * CONTROL_RATE) : i0 + int((STEADY_AFTER + 2.0) * CONTROL_RATE)]
                    if len(seg) > 200:
                        spec = np.abs(np.fft.rfft(seg - seg.mean())) * 2 / len(seg)
                        amp = float(spec[np.argmin(np.abs(np.fft.rfftfreq(len(seg), 1 / CONTROL_RATE) - 1 / DT))])
                lines.append(
                    f"| {off * 100:+.1f} | {KIND_NAMES[kind]} | {'ramped' if ramp else 'held'} | "
                    f"{m['steady_std']:.3f} | {amp:.3f} | {100 * m['within_1N']:.0f}% | {100 * m['coverage']:.0f}% | "
                    f"{np.abs(rec.v).max():.2f} |"
                )
    table = "\n".join(lines)
    (out / f"ripple_{motion}.md").write_text(
        f"# {motion}: references held or ramped between filter steps\n\n`python -m hmmotion.experiments.smc_drawing "
        f"--out {out} --ripple {' '.join(str(o) for o in offsets)} --seed {random_state}` (the models of the full "
        f"run; one trial per row)\n\n{table}\n"
    )
    return table


#: issue 21's targets per cell of "proposed+gentle" (worst trial): (metric, how the worst is taken, bound, sense)
TARGETS = (
    ("impact_peak", "max", IMPACT_BOUND, "<="),
    ("within_1N", "min", 0.90, ">="),
    ("coverage", "min", 0.98, ">="),
    ("steady_std", "max", 0.5, "<="),
)


def targets_table(summary: Dict[str, Any]) -> str:
    """Issue 21's targets, cell by cell: the worst "proposed+gentle" trial of every (motion, board) against each
    target, beside the other controllers' worst first-contact peaks.

    Parameters
    ----------
    summary : dict
        A full run's summary ("<motion>/<kind>/<board>" -> {"metrics": [per trial]}, as written to summary.json).

    Returns
    -------
    str
        Markdown: one row per (motion, board) and a last line counting the cells that meet each target.
    """
    cells: Dict[Tuple[str, str], Dict[str, list]] = {}
    for key, val in summary.items():
        if not isinstance(val, dict) or "metrics" not in val or key.count("/") != 2:
            continue
        motion, kind, board = key.split("/")
        if kind != "demos":
            cells.setdefault((motion, board), {})[kind] = val["metrics"]
    others = [k for k in KIND_STYLE if k != "proposed+gentle"]
    present = [k for k in others if any(k in c for c in cells.values())]
    head = ["motion", "board"] + [f"{k}: peak (N) max" for k in present]
    head += [
        "+gentle: trials",
        "peak (N) max",
        "above 15 N (ms) max",
        "within 1 N min",
        "shape drawn min",
        "steady std (N) max",
        "re-contacts max",
    ]
    lines = ["| " + " | ".join(head) + " |", "|---|---|" + "---:|" * (len(head) - 2)]
    met = {t[0]: 0 for t in TARGETS}
    n = 0

    def worst(ms, key, how):
        v = np.array([m.get(key, np.nan) for m in ms], dtype=float)
        if not np.isfinite(v).any():
            return float("nan")
        return float(np.nanmax(v) if how == "max" else np.nanmin(v))

    for (motion, board), kinds in cells.items():
        row = [motion, board]
        for k in present:
            peak = worst(kinds[k], "impact_peak", "max") if k in kinds else None
            row.append("" if peak is None else ("no contact" if not np.isfinite(peak) else f"{peak:.1f}"))
        g = kinds.get("proposed+gentle")
        if g is None:
            continue
        n += 1
        for key, how, bound, sense in TARGETS:
            w = worst(g, key, how)
            if np.isfinite(w) and (w <= bound if sense == "<=" else w >= bound):
                met[key] += 1
        row += [
            str(len(g)),
            f"{worst(g, 'impact_peak', 'max'):.1f}",
            f"{1000 * worst(g, 'time_above', 'max'):.0f}",
            f"{100 * worst(g, 'within_1N', 'min'):.0f}%",
            f"{100 * worst(g, 'coverage', 'min'):.0f}%",
            f"{worst(g, 'steady_std', 'max'):.2f}",
            f"{worst(g, 'recontacts', 'max'):.0f}",
        ]
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    lines.append(
        f"Cells of proposed+gentle meeting each target (worst trial), of {n}: "
        + ", ".join(f"{key} {sense} {bound:g}: {met[key]}" for key, _, bound, sense in TARGETS)
    )
    return "\n".join(lines)


#: diagnose(): the "+gentle" variants compared (name, correction_iterations, depth_gravity)
DIAGNOSE_VARIANTS = (
    ("linear correction, training-depth gravity (before)", 0, False),
    ("exact correction", 2, False),
    ("exact correction + depth-corrected gravity (now)", 2, True),
)


def diagnose(out: Path, motion: str, offset: float, random_state: int, scheduler=None) -> str:
    """Issue 21's diagnosis on one board: the "+gentle" controller with the linear depth correction and the
    reference torque's training-depth gravity (as before), with the exact correction, and with both fixes, one
    trial each (the same random state), and the first variant's internals logged around its first re-contact.

    Parameters
    ----------
    out : Path
        The folder of a full run; writes diagnose_<motion>.md there.
    motion : str
        One of MOTIONS.
    offset : float
        m along the normal, positive away from the robot.
    random_state : int
        The entropy the trial's random state is derived from.
    scheduler : optional
        Where the trials run (:func:`hmmotion.parallel.get_executor`).

    Returns
    -------
    str
        The markdown: one metrics row per variant, then the trace (every 10 ms from 0.15 s before the first
        re-contact, or from 0.35 s after the first contact without one): normal force, the pen's normal speed, the
        filter's contact-phase estimate, sigma, the press weight, the normal damping, the contact observer, the
        elbow angle and the largest joint speed.
    """
    import dataclasses

    from hmmotion.parallel import Cell, derived_seed, run_grid

    hmm, profile, q_home, k = _load_trained(out, motion)
    center = np.array([BOARD_X, 0.0, TIP_START[2]])
    seed = derived_seed(random_state, (motion, normal_board(offset), "diagnose"))
    cells = []
    for name, iterations, gravity in DIAGNOSE_VARIANTS:
        cfg = Settings(contact_stiffness=k, correction_iterations=iterations, depth_gravity=gravity)
        spec = trial_spec(
            "proposed+gentle",
            motion,
            hmm,
            profile,
            q_home,
            12.0,
            center + offset * (-NORMAL),
            center,
            cfg,
            seed,
            120,
            probe=True,
        )
        cells.append(Cell((name,), trial_cell, (spec,)))
    outs = run_grid(cells, scheduler, desc="diagnose")
    lines = [
        "| variant | within 1 N | peak first 0.3 s (N) | steady std (N) | re-contacts | shape drawn | "
        "path dev mean (mm) | max joint speed (rad/s) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for (name, _, _), o in zip(DIAGNOSE_VARIANTS, outs):
        m = o["metrics"]
        lines.append(
            f"| {name} | {100 * m['within_1N']:.0f}% | {m['impact_peak']:.1f} | {m['steady_std']:.2f} | "
            f"{m['recontacts']:.0f} | {100 * m['coverage']:.0f}% | {1000 * m['path_dev_mean']:.1f} | "
            f"{m['max_joint_speed']:.2f} |"
        )
    o = outs[0]
    f, tip, pr = o["force"], o["tip"], o["probe"]
    contact = f > 0.5
    i0 = int(np.argmax(contact)) if contact.any() else 0
    onsets = np.flatnonzero(np.diff(contact.astype(np.int8)) == 1) + 1
    onsets = onsets[onsets > i0]  # the re-contacts
    start = int(onsets[0]) - 150 if len(onsets) else i0 + 350
    vn = np.gradient(tip @ NORMAL) * CONTROL_RATE
    trace = [
        "| t (s) | force (N) | normal speed (mm/s, + away) | phase | sigma | press | b (N s/m) | observer (N) | "
        "elbow q4 (rad) | max joint speed (rad/s) |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for i in range(max(0, start), min(len(f), start + 300), 10):
        j = min(i // TRACE_STEP, len(o["q"]) - 1)
        speed = np.abs(np.diff(o["q"][max(0, j - 1) : j + 1], axis=0)).max() * CONTROL_RATE / TRACE_STEP if j else 0.0
        trace.append(
            f"| {i / CONTROL_RATE:.3f} | {f[i]:.2f} | {1000 * vn[i]:.1f} | {pr['phase'][i]:.3f} | "
            f"{pr['sigma'][i]:.2f} | {pr['press_weight'][i]:.2f} | {pr['normal_damping'][i]:.0f} | "
            f"{pr['contact_estimate'][i]:.1f} | {o['q'][j, 3]:.3f} | {speed:.2f} |"
        )
    text = (
        f"# {motion}, board {offset * 100:+.1f} cm along the normal: the +gentle controller's re-contacts and "
        f"missing shape\n\n`python -m hmmotion.experiments.smc_drawing --out {out} --diagnose {motion} {offset:g} "
        f"--seed {random_state}` (the models of the full run; one trial per variant, the same random state; "
        f"settings {dataclasses.asdict(Settings(contact_stiffness=k))['damping_ratio']} damping ratio)\n\n"
        + "\n".join(lines)
        + f"\n\nThe first variant around its first re-contact (first contact at {i0 / CONTROL_RATE:.3f} s; re-contacts "
        f"start at {', '.join(f'{x / CONTROL_RATE:.3f}' for x in onsets[:6])} s):\n\n" + "\n".join(trace) + "\n"
    )
    (out / f"diagnose_{motion}.md").write_text(text)
    return text


#: the zeta sweep's choice: the smallest damping ratio whose worst first-contact peak is within this fraction of
#: IMPACT_BOUND (a margin for the trials the sweep did not run)
ZETA_MARGIN = 0.9


def zeta_sweep(
    out: Path,
    motions: Sequence[str],
    zetas: Sequence[float],
    offsets: Sequence[float],
    random_state: int,
    scheduler=None,
    n_trials: int = 1,
) -> Tuple[str, Optional[float]]:
    """Choose the impact-aware approach's damping ratio: "proposed+gentle" trials of the trained models on boards
    moved along the normal, for every damping ratio.

    The chosen ratio is the smallest (the fastest approach, F / (2 zeta sqrt(k Lambda_n))) whose worst
    first-contact peak over every motion, board and trial is at most ZETA_MARGIN * IMPACT_BOUND.

    Parameters
    ----------
    out : Path
        The folder of a full run (hmm_<motion>.json, controller_<motion>.json with the measured contact
        stiffness); writes zeta_sweep.md there.
    motions : sequence of str
        From MOTIONS.
    zetas : sequence of float
        Damping ratios, > 0.
    offsets : sequence of float
        m along the normal, positive away from the robot.
    random_state : int
        The entropy the trials' random states are derived from (with their coordinates).
    scheduler : optional
        Where the trials run (:func:`hmmotion.parallel.get_executor`).
    n_trials : int, default 1
        Trials per (zeta, motion, board).

    Returns
    -------
    table : str
        Markdown: per zeta, the worst and mean first-contact peak, time above 15 N, within 1 N, shape drawn and the
        mean time to first contact over the motions and boards.
    chosen : float or None
        The chosen damping ratio (None if none qualifies).

    Raises
    ------
    ValueError
        Naming ``out`` if its controller files hold no contact stiffness.
    """
    from hmmotion.parallel import run_grid

    center = np.array([BOARD_X, 0.0, TIP_START[2]])
    cells, per = [], []
    for motion in motions:
        hmm, profile, q_home, k = _load_trained(out, motion)
        if k is None:
            raise ValueError(f"out: {out}/controller_{motion}.json has no measured contact stiffness")
        demo_duration = 12.0
        for zeta in zetas:
            cfg = Settings(contact_stiffness=k, damping_ratio=float(zeta))
            for off in offsets:
                board = normal_board(off)
                spec = trial_spec(
                    "proposed+gentle",
                    motion,
                    hmm,
                    profile,
                    q_home,
                    demo_duration,
                    center + off * (-NORMAL),
                    center,
                    cfg,
                    0,
                    110,
                )
                for c in _trial_cells(motion, "proposed+gentle", board, spec, n_trials, random_state):
                    cells.append(type(c)((f"zeta {zeta:g}",) + c.coords, c.fn, c.args))
                    per.append((float(zeta), motion, off))
    outs = run_grid(cells, scheduler, desc="zeta sweep", progress=True)
    lines = [
        "| zeta | motions x boards x trials | peak first 0.3 s (N) worst / mean | above 15 N (ms) worst | "
        "within 1 N worst / mean | shape drawn worst / mean | first contact (s) mean / worst |",
        "|---:|---:|---:|---:|---:|---:|---:|",
    ]
    chosen = None
    for zeta in zetas:
        ms = [o["metrics"] for o, (z, _, _) in zip(outs, per) if z == float(zeta)]
        peak = np.array([m["impact_peak"] for m in ms], dtype=float)
        worst = float(np.nanmax(peak)) if np.isfinite(peak).any() and np.isfinite(peak).all() else float("inf")
        within = np.array([m["within_1N"] for m in ms])
        cover = np.array([m["coverage"] for m in ms])
        first = np.array([m["first_contact"] for m in ms], dtype=float)
        lines.append(
            f"| {zeta:g} | {len(ms)} | {worst:.1f} / {np.nanmean(peak):.1f} | "
            f"{1000 * max(m['time_above'] for m in ms):.0f} | {100 * within.min():.0f}% / {100 * within.mean():.0f}% | "
            f"{100 * cover.min():.0f}% / {100 * cover.mean():.0f}% | {np.nanmean(first):.2f} / {np.nanmax(first):.2f} |"
        )
        if chosen is None and worst <= ZETA_MARGIN * IMPACT_BOUND:
            chosen = float(zeta)
    table = "\n".join(lines)
    pick = (
        f"chosen: zeta = {chosen:g}, the smallest whose worst peak is <= {ZETA_MARGIN:g} x {IMPACT_BOUND:g} N"
        if chosen is not None
        else f"no zeta has its worst peak <= {ZETA_MARGIN:g} x {IMPACT_BOUND:g} N"
    )
    (out / "zeta_sweep.md").write_text(
        f"# The impact-aware approach's damping ratio\n\n`python -m hmmotion.experiments.smc_drawing --out {out} "
        f"--zeta-sweep {' '.join(f'{z:g}' for z in zetas)} --normal-offsets {' '.join(f'{o:g}' for o in offsets)} "
        f"--motions {' '.join(motions)} --trials {n_trials} --seed {random_state}` (the models of the full run; "
        f"proposed+gentle, {n_trials} trial(s) per motion and board, boards moved along the normal by "
        f"{[round(100 * o, 1) for o in offsets]} cm)\n\n{table}\n\n{pick}\n"
    )
    return table, chosen


def q_home_pose(robot) -> np.ndarray:
    """The start pose: the pen tip at TIP_START pointing at the board (:func:`ik`).

    Parameters
    ----------
    robot : hmmotion.robots.Robot

    Returns
    -------
    ndarray, shape (7,)
    """
    return ik(robot, TIP_START, rot_tool_forward(), np.array([0.0, 0.3, 0.0, -1.8, 0.0, 3.0, 0.785]))


def _parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    """The command line of :func:`main`."""
    ap = argparse.ArgumentParser(
        prog="python -m hmmotion.experiments.smc_drawing", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument("--out", default="results/smc_drawing")
    ap.add_argument("--seed", type=int, default=0, help="random_state of the demonstrations, models and trials")
    ap.add_argument("--quick", action="store_true", help="one motion, 2 demos, 1+1 trials, fewer states and particles")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--particles", type=int, default=None)
    ap.add_argument("--motions", nargs="*", default=None)
    ap.add_argument(
        "--offsets",
        nargs="*",
        type=float,
        default=None,
        help="only run the first motion's trained model (from --out) on boards moved by these normal offsets (m)",
    )
    ap.add_argument("--kinds", nargs="*", default=None, help="controllers on the moved board (Settings.kinds)")
    ap.add_argument(
        "--normal-offsets",
        nargs="*",
        type=float,
        default=None,
        help="boards moved only along the normal by these offsets (m; Settings.normal_offsets)",
    )
    ap.add_argument(
        "--normal-kinds", nargs="*", default=None, help="controllers on those boards (Settings.normal_kinds)"
    )
    ap.add_argument(
        "--scheduler",
        default=None,
        help="where the trials run: serial (default), processes[:N] or a Dask scheduler address (hmmotion.parallel)",
    )
    ap.add_argument("--trials", type=int, default=None, help="trials per cell (Settings.n_trials)")
    ap.add_argument(
        "--reference-trials",
        type=int,
        default=None,
        help="trials per cell of the kinds other than proposed+gentle (Settings.n_trials_reference)",
    )
    ap.add_argument(
        "--damping-ratio", type=float, default=None, help="the impact-aware approach's zeta (Settings.damping_ratio)"
    )
    ap.add_argument(
        "--zeta-sweep",
        nargs="*",
        type=float,
        default=None,
        help="only sweep the impact-aware approach's damping ratio over these values (zeta_sweep) with the trained "
        "models of --out on boards moved along the normal by --normal-offsets",
    )
    ap.add_argument(
        "--targets",
        action="store_true",
        help="only write OUT/targets.md: issue 21's targets per cell, from OUT/summary.json (targets_table)",
    )
    ap.add_argument(
        "--diagnose",
        nargs=2,
        default=None,
        metavar=("MOTION", "OFFSET"),
        help="only compare the +gentle controller with and without the exact depth correction and the "
        "depth-corrected gravity on one board (diagnose), with the trained model of --out",
    )
    ap.add_argument(
        "--ripple",
        nargs="*",
        type=float,
        default=None,
        help="only compare held and ramped references (ripple_study) on the first motion's trained model (from "
        "--out) on boards moved by these normal offsets (m)",
    )
    return ap.parse_args(argv)


def _settings(args: argparse.Namespace) -> Settings:
    """The experiment's Settings from the command line (``--quick``: the small version)."""
    cfg = Settings(n_threads=args.threads)
    if args.quick:
        cfg = Settings(
            n_demos=2,
            n_trials=1,
            n_states=20,
            n_particles=200,
            motions=("horizontal",),
            mc_sequences=5,
            n_threads=args.threads,
            boards=("moved",),
            normal_offsets=(0.10,),
            normal_kinds=("proposed+gentle",),
        )
    if args.particles:
        cfg.n_particles = args.particles
    if args.motions:
        cfg.motions = tuple(args.motions)
    if args.kinds is not None:
        cfg.kinds = tuple(args.kinds)
    if args.normal_offsets is not None:
        cfg.normal_offsets = tuple(args.normal_offsets)
    if args.normal_kinds is not None:
        cfg.normal_kinds = tuple(args.normal_kinds)
    if args.trials is not None:
        cfg.n_trials = args.trials
    if args.reference_trials is not None:
        cfg.n_trials_reference = args.reference_trials
    if args.damping_ratio is not None:
        cfg.damping_ratio = args.damping_ratio
    return cfg


def _trials_per_kind(cfg: Settings, args: argparse.Namespace):
    """Trials per cell of a controller kind: cfg.n_trials for the target "proposed+gentle", else
    cfg.n_trials_reference (default cfg.n_trials)."""
    ref = cfg.n_trials if cfg.n_trials_reference is None else cfg.n_trials_reference
    return lambda kind: cfg.n_trials if kind == "proposed+gentle" else ref


def _board_centres(cfg: Settings) -> Tuple[np.ndarray, Dict[str, np.ndarray]]:
    """The training board's centre and the centre of each trial board ("moved", "in-plane only")."""
    train_center = np.array([BOARD_X, 0.0, TIP_START[2]])
    moved_center = (
        train_center
        + cfg.board_shift_normal * (-NORMAL)
        + cfg.board_shift_plane[0] * U_AXIS
        + cfg.board_shift_plane[1] * W_AXIS
    )
    plane_center = train_center + cfg.board_shift_plane[0] * U_AXIS + cfg.board_shift_plane[1] * W_AXIS
    centres = {"moved": moved_center, "in-plane only": plane_center}
    for off in cfg.normal_offsets:  # issue 21's grid: moved along the normal only
        centres[normal_board(off)] = train_center + off * (-NORMAL)
    return train_center, centres


def normal_board(offset: float) -> str:
    """The name of the board moved ``offset`` m along its normal (away from the robot) and not in its plane."""
    return f"normal {offset * 100:+.1f} cm"


def _train_motion(
    motion: str,
    cfg: Settings,
    rng: np.random.Generator,
    random_state: int,
    q_home: np.ndarray,
    out: Path,
    moved_center: np.ndarray,
    bar,
):
    """Stages 1-2 for one motion, data and training: record the demonstrations, fit the HMM, derive the force
    profile, and write hmm_<motion>.json and controller_<motion>.json (what the standalone C++ demo
    cpp/demos/particle_control.cpp needs besides the model). Returns (robot, demos, hmm, profile)."""
    robot, demos = record_demos(motion, cfg.n_demos, rng, q_home, bar)
    seqs = training_sequences(demos)
    hmm = train(seqs, cfg.n_states, random_state)
    hmm.save(out / f"hmm_{motion}.json")
    profile = force_profile(hmm, seqs, demos)
    (out / f"controller_{motion}.json").write_text(
        json.dumps(
            {
                "wrench_profile": profile.tolist(),
                "q_home": q_home.tolist(),
                "training_board_x": BOARD_X,
                "moved_board_x": float(moved_center[0]),
                "kp": list(cfg.kp),
                "kd": list(cfg.kd),
                "w_theta": cfg.w_theta,
                "torque_noise": cfg.torque_noise,
                "weighting": cfg.weighting,
                "normal_selection": {
                    "damping": cfg.normal_damping,
                    "switch_time": cfg.switch_time,
                    "release_time": cfg.release_time,
                },
                "pd_gravity": cfg.pd_gravity,
                "impact_aware": {
                    "contact_stiffness": cfg.contact_stiffness,
                    "damping_ratio": cfg.damping_ratio,
                    "release_force_time": cfg.release_force_time,
                    "correction_iterations": cfg.correction_iterations,
                    "depth_gravity": cfg.depth_gravity,
                },
            }
        )
    )
    return robot, demos, hmm, profile


def _trial_cells(
    motion: str,
    kind: str,
    board: str,
    spec: Dict[str, Any],
    n_trials: int,
    random_state: int,
) -> list:
    """Stage 3, evaluation, as grid cells: ``n_trials`` trials of one controller kind on one board, each a
    :func:`trial_cell` named (motion, board, kind, trial) whose random state is derived from those coordinates
    (:func:`hmmotion.parallel.derived_seed`), so where and in which order they run cannot change a result."""
    from hmmotion.parallel import Cell, derived_seed

    cells = []
    for k in range(n_trials):
        coords = (motion, board, kind, k)
        cells.append(
            Cell(coords, trial_cell, ({**spec, "kind": kind, "random_state": derived_seed(random_state, coords)},))
        )
    return cells


def _results_table(rows) -> Tuple[str, Dict]:
    """Stage 4, tables: the markdown table of every (motion, controller, board) row and the summary dict."""

    def agg(ms, key, scale=1.0, how=np.nanmean, fmt=".2f"):
        v = np.array([m.get(key, np.nan) for m in ms], dtype=float) * scale
        return f"{how(v):{fmt}}" if np.isfinite(v).any() else "n/a"

    header = (
        "motion",
        "controller",
        "board",
        "force mean (N)",
        "force std (N)",
        "within 1 N of 10 N",
        "first contact (s)",
        "path dev mean (mm)",
        "path dev p95 (mm)",
        "shape drawn",
        "repeatability (mm)",
        "contact (s)",
        "peak first 0.3 s (N) mean / max",
        "above 15 N (ms)",
        "steady std (N)",
        "re-contacts",
        "lift speed (mm/s)",
    )
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    summary = {}
    for motion, kind, board, ms, rep in rows:
        name = KIND_NAMES[kind]
        within = np.array([m.get("within_1N", 0.0) for m in ms])
        lines.append(
            "| "
            + " | ".join(
                [
                    motion,
                    name,
                    board,
                    agg(ms, "force_mean"),
                    agg(ms, "force_std"),
                    f"{100 * within.mean():.0f}%",
                    agg(ms, "first_contact"),
                    agg(ms, "path_dev_mean", 1000),
                    agg(ms, "path_dev_max", 1000),
                    f"{100 * np.mean([m.get('coverage', 0.0) for m in ms]):.0f}%",
                    "" if kind == "demos" else (f"{1000 * rep:.2f}" if np.isfinite(rep) else "n/a"),
                    agg(ms, "contact_time"),
                    f"{agg(ms, 'impact_peak', fmt='.1f')} / {agg(ms, 'impact_peak', how=np.nanmax, fmt='.1f')}",
                    agg(ms, "time_above", 1000, fmt=".0f"),
                    agg(ms, "steady_std"),
                    agg(ms, "recontacts", fmt=".1f"),
                    agg(ms, "lift_speed", 1000, fmt=".0f"),
                ]
            )
            + " |"
        )
        summary[f"{motion}/{kind}/{board}"] = {"metrics": ms, "repeatability_m": rep}
    return "\n".join(lines), summary


def _figures(
    out: Path,
    cfg: Settings,
    results: Dict,
    demo_recs: Dict,
    train_center: np.ndarray,
    board_centers: Dict[str, np.ndarray],
) -> List[str]:
    """Stage 5, figures: paths and force per board, the first motion's joint angles and torques; their paths."""
    figs = []
    for board in cfg.boards:
        tag = board.split()[0]
        figs.append(plot_paths(out, results[board], {"train": train_center, "moved": board_centers[board]}, tag))
        figs.append(plot_force(out, results[board], tag))
    m0 = cfg.motions[0]
    shown = "proposed+selection" if "proposed+selection" in cfg.kinds else "proposed"
    label = f"{KIND_NAMES[shown]} ({cfg.boards[0]} board)"
    figs.append(plot_profiles(out, m0, demo_recs[m0], results[cfg.boards[0]][m0][shown], "angles", label))
    figs.append(plot_profiles(out, m0, demo_recs[m0], results[cfg.boards[0]][m0][shown], "torques", label))
    return figs


def _settings_text(cfg: Settings, random_state: int, elapsed: float) -> str:
    """The paragraph under the table: every setting of the run and its wall time."""
    return (
        f"seed {random_state}; {cfg.n_demos} demos per motion; {cfg.n_trials} trials per cell of proposed+gentle, "
        f"{cfg.n_trials if cfg.n_trials_reference is None else cfg.n_trials_reference} of the other controllers "
        f"(each trial's random state derived from its (motion, board, controller, trial) coordinates); "
        f"{cfg.n_states}-state left-to-right full-covariance HMM over [angles, torques] at {DT * 1000:.0f} ms; "
        f"{cfg.n_particles} particles ({cfg.weighting} weights, torque model-error variance {cfg.torque_noise} N^2 m^2), "  # noqa: E501
        f"{cfg.n_threads} thread(s); board moved {cfg.board_shift_normal * 100:.0f} cm "
        f"away along its normal and ({cfg.board_shift_plane[0] * 100:.0f}, {cfg.board_shift_plane[1] * 100:.0f}) cm "
        f"in its plane; F_des = [-10, 0, 0, 0, 0, 0] in the board frame; seed 001 eq. 11 Kp={list(cfg.kp)}, "
        f"Kd={list(cfg.kd)}, W_theta={cfg.w_theta} I; seed 001 eq. 3 Kp={cfg.kp_acc}, Kd={cfg.kd_acc}; "
        f"extended seed 001 eq. 11: normal selection (damping {cfg.normal_damping} N s/m, "
        f"switch {cfg.switch_time} s, release {cfg.release_time} s) and PD gravity compensation {cfg.pd_gravity}; "
        f"trials {cfg.duration_factor}x the demonstrations' duration; "
        f'impact-aware approach and gentle release ("+gentle"): contact stiffness {cfg.contact_stiffness} N/m, '
        f"damping ratio {cfg.damping_ratio}, release force ramp {cfg.release_force_time} s; boards moved along the "
        f"normal only by {[round(100 * o, 1) for o in cfg.normal_offsets]} cm with {list(cfg.normal_kinds)}; "
        f"boards {list(cfg.boards)} with {list(cfg.kinds)}; "
        f"MuJoCo at 1 ms; {elapsed:.0f} s wall"
    )


PAPER = (
    "Paper (Takano et al. 2019, section 4): qualitative only. Figs. 9-11: the proposed controller draws on a "
    "board moved from its training place, moves to it in straight lines with high repeatability over 5 trials; "
    "Monte Carlo sampling without the equation of motion 'leads to wobbling'. No force numbers are given."
)


def main(argv: Optional[Sequence[str]] = None) -> Dict:
    """Run the experiment (or, with ``--offsets``, the normal-offset sweep of :func:`offset_sweep`).

    Parameters
    ----------
    argv : sequence of str, optional
        The command line (default ``sys.argv[1:]``); see ``--help``.

    Returns
    -------
    dict
        "table" (markdown, also printed and written to OUT/table.md), "summary" (also OUT/summary.json),
        "figures" (PNG paths), "elapsed" (s) and "results" ({board: {motion: {kind: trials}}}); with
        ``--offsets`` only "table".
    """
    args = _parse_args(argv)
    if args.targets:
        text = targets_table(json.loads((Path(args.out) / "summary.json").read_text()))
        (Path(args.out) / "targets.md").write_text(
            f"# Issue 21's targets, per cell\n\n`python -m hmmotion.experiments.smc_drawing --out {args.out} "
            f"--targets` (from the run's summary.json)\n\n{text}\n"
        )
        print(text)
        return {"table": text}
    if args.diagnose:
        text = diagnose(Path(args.out), args.diagnose[0], float(args.diagnose[1]), args.seed, args.scheduler)
        print(text)
        return {"table": text}
    if args.zeta_sweep:
        table, chosen = zeta_sweep(
            Path(args.out),
            args.motions or list(MOTIONS),
            args.zeta_sweep,
            args.normal_offsets if args.normal_offsets is not None else list(Settings().normal_offsets),
            args.seed,
            args.scheduler,
            args.trials or 1,
        )
        print(table)
        print(f"chosen zeta: {chosen}")
        return {"table": table, "zeta": chosen}
    if args.ripple:
        table = ripple_study(Path(args.out), (args.motions or ["horizontal"])[0], args.ripple, args.seed)
        print(table)
        return {"table": table}
    if args.offsets:
        table = offset_sweep(Path(args.out), (args.motions or ["horizontal"])[0], args.offsets, args.seed)
        print(table)
        return {"table": table}
    from tqdm import tqdm

    cfg = _settings(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    robot = robots.load("panda")
    q_home = q_home_pose(robot)
    train_center, board_centers = _board_centres(cfg)
    stiffness = None
    if cfg.contact_stiffness is None:
        # the approach-speed limit of the impact-aware approach from the contact stiffness measured in MuJoCo
        stiffness = (
            measure_contact_stiffness(q_home, forces=(10.0, 20.0), duration=3.0)
            if args.quick
            else measure_contact_stiffness(q_home)
        )
        cfg.contact_stiffness = stiffness["stiffness"]
        print(
            f"contact stiffness {stiffness['stiffness']:.0f} N/m, effective mass {stiffness['effective_mass']:.2f} "
            f"kg: critical damping {stiffness['critical_damping']:.0f} N s/m, approach speed "
            f"{1000 * stiffness['approach_speed']:.0f} mm/s"
        )
    grid = [(b, cfg.kinds) for b in cfg.boards] + [(normal_board(o), cfg.normal_kinds) for o in cfg.normal_offsets]
    trials_of = _trials_per_kind(cfg, args)

    results: Dict[str, Dict] = {}  # results[board][motion][kind]
    rows = []
    t_start = time.perf_counter()
    demo_recs = {}
    cells, demo_rows = [], {}
    with tqdm(total=len(cfg.motions) * cfg.n_demos, desc="smc_drawing demos", disable=None) as bar:
        for motion in cfg.motions:
            robot, demos, hmm, profile = _train_motion(
                motion, cfg, rng, args.seed, q_home, out, board_centers["moved"], bar
            )
            demo_recs[motion] = demos
            duration = round(cfg.duration_factor * float(np.mean([p.duration for p, _ in demos])) + 0.5, 1)
            n_frames = int(round(duration / DT))
            demo_rows[motion] = [
                path_metrics(motion, tip_positions(robot, rec), board_force(rec), train_center) for _, rec in demos
            ]
            for board, kinds in grid:
                spec = trial_spec(
                    "", motion, hmm, profile, q_home, duration, board_centers[board], train_center, cfg, 0, n_frames
                )
                for kind in kinds:
                    cells += _trial_cells(motion, kind, board, spec, trials_of(kind), args.seed)
    from hmmotion.parallel import run_grid

    outs = run_grid(cells, args.scheduler, desc="smc_drawing trials", progress=True)
    by_cell: Dict[Tuple[str, str, str], list] = {}
    for c, o in zip(cells, outs):
        by_cell.setdefault(tuple(c.coords[:3]), []).append(o)
    for motion in cfg.motions:
        rows.append((motion, "demos", "training", demo_rows[motion], float("nan")))
        for board, kinds in grid:
            res = results.setdefault(board, {}).setdefault(motion, {})
            for kind in kinds:
                trials = by_cell[(motion, board, kind)]
                res[kind] = trials
                rows.append(
                    (motion, kind, board, [t["metrics"] for t in trials], repeatability([t["path"] for t in trials]))
                )
    elapsed = time.perf_counter() - t_start

    table, summary = _results_table(rows)
    print()
    print(PAPER)
    print()
    print(table)
    figs = _figures(out, cfg, results, demo_recs, train_center, board_centers)
    if cfg.normal_offsets:
        figs.append(plot_impact(out, {normal_board(o): results[normal_board(o)] for o in cfg.normal_offsets}))
    settings_text = _settings_text(cfg, args.seed, elapsed)
    if stiffness is not None:
        settings_text += (
            f"; contact stiffness measured in MuJoCo {stiffness['stiffness']:.0f} N/m (static presses), "
            f"effective mass along the normal {stiffness['effective_mass']:.2f} kg, critical damping "
            f"{stiffness['critical_damping']:.0f} N s/m, approach speed {1000 * stiffness['approach_speed']:.0f} mm/s"
        )
    print()
    print(settings_text)
    (out / "table.md").write_text(
        f"# Seed 001: particle controller on a moved whiteboard\n\n{PAPER}\n\n{table}\n\n{settings_text}\n"
    )
    if stiffness is not None:
        summary["contact_stiffness"] = stiffness
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    if any(k.endswith("/proposed+gentle/" + b) for k in summary for b in board_centers):
        (out / "targets.md").write_text(
            f"# Issue 21's targets, per cell\n\n(the run above; `--targets` rewrites it from summary.json)\n\n"
            f"{targets_table(summary)}\n"
        )
    return {"table": table, "summary": summary, "figures": figs, "elapsed": elapsed, "results": results}


if __name__ == "__main__":
    main()
