"""
Seed 001's sequential Monte Carlo controller and seed 001 eq. 11 (cpp/include/hmmotion/control)
"""

from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing

__all__: list[str] = [
    "CommandGains",
    "ContactSelection",
    "ContactSelectionSettings",
    "ParticleController",
    "ParticleSettings",
    "command_torque",
]

class ParticleSettings:
    """
    Settings of the particle filter (C++ control::ParticleSettings, seed 001 sec. 3.2). Fields are checked when a controller is built from them. Per-joint fields take one value (every joint) or nv values.
    """
    def __init__(self) -> None: ...
    def __repr__(self) -> str: ...
    @property
    def dt(self) -> float:
        """
        the reference period (s), > 0
        """
    @dt.setter
    def dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def dynamics(self) -> str:
        """
        seed 001 eq. 4's inverse dynamics: "auto", "chain" or "pinocchio"
        """
    @dynamics.setter
    def dynamics(self, arg1: str) -> None: ...
    @property
    def kd(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        seed 001 eq. 3 Kd (1/s), one value or nv; empty: zeros
        """
    @kd.setter
    def kd(self, arg1: typing.Any) -> None: ...
    @property
    def kp(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        seed 001 eq. 3 Kp (1/s^2), one value or nv; empty: zeros
        """
    @kp.setter
    def kp(self, arg1: typing.Any) -> None: ...
    @property
    def n_particles(self) -> int:
        """
        N, >= 1
        """
    @n_particles.setter
    def n_particles(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def n_threads(self) -> int:
        """
        threads per step, 1..256
        """
    @n_threads.setter
    def n_threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def seed(self) -> int:
        """
        seeds every RNG stream
        """
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def torque_noise(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        model-error variance added to the torque block in seed 001 eq. 5 (N^2 m^2), one value or nv
        """
    @torque_noise.setter
    def torque_noise(self, arg1: typing.Any) -> None: ...
    @property
    def weighting(self) -> str:
        """
        "joint" (seed 001 eq. 5 as printed) or "conditional" (the proposal divided out)
        """
    @weighting.setter
    def weighting(self, arg1: str) -> None: ...
    @property
    def wrench(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        F_des (6): the wrench the environment applies to the robot at the contact frame, world axes
        """
    @wrench.setter
    def wrench(self, arg1: typing.Any) -> None: ...
    @property
    def wrench_profile(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (K, each in [0, 1]) the fraction of the wrench per HMM state; empty: 1 in every state
        """
    @wrench_profile.setter
    def wrench_profile(self, arg1: typing.Any) -> None: ...

class CommandGains:
    """
    Gains of seed 001 eq. 11 (C++ control::CommandGains): Kp, Kd, the diagonal of W_theta (one value or nv each) and dt. Checked when used.
    """
    def __init__(self) -> None: ...
    def __repr__(self) -> str: ...
    @property
    def dt(self) -> float:
        """
        the reference period of theta_ref_dot = (theta_ref - theta) / dt (s)
        """
    @dt.setter
    def dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def kd(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Kd (N m s / rad), >= 0
        """
    @kd.setter
    def kd(self, arg1: typing.Any) -> None: ...
    @property
    def kp(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Kp (N m / rad), >= 0
        """
    @kp.setter
    def kp(self, arg1: typing.Any) -> None: ...
    @property
    def w_theta(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the diagonal of W_theta, each in [0, 1]; W_tau = I - W_theta
        """
    @w_theta.setter
    def w_theta(self, arg1: typing.Any) -> None: ...

class ContactSelectionSettings:
    """
    Settings of the contact-normal selection (C++ control::ContactSelectionSettings). Checked when used.
    """
    def __init__(self) -> None: ...
    def __repr__(self) -> str: ...
    @property
    def contact_stiffness(self) -> float:
        """
        k (N/m) of the impact-aware approach: normal damping max(damping, damping_ratio 2 sqrt(k Lambda_n)); 0: off
        """
    @contact_stiffness.setter
    def contact_stiffness(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def correction_iterations(self) -> int:
        """
        Newton steps of the exact depth correction after the linear one (0: off, at most 10)
        """
    @correction_iterations.setter
    def correction_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def damping(self) -> float:
        """
        b (N s / m) along the normal, >= 0
        """
    @damping.setter
    def damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def damping_ratio(self) -> float:
        """
        zeta of the impact-aware approach's damping, >= 0
        """
    @damping_ratio.setter
    def damping_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def depth_gravity(self) -> bool:
        """
        add W_tau (G(theta) - G(theta_c)) to seed 001 eq. 11's torque (the particle controller)
        """
    @depth_gravity.setter
    def depth_gravity(self, arg0: bool) -> None: ...
    @property
    def hold_timeout(self) -> float:
        """
        s: the longest hold, > 0
        """
    @hold_timeout.setter
    def hold_timeout(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def hold_until_contact(self) -> bool:
        """
        hold the particle controller's references from sigma = 1 until the contact observer says the pen touches (at most hold_timeout s)
        """
    @hold_until_contact.setter
    def hold_until_contact(self, arg0: bool) -> None: ...
    @property
    def release_force_time(self) -> float:
        """
        s: the gentle release ramps the pressing force to 0 over this time before sigma falls; 0: off
        """
    @release_force_time.setter
    def release_force_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def release_time(self) -> float:
        """
        s: the depth correction fades out over this time after contact, >= 0
        """
    @release_time.setter
    def release_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def switch_time(self) -> float:
        """
        s: sigma ramps over this time, >= 0
        """
    @switch_time.setter
    def switch_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class ParticleController:
    """
    The particle filter of seed 001 sec. 3.2 at the reference period dt and seed 001 eq. 11 at every call. Sizes: angles, velocities, torques (nv); wrench (6, world axes, what the environment applies to the robot).
    """
    def __call__(
        self, t: typing.SupportsFloat | typing.SupportsIndex, q: typing.Any, v: typing.Any
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        tau_in (nv) of seed 001 eq. 11 at time t (s) for the measured q, v (nv); a filter step runs first whenever t reaches the next reference instant. The signature of hmmotion.sim.run's controllers.
        """
    def __init__(
        self,
        hmm_json: str,
        urdf_path: str,
        locked_joints: collections.abc.Sequence[str],
        frame: str,
        settings: ParticleSettings,
        gains: CommandGains,
        ramp_references: bool = False,
        pd_gravity: bool = False,
        contact_selection: ContactSelectionSettings | None = None,
    ) -> None:
        """
        hmm_json: the HMM's JSON document; settings: ParticleSettings (frame is set from `frame`); gains: CommandGains; contact_selection: ContactSelectionSettings to turn the selection on, or None.
        """
    def reset(self, theta0: typing.Any, seed: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Start at time 0 from the measured angles theta0 (nv), reseeding.
        """
    def step(
        self, theta_prev: typing.Any, theta_prev2: typing.Any, vel_prev: typing.Any
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        One filter step by itself (seed 001 eqs. 3-9 and resampling) from theta_{t-1}, theta_{t-2} and the velocity at t-1 (nv each); returns (theta_ref, tau_ref).
        """
    @property
    def collapsed(self) -> bool: ...
    @property
    def contact_phase(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def effort_limits(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def ess(self) -> float: ...
    @property
    def log_weights(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def map_state(self) -> int: ...
    @property
    def max_log_weight(self) -> float: ...
    @property
    def n_particles(self) -> int: ...
    @property
    def n_threads(self) -> int: ...
    @property
    def n_updates(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def particle_angles(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def particle_states(self) -> numpy.typing.NDArray[numpy.int64]: ...
    @property
    def particle_torques(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def selection_state(self) -> dict:
        """
        The contact-normal selection's state after the last command (empty without the selection): sigma, correction_weight, press_weight, normal_damping (N s/m), contact_estimate (N, the contact observer), touched, holding.
        """
    @property
    def selection_weight(self) -> float: ...
    @property
    def tau_ref(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def theta_ref(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def torque_limited(self) -> bool:
        """
        Whether the last command was clamped to an effort limit.
        """
    @property
    def torque_limits(self) -> bool:
        """
        Clamp every command to the URDF effort limits (default True).
        """
    @torque_limits.setter
    def torque_limits(self, arg1: bool) -> None: ...
    @property
    def weights(self) -> numpy.typing.NDArray[numpy.float64]: ...

class ContactSelection:
    """
    The contact-normal selection of seed 001 eq. 11 (cpp/include/hmmotion/control/contact_selection.hpp) around any seed 001 eq. 11 controller: correct() the measurement, compute tau_11 on it, then apply().
    """
    def __init__(
        self,
        urdf_path: str,
        locked_joints: collections.abc.Sequence[str],
        frame: str,
        normal: typing.Any,
        settings: ContactSelectionSettings = ...,
    ) -> None: ...
    def apply(
        self, theta: typing.Any, vel: typing.Any, tau_11: typing.Any, force: typing.SupportsFloat | typing.SupportsIndex
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    def correct(
        self,
        t: typing.SupportsFloat | typing.SupportsIndex,
        phase: typing.SupportsFloat | typing.SupportsIndex,
        theta: typing.Any,
        vel: typing.Any,
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        Step the selection weight to t from the contact-phase estimate and return the corrected (theta, vel).
        """
    def reset(self, t0: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None: ...
    def set_anchor(self, theta_ref: typing.Any) -> None: ...
    @property
    def contact_estimate(self) -> float: ...
    @property
    def correction_weight(self) -> float: ...
    @property
    def effective_mass(self) -> float: ...
    @property
    def normal_damping(self) -> float: ...
    @property
    def press_weight(self) -> float: ...
    @property
    def sigma(self) -> float: ...
    @property
    def touched(self) -> bool: ...

def command_torque(
    theta_ref: typing.Any, tau_ref: typing.Any, theta: typing.Any, vel: typing.Any, gains: CommandGains
) -> numpy.typing.NDArray[numpy.float64]:
    """
    Seed 001 eq. 11: W_theta {Kp (theta_ref - theta) + Kd ((theta_ref - theta) / dt - vel)} + (I - W_theta) tau_ref (nv), with the CommandGains `gains`.
    """
