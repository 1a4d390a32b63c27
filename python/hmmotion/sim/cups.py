"""Cups, a pouring container and small spheres in a MuJoCo scene with the Panda (seed 002 sec. 4.3.2's cup filling).

A cup is built from primitive geoms (MuJoCo has no hollow solids): a floor and a ring of wall boxes (``round``: 16
segments, ``hexagon``: 6, ``square``: 4; ``tapered``: 16 segments leaning outwards), optionally a lid, placed
upright or upside down, turned about the vertical by ``yaw``; a ``plate`` is one thin disk. The cups are static
(world bodies without joints); the container is a round open cup fixed in front of the Panda's TCP with its
opening facing away from the hand's x axis, so that rolling the last joint tips it over; the spheres are free
bodies. Collision bits: spheres, cups and container touch each other, spheres touch the table, the robot's own
meshes touch nothing (as in :func:`hmmotion.sim.build_scene`).

The fill level of a cup (:meth:`CupWorld.fill`) is the fraction of the spheres whose centres lie in its interior:
in the cup's own frame, above its floor, below its rim, inside its inner wall. An upside-down cup's interior is the
hollow under it and a plate has none, so what they hold counts as nothing.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

# offscreen rendering needs a GL backend chosen before mujoco is first imported (as hmmotion.sim.scene does)
os.environ.setdefault("MUJOCO_GL", "egl")
import mujoco  # noqa: E402

from hmmotion._core import InvalidArgumentError  # noqa: E402
from hmmotion.sim.scene import MujocoScene, SceneOptions, Table, robot_scene  # noqa: E402

__all__ = ["Cup", "PourSettings", "PourResult", "CupWorld", "SHAPES", "invariant_features"]

SHAPES = ("round", "hexagon", "square", "tapered", "plate")
_SEGMENTS = {"round": 16, "hexagon": 6, "square": 4, "tapered": 16}
_CUP_GROUP = 2  # geom group of the cups (the feature renders show this group only)
_SPHERE_GROUP = 1  # spheres and container: shown in the scene figures (groups 0-2), not in the feature renders
_CONTAINER_GROUP = 1
_BITS = 8  # contact bit shared by spheres, cups and the container
_TABLE_BITS = 4  # a bit the table accepts (its conaffinity in hmmotion.sim.scene) that the tool tip does not


@dataclass
class Cup:
    """One object to pour into.

    Parameters
    ----------
    name : str
        Unique; the MuJoCo body is ``cup_<name>``.
    shape : {"round", "hexagon", "square", "tapered", "plate"}
    radius : float, default 0.045
        m: the outer radius (round, tapered: at the floor), the apothem (hexagon) or the half side (square); a
        plate's radius.
    height : float, default 0.08
        m, floor to rim (a plate: its thickness is ``wall``).
    rgba : (float, float, float, float)
        Its colour.
    upside_down : bool, default False
        Turned over (the opening on the table).
    lid : bool, default False
        A disk closes the opening.
    yaw : float, default 0.0
        rad, a turn about the vertical.
    xy : (float, float), default (0.55, 0.0)
        Its centre on the table, m.
    flare : float, default 0.02
        m, how much wider the rim of a ``tapered`` cup is than its floor.
    wall : float, default 0.005
        m, wall, floor and lid thickness.
    """

    name: str
    shape: str
    radius: float = 0.045
    height: float = 0.08
    rgba: Tuple[float, float, float, float] = (0.8, 0.2, 0.2, 1.0)
    upside_down: bool = False
    lid: bool = False
    yaw: float = 0.0
    xy: Tuple[float, float] = (0.55, 0.0)
    flare: float = 0.02
    wall: float = 0.005

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise InvalidArgumentError(f"shape: expected one of {', '.join(SHAPES)}, got {self.shape!r}")
        for arg in ("radius", "height", "wall"):
            if not getattr(self, arg) > 0:
                raise InvalidArgumentError(f"{arg}: expected > 0 m, got {getattr(self, arg)}")
        if not self.wall < self.radius / 2:
            raise InvalidArgumentError(f"wall: expected < radius / 2, got {self.wall}")

    @property
    def affords_filling(self) -> bool:
        """The truth this experiment scores against: open (no lid, not a plate) and upright."""
        return self.shape != "plate" and not self.upside_down and not self.lid

    @property
    def top(self) -> float:
        """m: the height of its highest point above the table."""
        if self.shape == "plate":
            return self.wall
        return self.height + (self.wall if self.lid else 0.0)

    @property
    def rim_radius(self) -> float:
        """m: the outer radius (or apothem) at the rim."""
        return self.radius + (self.flare if self.shape == "tapered" else 0.0)


def _quat_z(a: float) -> np.ndarray:
    return np.array([np.cos(a / 2), 0.0, 0.0, np.sin(a / 2)])


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mulQuat(q, a, b)
    return q


def _add_cup(world, cup: Cup) -> None:
    """The cup's geoms under a static body ``cup_<name>`` whose frame has z up through the floor's centre (z = 0
    on the floor's underside) when upright."""
    quat = _quat_z(cup.yaw)
    pos = [cup.xy[0], cup.xy[1], 0.0]
    if cup.upside_down:
        quat = _quat_mul(quat, np.array([0.0, 1.0, 0.0, 0.0]))  # 180 deg about x
        pos[2] = cup.top
    body = world.add_body(name=f"cup_{cup.name}", pos=pos, quat=quat)
    common = dict(rgba=list(cup.rgba), contype=_BITS, conaffinity=_BITS, group=_CUP_GROUP, friction=[0.6, 0.005, 1e-4])
    t = cup.wall
    if cup.shape == "plate":
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[cup.radius, t / 2, 0], pos=[0, 0, t / 2], **common)
        return
    n = _SEGMENTS[cup.shape]
    r0, r1, h = cup.radius, cup.rim_radius, cup.height
    if cup.shape in ("round", "tapered"):
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r0, t / 2, 0], pos=[0, 0, t / 2], **common)
    else:  # a polygon floor: one box per side from the centre (square: one box)
        for i in range(n if n != 4 else 1):
            a = 2 * np.pi * i / n
            half = r0 * np.tan(np.pi / n)
            body.add_geom(
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[r0 / 2 if n != 4 else r0, half if n != 4 else r0, t / 2],
                pos=[np.cos(a) * r0 / 2 if n != 4 else 0, np.sin(a) * r0 / 2 if n != 4 else 0, t / 2],
                quat=_quat_z(a),
                **common,
            )
    tilt = np.arctan2(r1 - r0, h)
    length = np.hypot(h, r1 - r0)
    for i in range(n):
        a = 2 * np.pi * i / n
        rc = (r0 + r1) / 2 - t / 2
        half_w = r1 * np.tan(np.pi / n) + (t if n >= 6 else 0.0)
        q = _quat_mul(_quat_z(a), np.array([np.cos(tilt / 2), 0.0, np.sin(tilt / 2), 0.0]))
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[t / 2, half_w, length / 2],
            pos=[rc * np.cos(a), rc * np.sin(a), h / 2],
            quat=q,
            **common,
        )
    if cup.lid:
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[r1 / np.cos(np.pi / n), t / 2, 0],
            pos=[0, 0, h + t / 2],
            **common,
        )


