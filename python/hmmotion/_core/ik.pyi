"""
Constrained inverse kinematics (cpp/include/hmmotion/ik)
"""

from __future__ import annotations
import numpy
import numpy.typing
import typing

__all__: list[str] = [
    "DifferentialIK",
    "DifferentialIKSettings",
    "PoseIK",
    "PoseIKResult",
    "PoseIKSettings",
    "StepResult",
    "convex_hull",
]

class PoseIKSettings:
    """
    Settings of PoseIK (C++ ik::PoseIKSettings); checked when a PoseIK is built.
    """
    def __init__(self) -> None: ...
    def __repr__(self) -> str: ...
    @property
    def attempt_iterations(self) -> int:
        """
        iterations before a restart
        """
    @attempt_iterations.setter
    def attempt_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def budget_s(self) -> float:
        """
        wall-clock budget per solve (s); <= 0: none
        """
    @budget_s.setter
    def budget_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def damping(self) -> float:
        """
        the constant damping
        """
    @damping.setter
    def damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def error_damping(self) -> float:
        """
        Sugihara's error-dependent damping factor
        """
    @error_damping.setter
    def error_damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def max_iterations(self) -> int:
        """
        iteration cap over all attempts; 0: none
        """
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def seed(self) -> int:
        """
        seeds the restarts' random joint vectors (reseeded every solve)
        """
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def stall_iterations(self) -> int:
        """
        iterations in a row with < 1 % progress before a restart
        """
    @stall_iterations.setter
    def stall_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def tolerance(self) -> float:
        """
        largest accepted |error| per component (m, rad)
        """
    @tolerance.setter
    def tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def weights(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (6) position x y z, rotation x y z; 0 drops a component
        """
    @weights.setter
    def weights(self, arg1: typing.Any) -> None: ...

class DifferentialIKSettings:
    """
    Settings of DifferentialIK (C++ ik::DifferentialIKSettings); checked when a DifferentialIK is built.
    """
    def __init__(self) -> None: ...
    def __repr__(self) -> str: ...
    @property
    def base_angular_velocity(self) -> float:
        """
        a floating base's step bound (rad/s per axis)
        """
    @base_angular_velocity.setter
    def base_angular_velocity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def base_linear_velocity(self) -> float:
        """
        a floating base's step bound (m/s per axis)
        """
    @base_linear_velocity.setter
    def base_linear_velocity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def damping(self) -> float:
        """
        mu: the Tikhonov term of every level's QP
        """
    @damping.setter
    def damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def dt(self) -> float:
        """
        s per step, for the velocity limits
        """
    @dt.setter
    def dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def position_limits(self) -> bool:
        """
        keep q inside the URDF limits
        """
    @position_limits.setter
    def position_limits(self, arg0: bool) -> None: ...
    @property
    def qp_eps(self) -> float:
        """
        ProxQP's absolute tolerance
        """
    @qp_eps.setter
    def qp_eps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def qp_max_iter(self) -> int:
        """
        ProxQP's iteration cap
        """
    @qp_max_iter.setter
    def qp_max_iter(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def velocity_limits(self) -> bool:
        """
        |dq_j| <= velocity_scale * v_max,j * dt
        """
    @velocity_limits.setter
    def velocity_limits(self, arg0: bool) -> None: ...
    @property
    def velocity_scale(self) -> float: ...
    @velocity_scale.setter
    def velocity_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class PoseIKResult:
    """
    The outcome of PoseIK.solve.
    """
    def __repr__(self) -> str: ...
    @property
    def error(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (6) position error (m), rotation vector error (rad), world axes
        """
    @property
    def iterations(self) -> int: ...
    @property
    def q(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (nq) the solution or the best q found
        """
    @property
    def residual(self) -> float:
        """
        max |error component| (m, rad) over the weighted ones
        """
    @property
    def restarts(self) -> int: ...
    @property
    def solved(self) -> bool: ...
    @property
    def status(self) -> str:
        """
        'solved', 'budget_exhausted' or 'infeasible'
        """
    @property
    def time_s(self) -> float: ...

class PoseIK:
    """
    Pose IK for one frame with joint limits as hard bounds: Levenberg-Marquardt with a box active set and random restarts inside a time budget (cpp/include/hmmotion/ik/pose_ik.hpp).
    """
    def __init__(self, robot: typing.Any, frame: typing.Any, settings: PoseIKSettings = ...) -> None:
        """
        robot: an hmmotion.robots.Robot with revolute, prismatic or continuous joints (a continuous joint is (cos, sin) in q); frame: name or index; settings: PoseIKSettings (checked here).
        """
    def solve(self, position: typing.Any, rotation: typing.Any, q0: typing.Any = None) -> PoseIKResult:
        """
        Solve for the frame at (position (3), rotation (3 x 3)) from q0 (nq; default the range midpoint).
        """
    def solve_batch(self, positions: typing.Any, rotations: typing.Any, q0: typing.Any = None) -> dict:
        """
        Solve T independent targets (positions (T x 3), rotations (T x 3 x 3)) from one start q0; returns a dict of q (T x nq), residual (T), time_s (T), status (T strings). Releases the GIL.
        """
    def track_path(self, positions: typing.Any, rotations: typing.Any, q0: typing.Any) -> dict:
        """
        Trajectory IK: each frame of the path seeded with the previous solution (continuous in joint space).
        """
    @property
    def budget_s(self) -> float: ...
    @property
    def frame(self) -> int: ...
    @property
    def lower(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def midpoint(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (nq) the middle of the joint ranges (TRAC-IK's benchmark seed)
        """
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def reach(self) -> tuple[numpy.typing.NDArray[numpy.float64], float]:
        """
        (centre (3), radius): a ball holding every reachable position of the frame
        """
    @property
    def sample_lower(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (nv) the box restarts draw each joint's coordinate from (a continuous joint's angle in [-pi, pi])
        """
    @property
    def sample_upper(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (nv) the upper side of the restarts' box
        """
    @property
    def settings(self) -> PoseIKSettings:
        """
        A copy of the PoseIKSettings in use.
        """
    @property
    def tolerance(self) -> float: ...
    @property
    def upper(self) -> numpy.typing.NDArray[numpy.float64]: ...

class StepResult:
    """
    The outcome of DifferentialIK.step.
    """
    def __repr__(self) -> str: ...
    @property
    def constraint_errors(self) -> list[float]: ...
    @property
    def dq(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (nv) the step
        """
    @property
    def equality_residual(self) -> float: ...
    @property
    def inequality_violation(self) -> float: ...
    @property
    def q(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (nq) q integrated by dq
        """
    @property
    def qp_iterations(self) -> int: ...
    @property
    def qp_status(self) -> int:
        """
        ProxQP's status of the last level (0 solved, 1 max iter, 2 primal infeasible, 3 closest feasible, 4 dual infeasible)
        """
    @property
    def status(self) -> str: ...
    @property
    def task_errors(self) -> list[float]: ...
    @property
    def time_s(self) -> float: ...

class DifferentialIK:
    """
    Differential IK: one prioritised QP per step (ProxQP) with tasks, hard equalities, joint position and velocity limits and the CoM over a support polygon (cpp/include/hmmotion/ik/differential_ik.hpp).
    """
    def __init__(self, robot: typing.Any, settings: DifferentialIKSettings = ...) -> None:
        """
        robot: an hmmotion.robots.Robot; settings: DifferentialIKSettings (checked here).
        """
    def add_com_task(
        self,
        target: typing.Any,
        weights: typing.Any = None,
        gain: typing.SupportsFloat | typing.SupportsIndex = 1.0,
        priority: typing.SupportsInt | typing.SupportsIndex = 0,
    ) -> int: ...
    def add_frame_constraint(
        self,
        frame: typing.Any,
        position: typing.Any,
        rotation: typing.Any,
        mask: typing.Any = None,
        gain: typing.SupportsFloat | typing.SupportsIndex = 1.0,
    ) -> int: ...
    def add_frame_task(
        self,
        frame: typing.Any,
        position: typing.Any,
        rotation: typing.Any,
        weights: typing.Any = None,
        gain: typing.SupportsFloat | typing.SupportsIndex = 1.0,
        priority: typing.SupportsInt | typing.SupportsIndex = 0,
    ) -> int: ...
    def add_posture_task(
        self,
        target: typing.Any,
        weights: typing.Any = None,
        gain: typing.SupportsFloat | typing.SupportsIndex = 1.0,
        priority: typing.SupportsInt | typing.SupportsIndex = 0,
    ) -> int: ...
    def add_relative_frame_task(
        self,
        frame: typing.Any,
        reference: typing.Any,
        position: typing.Any,
        rotation: typing.Any,
        weights: typing.Any = None,
        gain: typing.SupportsFloat | typing.SupportsIndex = 1.0,
        priority: typing.SupportsInt | typing.SupportsIndex = 0,
    ) -> int: ...
    def set_com_target(self, task: typing.SupportsInt | typing.SupportsIndex, target: typing.Any) -> None: ...
    def set_constraint_target(
        self, constraint: typing.SupportsInt | typing.SupportsIndex, position: typing.Any, rotation: typing.Any
    ) -> None: ...
    def set_frame_target(
        self, task: typing.SupportsInt | typing.SupportsIndex, position: typing.Any, rotation: typing.Any
    ) -> None: ...
    def set_posture_target(self, task: typing.SupportsInt | typing.SupportsIndex, target: typing.Any) -> None: ...
    def set_support_polygon(
        self, vertices: typing.Any, margin: typing.SupportsFloat | typing.SupportsIndex = 0.0
    ) -> None: ...
    def set_weights(self, task: typing.SupportsInt | typing.SupportsIndex, weights: typing.Any) -> None: ...
    def step(self, q: typing.Any) -> StepResult:
        """
        One QP step from q (nq).
        """
    def track_path(
        self,
        task: typing.SupportsInt | typing.SupportsIndex,
        positions: typing.Any,
        rotations: typing.Any,
        q0: typing.Any,
        max_steps: typing.SupportsInt | typing.SupportsIndex = 20,
        tol: typing.SupportsFloat | typing.SupportsIndex = 1e-06,
        postures: typing.Any = None,
        posture_task: typing.SupportsInt | typing.SupportsIndex = -1,
    ) -> dict:
        """
        Trajectory IK, whole body: moves frame task `task` along the path (positions T x 3, rotations T x 3 x 3) from q0, up to max_steps QP steps per frame; returns q (T x nq) and per-frame errors.
        """
    @property
    def num_constraints(self) -> int: ...
    @property
    def num_tasks(self) -> int: ...
    @property
    def settings(self) -> DifferentialIKSettings:
        """
        A copy of the DifferentialIKSettings in use.
        """
    @property
    def support_polygon(self) -> numpy.typing.NDArray[numpy.float64]: ...

def convex_hull(points: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Convex hull (counter-clockwise, k x 2) of 2-D points (n x 2).
    """
