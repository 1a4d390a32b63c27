"""Simulated ball catching for seed 003's Experiment 1 (issue 15): the demonstrations and the robot's execution.

The seed's data are motion capture of a right-handed person catching a ball (11 patterns at 5 ms: 4 under, 5 over,
2 side catches). Here they are simulated (docs/notes/association.md, "Ball catching"):

* **The humanoid** is Talos (example-robot-data's ``talos_reduced.urdf``, 1.75 m, floating base), the demonstrator
  and the robot alike (the brief allows another documented choice than the human URDF: the IK layer's humanoid
  helpers, the sole rectangles and the MuJoCo scene already exist for it).
* **The ball** (radius 3.5 cm, 60 g) flies a physically simulated ballistic path in MuJoCo (gravity, a 1 ms step),
  thrown from 2.1-2.9 m in front of the robot so that it reaches the throw's catch point after the throw's flight
  time; its position is recorded every 5 ms.
* **The demonstrator** is scripted with human-like variability: a reaction time (15-50 ms), a minimum-jerk hand path
  whose via point bulges by a random amount (the arm's arc), a catch height and side drawn per throw, the ball's
  speed (flight time), and body sway (the pelvis drawn toward the ball by a random fraction, lowered for an under
  catch). The hand (``gripper_right_base_link``'s origin, the catching point) meets the ball at the catch frame,
  then holds it for ``HOLD_FRAMES`` frames while giving way along the ball's direction. Whole-body differential IK
  (:class:`hmmotion.ik.DifferentialIK`): both soles fixed (hard), the CoM inside the support polygon, the hand
  (priority 0), the pelvis's sway and a rest posture (priority 1).
* **Recorded** per 5 ms frame: the 6 body parts' poses (head, hip, right hand, left hand, right foot, left foot),
  the joint vector, the ball.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Dict, List, Optional

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported (CatchScene renders offscreen)

DT = 0.005
HOLD_FRAMES = 10
CATCH_TYPES = ("under", "over", "side")
#: seed 003 sec. V: the number of observations and their mean length in frames
PAPER_SET = {"under": 4, "over": 5, "side": 2}
PAPER_FRAMES = {"under": 73, "over": 61, "side": 76}
#: the 6 candidate body parts of seed 003 sec. III and their Talos frames
PART_FRAMES = {
    "head": "head_2_link",
    "hip": "base_link",
    "right_hand": "gripper_right_base_link",
    "left_hand": "gripper_left_base_link",
    "right_foot": "right_sole_link",
    "left_foot": "left_sole_link",
}
PARTS = tuple(PART_FRAMES)
HAND = PART_FRAMES["right_hand"]
#: the catching point (the right hand's frame origin) in the ready stance, m
READY_HAND = (0.30, -0.25, 1.10)
BALL_RADIUS = 0.035
BALL_MASS = 0.06
#: the thrower's release point (m) and its variation (uniform +-, m)
RELEASE = (2.8, -0.1, 1.3)
RELEASE_SPREAD = (0.05, 0.05, 0.05)
#: nominal catch point (robot frame: x forward, y left, z up; m) and how far it varies per throw (uniform +-)
NOMINAL = {
    "under": {"catch": (0.40, -0.22, 0.86), "spread": (0.01, 0.06, 0.05), "sway": (0.03, -0.02, -0.06)},
    "over": {"catch": (0.30, -0.30, 1.52), "spread": (0.01, 0.06, 0.05), "sway": (0.02, -0.02, 0.0)},
    "side": {"catch": (0.08, -0.62, 1.18), "spread": (0.01, 0.05, 0.05), "sway": (0.0, -0.04, -0.01)},
}


@dataclass
class Throw:
    """One throw and the demonstrator's variability for it.

    kind: the catch type; catch: where the hand meets the ball (m); flight_frames: release to catch (5 ms frames);
    release: the ball's release point (m); reaction_frames: frames before the hand starts; bulge: the hand path's
    via-point offset (m, 3); sway: the pelvis's displacement at the catch (m, 3); give: how far the hand gives way
    while holding (m).
    """

    kind: str
    catch: np.ndarray
    flight_frames: int
    release: np.ndarray
    reaction_frames: int
    bulge: np.ndarray
    sway: np.ndarray
    give: float

    @property
    def velocity(self) -> np.ndarray:
        """The release velocity of the ballistic path through `catch` after the flight time (m/s)."""
        T = self.flight_frames * DT
        g = np.array([0.0, 0.0, -9.81])
        return (self.catch - self.release - 0.5 * g * T * T) / T


def sample_throw(kind: str, rng: np.random.Generator, speed: float = 1.0, spread: float = 1.0) -> Throw:
    """A throw of catch type `kind` with the demonstrator's variability.

    speed scales the ball's speed (the flight time is the nominal one divided by it); spread scales the catch
    point's variation (1: the training range; > 1 reaches beyond it)."""
    nom = NOMINAL[kind]
    catch = np.array(nom["catch"]) + spread * rng.uniform(-1, 1, 3) * np.array(nom["spread"])
    flight = int(round((PAPER_FRAMES[kind] - HOLD_FRAMES) * rng.uniform(0.93, 1.07) / speed))
    release = np.array(RELEASE) + rng.uniform(-1, 1, 3) * np.array(RELEASE_SPREAD)
    return Throw(
        kind=kind,
        catch=catch,
        flight_frames=max(flight, 20),
        release=release,
        reaction_frames=int(rng.integers(3, 11)),
        bulge=rng.normal(0.0, 1.0, 3) * np.array([0.02, 0.02, 0.03]) + _BULGE[kind],
        sway=np.array(nom["sway"]) * rng.uniform(0.5, 1.5),
        give=rng.uniform(0.01, 0.04),
    )


