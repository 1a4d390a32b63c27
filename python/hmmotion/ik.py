"""Constrained inverse kinematics (seed 003 sec. IV-D; seed 002's joint-space redundancy resolution).

Three tools over the robot layer (:mod:`hmmotion.robots`):

* :class:`PoseIK`: the joint vector that puts one frame at a pose (position, orientation or both, weighted),
  joint limits as hard bounds, Levenberg-Marquardt with random restarts inside a time budget::

      panda = robots.load("panda")
      ik = PoseIK(panda, "panda_hand_tcp")               # tolerance 1e-5, budget 5 ms
      r = ik.solve((position, rotation), q0=q)           # r.q, r.status, r.residual, r.iterations

* :class:`DifferentialIK`: one quadratic program per step (ProxQP) with tasks by priority and weight
  (:class:`FrameTask`, :class:`RelativeFrameTask`, :class:`ComTask`, :class:`PostureTask`), hard equalities
  (:class:`FrameConstraint`: feet fixed, a hand on a path), joint position and velocity limits and the CoM over a
  support polygon (:func:`feet_support_polygon`)::

      talos = load_talos(); q = talos_half_sitting(talos)
      dik = DifferentialIK(talos, dt=0.01)
      dik.add(FrameConstraint("left_sole_link", talos.frame_pose(q, "left_sole_link")))
      hand = dik.add(FrameTask("arm_right_7_link", target, priority=0))
      dik.add(PostureTask(q, weight=1e-2, priority=1))
      q = dik.step(q).q

* :func:`track_path`: trajectory IK, continuous in joint space, with the deviation per frame.

Poses are ``(position (3), rotation (3 x 3))`` pairs or 4 x 4 homogeneous matrices, world axes. Statuses are
``"solved"``, ``"budget_exhausted"`` and ``"infeasible"``: an unreachable target is a status, never an exception.
A start joint vector is ``q0``; ``random_state`` seeds the restarts. The method: ``docs/notes/ik.md``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from hmmotion._core import InvalidArgumentError
from hmmotion._core import ik as _ik
from hmmotion._validation import INT32_MAX, as_float_array, check_bool, check_float, check_int, check_seed

PoseIKResult = _ik.PoseIKResult
PoseIKSettings = _ik.PoseIKSettings
StepResult = _ik.StepResult
DifferentialIKSettings = _ik.DifferentialIKSettings
convex_hull = _ik.convex_hull

__all__ = [
    "PoseIK",
    "PoseIKResult",
    "PoseIKSettings",
    "DifferentialIK",
    "DifferentialIKSettings",
    "StepResult",
    "FrameTask",
    "RelativeFrameTask",
    "ComTask",
    "PostureTask",
    "FrameConstraint",
    "track_path",
    "feet_support_polygon",
    "convex_hull",
    "as_pose",
    "load_talos",
    "talos_half_sitting",
    "TALOS_SOLE_HALF_EXTENTS",
]

Pose = Union[Tuple[np.ndarray, np.ndarray], np.ndarray]


def as_pose(pose: Pose, arg: str = "target") -> Tuple[np.ndarray, np.ndarray]:
    """A pose as ``(position, rotation)`` arrays.

    Parameters
    ----------
    pose : tuple of (array of shape (3,), array of shape (3, 3)) or array of shape (4, 4)
        A (position, rotation) pair or a homogeneous matrix, world axes.
    arg : str
        The argument name used in error messages.

    Returns
    -------
    position : ndarray of shape (3,)
    rotation : ndarray of shape (3, 3)
        float64, C order.
    """
    if isinstance(pose, np.ndarray) and pose.shape == (4, 4):
        pose = as_float_array(pose, arg)
        return np.ascontiguousarray(pose[:3, 3]), np.ascontiguousarray(pose[:3, :3])
    try:
        p, R = pose
    except (TypeError, ValueError):
        raise InvalidArgumentError(f"{arg}: expected (position (3), rotation (3 x 3)) or a 4 x 4 matrix") from None
    return np.ascontiguousarray(as_float_array(p, arg)), np.ascontiguousarray(as_float_array(R, arg))


def _check_robot(robot, frame=None, check_frame: bool = False):
    from hmmotion.robots import Robot

    if not isinstance(robot, Robot):
        raise InvalidArgumentError(
            f"robot: expected an hmmotion.robots.Robot (hmmotion.robots.load(name)), got {type(robot).__name__}"
        )
    if check_frame and (isinstance(frame, bool) or not isinstance(frame, (str, int, np.integer))):
        raise InvalidArgumentError(f"frame: expected a frame name (str) or index (int), got {type(frame).__name__}")


def _q0(q0, seed, owner: str):
    """``q0`` unless the deprecated ``seed`` was given for it (then ``seed``, with a DeprecationWarning)."""
    if seed is None:
        return q0
    warnings.warn(
        f"{owner}: the start joint vector is `q0` now, `seed` is deprecated", DeprecationWarning, stacklevel=3
    )
    return seed


class PoseIK:
    """Pose IK for one frame with joint limits as hard bounds (``cpp/include/hmmotion/ik/pose_ik.hpp``).

    Levenberg-Marquardt with a box active set and random restarts inside a time budget (seed 003 sec. IV-D, one
    frame at a time).

    Parameters
    ----------
    robot : hmmotion.robots.Robot
        A fixed-base robot whose joints are revolute, prismatic or continuous (a continuous joint is
        (cos, sin) in q, so nq > nv: the step is taken on the configuration manifold and only bounded joints are
        clamped; Kinova Jaco2 of example-robot-data has three). Floating bases are refused: use
        :class:`DifferentialIK`.
    frame : str or int
        The frame to place, by name or index.
    tolerance : float
        Largest accepted |error| per component (m, rad), > 0.
    budget_s : float
        Wall-clock budget per solve (s), restarts included; 0: none (then ``max_iterations`` bounds it).
    max_iterations : int
        An iteration cap over all attempts (0 = none; with ``budget_s=0`` the solve is deterministic).
    weights : array of shape (6,), optional
        Position x y z, rotation x y z; 0 drops a component (default: all ones).
    error_damping, damping : float
        The damping lambda = error_damping e'We + damping.
    attempt_iterations, stall_iterations : int
        An attempt restarts after ``attempt_iterations``, or after ``stall_iterations`` in a row with < 1 %
        progress.
    random_state : int
        Seeds the restarts' random stream (reseeded every solve), in [0, 2**64).
    seed : int, optional
        Deprecated alias of ``random_state``.
    """

    def __init__(
        self,
        robot,
        frame,
        tolerance: float = 1e-5,
        budget_s: float = 0.005,
        max_iterations: int = 0,
        weights=None,
        error_damping: float = 0.1,
        damping: float = 1e-10,
        attempt_iterations: int = 30,
        stall_iterations: int = 4,
        random_state: int = 0,
        seed: Optional[int] = None,
    ):
        _check_robot(robot, frame, check_frame=True)
        if seed is not None:
            warnings.warn("PoseIK: `seed` is deprecated, use `random_state`", DeprecationWarning, stacklevel=2)
            random_state = check_seed(seed, "seed")
        s = PoseIKSettings()
        s.tolerance, s.budget_s = check_float(tolerance, "tolerance", 0.0), check_float(budget_s, "budget_s", 0.0)
        s.error_damping = check_float(error_damping, "error_damping", 0.0)
        s.damping = check_float(damping, "damping", 0.0)
        s.max_iterations = check_int(max_iterations, "max_iterations", 0)
        s.attempt_iterations = check_int(attempt_iterations, "attempt_iterations", 0)
        s.stall_iterations = check_int(stall_iterations, "stall_iterations", 0)
        s.seed = check_seed(random_state, "random_state")
        if weights is not None:
            s.weights = as_float_array(weights, "weights")
        self.robot = robot
        self.random_state = s.seed
        self._s = _ik.PoseIK(robot, frame, s)
        # bound method: one attribute lookup less per call on the hot path
        self._solve = self._s.solve

    @property
    def settings(self) -> PoseIKSettings:
        """A copy of the :class:`PoseIKSettings` in use."""
        return self._s.settings

    @property
    def lower(self) -> np.ndarray:
        """(nq) the lower joint limits used for q (-inf for a continuous joint's (cos, sin) entries)."""
        return self._s.lower

    @property
    def upper(self) -> np.ndarray:
        """(nq) the upper joint limits used for q."""
        return self._s.upper

    @property
    def midpoint(self) -> np.ndarray:
        """(nq) the middle of the joint ranges: TRAC-IK's benchmark start, the default ``q0`` (a continuous
        joint at angle 0, (cos, sin) = (1, 0))."""
        return self._s.midpoint

    @property
    def reach(self) -> Tuple[np.ndarray, float]:
        """(centre (3), radius): every position of the frame lies in this ball; targets outside are infeasible."""
        return self._s.reach

    def solve(self, target: Pose, q0=None, seed=None) -> PoseIKResult:
        """Solve for the frame at ``target``.

        Parameters
        ----------
        target : pose
            A (position, rotation) pair or a 4 x 4 matrix (see :func:`as_pose`).
        q0 : array of shape (nq,), optional
            The start joint vector (default: the midpoint of the joint ranges); clamped into the limits, a
            continuous joint's (cos, sin) pair normalised.
        seed : array of shape (nq,), optional
            Deprecated alias of ``q0``.

        Returns
        -------
        PoseIKResult
            q, status, residual, error, iterations, restarts, time_s; an unreachable target is a status.
        """
        if seed is not None:
            q0 = _q0(q0, seed, "PoseIK.solve")
        if type(target) is tuple and len(target) == 2:
            return self._solve(target[0], target[1], q0)
        p, R = as_pose(target)
        return self._solve(p, R, q0)

    def solve_batch(self, positions, rotations, q0=None, seed=None) -> Dict[str, np.ndarray]:
        """Independent targets, each solved from the same start; the GIL is released.

        Parameters
        ----------
        positions : array of shape (T, 3)
        rotations : array of shape (T, 3, 3)
        q0 : array of shape (nq,), optional
            The start joint vector of every solve (default: the midpoint of the joint ranges).
        seed : array of shape (nq,), optional
            Deprecated alias of ``q0``.

        Returns
        -------
        dict
            q (T x nq), residual (T), time_s (T), status (T strings).
        """
        q0 = _q0(q0, seed, "PoseIK.solve_batch")
        return self._s.solve_batch(np.asarray(positions, dtype=float), np.asarray(rotations, dtype=float), q0)

    def track_path(self, positions, rotations, q0) -> Dict[str, np.ndarray]:
        """Trajectory IK: frame t starts from frame t-1's solution. See :func:`track_path`.

        Parameters
        ----------
        positions : array of shape (T, 3)
        rotations : array of shape (T, 3, 3)
        q0 : array of shape (nq,)
            The start joint vector of the first frame.

        Returns
        -------
        dict
            As :func:`track_path`.
        """
        return self._s.track_path(
            np.asarray(positions, dtype=float), np.asarray(rotations, dtype=float), np.asarray(q0, dtype=float)
        )


# --- differential IK: a small task API ------------------------------------------------------------------------


@dataclass
class FrameTask:
    """A soft task: move ``frame`` to ``target``.

    Parameters
    ----------
    frame : str or int
        The frame to move.
    target : pose
        Its world pose.
    weights : array of shape (6,), optional
        Per-row weights, position x y z then rotation x y z (default: all ones; 0 drops a row).
    gain : float
        The fraction of the error removed in one step, (0, 1].
    priority : int
        0 is the highest; tasks of one priority are traded off by their weights.
    """

    frame: Union[str, int]
    target: Pose
    weights: Optional[Sequence[float]] = None
    gain: float = 1.0
    priority: int = 0


@dataclass
class RelativeFrameTask:
    """A soft task: hold ``frame`` at ``target`` expressed in ``reference``'s frame (e.g. a hand relative to the
    other).

    Parameters
    ----------
    frame, reference : str or int
        The frame to move and the frame ``target`` is expressed in.
    target : pose
        The pose of ``frame`` in ``reference``.
    weights, gain, priority
        As in :class:`FrameTask`.
    """

    frame: Union[str, int]
    reference: Union[str, int]
    target: Pose
    weights: Optional[Sequence[float]] = None
    gain: float = 1.0
    priority: int = 0


@dataclass
class ComTask:
    """A soft task: move the centre of mass to ``target``.

    Parameters
    ----------
    target : array of shape (3,)
        The CoM position, world axes.
    weights : array of shape (3,), optional
        Per-axis weights.
    gain, priority
        As in :class:`FrameTask`.
    """

    target: Sequence[float]
    weights: Optional[Sequence[float]] = None
    gain: float = 1.0
    priority: int = 0


@dataclass
class PostureTask:
    """A soft task: move towards a configuration, e.g. an HMM-generated body posture (seed 003's B-HMM, seed 002's
    joint-space trajectory).

    Parameters
    ----------
    target : array of shape (nq,)
        The configuration.
    weight : float
        One weight for every joint (a floating base's 6 rows get 0).
    weights : array of shape (nv,), optional
        Per-joint weights, instead of ``weight``.
    gain, priority
        As in :class:`FrameTask`.
    """

    target: Sequence[float]
    weight: float = 1.0
    weights: Optional[Sequence[float]] = None
    gain: float = 1.0
    priority: int = 0


@dataclass
class FrameConstraint:
    """A hard equality: ``frame`` at ``target`` on the rows selected by ``mask``.

    Parameters
    ----------
    frame : str or int
        The constrained frame (a foot on the ground, a hand on a path).
    target : pose
        Its world pose.
    mask : array of shape (6,), optional
        1 selects a row (position x y z, rotation x y z), 0 leaves it free (default: all rows).
    gain : float
        The fraction of the error removed in one step.
    """

    frame: Union[str, int]
    target: Pose
    mask: Optional[Sequence[float]] = None
    gain: float = 1.0


class DifferentialIK:
    """Differential IK, one prioritised QP per step (``cpp/include/hmmotion/ik/differential_ik.hpp``).

    Parameters
    ----------
    robot : hmmotion.robots.Robot
        The robot (fixed or floating base).
    dt : float
        Seconds per step: the velocity limits allow v_max * velocity_scale * dt per step.
    position_limits, velocity_limits : bool
        Toggle the joint bounds (and, for a floating base, the base step bounds).
    velocity_scale : float
        Scales the URDF velocity limits.
    base_linear_velocity, base_angular_velocity : float
        A floating base's step bounds (m/s, rad/s per axis).
    damping : float
        The Tikhonov term that keeps each QP strictly convex and fixes the step's null-space part (ProxQP
        resolves it to about qp_eps / damping).
    qp_eps : float
        ProxQP's absolute tolerance.
    qp_max_iter : int
        ProxQP's iteration cap.
    """

    def __init__(
        self,
        robot,
        dt: float = 0.01,
        position_limits: bool = True,
        velocity_limits: bool = True,
        velocity_scale: float = 1.0,
        base_linear_velocity: float = 1.0,
        base_angular_velocity: float = 2.0,
        damping: float = 1e-4,
        qp_eps: float = 1e-10,
        qp_max_iter: int = 2000,
    ):
        _check_robot(robot)
        s = DifferentialIKSettings()
        s.dt = check_float(dt, "dt", 0.0)
        s.velocity_scale = check_float(velocity_scale, "velocity_scale", 0.0)
        s.base_linear_velocity = check_float(base_linear_velocity, "base_linear_velocity", 0.0)
        s.base_angular_velocity = check_float(base_angular_velocity, "base_angular_velocity", 0.0)
        s.damping, s.qp_eps = check_float(damping, "damping", 0.0), check_float(qp_eps, "qp_eps", 0.0)
        s.qp_max_iter = check_int(qp_max_iter, "qp_max_iter", 1, INT32_MAX)
        s.position_limits = check_bool(position_limits, "position_limits")
        s.velocity_limits = check_bool(velocity_limits, "velocity_limits")
        self.robot = robot
        self._d = _ik.DifferentialIK(robot, s)
        self.tasks: List[object] = []
        self.constraints: List[FrameConstraint] = []

    @property
    def settings(self) -> DifferentialIKSettings:
        """A copy of the :class:`DifferentialIKSettings` in use."""
        return self._d.settings

    def add(self, item) -> int:
        """Add a task or a hard constraint.

        Parameters
        ----------
        item : FrameTask, RelativeFrameTask, ComTask, PostureTask or FrameConstraint

        Returns
        -------
        int
            Its index (tasks and constraints are counted separately).
        """
        d = self._d
        w = lambda x: None if x is None else np.asarray(x, dtype=float)  # noqa: E731
        if isinstance(item, FrameTask):
            p, R = as_pose(item.target)
            i = d.add_frame_task(item.frame, p, R, w(item.weights), item.gain, item.priority)
        elif isinstance(item, RelativeFrameTask):
            p, R = as_pose(item.target)
            i = d.add_relative_frame_task(item.frame, item.reference, p, R, w(item.weights), item.gain, item.priority)
        elif isinstance(item, ComTask):
            i = d.add_com_task(np.asarray(item.target, dtype=float), w(item.weights), item.gain, item.priority)
        elif isinstance(item, PostureTask):
            weights = w(item.weights)
            if weights is None:
                weights = np.full(self.robot.nv, float(item.weight))
                if self.robot.floating_base:
                    weights[:6] = 0.0
            i = d.add_posture_task(np.asarray(item.target, dtype=float), weights, item.gain, item.priority)
        elif isinstance(item, FrameConstraint):
            p, R = as_pose(item.target)
            i = d.add_frame_constraint(item.frame, p, R, w(item.mask), item.gain)
            self.constraints.append(item)
            return i
        else:
            raise InvalidArgumentError(f"item: expected a task or a FrameConstraint, got {type(item).__name__}")
        self.tasks.append(item)
        return i

    def set_target(self, task: int, target) -> None:
        """Retarget a task.

        Parameters
        ----------
        task : int
            The task's index (from :meth:`add`).
        target
            A pose for frame tasks, 3 values for the CoM, nq values for a posture.
        """
        t = self.tasks[task]
        if isinstance(t, (FrameTask, RelativeFrameTask)):
            p, R = as_pose(target)
            self._d.set_frame_target(task, p, R)
        elif isinstance(t, ComTask):
            self._d.set_com_target(task, np.asarray(target, dtype=float))
        else:
            self._d.set_posture_target(task, np.asarray(target, dtype=float))

    def set_weights(self, task: int, weights) -> None:
        """New per-row weights (m values, >= 0) for task ``task``."""
        self._d.set_weights(task, np.asarray(weights, dtype=float))

    def set_constraint_target(self, constraint: int, target: Pose) -> None:
        """New world pose ``target`` for hard constraint ``constraint`` (its index from :meth:`add`)."""
        p, R = as_pose(target)
        self._d.set_constraint_target(constraint, p, R)

    def set_support_polygon(self, vertices, margin: float = 0.0) -> None:
        """Keep the CoM's ground projection inside a polygon.

        Parameters
        ----------
        vertices : array of shape (k, 2)
            World x y points, k >= 3, any order (their convex hull is used); an empty array removes the polygon.
        margin : float
            Metres the hull is shrunk by.
        """
        self._d.set_support_polygon(np.asarray(vertices, dtype=float), margin)

    @property
    def support_polygon(self) -> np.ndarray:
        """(k x 2) the support polygon's hull, counter-clockwise (0 rows without one)."""
        return self._d.support_polygon

    def step(self, q) -> StepResult:
        """One QP step from ``q`` (nq).

        Returns
        -------
        StepResult
            q, dq, status, equality_residual, inequality_violation, task_errors, constraint_errors,
            qp_iterations, time_s.
        """
        return self._d.step(as_float_array(q, "q"))

    def track_path(
        self,
        task: int,
        positions,
        rotations,
        q0,
        max_steps: int = 20,
        tol: float = 1e-6,
        postures=None,
        posture_task: int = -1,
    ) -> Dict[str, np.ndarray]:
        """Trajectory IK, whole body: frame task ``task`` follows the path. See :func:`track_path`."""
        return self._d.track_path(
            task,
            np.asarray(positions, dtype=float),
            np.asarray(rotations, dtype=float),
            np.asarray(q0, dtype=float),
            max_steps,
            tol,
            None if postures is None else np.asarray(postures, dtype=float),
            posture_task,
        )


def track_path(
    solver: Union[PoseIK, DifferentialIK],
    path,
    q0,
    task: int = 0,
    max_steps: int = 20,
    tol: float = 1e-6,
    postures=None,
    posture_task: int = -1,
) -> Dict[str, np.ndarray]:
    """Trajectory IK: track a Cartesian path frame by frame from the start posture q0, continuous in joint space.

    With a :class:`PoseIK` each frame starts from the previous solution; with a :class:`DifferentialIK` frame task
    ``task`` follows the path with up to ``max_steps`` QP steps per frame (hard constraints and limits kept),
    optionally retargeting posture task ``posture_task`` to ``postures`` frame by frame (seed 003 sec. IV-D).

    Parameters
    ----------
    solver : PoseIK or DifferentialIK
    path : tuple of (array of shape (T, 3), array of shape (T, 3, 3)) or sequence of poses
    q0 : array of shape (nq,)
        The start joint vector.
    task : int
        DifferentialIK only: the frame task that follows the path.
    max_steps : int
        DifferentialIK only: QP steps per frame at most.
    tol : float
        DifferentialIK only: the position (m) and rotation (rad) error at which a frame is done.
    postures : array of shape (T, nq), optional
        DifferentialIK only: per-frame targets of posture task ``posture_task`` (seed 003's HMM-associated
        posture).
    posture_task : int
        DifferentialIK only: the posture task to retarget (-1: none).

    Returns
    -------
    dict
        q (T x nq), position_error and rotation_error (T; m, rad), constraint_error (T), com_margin (T; m inside
        the support polygon, NaN without one), steps (T), status (T; 0 solved, 1 budget exhausted,
        2 infeasible), max_joint_jump (rad), time_s.
    """
    if isinstance(path, tuple) and len(path) == 2 and np.ndim(path[1]) == 3:
        positions, rotations = path
    else:
        poses = [as_pose(p, "path") for p in path]
        positions = np.array([p for p, _ in poses])
        rotations = np.array([R for _, R in poses])
    if isinstance(solver, PoseIK):
        return solver.track_path(positions, rotations, q0)
    return solver.track_path(task, positions, rotations, q0, max_steps, tol, postures, posture_task)


# --- humanoid helpers -------------------------------------------------------------------------------------------

#: Talos's sole rectangle around left_sole_link / right_sole_link: (back, front, half width) in m.
TALOS_SOLE_HALF_EXTENTS = (0.10, 0.11, 0.065)


def feet_support_polygon(
    robot,
    q,
    feet: Sequence[str] = ("left_sole_link", "right_sole_link"),
    extents: Tuple[float, float, float] = TALOS_SOLE_HALF_EXTENTS,
) -> np.ndarray:
    """The support polygon of flat feet.

    Parameters
    ----------
    robot : hmmotion.robots.Robot
    q : array of shape (nq,)
        The configuration.
    feet : sequence of str
        The foot frames.
    extents : tuple of float
        (back, front, half width) of each sole's rectangle around its frame, m.

    Returns
    -------
    ndarray of shape (k, 2)
        The convex hull (counter-clockwise, world x y) of every sole's rectangle.
    """
    back, front, half = extents
    pts = []
    for foot in feet:
        p, R = robot.frame_pose(q, foot)
        for dx in (-back, front):
            for dy in (-half, half):
                pts.append((p + R @ np.array([dx, dy, 0.0]))[:2])
    return convex_hull(np.array(pts))


def load_talos():
    """Talos on a free-flyer base.

    Returns
    -------
    hmmotion.robots.Robot
        example-robot-data's talos_reduced.urdf: nq 39, nv 38.
    """
    from hmmotion import robots

    return robots.Robot(f"{robots.robots_dir()}/talos_data/robots/talos_reduced.urdf", floating_base=True)


#: example-robot-data's half-sitting posture of Talos (talos.srdf), by joint name; the base at z = 1.01927 m.
_TALOS_HALF_SITTING = {
    "arm_left_1_joint": 0.25847,
    "arm_left_2_joint": 0.173046,
    "arm_left_3_joint": -0.0002,
    "arm_left_4_joint": -0.525366,
    "arm_left_7_joint": 0.1,
    "arm_right_1_joint": -0.25847,
    "arm_right_2_joint": -0.173046,
    "arm_right_3_joint": 0.0002,
    "arm_right_4_joint": -0.525366,
    "arm_right_7_joint": 0.1,
    "leg_left_3_joint": -0.411354,
    "leg_left_4_joint": 0.859395,
    "leg_left_5_joint": -0.448041,
    "leg_left_6_joint": -0.001708,
    "leg_right_3_joint": -0.411354,
    "leg_right_4_joint": 0.859395,
    "leg_right_5_joint": -0.448041,
    "leg_right_6_joint": -0.001708,
    "torso_2_joint": 0.006761,
}


def talos_half_sitting(robot) -> np.ndarray:
    """Talos's half-sitting configuration.

    Parameters
    ----------
    robot : hmmotion.robots.Robot
        From :func:`load_talos`.

    Returns
    -------
    ndarray of shape (nq,)
    """
    q = robot.neutral()
    q[2] = 1.01927
    names = robot.joint_names
    for k, name in enumerate(names):
        if name in _TALOS_HALF_SITTING:
            q[robot.joint_q_index[k]] = _TALOS_HALF_SITTING[name]
    return q
