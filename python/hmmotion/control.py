"""Seed 001's sequential Monte Carlo (particle) controller and its baseline, on the compiled core.

>>> from hmmotion.control import ParticleController
>>> ctl = ParticleController(hmm, robot="panda", wrench=[-10, 0, 0, 0, 0, 0], n_particles=500)
>>> ctl.reset(q0, random_state=1)
>>> rec = hmmotion.sim.run(scene, ctl, duration=8.0, control_rate=1000.0, q0=q0)   # ctl(t, q, v) -> tau

The HMM is over x = [joint angles (nv), joint torques (nv)] sampled every ``dt`` seconds. Every ``dt`` the filter
(seed 001 sec. 3.2) turns the measured angles into reference angles and torques; every call applies seed 001
seed 001 eq. 11, tau_in = W_theta {Kp (theta_ref - theta) + Kd (theta_ref_dot - theta_dot)} + (I - W_theta) tau_ref.
The baseline of the paper (Monte Carlo sampling from the HMM without the equation of motion, then seed 001 eq. 11)
is :func:`monte_carlo_references` with :class:`ReferenceController`. Derivations and measurements behind the
options: ``docs/notes/control.md``.
"""

from __future__ import annotations

import warnings
from typing import Any, Optional, Tuple

import numpy as np

from hmmotion import limits, robots
from hmmotion._core import InvalidArgumentError
from hmmotion._core import control as _control
from hmmotion._validation import INT32_MAX, as_float_array, check_bool, check_float, check_int, check_seed

__all__ = [
    "CommandGains",
    "ContactSelection",
    "ContactSelectionSettings",
    "ParticleController",
    "ParticleSettings",
    "ReferenceController",
    "command_gains",
    "command_torque",
    "monte_carlo_references",
]

ParticleSettings = _control.ParticleSettings
CommandGains = _control.CommandGains
ContactSelectionSettings = _control.ContactSelectionSettings


def _deprecated_seed(seed, random_state, owner: str):
    """``random_state`` unless the deprecated ``seed`` was given (then ``seed``, with a DeprecationWarning)."""
    if seed is None:
        return random_state
    warnings.warn(f"{owner}: `seed` is deprecated, use `random_state`", DeprecationWarning, stacklevel=3)
    return check_seed(seed, "seed")


def command_gains(kp=100.0, kd=10.0, w_theta=0.5, dt: float = 0.1) -> CommandGains:
    """The :class:`CommandGains` of seed 001 eq. 11 from keyword values.

    Parameters
    ----------
    kp, kd : float or array of shape (nv,)
        The PD gains (N m / rad, N m s / rad), >= 0.
    w_theta : float or array of shape (nv,)
        The diagonal of W_theta, each in [0, 1]; W_tau = I - W_theta.
    dt : float
        The reference period (s) of theta_ref_dot = (theta_ref - theta) / dt.

    Returns
    -------
    CommandGains
        Checked when used (the sizes against nv).
    """
    g = CommandGains()
    g.kp, g.kd, g.w_theta = _g(kp, arg="kp"), _g(kd, arg="kd"), _g(w_theta, arg="w_theta")
    g.dt = check_float(dt, "dt")
    return g


def command_torque(
    theta_ref,
    tau_ref,
    theta,
    vel,
    kp=100.0,
    kd=10.0,
    w_theta=0.5,
    dt: float = 0.1,
    gains: Optional[CommandGains] = None,
) -> np.ndarray:
    """Seed 001 eq. 11: tau_in = W_theta {Kp (theta_ref - theta) + Kd ((theta_ref - theta) / dt - vel)} +
    (I - W_theta) tau_ref.

    Parameters
    ----------
    theta_ref, tau_ref, theta, vel : array of shape (nv,)
        Reference angles and torques, measured angles and velocities.
    kp, kd, w_theta, dt
        The gains, as in :func:`command_gains`; ignored when ``gains`` is given.
    gains : CommandGains, optional
        Prebuilt gains (faster in a loop).

    Returns
    -------
    ndarray of shape (nv,)
        The joint torque command.
    """
    if gains is None:
        gains = command_gains(kp, kd, w_theta, dt)
    return _control.command_torque(theta_ref, tau_ref, theta, vel, gains)