@dataclass
class PourSettings:
    """The pour: the container, the spheres and the scripted wrist roll.

    Parameters
    ----------
    n_spheres : int, default 12
    sphere_radius : float, default 0.008
        m.
    sphere_mass : float, default 0.002
        kg.
    container_radius, container_height : float, default 0.03, 0.06
        m, the inner radius and height of the container.
    pour_height : float, default 0.075
        m above the cup's top: the height of the container's lip (the container hangs below it before the roll).
    lip_shift : (float, float), default (0.0, 0.02)
        m, world x y: where the lip is held relative to the cup's centre (the spheres leave it moving towards -y).
    plan_dt : float, default 0.02
        s between two IK samples of the roll.
    roll : float, default 2.4
        rad, how far the last joint turns.
    settle, roll_time, hold : float, default 0.3, 2.5, 1.0
        s: the spheres settle in the container, the roll (minimum-jerk), then the arm holds still.
    timestep : float, default 0.004
        s, the physics step.
    sample_every : int, default 10
        Physics steps between two fill samples.
    """

    n_spheres: int = 12
    sphere_radius: float = 0.008
    sphere_mass: float = 0.002
    container_radius: float = 0.03
    container_height: float = 0.06
    pour_height: float = 0.075
    lip_shift: Tuple[float, float] = (0.0, 0.02)
    plan_dt: float = 0.02
    roll: float = 2.4
    settle: float = 0.3
    roll_time: float = 2.5
    hold: float = 1.0
    timestep: float = 0.004
    sample_every: int = 10


