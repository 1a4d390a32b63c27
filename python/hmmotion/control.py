"""Seed 001's sequential Monte Carlo (particle) controller and its baseline, on the compiled core.

>>> from hmmotion.control import ParticleController
>>> ctl = ParticleController(hmm, robot="panda", wrench=[-10, 0, 0, 0, 0, 0], n_particles=500)
>>> ctl.reset(q0, seed=1)
>>> rec = hmmotion.sim.run(scene, ctl, duration=8.0, control_rate=1000.0, q0=q0)   # ctl(t, q, v) -> tau

The HMM is over x = [joint angles (nv), joint torques (nv)] sampled every ``dt`` seconds. Every ``dt`` the filter
(section 3.2) turns the measured angles into reference angles and torques; every call applies eq. 11,
tau_in = W_theta {Kp (theta_ref - theta) + Kd (theta_ref_dot - theta_dot)} + (I - W_theta) tau_ref.
The baseline of the paper (Monte Carlo sampling from the HMM without the equation of motion, then eq. 11) is
:func:`monte_carlo_references` with :class:`ReferenceController`.
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from hmmotion import limits, robots
from hmmotion._core import InvalidArgumentError
from hmmotion._validation import INT32_MAX, as_float_array, check_bool, check_float, check_int, check_seed
from hmmotion._core import control as _control

__all__ = ["ContactSelection", "ParticleController", "ReferenceController", "command_torque",
           "monte_carlo_references"]

ContactSelection = _control.ContactSelection

command_torque = _control.command_torque


class ParticleController:
    """The particle controller of seed 001 around an example-robot-data robot (see hmmotion.robots.ROBOTS).

    hmm: a fitted hmmotion.GaussianHMM over [angles, torques] (2 nv columns). frame: the contact frame of the
    desired wrench (default: the robot's end effector). wrench (6): F_des, what the environment should apply to
    the robot there (world axes). kp_acc, kd_acc: eq. 3 gains (scalar or nv). kp, kd: eq. 10's PD gains used by
    eq. 11; w_theta: the diagonal of W_theta (W_tau = I - W_theta). n_threads: threads per filter step (results
    are identical for a given seed and thread count). wrench_profile (K, in [0, 1]): the desired force per HMM
    state, as a fraction of ``wrench`` (default: the full wrench in every state). torque_noise (scalar or nv,
    N^2 m^2): a model-error variance added to the torque block of every state's covariance in the weights (eq. 5);
    0 is the paper's weighting (see ParticleModel in particle_controller.hpp for why a simulation needs it).
    weighting: "joint" (eq. 5 as printed, b_q([theta, tau])) or "conditional" (the importance weight
    p(tau | theta, q): the angle marginal the particles were drawn from divided out). ramp_references: eq. 11 sees
    the references ramp linearly from one filter step to the next instead of jumping (the paper does not say;
    measured: the ramp's lag destabilises the drawing loop, so the default is the hold).
    contact_selection: an hmmotion extension of eq. 11 for a contact surface that is not where it was during
    training (hybrid position/force control, see cpp/include/hmmotion/control/contact_selection.hpp): while the
    filter's contact-phase estimate sum_k p_k wrench_profile(q_k) is at least 1/2, the measurement the filter and
    the PD see is moved back to the reference's depth along the force direction, the PD acts only where it does not
    accelerate the contact frame along it, and the wrench's force is applied there with the damping
    ``normal_damping`` (N s/m) against the approach speed; ``switch_time`` (s) ramps the selection on and off;
    after contact the depth correction fades out over ``release_time`` (s).
    pd_gravity: eq. 11's PD term with gravity compensation at the measured angles, W_theta {PD + G(theta)} +
    W_tau tau_ref (an option; eq. 11 as printed leaves the PD to hold W_theta G through its error, a sag of
    G / (Kp + Kd / dt) whatever W_theta).
    torque_limits: clamp every command to the URDF effort limits of the joints that have one (default True; the
    attribute ``torque_limited`` says whether the last command was clamped, ``effort_limits`` gives the limits).
    Whatever this setting, a command is never NaN or infinite (NumericalError instead), and measured angles
    outside the joint limits widened by two turns (or beyond 1e3 rad) or velocities beyond 1e3 rad/s are
    refused with an InvalidArgumentError naming q or v.
    """

    def __init__(self, hmm, robot: str = "panda", frame: Optional[str] = None, wrench=(0, 0, 0, 0, 0, 0),
                 n_particles: int = 200, dt: float = 0.1, kp_acc=0.0, kd_acc=0.0, kp=100.0, kd=10.0,
                 w_theta=0.5, n_threads: int = 1, seed: int = 0, wrench_profile=None,
                 torque_noise=0.0, weighting: str = "joint", ramp_references: bool = False,
                 contact_selection: bool = False, normal_damping: float = 100.0, switch_time: float = 0.05,
                 pd_gravity: bool = False, release_time: float = 2.0, torque_limits: bool = True):
        from hmmotion.hmm import GaussianHMM
        if not isinstance(hmm, GaussianHMM):
            raise InvalidArgumentError(f"hmm: expected a fitted hmmotion.GaussianHMM, got {type(hmm).__name__}")
        if not isinstance(robot, str):
            raise InvalidArgumentError(f"robot: expected a robot name (str), got {type(robot).__name__}")
        if frame is not None and not isinstance(frame, str):
            raise InvalidArgumentError(f"frame: expected a frame name (str) or None, got {type(frame).__name__}")
        n_particles = check_int(n_particles, "n_particles")  # (>= 1: the C++ settings check names it)
        n_threads = check_int(n_threads, "n_threads", 1, INT32_MAX)
        seed = check_seed(seed)
        dt = check_float(dt, "dt", 0.0)
        if dt <= 0:
            raise InvalidArgumentError(f"dt: expected a positive reference period in s, got {dt}")
        for name, value in (("normal_damping", normal_damping), ("switch_time", switch_time),
                            ("release_time", release_time)):
            check_float(value, name)
        if not isinstance(weighting, str):
            raise InvalidArgumentError(f"weighting: expected \"joint\" or \"conditional\", got {weighting!r}")
        flags = {name: check_bool(value, name) for name, value in (
            ("ramp_references", ramp_references), ("contact_selection", contact_selection),
            ("pd_gravity", pd_gravity), ("torque_limits", torque_limits))}
        if hmm.n_features is None:
            raise InvalidArgumentError("hmm: not fitted yet; call fit() first")
        # the particles' angles, torques, accelerations and weights, per particle (and the resampling copies)
        limits.check_bytes("n_particles", 8.0 * max(n_particles, 0) * (4.0 * hmm.n_features + hmm.n_states + 16.0),
                           f"{n_particles} particles")
        spec = robots.spec(robot)
        if spec.floating_base:
            raise InvalidArgumentError(f"robot: the particle controller needs a fixed-base arm, {robot!r} is floating")
        self.robot_name = robot
        self.frame = frame or spec.end_effector
        self._c = _control.ParticleController(
            hmm.to_json(), robots.urdf_path(robot), list(spec.locked_joints), self.frame,
            as_float_array(wrench, "wrench"), n_particles, dt, _g(kp_acc, arg="kp_acc"), _g(kd_acc, arg="kd_acc"),
            _g(kp, arg="kp"), _g(kd, arg="kd"), _g(w_theta, arg="w_theta"), n_threads, seed,
            None if wrench_profile is None else np.ascontiguousarray(as_float_array(wrench_profile, "wrench_profile")),
            _g(torque_noise, arg="torque_noise"), weighting, flags["ramp_references"], flags["contact_selection"],
            float(normal_damping), float(switch_time), flags["pd_gravity"], float(release_time))
        self._c.torque_limits = flags["torque_limits"]
        self.seed = seed

    def reset(self, q0, seed: Optional[int] = None) -> "ParticleController":
        """Start again at time 0 from the measured angles q0 (nv)."""
        self._c.reset(as_float_array(q0, "q0"), self.seed if seed is None else check_seed(seed))
        return self

    def __call__(self, t, q, v) -> np.ndarray:
        """tau_in (nv) at time t for measured q, v: a controller for hmmotion.sim.run."""
        return self._c(float(t), q, v)

    def step(self, theta_prev, theta_prev2, vel_prev):
        """One filter step by itself; returns (theta_ref, tau_ref)."""
        return self._c.step(theta_prev, theta_prev2, vel_prev)

    def __getattr__(self, name):  # theta_ref, tau_ref, ess, collapsed, weights, particle_angles, ...
        if name == "_c":
            raise AttributeError(name)
        return getattr(self._c, name)


class ReferenceController:
    """Eq. 11 around fixed reference sequences theta_ref, tau_ref (T x nv) sampled every dt seconds, held
    (zero-order) over each period: the paper's baseline once the references come from
    :func:`monte_carlo_references`.

    With ``selection`` (a dict: robot, frame, normal (3, the direction to press in), phase (T, the contact
    fraction of each reference frame), and optionally damping, switch_time, release_time) the contact-normal selection of
    :class:`ParticleController` is applied the same way; the force pressed with along the normal is then what the
    reference torque holds beyond gravity, the dynamically consistent normal share of tau_ref - G(theta_ref) (the
    baseline has no F_des: it samples torques without the equation of motion). ``pd_gravity`` (a robot name)
    adds W_theta G(theta) at the measured angles, as :class:`ParticleController`'s option of the same name.
    """

    def __init__(self, theta_ref, tau_ref, dt: float = 0.1, kp=100.0, kd=10.0, w_theta=0.5,
                 selection: Optional[dict] = None, pd_gravity: Optional[str] = None):
        self.theta_ref = np.ascontiguousarray(as_float_array(theta_ref, "theta_ref"))
        self.tau_ref = np.ascontiguousarray(as_float_array(tau_ref, "tau_ref"))
        if self.theta_ref.ndim != 2 or self.theta_ref.shape != self.tau_ref.shape:
            raise InvalidArgumentError(f"tau_ref: expected the shape of theta_ref {self.theta_ref.shape}, got "
                                       f"{self.tau_ref.shape}")
        if check_float(dt, "dt") <= 0:
            raise InvalidArgumentError(f"dt: expected a positive period in s, got {dt}")
        n = self.theta_ref.shape[1]
        self.dt, self.kp, self.kd, self.w_theta = float(dt), _g(kp, n), _g(kd, n), _g(w_theta, n)
        self._sel = None
        self._grav = None if pd_gravity is None else robots.load(pd_gravity)
        if selection is not None:
            unknown = set(selection) - {"robot", "frame", "normal", "phase", "damping", "switch_time", "release_time"}
            if unknown:
                raise InvalidArgumentError(f"selection: unknown keys {sorted(unknown)}")
            name = selection["robot"]
            spec = robots.spec(name)
            # one robot model for both options when they name the same robot
            self._robot = self._grav if pd_gravity == name else robots.load(name)
            self._frame = selection.get("frame") or spec.end_effector
            self._normal = np.asarray(selection["normal"], dtype=float)
            self._phase = np.asarray(selection["phase"], dtype=float)
            if self._phase.shape != (len(self.theta_ref),):
                raise InvalidArgumentError(f"selection: expected 'phase' of shape ({len(self.theta_ref)},), got "
                                           f"{self._phase.shape}")
            self._sel = _control.ContactSelection(robots.urdf_path(name), list(spec.locked_joints), self._frame,
                                                  self._normal, float(selection.get("damping", 100.0)),
                                                  float(selection.get("switch_time", 0.05)),
                                                  float(selection.get("release_time", 2.0)))
            self._anchored = -1

    @property
    def selection_weight(self) -> float:
        return 0.0 if self._sel is None else self._sel.sigma

    def __call__(self, t, q, v) -> np.ndarray:
        i = min(int(t / self.dt + 1e-9) + 1, len(self.theta_ref) - 1)  # the reference for the end of this period
        if self._sel is None:
            tau = command_torque(self.theta_ref[i], self.tau_ref[i], q, v, self.kp, self.kd, self.w_theta, self.dt)
            return tau if self._grav is None else tau + self.w_theta * self._grav.gravity_torques(q)
        if i != self._anchored:
            self._sel.set_anchor(self.theta_ref[i])
            self._anchored = i
        qc, vc = self._sel.correct(float(t), float(self._phase[i]), q, v)
        tau = command_torque(self.theta_ref[i], self.tau_ref[i], qc, vc, self.kp, self.kd, self.w_theta, self.dt)
        if self._grav is not None:
            tau = tau + self.w_theta * self._grav.gravity_torques(q)
        if self._sel.sigma <= 0:
            return tau
        # the force the reference torque holds beyond gravity, along the normal: J̄_n^T (tau_ref - G(theta_ref))
        r, th = self._robot, self.theta_ref[i]
        ext = self.tau_ref[i] - r.gravity_torques(th)
        jn = self._normal / np.linalg.norm(self._normal) @ r.frame_jacobian(q, self._frame)[:3]
        mi_jn = np.linalg.solve(r.mass_matrix(q), jn)
        force = float(mi_jn @ ext / (jn @ mi_jn))
        return self._sel.apply(q, v, tau, force)


def monte_carlo_references(hmm, n_frames: int, n_sequences: int = 20, seed: int = 0, state_profile=None):
    """Section 3.1's generation without the equation of motion: ``n_sequences`` state and observation sequences
    of ``n_frames`` frames sampled from the HMM and averaged frame by frame. Returns (theta_ref, tau_ref), each
    (n_frames x nv); with ``state_profile`` (K values, e.g. the contact fraction of each state) also the frame-by-
    frame mean of state_profile over the sampled state sequences (n_frames), the baseline's contact phase."""
    n_sequences = check_int(n_sequences, "n_sequences", 1)
    n_frames = check_int(n_frames, "n_frames", 1)
    seed = check_seed(seed)
    prof = None
    if state_profile is not None:
        prof = np.asarray(state_profile, dtype=float)
        if prof.shape != (hmm.n_states,) or not np.isfinite(prof).all():
            raise InvalidArgumentError(f"state_profile: expected {hmm.n_states} finite values, got shape {prof.shape}")
    rng = np.random.default_rng(seed)
    acc, phase = 0.0, 0.0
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
    a = as_float_array(x, arg)
    if a.ndim == 0:
        return float(a) if n is None else np.full(n, float(a))
    return np.ascontiguousarray(a)