_BULGE = {
    "under": np.array([0.0, 0.0, -0.05]),
    "over": np.array([-0.05, 0.0, 0.08]),
    "side": np.array([-0.04, -0.05, 0.03]),
}


def _ball_model(extra_bodies: str = ""):
    import mujoco

    xml = f"""<mujoco><option timestep="0.001" gravity="0 0 -9.81"/>
    <worldbody><body name="ball"><freejoint name="ball_free"/>
    <geom name="ball" type="sphere" size="{BALL_RADIUS}" mass="{BALL_MASS}" rgba="0.9 0.4 0.1 1"/></body>{extra_bodies}
    </worldbody></mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def simulate_ball(release, velocity, n_frames: int, dt: float = DT) -> np.ndarray:
    """The ball's centre every `dt` for `n_frames` + 1 frames (frame 0 the release), simulated in MuJoCo."""
    import mujoco

    m = _ball_model()
    d = mujoco.MjData(m)
    d.qpos[:3] = release
    d.qpos[3:7] = (1, 0, 0, 0)
    d.qvel[:3] = velocity
    sub = int(round(dt / m.opt.timestep))
    out = np.empty((n_frames + 1, 3))
    out[0] = d.qpos[:3]
    for k in range(1, n_frames + 1):
        mujoco.mj_step(m, d, nstep=sub)
        out[k] = d.qpos[:3]
    return out


def _min_jerk(s):
    s = np.clip(s, 0.0, 1.0)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


@dataclass
class Demonstration:
    """One recorded catch: T frames at 5 ms.

    kind, throw; ball (T, 3); q (T, nq) Talos's configuration; parts: part -> (T, 3) positions and
    part_rotations: part -> (T, 3, 3); flight_frames: frames of the ball's flight inside the segment (release at 0,
    the catch at flight_frames); hand (T, 3) the catching point (the right hand part's position).
    """

    kind: str
    throw: Throw
    ball: np.ndarray
    q: np.ndarray
    parts: Dict[str, np.ndarray]
    part_rotations: Dict[str, np.ndarray]
    flight_frames: int
    ik_error: float = 0.0
    foot_error: float = 0.0
    com_margin: float = 0.0

    @property
    def hand(self) -> np.ndarray:
        return self.parts["right_hand"]

    @property
    def n_frames(self) -> int:
        return self.ball.shape[0]

    def relative(self, part: str) -> np.ndarray:
        """(T, 3) the ball's position in `part`'s frame (seed 003 sec. III Step 1)."""
        p, R = self.parts[part], self.part_rotations[part]
        return np.einsum("tji,tj->ti", R, self.ball - p)