class ContactSelection:
    """The contact-normal selection around any seed 001 eq. 11 controller (an hmmotion extension; C++
    ``control::ContactSelection``): :meth:`correct` the measurement, compute tau_11 on it, then :meth:`apply`.

    Parameters
    ----------
    urdf_path : str
        The robot's URDF (e.g. ``hmmotion.robots.urdf_path("panda")``).
    locked_joints : list of str
        Joints locked at their neutral position (e.g. ``hmmotion.robots.spec("panda").locked_joints``).
    frame : str
        The contact frame.
    normal : array of shape (3,)
        The direction the robot presses in (world axes, any non-zero length).
    damping : float
        b (N s / m) along the normal while selected: the approach speed is force / b.
    switch_time : float
        Seconds over which the selection weight sigma ramps between 0 and 1.
    release_time : float
        Seconds over which the depth correction fades out after contact.
    contact_stiffness : float, default 0.0
        k (N/m) of the impact-aware approach (an hmmotion extension, 0 = off): while selected the normal damping is
        max(damping, damping_ratio 2 sqrt(k Lambda_n)), so the pen meets a board of that stiffness without a
        force overshoot (docs/notes/control.md).
    damping_ratio : float, default 1.0
        zeta of that damping.
    release_force_time : float, default 0.0
        The gentle release (0 = off): seconds over which the pressing force ramps to 0 when the contact phase
        ends, before sigma falls.
    """

    def __init__(
        self,
        urdf_path: str,
        locked_joints,
        frame: str,
        normal,
        damping: float = 100.0,
        switch_time: float = 0.05,
        release_time: float = 2.0,
        contact_stiffness: float = 0.0,
        damping_ratio: float = 1.0,
        release_force_time: float = 0.0,
    ):
        settings = _selection_settings(
            damping, switch_time, release_time, contact_stiffness, damping_ratio, release_force_time
        )
        self._s = _control.ContactSelection(urdf_path, list(locked_joints), frame, normal, settings)

    def reset(self, t0: float = 0.0) -> None:
        """Back to sigma = 0 and no anchor, at time ``t0`` (s)."""
        self._s.reset(t0)

    def correct(self, t: float, phase: float, theta, vel) -> Tuple[np.ndarray, np.ndarray]:
        """Step sigma to time ``t`` from the contact-phase estimate ``phase`` and return the corrected
        ``(theta, vel)`` (nv each) for the measured ``theta``, ``vel`` (nv)."""
        return self._s.correct(t, phase, theta, vel)

    def set_anchor(self, theta_ref) -> None:
        """The anchor depth: the contact frame's position at the reference angles ``theta_ref`` (nv)."""
        self._s.set_anchor(theta_ref)

    def apply(self, theta, vel, tau_11, force: float) -> np.ndarray:
        """tau_in (nv) from ``tau_11`` (nv) at the measured ``theta``, ``vel`` with pressing ``force`` (N)."""
        return self._s.apply(theta, vel, tau_11, force)

    @property
    def sigma(self) -> float:
        """The selection weight in [0, 1]."""
        return self._s.sigma

    @property
    def correction_weight(self) -> float:
        """The weight of the depth correction: sigma while it rises, then fading over ``release_time``."""
        return self._s.correction_weight

    @property
    def effective_mass(self) -> float:
        """Lambda_n (kg) along the normal at the last correction with sigma > 0."""
        return self._s.effective_mass

    @property
    def press_weight(self) -> float:
        """The pressing force's weight in [0, 1] (below 1 while the gentle release ramps it down)."""
        return self._s.press_weight

    @property
    def normal_damping(self) -> float:
        """The normal damping (N s/m) of the last apply with sigma > 0."""
        return self._s.normal_damping

    @property
    def contact_estimate(self) -> float:
        """The contact observer's normal force estimate (N; 0 unless sigma = 1)."""
        return self._s.contact_estimate

    @property
    def touched(self) -> bool:
        """Whether the observer has seen half the pressing force since sigma last rose."""
        return self._s.touched


def _selection_settings(
    damping,
    switch_time,
    release_time,
    contact_stiffness=0.0,
    damping_ratio=1.0,
    release_force_time=0.0,
    hold_until_contact=False,
    correction_iterations=0,
    depth_gravity=False,
) -> ContactSelectionSettings:
    """ContactSelectionSettings from the keyword values, each checked a float under its own name (the C++
    validation checks the ranges and names the field)."""
    settings = ContactSelectionSettings()
    settings.damping = check_float(damping, "damping")
    settings.switch_time = check_float(switch_time, "switch_time")
    settings.release_time = check_float(release_time, "release_time")
    settings.contact_stiffness = check_float(contact_stiffness, "contact_stiffness")
    settings.damping_ratio = check_float(damping_ratio, "damping_ratio")
    settings.release_force_time = check_float(release_force_time, "release_force_time")
    settings.hold_until_contact = check_bool(hold_until_contact, "hold_until_contact")
    settings.correction_iterations = check_int(correction_iterations, "correction_iterations", 0, 10)
    settings.depth_gravity = check_bool(depth_gravity, "depth_gravity")
    return settings