def _min_jerk(s: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """The minimum-jerk blend 10 s^3 - 15 s^4 + 6 s^5 on [0, 1] and its derivative in s."""
    s = np.clip(s, 0.0, 1.0)
    return 10 * s**3 - 15 * s**4 + 6 * s**5, 30 * s**2 - 60 * s**3 + 30 * s**4


def _sphere_layout(n: int, r: float) -> np.ndarray:
    """(n, 3) start positions in the container's frame: layers of a centre and a ring of six, 2.2 r apart."""
    ring = [(0.0, 0.0)] + [(2.2 * r * np.cos(a), 2.2 * r * np.sin(a)) for a in np.arange(6) * np.pi / 3]
    return np.array([(*ring[i % 7], (1.2 + 2.2 * (i // 7)) * r) for i in range(n)])


# the TCP while pouring: the hand's z axis along the world's +x (the gripper points forwards, horizontally), its
# x axis down: rolling the last joint tips the container sideways
POUR_ROTATION = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


@dataclass
class PourResult:
    """One pour.

    Attributes
    ----------
    t : ndarray (T,)
        s from the start of the roll.
    fill : ndarray (T,)
        The fraction of the spheres inside the cup (the varying feature g_fill of seed 002 sec. 4.3.2).
    q : ndarray (7,)
        The arm's joints at the start of the roll (PoseIK).
    ik_ok : bool
        Whether PoseIK reached every pose of the plan.
    landed : ndarray (n_spheres, 3)
        Where the spheres are at the end, m, world axes.
    snapshots : list of ndarray
        The pictures asked for (``pour(snapshots=...)``).
    """

    t: np.ndarray
    fill: np.ndarray
    q: np.ndarray
    ik_ok: bool
    landed: np.ndarray
    snapshots: List[np.ndarray] = field(default_factory=list)


def _check_settings(s: PourSettings) -> None:
    """InvalidArgumentError naming the first bad field of ``s``."""
    for f in ("sphere_radius", "sphere_mass", "container_radius", "container_height", "pour_height", "roll"):
        if not getattr(s, f) > 0:
            raise InvalidArgumentError(f"settings.{f}: expected > 0, got {getattr(s, f)}")
    for f in ("plan_dt", "roll_time", "timestep"):
        if not getattr(s, f) > 0:
            raise InvalidArgumentError(f"settings.{f}: expected > 0 s, got {getattr(s, f)}")
    for f in ("settle", "hold"):
        if not getattr(s, f) >= 0:
            raise InvalidArgumentError(f"settings.{f}: expected >= 0 s, got {getattr(s, f)}")
    if not (isinstance(s.sample_every, int) and s.sample_every >= 1):
        raise InvalidArgumentError(f"settings.sample_every: expected a whole number >= 1, got {s.sample_every!r}")
    if not s.container_radius > 3.2 * s.sphere_radius:
        raise InvalidArgumentError("settings.container_radius: expected > 3.2 sphere radii (a ring of six around one)")
    layers = int((s.container_height / s.sphere_radius - 2.2) // 2.2) + 1  # layers of 7 below the rim
    if not (isinstance(s.n_spheres, int) and 1 <= s.n_spheres <= 7 * layers):
        raise InvalidArgumentError(
            f"settings.n_spheres: expected 1 to {7 * layers} (the container), got {s.n_spheres!r}"
        )


class CupWorld:
    """The Panda on a table with a container of spheres at its TCP and the given cups (static bodies).

    Parameters
    ----------
    cups : sequence of Cup
        Unique names.
    settings : PourSettings, optional

    Attributes
    ----------
    robot : hmmotion.robots.Robot
    scene : hmmotion.sim.MujocoScene
    """

    def __init__(self, cups: Sequence[Cup], settings: Optional[PourSettings] = None):
        self.settings = s = settings or PourSettings()
        _check_settings(s)
        self.cups = {c.name: c for c in cups}
        if len(self.cups) != len(cups):
            raise InvalidArgumentError("cups: expected unique names")
        opt = SceneOptions(timestep=s.timestep, table=Table(height=0.0, xy=(0.5, 0.0), size=(0.9, 1.2)))
        robot, base = robot_scene("panda", opt)
        spec = base.spec
        world = spec.worldbody
        for c in cups:
            _add_cup(world, c)
        self._add_container(spec)
        for i in range(s.n_spheres):
            b = world.add_body(name=f"sphere{i}", pos=[0.0, 0.0, -1.0 - 0.1 * i])
            # the scene takes inertias from the bodies, not the geoms (hmmotion.sim.scene): give them
            b.explicitinertial = True
            b.ipos = [0.0, 0.0, 0.0]  # (left unset, the centre of mass sat at the body's creation offset)
            b.mass = s.sphere_mass
            b.inertia = [0.4 * s.sphere_mass * s.sphere_radius**2] * 3
            b.add_freejoint()
            b.add_geom(
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[s.sphere_radius, 0, 0],
                rgba=[0.95, 0.85, 0.2, 1],
                contype=_BITS | _TABLE_BITS,
                conaffinity=_BITS,
                group=_SPHERE_GROUP,
                friction=[0.5, 0.005, 1e-4],
            )
        self.robot = robot
        self.scene = MujocoScene(spec, base.joint_names, opt)
        m = self.scene.model
        self._sphere_body = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"sphere{i}") for i in range(s.n_spheres)]
        )
        self._sphere_q = np.array([m.jnt_qposadr[m.body_jntadr[b]] for b in self._sphere_body])
        self._sphere_v = np.array([m.jnt_dofadr[m.body_jntadr[b]] for b in self._sphere_body])
        self._container = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "container")
        self._cont_q = int(m.jnt_qposadr[m.body_jntadr[self._container]])
        self._cont_v = int(m.jnt_dofadr[m.body_jntadr[self._container]])
        self._tcp = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "panda_hand_tcp")
        self._body = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"cup_{n}") for n in self.cups}
        from hmmotion.ik import PoseIK

        self._ik = PoseIK(robot, "panda_hand_tcp", tolerance=1e-5, budget_s=0.0, max_iterations=400)
        self._renderers: Dict[Tuple[int, int], mujoco.Renderer] = {}
        mujoco.mj_forward(self.scene.model, self.scene.data)  # the cups' poses for inside() before any pour

    def _add_container(self, spec) -> None:
        """The container: a free body with gravity compensation whose pose and velocity :meth:`pour` writes before
        every physics step, at a fixed offset from the TCP (kinematic, but with the true velocity, so its contacts
        with the spheres see the right relative motion: a mocap body's zero velocity kicked them out); its local z
        (floor to opening) is the hand's -x and the point of its rim on the side it tips towards (the lip;
        :meth:`pour` sets the side) lies on the TCP's z axis, r + t ahead of the TCP."""
        s = self.settings
        r, h, t = s.container_radius, s.container_height, 0.004
        self._offset_pos = np.array([h, r + t, r + t])
        self._offset_quat = np.array([np.cos(-np.pi / 4), 0.0, np.sin(-np.pi / 4), 0.0])
        body = spec.worldbody.add_body(name="container", pos=[0, 0, 1.0], gravcomp=1.0)
        body.add_freejoint()
        body.explicitinertial = True
        body.ipos = [0.0, 0.0, 0.0]
        body.mass = 1.0
        body.inertia = [1e-3] * 3
        common = dict(rgba=[0.6, 0.6, 0.65, 0.6], contype=_BITS, conaffinity=_BITS, group=_CONTAINER_GROUP)
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r + t, t / 2, 0], pos=[0, 0, -t / 2], **common)
        n = 12
        for i in range(n):
            a = 2 * np.pi * i / n
            body.add_geom(
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[t / 2, (r + t) * np.tan(np.pi / n) + t / 2, h / 2],
                pos=[(r + t / 2) * np.cos(a), (r + t / 2) * np.sin(a), h / 2],
                quat=_quat_z(a),
                **common,
            )

    def _follow(self) -> None:
        """Put the container at its place at the TCP with the TCP's velocity (call after the arm's kinematics and
        velocities: mj_kinematics, mj_comVel)."""
        m, d = self.scene.model, self.scene.data
        pos, quat = d.xpos[self._tcp], d.xquat[self._tcp]
        R = d.xmat[self._tcp].reshape(3, 3)
        p = pos + R @ self._offset_pos
        q = _quat_mul(quat, self._offset_quat)
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, self._tcp, vel, 0)  # [angular, linear], world
        w, v = vel[:3], vel[3:] + np.cross(vel[:3], p - pos)
        Rc = np.zeros(9)
        mujoco.mju_quat2Mat(Rc, q)
        a, b = self._cont_q, self._cont_v
        d.qpos[a : a + 3], d.qpos[a + 3 : a + 7] = p, q
        d.qvel[b : b + 3], d.qvel[b + 3 : b + 6] = v, Rc.reshape(3, 3).T @ w

    # --- the fill level ---------------------------------------------------------------------------------------
    def sphere_positions(self) -> np.ndarray:
        """(n_spheres, 3) sphere centres, m, world axes."""
        return np.stack([self.scene.data.qpos[a : a + 3] for a in self._sphere_q])

    def inside(self, name: str, points: np.ndarray) -> np.ndarray:
        """Which points (N, 3) lie in the interior of cup ``name`` (see the module docstring)."""
        cup = self.cups[name]
        if cup.shape == "plate":
            return np.zeros(len(points), dtype=bool)
        d = self.scene.data
        b = self._body[name]
        R = d.xmat[b].reshape(3, 3)
        p = (points - d.xpos[b]) @ R  # the cup's frame
        t, h = cup.wall, cup.height
        ok = (p[:, 2] > t) & (p[:, 2] < h)
        if cup.shape in ("round", "tapered"):
            r_in = cup.radius + (cup.rim_radius - cup.radius) * np.clip(p[:, 2] / h, 0, 1) - t
            return ok & (np.hypot(p[:, 0], p[:, 1]) < r_in)
        n = _SEGMENTS[cup.shape]
        a = 2 * np.pi * np.arange(n) / n
        proj = p[:, :2] @ np.stack([np.cos(a), np.sin(a)])
        return ok & (proj.max(axis=1) < cup.radius - t)

    def fill(self, name: str) -> float:
        """The fraction of the spheres inside cup ``name`` now."""
        return float(self.inside(name, self.sphere_positions()).mean())

    # --- the pour ---------------------------------------------------------------------------------------------
    def lip_position(self, name: str, offset=(0.0, 0.0), side: float = 1.0) -> np.ndarray:
        """Where the container's lip is held to pour into cup ``name`` tipping towards world y ``side`` (+1 / -1),
        shifted by ``offset`` (m, world x y)."""
        s, cup = self.settings, self.cups[name]
        return np.array(
            [
                cup.xy[0] + s.lip_shift[0] + offset[0],
                cup.xy[1] - side * s.lip_shift[1] + offset[1],
                cup.top + s.pour_height,
            ]
        )

    def plan(self, name: str, offset=(0.0, 0.0), roll_time: Optional[float] = None, q0=None):
        """The scripted pour as joint samples: (t (K,), q (K, 7), side, ik_ok).

        PoseIK (from ``q0``, default the midpoint of the joint ranges) places the TCP so the lip is at
        :meth:`lip_position`, the hand pointing along world +x with its x axis down; then the last joint alone
        turns by ``settings.roll`` (minimum jerk over ``roll_time``), in the direction its limits leave room for,
        which rolls the hand about its own z axis, through the lip, so the lip stays put. ``side`` (+1 / -1) is
        the world y direction the opening tips towards: the container hangs on the other side of its lip, and the
        lip is held ``lip_shift`` upstream of the cup's centre.
        """
        s = self.settings
        T_roll = s.roll_time if roll_time is None else float(roll_time)
        if not T_roll > 0:
            raise InvalidArgumentError(f"roll_time: expected > 0 s, got {roll_time}")
        ahead = np.array([s.container_radius + 0.004, 0.0, 0.0])  # the lip is this far ahead of the TCP
        lo, hi = self._ik.lower, self._ik.upper
        side, q, status, direction = 1.0, q0, "", 1.0
        for _ in range(2):  # solve, find which way the opening tips, solve again if the lip must move
            lip = self.lip_position(name, offset, side)
            res = self._ik.solve((lip - ahead, POUR_ROTATION), q0=q)
            q, status = np.asarray(res.q, dtype=float), str(res.status)
            direction = 1.0 if q[6] + s.roll <= hi[6] else -1.0
            qt = q.copy()
            qt[6] += direction * 0.1
            rot = np.asarray(self.robot.frame_pose(qt, "panda_hand_tcp")[1])
            new_side = float(np.sign(-rot[1, 0]))  # the opening is the hand's -x: its world y after a small turn
            if new_side == side:
                break
            side = new_side
        t = np.arange(0.0, T_roll + 1e-9, s.plan_dt)
        qp = np.repeat(q[None], len(t), axis=0)
        qp[:, 6] += direction * s.roll * _min_jerk(t / T_roll)[0]
        ok = status == "solved" and lo[6] - 1e-9 <= qp[-1, 6] <= hi[6] + 1e-9
        return t, qp, side, ok

    def pour(
        self, name: str, offset=(0.0, 0.0), roll_time: Optional[float] = None, q0=None, snapshots: Sequence[float] = ()
    ) -> PourResult:
        """Pour the spheres into cup ``name`` (or beside it: ``offset``), recording its fill level.

        The arm follows :meth:`plan` kinematically (its joint positions are written before every physics step,
        linearly interpolated between the plan's samples) and carries the container; the spheres are simulated:
        they settle in the container for ``settings.settle`` s, the roll pours them, the arm holds still for
        ``settings.hold`` s. The fill level (:meth:`fill`) is sampled every ``settings.sample_every`` steps from
        the start of the roll; ``snapshots`` (s from the start of the roll) are pictures (:meth:`render_scene`)
        returned in ``PourResult.snapshots``.
        """
        s = self.settings
        if name not in self.cups:
            raise InvalidArgumentError(f"name: no cup {name!r}; one of {', '.join(self.cups)}")
        tp, qp, side, ok = self.plan(name, offset, roll_time, q0)
        self._offset_pos[1] = -side * (s.container_radius + 0.004)
        m, d, sc = self.scene.model, self.scene.data, self.scene
        sc.reset(qp[0])
        self._follow()
        mujoco.mj_forward(m, d)
        R = d.xmat[self._container].reshape(3, 3)
        c = d.xpos[self._container]
        pts = _sphere_layout(s.n_spheres, s.sphere_radius)
        for i, a in enumerate(self._sphere_q):
            d.qpos[a : a + 3] = c + R @ pts[i]
            d.qpos[a + 3 : a + 7] = [1, 0, 0, 0]
        mujoco.mj_forward(m, d)
        n_settle = int(round(s.settle / s.timestep))
        n_rest = int(round((tp[-1] + s.hold) / s.timestep))
        qi = sc.qpos_index
        ts, fills, shots = [], [], []
        shot_steps = {n_settle + int(round(t / s.timestep)) for t in snapshots}
        for step in range(n_settle + n_rest):
            u = (step - n_settle) * s.timestep
            now = np.array([np.interp(u, tp, qp[:, j]) for j in range(qp.shape[1])])
            nxt = np.array([np.interp(u + s.timestep, tp, qp[:, j]) for j in range(qp.shape[1])])
            d.qpos[qi] = now
            d.qvel[sc.dof_index] = (nxt - now) / s.timestep
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comVel(m, d)
            self._follow()
            if step >= n_settle and (step - n_settle) % s.sample_every == 0:
                ts.append(u)
                fills.append(self.fill(name))
            if step in shot_steps:
                shots.append(self.render_scene(lookat=(*self.cups[name].xy, 0.1)))
            mujoco.mj_step(m, d)
        mujoco.mj_kinematics(m, d)
        return PourResult(np.array(ts), np.array(fills), qp[0], ok, self.sphere_positions(), shots)

    # --- rendering ----------------------------------------------------------------------------------------------
    def _renderer(self, height: int, width: int) -> mujoco.Renderer:
        key = (height, width)
        if key not in self._renderers:
            self._renderers[key] = mujoco.Renderer(self.scene.model, height, width)
        return self._renderers[key]

    def close(self) -> None:
        """Free the offscreen renderers (GL contexts)."""
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()

    def views(self, name: str, size: int = 128) -> Dict[str, np.ndarray]:
        """Offscreen renders of cup ``name`` alone (only the cups' geom group is drawn; the arm, container, spheres
        and table are hidden), after mj_forward.

        Returns
        -------
        dict
            ``top_rgb`` (size, size, 3) uint8, ``top_depth`` (size, size) m and ``top_mask`` (size, size) bool from
            a camera 0.35 m above the cup's top looking straight down; ``side_rgb`` and ``side_mask`` from a camera
            level with the cup's mid-height, 0.4 m away on its -y side, looking along +y. The masks are MuJoCo's
            segmentation render (the pixels whose geom belongs to the cup's body).
        """
        if name not in self.cups:
            raise InvalidArgumentError(f"name: no cup {name!r}; one of {', '.join(self.cups)}")
        m, d = self.scene.model, self.scene.data
        mujoco.mj_forward(m, d)
        cup = self.cups[name]
        opt = mujoco.MjvOption()
        opt.geomgroup[:] = 0
        opt.geomgroup[_CUP_GROUP] = 1
        r = self._renderer(size, size)
        out = {}
        for view, (dist, el, az, z) in {
            "top": (0.35, -90.0, 90.0, cup.top),
            "side": (0.4, 0.0, 90.0, cup.top / 2),
        }.items():
            cam = mujoco.MjvCamera()
            cam.distance, cam.elevation, cam.azimuth = dist, el, az
            cam.lookat[:] = (cup.xy[0], cup.xy[1], z)
            r.update_scene(d, camera=cam, scene_option=opt)
            out[f"{view}_rgb"] = r.render().copy()
            r.enable_segmentation_rendering()
            r.update_scene(d, camera=cam, scene_option=opt)
            seg = r.render()
            r.disable_segmentation_rendering()
            ids = seg[..., 0]
            ok = (seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (ids >= 0)
            mask = np.zeros(ids.shape, dtype=bool)
            mask[ok] = m.geom_bodyid[ids[ok]] == self._body[name]
            out[f"{view}_mask"] = mask
            if view == "top":
                r.enable_depth_rendering()
                r.update_scene(d, camera=cam, scene_option=opt)
                out["top_depth"] = r.render().copy()
                r.disable_depth_rendering()
        return out

    def render_scene(self, width: int = 640, height: int = 480, camera=(1.1, 150.0, -30.0), lookat=(0.5, 0.0, 0.1)):
        """An RGB picture of everything (arm, container, spheres, cups, table) from a free camera
        (distance m, azimuth deg, elevation deg) looking at ``lookat``."""
        m, d = self.scene.model, self.scene.data
        mujoco.mj_forward(m, d)
        cam = mujoco.MjvCamera()
        cam.distance, cam.azimuth, cam.elevation = camera
        cam.lookat[:] = lookat
        r = self._renderer(height, width)
        r.update_scene(d, camera=cam)
        return r.render().copy()


def _erode(mask: np.ndarray, k: int) -> np.ndarray:
    """Binary erosion by a (2k+1) square (pixels outside the image count as background)."""
    out = mask.copy()
    for _ in range(k):
        p = np.pad(out, 1, constant_values=False)
        out = p[1:-1, 1:-1] & p[:-2, 1:-1] & p[2:, 1:-1] & p[1:-1, :-2] & p[1:-1, 2:]
    return out


def invariant_features(views: Dict[str, np.ndarray], recess: float = 0.01) -> Dict[str, np.ndarray]:
    """The invariant features F(P) of one cup from its renders (:meth:`CupWorld.views`).

    - ``colour`` (2): the saturation-weighted mean hue of the side view's cup pixels as a vector,
      mean(s (cos 2 pi h, sin 2 pi h)) in HSV (grey -> (0, 0); a hue vector has no wrap-around at red).
    - ``aspect`` (1): the side silhouette's height / width (its bounding box in pixels).
    - ``opening`` (1): the share of the top view's inner pixels (the silhouette eroded by 3 pixels) that lie more
      than ``recess`` m deeper than the silhouette's outline (the median depth of its boundary pixels): about 1 for
      an open, upright cup (its floor is seen through its rim), 0 for a closed top, a turned-over cup (its
      outline is its rim on the table, its middle nearer) or a plate.

    Raises
    ------
    InvalidArgumentError
        If a view shows no pixel of the cup.
    """
    from matplotlib.colors import rgb_to_hsv

    side, top = views["side_mask"], views["top_mask"]
    if side.sum() < 4 or top.sum() < 4:
        raise InvalidArgumentError("views: the cup is not visible in the renders")
    hsv = rgb_to_hsv(views["side_rgb"][side].astype(float) / 255.0)
    ang = 2 * np.pi * hsv[:, 0]
    colour = np.array([np.mean(hsv[:, 1] * np.cos(ang)), np.mean(hsv[:, 1] * np.sin(ang))])
    rows, cols = np.nonzero(side)
    aspect = (rows.max() - rows.min() + 1) / (cols.max() - cols.min() + 1)
    depth = views["top_depth"]
    boundary = top & ~_erode(top, 1)
    inner = _erode(top, 3)
    rim = float(np.median(depth[boundary]))
    opening = float(np.mean(depth[inner] > rim + recess)) if inner.any() else 0.0
    return {"colour": colour, "aspect": np.array([aspect]), "opening": np.array([opening])}