class Humanoid:
    """Talos with the whole-body IK of seed 003 sec. IV-D: both soles fixed, the CoM inside the support polygon."""

    def __init__(self, ik_steps: int = 4, velocity_scale: float = 2.0):
        from hmmotion import ik

        self.ik = ik
        self.robot = ik.load_talos()
        self.q_rest = ik.talos_half_sitting(self.robot)
        self.ik_steps = ik_steps
        self.velocity_scale = velocity_scale
        self.joint_names = [n for n in self.robot.joint_names if n != "root_joint"]
        # the ready stance: the catching hand held in front at READY_HAND (IK from half-sitting)
        self.q_rest = self.track(np.tile(READY_HAND, (60, 1)), steps=10, velocity_scale=1.0)["q"][-1]
        self.hand_rest = self.frame(self.q_rest, HAND)[0]
        self.base_rest, self.base_rest_R = self.frame(self.q_rest, "base_link")

    def frame(self, q, name):
        return self.robot.frame_pose(q, name)

    def solver(self, posture_weight: float = 1e-2, velocity_scale: Optional[float] = None):
        ik, r, q0 = self.ik, self.robot, self.q_rest
        vs = self.velocity_scale if velocity_scale is None else velocity_scale
        dik = ik.DifferentialIK(r, dt=DT / self.ik_steps, velocity_scale=vs)  # the limits per 5 ms frame
        for f in ("left_sole_link", "right_sole_link"):
            dik.add(ik.FrameConstraint(f, r.frame_pose(q0, f)))
        dik.set_support_polygon(ik.feet_support_polygon(r, q0), margin=0.02)
        hand = dik.add(ik.FrameTask(HAND, r.frame_pose(q0, HAND), weights=[1, 1, 1, 0, 0, 0], priority=0))
        base = dik.add(
            ik.FrameTask("base_link", r.frame_pose(q0, "base_link"), weights=[1, 1, 1, 0.5, 0.5, 0.5], priority=1)
        )
        post = dik.add(ik.PostureTask(q0, weight=posture_weight, priority=1))
        return dik, hand, base, post

    def track(
        self, hand_path, base_path=None, postures=None, q0=None, steps: Optional[int] = None, velocity_scale=None
    ) -> dict:
        """Whole-body IK along a hand path (T, 3): soles fixed, CoM in the polygon, the pelvis path and the
        postures (T, nq) at priority 1. Returns q (T, nq), hand_error (T, m), foot_error (T, m), com_margin (T, m)."""
        dik, hand, base, post = self.solver(velocity_scale=velocity_scale)
        q = (self.q_rest if q0 is None else q0).copy()
        steps = self.ik_steps if steps is None else steps
        T = len(hand_path)
        Q = np.empty((T, self.robot.nq))
        herr, ferr, cm = np.empty(T), np.empty(T), np.empty(T)
        feet0 = [self.frame(self.q_rest, f)[0] for f in ("left_sole_link", "right_sole_link")]
        poly = dik.support_polygon
        for t in range(T):
            dik.set_target(hand, (hand_path[t], np.eye(3)))
            if base_path is not None:
                dik.set_target(base, (base_path[t], getattr(self, "base_rest_R", np.eye(3))))
            else:
                dik.set_weights(base, np.zeros(6))
            if postures is not None:
                dik.set_target(post, postures[t])
            for _ in range(steps):
                q = dik.step(q).q
            Q[t] = q
            herr[t] = np.linalg.norm(self.frame(q, HAND)[0] - hand_path[t])
            ferr[t] = max(
                np.linalg.norm(self.frame(q, f)[0] - p) for f, p in zip(("left_sole_link", "right_sole_link"), feet0)
            )
            cm[t] = _polygon_margin(poly, self.robot.center_of_mass(q)[:2])
        return {"q": Q, "hand_error": herr, "foot_error": ferr, "com_margin": cm}

    def record(self, Q) -> tuple:
        parts = {p: np.empty((len(Q), 3)) for p in PARTS}
        rots = {p: np.empty((len(Q), 3, 3)) for p in PARTS}
        for t, q in enumerate(Q):
            for p, f in PART_FRAMES.items():
                parts[p][t], rots[p][t] = self.frame(q, f)
        return parts, rots