def _robot_source(robot):
    """(URDF path, locked joints, default contact frame or None, floating base, name) of a robot given by name,
    URDF path or loaded ``hmmotion.robots.Robot``."""
    import os

    if isinstance(robot, str) and robot in robots.ROBOTS:
        spec = robots.spec(robot)
        return robots.urdf_path(robot), list(spec.locked_joints), spec.end_effector, spec.floating_base, robot
    if isinstance(robot, robots.Robot):
        full = robots.Robot(robot.urdf_path)
        kept = set(robot.joint_names)
        locked = [j for j in full.joint_names if j not in kept]
        spec = robots.ROBOTS.get(robot.name)
        same = spec is not None and os.path.realpath(robots.urdf_path(robot.name)) == os.path.realpath(robot.urdf_path)
        return robot.urdf_path, locked, spec.end_effector if same else None, bool(robot.floating_base), robot.name
    if isinstance(robot, (str, os.PathLike)):
        path = os.fspath(robot)
        if not os.path.isfile(path):
            raise InvalidArgumentError(
                f"robot: expected one of {', '.join(robots.ROBOTS)}, a URDF file or a hmmotion.robots.Robot, got "
                f"{path!r}"
            )
        loaded = robots.Robot(path)
        return path, [], None, bool(loaded.floating_base), loaded.name
    raise InvalidArgumentError(
        f"robot: expected a robot name, a URDF path or a hmmotion.robots.Robot, got {type(robot).__name__}"
    )


def _resolve_robot(robot):
    """(loaded ``hmmotion.robots.Robot``, URDF path, locked joints, default contact frame or None, name) of a robot
    given as :func:`_robot_source` takes it; a given ``Robot`` is used as it is."""
    urdf, locked, default_frame, floating, name = _robot_source(robot)
    loaded = robot if isinstance(robot, robots.Robot) else robots.Robot(urdf, locked, floating_base=floating)
    return loaded, urdf, locked, default_frame, name


class ParticleController:
    """The particle controller of seed 001 around an example-robot-data robot (see ``hmmotion.robots.ROBOTS``).

    Every ``dt`` seconds the filter of seed 001 sec. 3.2 (seed 001 eqs. 3-9 and resampling) turns the measured
    angles into reference angles and torques; every call applies seed 001 eq. 11. Whatever the options, a command
    is never NaN or infinite (NumericalError instead), and measured angles outside the joint limits widened by two
    turns (or beyond 1e3 rad) or velocities beyond 1e3 rad/s are refused with an InvalidArgumentError naming q or v.

    Parameters
    ----------
    hmm : hmmotion.GaussianHMM
        A fitted HMM over [angles, torques] (2 nv columns).
    robot : str, path-like or hmmotion.robots.Robot
        A fixed-base robot: a name of ``hmmotion.robots``, a URDF file, or a loaded ``Robot`` (its locked joints and
        sub-chain are kept: the joints the full URDF has beyond the Robot's are locked).
    frame : str, optional
        The contact frame of the desired wrench (default: a named robot's end effector; required otherwise).
    wrench : array of shape (6,)
        F_des, what the environment should apply to the robot at ``frame`` (world axes).
    n_particles : int
        N, >= 1.
    dt : float
        The reference period (s), the HMM's sampling interval.
    kp_acc, kd_acc : float or array of shape (nv,)
        Seed 001 eq. 3 gains (1/s^2, 1/s).
    kp, kd : float or array of shape (nv,)
        Seed 001 eq. 10's PD gains used by seed 001 eq. 11.
    w_theta : float or array of shape (nv,)
        The diagonal of W_theta (W_tau = I - W_theta), each in [0, 1].
    n_threads : int
        Threads per filter step; results are identical for a given random_state and thread count.
    random_state : int
        Seeds every random stream of the filter, in [0, 2**64).
    wrench_profile : array of shape (K,), optional
        The desired force per HMM state as a fraction of ``wrench``, each in [0, 1] (default: 1 in every state).
    torque_noise : float or array of shape (nv,)
        A model-error variance (N^2 m^2) added to the torque block of every state's covariance in the weights of
        seed 001 eq. 5; 0 is the paper's weighting (why a simulation needs it: docs/notes/control.md).
    weighting : {"joint", "conditional"}
        "joint": seed 001 eq. 5 as printed, b_q([theta, tau]); "conditional": the importance weight
        p(tau | theta, q), the angle marginal the particles were drawn from divided out.
    ramp_references : bool
        Ramp the references linearly from one filter step to the next instead of holding them.
    contact_selection : bool
        The contact-normal selection (an hmmotion extension of seed 001 eq. 11, :class:`ContactSelection`) for a
        contact surface that is not where it was during training.
    normal_damping : float
        The selection's damping b (N s / m) against the approach speed.
    switch_time : float
        Seconds over which the selection ramps on and off.
    pd_gravity : bool
        Seed 001 eq. 11's PD term with gravity compensation at the measured angles, W_theta {PD + G(theta)} +
        W_tau tau_ref.
    release_time : float
        Seconds over which the selection's depth correction fades out after contact.
    torque_limits : bool
        Clamp every command to the URDF effort limits of the joints that have one.
    seed : int, optional
        Deprecated alias of ``random_state``.
    contact_stiffness, damping_ratio, release_force_time : float
        With ``contact_selection``: the impact-aware approach (k in N/m, 0 = off; the normal damping becomes
        max(normal_damping, damping_ratio 2 sqrt(k Lambda_n))) and the gentle release (s, 0 = off), as in
        :class:`ContactSelection`; hmmotion extensions, off by default.
    hold_until_contact : bool, default False
        With ``contact_selection``: hold the references (skip filter steps) from the moment the selection is fully
        on until the selection's contact observer says the pen touches (5 s at most), so that a slow
        impact-aware approach does not leave the motion drawing in the air.
    correction_iterations : int, default 0
        With ``contact_selection``: Newton steps (0 to 10) that make the selection's depth correction exact (the
        measured pose moved back to the reference depth, not its first-order extrapolation); 0 = the linear
        correction, as before. An hmmotion extension (issue 21: the linear one destabilises an arm reaching a
        board 10 cm beyond the demonstrations'; docs/notes/control.md).
    depth_gravity : bool, default False
        With ``contact_selection``: add W_tau (G(q) - G(q_c)) to seed 001 eq. 11's torque, q_c the depth-corrected
        angles, so the reference torque's gravity is that of the measured pose, not of the training depth (an
        hmmotion extension, issue 21: without it the pen sags 1-2 cm in the board plane 10 cm beyond the
        demonstrations' board).
    """

    def __init__(
        self,
        hmm,
        robot: str = "panda",
        frame: Optional[str] = None,
        wrench=(0, 0, 0, 0, 0, 0),
        n_particles: int = 200,
        dt: float = 0.1,
        kp_acc=0.0,
        kd_acc=0.0,
        kp=100.0,
        kd=10.0,
        w_theta=0.5,
        n_threads: int = 1,
        random_state: int = 0,
        wrench_profile=None,
        torque_noise=0.0,
        weighting: str = "joint",
        ramp_references: bool = False,
        contact_selection: bool = False,
        normal_damping: float = 100.0,
        switch_time: float = 0.05,
        pd_gravity: bool = False,
        release_time: float = 2.0,
        torque_limits: bool = True,
        seed: Optional[int] = None,
        contact_stiffness: float = 0.0,
        damping_ratio: float = 1.0,
        release_force_time: float = 0.0,
        hold_until_contact: bool = False,
        correction_iterations: int = 0,
        depth_gravity: bool = False,
    ):
        from hmmotion.hmm import GaussianHMM

        if not isinstance(hmm, GaussianHMM):
            raise InvalidArgumentError(f"hmm: expected a fitted hmmotion.GaussianHMM, got {type(hmm).__name__}")
        urdf, locked, default_frame, floating, robot_name = _robot_source(robot)
        if frame is None and default_frame is None:
            raise InvalidArgumentError(f"frame: a robot given as {type(robot).__name__} needs the contact frame's name")
        if frame is not None and not isinstance(frame, str):
            raise InvalidArgumentError(f"frame: expected a frame name (str) or None, got {type(frame).__name__}")
        n_particles = check_int(n_particles, "n_particles")  # (>= 1: the C++ settings check names it)
        n_threads = check_int(n_threads, "n_threads", 1, INT32_MAX)
        random_state = check_seed(_deprecated_seed(seed, random_state, "ParticleController"), "random_state")
        dt = check_float(dt, "dt", 0.0)
        if dt <= 0:
            raise InvalidArgumentError(f"dt: expected a positive reference period in s, got {dt}")
        if not isinstance(weighting, str):
            raise InvalidArgumentError(f'weighting: expected "joint" or "conditional", got {weighting!r}')
        flags = {
            name: check_bool(value, name)
            for name, value in (
                ("ramp_references", ramp_references),
                ("contact_selection", contact_selection),
                ("pd_gravity", pd_gravity),
                ("torque_limits", torque_limits),
            )
        }
        if hmm.n_features is None:
            raise InvalidArgumentError("hmm: not fitted yet; call fit() first")
        # the particles' angles, torques, accelerations and weights, per particle (and the resampling copies)
        limits.check_bytes(
            "n_particles",
            8.0 * max(n_particles, 0) * (4.0 * hmm.n_features + hmm.n_states + 16.0),
            f"{n_particles} particles",
        )
        if floating:
            raise InvalidArgumentError(
                f"robot: the particle controller needs a fixed-base arm, {robot_name!r} is floating"
            )
        settings = ParticleSettings()
        settings.n_particles = n_particles
        settings.dt = dt
        settings.kp, settings.kd = _g(kp_acc, arg="kp_acc"), _g(kd_acc, arg="kd_acc")
        settings.wrench = as_float_array(wrench, "wrench")
        if wrench_profile is not None:
            settings.wrench_profile = np.ascontiguousarray(as_float_array(wrench_profile, "wrench_profile"))
        settings.torque_noise = _g(torque_noise, arg="torque_noise")
        settings.weighting = weighting
        settings.n_threads = n_threads
        settings.seed = random_state
        selection = None
        check_float(normal_damping, "normal_damping")
        if flags["contact_selection"]:
            selection = _selection_settings(
                normal_damping,
                switch_time,
                release_time,
                contact_stiffness,
                damping_ratio,
                release_force_time,
                hold_until_contact,
                correction_iterations,
                depth_gravity,
            )
        else:
            check_bool(hold_until_contact, "hold_until_contact")
            check_bool(depth_gravity, "depth_gravity")
            check_int(correction_iterations, "correction_iterations", 0, 10)
            for name, value in (
                ("switch_time", switch_time),
                ("release_time", release_time),
                ("contact_stiffness", contact_stiffness),
                ("damping_ratio", damping_ratio),
                ("release_force_time", release_force_time),
            ):
                check_float(value, name)
        self.robot_name = robot_name
        self.frame = frame or default_frame
        self.random_state = random_state
        self._c = _control.ParticleController(
            hmm.to_json(),
            urdf,
            locked,
            self.frame,
            settings,
            command_gains(kp, kd, w_theta, dt),
            flags["ramp_references"],
            flags["pd_gravity"],
            selection,
        )
        self._c.torque_limits = flags["torque_limits"]

    @property
    def seed(self) -> int:
        """Deprecated alias of ``random_state``."""
        warnings.warn("ParticleController.seed is deprecated, use random_state", DeprecationWarning, stacklevel=2)
        return self.random_state

    def reset(self, q0, random_state: Optional[int] = None, seed: Optional[int] = None) -> ParticleController:
        """Start again at time 0 from the measured angles ``q0`` (nv), at rest.

        Parameters
        ----------
        q0 : array of shape (nv,)
            The measured joint angles.
        random_state : int, optional
            Reseeds every random stream (default: the constructor's ``random_state``).
        seed : int, optional
            Deprecated alias of ``random_state``.

        Returns
        -------
        ParticleController
            self.
        """
        random_state = _deprecated_seed(seed, random_state, "ParticleController.reset")
        rs = self.random_state if random_state is None else check_seed(random_state, "random_state")
        self._c.reset(as_float_array(q0, "q0"), rs)
        return self

    def __call__(self, t, q, v) -> np.ndarray:
        """tau_in (nv) of seed 001 eq. 11 at time ``t`` (s) for the measured ``q``, ``v`` (nv); a filter step runs
        first whenever ``t`` reaches the next reference instant. A controller for ``hmmotion.sim.run``."""
        return self._c(float(t), q, v)

    def step(self, theta_prev, theta_prev2, vel_prev) -> Tuple[np.ndarray, np.ndarray]:
        """One filter step by itself (seed 001 eqs. 3-9 and resampling) from theta_{t-1}, theta_{t-2} and the
        velocity at t-1 (nv each); returns ``(theta_ref, tau_ref)`` (nv each)."""
        return self._c.step(theta_prev, theta_prev2, vel_prev)

    @property
    def nv(self) -> int:
        """The robot's number of joints."""
        return self._c.nv

    @property
    def n_particles(self) -> int:
        """N."""
        return self._c.n_particles

    @property
    def n_threads(self) -> int:
        """Threads (chunks) per filter step actually used (at most N)."""
        return self._c.n_threads

    @property
    def dt(self) -> float:
        """The reference period (s)."""
        return self._c.dt

    @property
    def theta_ref(self) -> np.ndarray:
        """(nv) seed 001 eq. 8 after the last filter step."""
        return self._c.theta_ref

    @property
    def tau_ref(self) -> np.ndarray:
        """(nv) seed 001 eq. 9 after the last filter step."""
        return self._c.tau_ref

    @property
    def ess(self) -> float:
        """The effective sample size 1 / sum p_k^2 before resampling, in [1, N]."""
        return self._c.ess

    @property
    def collapsed(self) -> bool:
        """Whether no particle had a finite log weight at the last step (uniform weights were used)."""
        return self._c.collapsed

    @property
    def max_log_weight(self) -> float:
        """max_k log b(x^(k)) at the last step (-inf if none finite)."""
        return self._c.max_log_weight

    @property
    def map_state(self) -> int:
        """The HMM state holding the largest total weight."""
        return self._c.map_state

    @property
    def contact_phase(self) -> float:
        """sum_k p_k wrench_profile(q_k) after the last filter step: the estimate of being in contact."""
        return self._c.contact_phase

    @property
    def selection_weight(self) -> float:
        """The contact-normal selection's sigma in [0, 1] (0 when the selection is off)."""
        return self._c.selection_weight

    @property
    def selection_state(self) -> dict:
        """The contact-normal selection after the last command (empty when it is off): "sigma",
        "correction_weight", "press_weight", "normal_damping" (N s/m), "contact_estimate" (N, the contact observer
        of the impact-aware approach), "touched" and "holding" (the references held until contact)."""
        return dict(self._c.selection_state)

    @property
    def n_updates(self) -> int:
        """Filter steps since the last reset."""
        return self._c.n_updates

    @property
    def torque_limits(self) -> bool:
        """Whether every command is clamped to the URDF effort limits."""
        return self._c.torque_limits

    @torque_limits.setter
    def torque_limits(self, on: bool) -> None:
        self._c.torque_limits = check_bool(on, "torque_limits")

    @property
    def torque_limited(self) -> bool:
        """Whether the last command was clamped to an effort limit."""
        return self._c.torque_limited

    @property
    def effort_limits(self) -> np.ndarray:
        """(nv) the URDF effort limits (N m)."""
        return self._c.effort_limits

    @property
    def particle_states(self) -> np.ndarray:
        """(N) each particle's HMM state q_t."""
        return self._c.particle_states

    @property
    def particle_angles(self) -> np.ndarray:
        """(N x nv) each particle's angles theta_t."""
        return self._c.particle_angles

    @property
    def particle_torques(self) -> np.ndarray:
        """(N x nv) each particle's torques tau_t (seed 001 eq. 4)."""
        return self._c.particle_torques

    @property
    def weights(self) -> np.ndarray:
        """(N) the normalised weights p_k (seed 001 eq. 7)."""
        return self._c.weights

    @property
    def log_weights(self) -> np.ndarray:
        """(N) the log weights (seed 001 eq. 5)."""
        return self._c.log_weights