def _polygon_margin(poly: np.ndarray, p: np.ndarray) -> float:
    """Signed distance of p inside a counter-clockwise convex polygon (> 0 inside), m."""
    best = np.inf
    k = len(poly)
    for i in range(k):
        a, b = poly[i], poly[(i + 1) % k]
        e = b - a
        n = np.array([-e[1], e[0]]) / np.linalg.norm(e)
        best = min(best, float(n @ (p - a)))
    return best


def demonstrate(human: Humanoid, throw: Throw) -> Demonstration:
    """The scripted demonstrator's catch of one throw (see the module docstring)."""
    F = throw.flight_frames
    ball = simulate_ball(throw.release, throw.velocity, F)
    catch = ball[F]
    T = F + 1 + HOLD_FRAMES
    h0 = human.hand_rest
    arrive = F - 1  # the hand is at the catching point one frame before the ball
    t = np.arange(T)
    s = _min_jerk((t - throw.reaction_frames) / max(arrive - throw.reaction_frames, 1))
    path = h0 + (catch - h0) * s[:, None] + np.sin(np.pi * s)[:, None] * throw.bulge
    # holding: the ball is in the hand, which gives way along the ball's direction and stops
    vdir = ball[F] - ball[F - 1]
    vdir /= np.linalg.norm(vdir)
    g = _min_jerk((t - F) / HOLD_FRAMES)[:, None] * throw.give * vdir
    path = path + np.where((t >= F)[:, None], g, 0.0)
    base = (
        human.base_rest
        + _min_jerk((t - throw.reaction_frames) / max(arrive - throw.reaction_frames, 1))[:, None] * throw.sway
    )
    r = human.track(path, base)
    parts, rots = human.record(r["q"])
    full_ball = np.vstack([ball, parts["right_hand"][F + 1 :]])  # held: the ball sits at the catching point
    return Demonstration(
        kind=throw.kind,
        throw=throw,
        ball=full_ball,
        q=r["q"],
        parts=parts,
        part_rotations=rots,
        flight_frames=F,
        ik_error=float(r["hand_error"].max()),
        foot_error=float(r["foot_error"].max()),
        com_margin=float(r["com_margin"].min()),
    )


def make_demonstrations(counts: Dict[str, int], seed: int, human: Optional[Humanoid] = None, speed=1.0, spread=1.0):
    """Demonstrations per catch type: counts kind -> number, one generator seeded by `seed`."""
    human = human or Humanoid()
    rng = np.random.default_rng(seed)
    out: Dict[str, List[Demonstration]] = {}
    for kind, n in counts.items():
        out[kind] = [demonstrate(human, sample_throw(kind, rng, speed=speed, spread=spread)) for _ in range(n)]
    return out


# --- the robot's execution in MuJoCo -------------------------------------------------------------------------------