class ReferenceController:
    """Seed 001 eq. 11 around fixed reference sequences, held (zero-order) over each period: the paper's baseline
    once the references come from :func:`monte_carlo_references`.

    With ``contact_selection`` the contact-normal selection of :class:`ParticleController` is applied the same way;
    the force pressed with along the normal is then what the reference torque holds beyond gravity, the
    dynamically consistent normal share of tau_ref - G(theta_ref) (the baseline has no F_des: it samples torques
    without the equation of motion).

    Parameters
    ----------
    theta_ref, tau_ref : array of shape (T, nv)
        Reference angles and torques sampled every ``dt`` seconds.
    dt : float
        The reference period (s), > 0.
    kp, kd, w_theta : float or array of shape (nv,)
        The gains of seed 001 eq. 11 (see :func:`command_gains`).
    robot : str, path-like or hmmotion.robots.Robot, optional
        A name of ``hmmotion.robots``, a URDF file (with ``frame``) or a loaded ``Robot`` (its locked joints kept),
        as :class:`ParticleController` takes it; needed by ``pd_gravity`` and ``contact_selection``.
    pd_gravity : bool
        Add W_theta G(theta) at the measured angles, as :class:`ParticleController`'s option of the same name.
    contact_selection : bool
        Apply the contact-normal selection.
    frame : str, optional
        The selection's contact frame (default: a named robot's end effector; required otherwise).
    normal : array of shape (3,), optional
        The direction to press in (world axes); required with ``contact_selection``.
    phase : array of shape (T,), optional
        The contact fraction of each reference frame; required with ``contact_selection``.
    normal_damping, switch_time, release_time : float
        The selection's settings, as in :class:`ParticleController`.
    selection : dict, optional
        Deprecated: the selection as a dict (robot, frame, normal, phase, damping, switch_time, release_time).
    contact_stiffness, damping_ratio, release_force_time : float
        The impact-aware approach and the gentle release, as in :class:`ContactSelection` (0, 1, 0: off).
    """

    def __init__(
        self,
        theta_ref,
        tau_ref,
        dt: float = 0.1,
        kp=100.0,
        kd=10.0,
        w_theta=0.5,
        robot: Any = None,
        pd_gravity=False,
        contact_selection: bool = False,
        frame: Optional[str] = None,
        normal=None,
        phase=None,
        normal_damping: float = 100.0,
        switch_time: float = 0.05,
        release_time: float = 2.0,
        selection: Optional[dict] = None,
        contact_stiffness: float = 0.0,
        damping_ratio: float = 1.0,
        release_force_time: float = 0.0,
    ):
        self.theta_ref = np.ascontiguousarray(as_float_array(theta_ref, "theta_ref"))
        self.tau_ref = np.ascontiguousarray(as_float_array(tau_ref, "tau_ref"))
        if self.theta_ref.ndim != 2 or self.theta_ref.shape != self.tau_ref.shape:
            raise InvalidArgumentError(
                f"tau_ref: expected the shape of theta_ref {self.theta_ref.shape}, got {self.tau_ref.shape}"
            )
        if check_float(dt, "dt") <= 0:
            raise InvalidArgumentError(f"dt: expected a positive period in s, got {dt}")
        if isinstance(pd_gravity, str):  # the former form: a robot name
            warnings.warn(
                "ReferenceController: pd_gravity is a bool now; name the robot with robot=",
                DeprecationWarning,
                stacklevel=2,
            )
            robot, pd_gravity = pd_gravity if robot is None else robot, True
        elif pd_gravity is None:
            pd_gravity = False
        pd_gravity = check_bool(pd_gravity, "pd_gravity")
        if selection is not None:
            warnings.warn(
                "ReferenceController: selection= is deprecated, pass contact_selection=True, robot, frame, "
                "normal, phase, normal_damping, switch_time, release_time",
                DeprecationWarning,
                stacklevel=2,
            )
            unknown = set(selection) - {"robot", "frame", "normal", "phase", "damping", "switch_time", "release_time"}
            if unknown:
                raise InvalidArgumentError(f"selection: unknown keys {sorted(unknown)}")
            if robot is not None and selection["robot"] != robot:
                raise InvalidArgumentError(f"selection: robot {selection['robot']!r} differs from robot {robot!r}")
            robot, contact_selection = selection["robot"], True
            frame, normal, phase = selection.get("frame"), selection["normal"], selection["phase"]
            normal_damping = selection.get("damping", 100.0)
            switch_time = selection.get("switch_time", 0.05)
            release_time = selection.get("release_time", 2.0)
        contact_selection = check_bool(contact_selection, "contact_selection")
        if (pd_gravity or contact_selection) and robot is None:
            raise InvalidArgumentError("robot: pd_gravity and contact_selection need the robot")
        n = self.theta_ref.shape[1]
        self.dt, self.kp, self.kd, self.w_theta = float(dt), _g(kp, n), _g(kd, n), _g(w_theta, n)
        self.gains = command_gains(self.kp, self.kd, self.w_theta, self.dt)
        self.pd_gravity = pd_gravity
        self._robot = None
        self.robot_name = robot if robot is None or isinstance(robot, str) else None
        urdf, locked, default_frame = "", [], None
        if robot is not None and (pd_gravity or contact_selection):
            self._robot, urdf, locked, default_frame, self.robot_name = _resolve_robot(robot)
        self._grav = self._robot if pd_gravity else None
        self._sel = None
        if contact_selection:
            if frame is None and default_frame is None:
                raise InvalidArgumentError(
                    f"frame: a robot given as {type(robot).__name__} needs the contact frame's name"
                )
            self._frame: str = frame if frame is not None else str(default_frame)
            if normal is None or phase is None:
                raise InvalidArgumentError("normal: contact_selection needs normal (3) and phase (T)")
            self._normal = np.asarray(normal, dtype=float)
            self._phase = np.asarray(phase, dtype=float)
            if self._phase.shape != (len(self.theta_ref),):
                raise InvalidArgumentError(
                    f"phase: expected the shape ({len(self.theta_ref)},), got {self._phase.shape} (selection)"
                )
            self._sel = ContactSelection(
                urdf,
                locked,
                self._frame,
                self._normal,
                damping=normal_damping,
                switch_time=switch_time,
                release_time=release_time,
                contact_stiffness=contact_stiffness,
                damping_ratio=damping_ratio,
                release_force_time=release_force_time,
            )
            self._anchored = -1

    @property
    def selection_weight(self) -> float:
        """The contact-normal selection's sigma in [0, 1] (0 without the selection)."""
        return 0.0 if self._sel is None else self._sel.sigma

    def __call__(self, t, q, v) -> np.ndarray:
        """tau_in (nv) of seed 001 eq. 11 at time ``t`` (s) for the measured ``q``, ``v`` (nv), with the
        references for the end of the current period. A controller for ``hmmotion.sim.run``."""
        i = min(int(t / self.dt + 1e-9) + 1, len(self.theta_ref) - 1)  # the reference for the end of this period
        g = self.gains
        if self._sel is None:
            tau = _control.command_torque(self.theta_ref[i], self.tau_ref[i], q, v, g)
            return tau if self._grav is None else tau + self.w_theta * self._grav.gravity_torques(q)
        if i != self._anchored:
            self._sel.set_anchor(self.theta_ref[i])
            self._anchored = i
        qc, vc = self._sel.correct(float(t), float(self._phase[i]), q, v)
        tau = _control.command_torque(self.theta_ref[i], self.tau_ref[i], qc, vc, g)
        if self._grav is not None:
            tau = tau + self.w_theta * self._grav.gravity_torques(q)
        if self._sel.sigma <= 0:
            return tau
        # the force the reference torque holds beyond gravity, along the normal: J̄_n^T (tau_ref - G(theta_ref))
        r, th = self._robot, self.theta_ref[i]
        assert r is not None  # the contact selection loads the robot
        ext = self.tau_ref[i] - r.gravity_torques(th)
        jn = self._normal / np.linalg.norm(self._normal) @ r.frame_jacobian(q, self._frame)[:3]
        mi_jn = np.linalg.solve(r.mass_matrix(q), jn)
        force = float(mi_jn @ ext / (jn @ mi_jn))
        return self._sel.apply(q, v, tau, force)


def monte_carlo_references(
    hmm, n_frames: int, n_sequences: int = 20, random_state: int = 0, state_profile=None, seed: Optional[int] = None
):
    """Seed 001 sec. 3.1's generation without the equation of motion: the paper's baseline references.

    ``n_sequences`` state and observation sequences of ``n_frames`` frames are sampled from the HMM and averaged
    frame by frame.

    Parameters
    ----------
    hmm : hmmotion.GaussianHMM
        A fitted HMM over [angles, torques] (2 nv columns).
    n_frames : int
        Frames per sequence, >= 1.
    n_sequences : int
        Sequences averaged, >= 1.
    random_state : int
        Seeds the sampling, in [0, 2**64).
    state_profile : array of shape (K,), optional
        A value per state (e.g. the contact fraction of each state).
    seed : int, optional
        Deprecated alias of ``random_state``.

    Returns
    -------
    theta_ref, tau_ref : ndarray of shape (n_frames, nv)
        The frame-by-frame means.
    phase : ndarray of shape (n_frames,)
        Only with ``state_profile``: its frame-by-frame mean over the sampled state sequences, the baseline's
        contact phase.
    """
    n_sequences = check_int(n_sequences, "n_sequences", 1)
    n_frames = check_int(n_frames, "n_frames", 1)
    seed = check_seed(_deprecated_seed(seed, random_state, "monte_carlo_references"), "random_state")
    prof = None
    if state_profile is not None:
        prof = np.asarray(state_profile, dtype=float)
        if prof.shape != (hmm.n_states,) or not np.isfinite(prof).all():
            raise InvalidArgumentError(f"state_profile: expected {hmm.n_states} finite values, got shape {prof.shape}")
    rng = np.random.default_rng(seed)
    acc: Any = 0.0
    phase: Any = 0.0
    for _ in range(int(n_sequences)):
        x, states = hmm.sample(int(n_frames), random_state=int(rng.integers(2**31)))
        acc = acc + x
        if prof is not None:
            phase = phase + prof[np.asarray(states)]
    mean = acc / n_sequences
    n = mean.shape[1] // 2
    out = (np.ascontiguousarray(mean[:, :n]), np.ascontiguousarray(mean[:, n:]))
    return out if prof is None else out + (np.asarray(phase, dtype=float) / n_sequences,)


def _g(x, n: Optional[int] = None, arg: str = "gain"):
    """A gain as a float (scalar input, n None), n copies of it, or a C-contiguous float64 array."""
    a = as_float_array(x, arg)
    if a.ndim == 0:
        return float(a) if n is None else np.full(n, float(a))
    return np.ascontiguousarray(a)