class CatchScene:
    """Talos and two balls in MuJoCo. The joints track the plan under computed-torque control (MuJoCo's inverse
    dynamics of the desired acceleration q''_d + kp (q_d - q) + kv (v_d - v) on the simulated state, applied by the
    joint motors; the URDF's torque limits are not applied, see docs/notes/association.md); the pelvis is driven
    kinematically along the plan (standing in for seed 003's COG balance controller [19]). A ball collides with a
    catching pad (a sphere of `pad_radius` at the catching point); a ghost ball on the same initial state collides
    with nothing, and its distance to the catching point is the closest-approach measure."""

    def __init__(self, human: Humanoid, pad_radius: float = 0.03, kp: float = 400.0, kv: float = 40.0):
        import mujoco

        from hmmotion.sim import scene as sc

        r = human.robot
        opt = sc.SceneOptions(
            timestep=0.001, tool_frame=HAND, tip_radius=pad_radius, robot_collisions=False, clamp_torques=False
        )
        base = sc.build_scene(r.urdf_path, r.joint_names, (), r.effort_limit[6:], opt, floating_base=True)
        spec = base.spec
        for name, bits, rgba in (("ball", 2, [0.95, 0.45, 0.1, 1]), ("ghost", 0, [0.5, 0.5, 0.5, 0.0])):
            b = spec.worldbody.add_body(name=name)
            b.mass = BALL_MASS  # the URDF import takes inertias from the bodies, not from the geoms
            b.inertia = [0.4 * BALL_MASS * BALL_RADIUS**2] * 3
            b.explicitinertial = True
            b.add_freejoint(name=f"{name}_free")
            b.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[BALL_RADIUS, 0, 0],
                contype=bits,
                conaffinity=bits,
                rgba=rgba,
            )
        self.mj = mujoco
        self.kp, self.kv = kp, kv
        self.scene = sc.MujocoScene(spec, base.joint_names, opt, floating_base=True)
        m = self.scene.model
        jid = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{n}_free") for n in ("ball", "ghost")}
        self._ball = {n: int(m.jnt_qposadr[j]) for n, j in jid.items()}
        self._ballv = {n: int(m.jnt_dofadr[j]) for n, j in jid.items()}
        self._site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tool_site")
        self._pad = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "tool_tip")
        self._ball_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball")
        self.worst_joint = ""

    def execute(
        self, q_plan: np.ndarray, release, velocity, n_frames: Optional[int] = None, frames_every: int = 0
    ) -> dict:
        """Run the plan (T x nq at 5 ms, held after its end) with a ball thrown at frame 0.

        Returns closest (m, the ghost ball's closest approach to the catching point), touched (the real ball touched
        the pad), tracking_error (rad, the largest joint tracking error), hand (frames x 3) and ball (frames x 3) at
        5 ms, and, with frames_every > 0, states: (qpos copies) every that many 5 ms frames, for rendering."""
        mj, s = self.mj, self.scene
        m, d = s.model, s.data
        T = len(q_plan)
        n_frames = T if n_frames is None else n_frames
        P = np.vstack([q_plan, np.repeat(q_plan[-1:], max(n_frames + 3 - T, 0), axis=0)])
        J = P[:, 7:]
        V = np.gradient(J, DT, axis=0)
        Acc = np.gradient(V, DT, axis=0)
        mj.mj_resetData(m, d)
        s.set_state(P[0])
        for n in ("ball", "ghost"):
            a, v = self._ball[n], self._ballv[n]
            d.qpos[a : a + 3] = release
            d.qpos[a + 3 : a + 7] = (1, 0, 0, 0)
            d.qvel[v : v + 3] = velocity
        d.qvel[s.dof_index] = V[0]
        mj.mj_forward(m, d)
        sub = int(round(DT / m.opt.timestep))
        qi, vi = s.qpos_index, s.dof_index
        b, bv = s._base_q, s._base_v
        gh = self._ball["ghost"]
        closest, touched, track = np.inf, False, 0.0
        hand, ball, states = [], [], []
        for t in range(n_frames):
            for k in range(sub):
                w = k / sub
                qd = (1 - w) * P[t] + w * P[t + 1]
                vd = (1 - w) * V[t] + w * V[t + 1]
                ad = (1 - w) * Acc[t] + w * Acc[t + 1]
                d.qpos[b : b + 3] = qd[:3]
                d.qpos[b + 3 : b + 7] = [qd[6], qd[3], qd[4], qd[5]]
                d.qvel[bv : bv + 3] = (P[t + 1, :3] - P[t, :3]) / DT
                d.qvel[bv + 3 : bv + 6] = 0.0
                d.qacc[:] = 0.0
                d.qacc[vi] = ad + self.kp * (qd[7:] - d.qpos[qi]) + self.kv * (vd - d.qvel[vi])
                mj.mj_inverse(m, d)
                d.ctrl[:] = d.qfrc_inverse[vi]
                mj.mj_step(m, d)
                for c in d.contact[: d.ncon]:
                    if {int(c.geom1), int(c.geom2)} == {self._pad, self._ball_geom}:
                        touched = True
                closest = min(closest, float(np.linalg.norm(d.site_xpos[self._site] - d.qpos[gh : gh + 3])))
            err = np.abs(d.qpos[qi] - P[t + 1, 7:])
            if err.max() > track:
                track, self.worst_joint = float(err.max()), s.joint_names[int(err.argmax())]
            hand.append(d.site_xpos[self._site].copy())
            ball.append(d.qpos[self._ball["ball"] : self._ball["ball"] + 3].copy())
            if frames_every and t % frames_every == 0:
                states.append(d.qpos.copy())
        return {
            "closest": closest,
            "touched": touched,
            "tracking_error": track,
            "hand": np.array(hand),
            "ball": np.array(ball),
            "states": states,
        }
