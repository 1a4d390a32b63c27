"""Seed 002's movement generation: adaptation relative to the start-end path (section 4.5.1, ``PathAdaptation``) and
the movement library of section 4.5.2 (``MovementLibrary``): new movements for a query [x_start, x_end, T] by locally
weighted regression over the B-spline coefficients of stored examples (seed 002 eqs. 4.10-4.18).

The computation is C++ (``hmmotion._core.learning.MovementLibrary``, cpp/include/hmmotion/learning/
movement_library.hpp); this module wraps it as an estimator with save/load. How it works and what was measured:
docs/notes/movement.md.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from hmmotion import _core
from hmmotion._base import BaseEstimator, NotFittedError
from hmmotion._core import InvalidArgumentError, ModelFileError
from hmmotion._files import check_path, read_document, write_document
from hmmotion._validation import as_float_array, as_sequences, check_bool, check_choice, check_float, check_int

__all__ = [
    "ArmActionModel",
    "KeyPointHMM",
    "MovementLibrary",
    "PathAdaptation",
    "detect_key_points",
    "orientation_angles",
]

FORMAT_VERSION = 1
END_CORRECTIONS = ("projection", "linear")
RESIDUAL_CORRECTIONS = ("none", "exact")


class MovementLibrary(BaseEstimator):
    """Generate movements between new start and end points from a library of examples (seed 002 sec. 4.5.2).

    Each example (a T_i x D trajectory) is time-normalised to [0, 1] and fitted with N uniform cubic B-splines
    (seed 002 eq. 4.10). A query q = [x_start, x_end, T, features] (seed 002 eq. 4.11) is answered by the spline
    coefficients that minimise the tricube-weighted (eq. 4.17) squared distance to the examples' coefficients
    (eqs. 4.13, 4.15), with the distance of eq. 4.16 and bandwidths a_i of eq. 4.18, subject to the start and end
    (eq. 4.14). An example's own query returns it exactly; the start and end are met exactly.

    Parameters
    ----------
    n_basis : int or "cv", default=20
        N, the number of B-spline basis functions (>= 4), or "cv" to choose it by cross-validation over
        held-out samples (``cv_candidates``, ``cv_folds``).
    cv_candidates : sequence of int or None, default=None
        Candidate N for ``n_basis="cv"`` (None: 4 .. min(40, what the shortest example allows)).
    cv_folds : int, default=5
        Folds of the cross-validation (sample s held out in fold s mod cv_folds).
    through_ends : bool, default=False
        False (seed 002 literal): plain least-squares fit, and each example's query holds its spline's start and
        end. True: the fit goes through the first and last recorded samples, which the query then holds.
    constrain_ends : bool, default=True
        Impose seed 002 eq. 4.14 (the start and end of the query). False: the plain weighted mean.
    support_widening : float, default=0.0
        0 (literal): a query outside every example's kernel support raises InvalidArgumentError. A factor
        rho > 1 (extension): distances are divided by max(1, rho * min_i d_i(q)), so the nearest example always
        has weight while every example still reproduces itself.
    query_scale : array-like or None, default=None
        Per component weights of the query in the distance (length 2 D + 1 + F; None: ones, the literal metric).
    bandwidth_neighbours : int or "loo", default=1
        k of the bandwidths: a_i is the distance from q_i to its k-th nearest other example. 1 is seed 002
        eq. 4.18 (literal); k > 1 (extension) widens every kernel so that about k neighbours blend (then
        M(q_i) = M_i only approximately); "loo" chooses k by leave-one-out over the examples
        (``bandwidth_candidates``; the errors are in ``bandwidth_cv_error_``).
    bandwidth_candidates : sequence of int or None, default=None
        Candidate k for ``bandwidth_neighbours="loo"`` (None: 1 .. min(n_examples - 1, 10)).
    end_correction : {"projection", "linear"}, default="projection"
        How seed 002 eq. 4.14 is imposed on the weighted mean: "projection" (literal: the constrained least-squares
        minimiser, which bends only the first and last spline segments) or "linear" (extension: add the straight-line
        blend (1 - t) e_start + t e_end of the end residuals, sec. 4.5.1's linear path). Both are exact.
    residual_correction : {"none", "exact"}, default="none"
        "none" (literal). "exact" (extension): add to the k-th-neighbour weighted mean the literal k = 1 tricube
        interpolation of its residuals at the examples, sum_i w_i(q) r_i / max(1, sum_i w_i(q)) with
        r_i = b_i - bbar_k(q_i), so that M(q_i) = M_i holds for every ``bandwidth_neighbours`` (before the end
        correction, which keeps it).

    Attributes
    ----------
    library_ : hmmotion._core.learning.MovementLibrary
        The C++ library.
    n_basis_ : int
        The N used.
    queries_ : ndarray (n_examples, 2 D + 1 + F)
        Each example's query point q_i.
    bandwidths_ : ndarray (n_examples,)
        a_i of seed 002 eq. 4.18 (inf for a one-example library).
    bandwidth_neighbours_ : int
        The k used for a_i.
    bandwidth_cv_error_ : dict
        k -> leave-one-out error (``bandwidth_neighbours="loo"``; empty otherwise).
    """

    def __init__(
        self,
        n_basis=20,
        cv_candidates: Optional[Sequence[int]] = None,
        cv_folds: int = 5,
        through_ends: bool = False,
        constrain_ends: bool = True,
        support_widening: float = 0.0,
        query_scale=None,
        bandwidth_neighbours=1,
        bandwidth_candidates: Optional[Sequence[int]] = None,
        end_correction: str = "projection",
        residual_correction: str = "none",
    ):
        self.n_basis = n_basis
        self.cv_candidates = cv_candidates
        self.cv_folds = cv_folds
        self.through_ends = through_ends
        self.constrain_ends = constrain_ends
        self.support_widening = support_widening
        self.query_scale = query_scale
        self.bandwidth_neighbours = bandwidth_neighbours
        self.bandwidth_candidates = bandwidth_candidates
        self.end_correction = end_correction
        self.residual_correction = residual_correction

    def _settings(self):
        st = _core.learning.MovementLibrarySettings()
        if isinstance(self.n_basis, str):
            if self.n_basis != "cv":
                raise InvalidArgumentError(f"n_basis: expected an int >= 4 or 'cv', got {self.n_basis!r}")
            st.fit.n_basis = 0
        else:
            st.fit.n_basis = check_int(self.n_basis, "n_basis", minimum=4)
        if self.cv_candidates is not None:
            st.fit.candidates = [check_int(n, "cv_candidates", minimum=4) for n in self.cv_candidates]
        st.fit.cv_folds = check_int(self.cv_folds, "cv_folds", minimum=2)
        st.fit.through_ends = check_bool(self.through_ends, "through_ends")
        st.ends_from_samples = st.fit.through_ends
        st.constrain_ends = check_bool(self.constrain_ends, "constrain_ends")
        w = check_float(self.support_widening, "support_widening", minimum=0.0)
        if w != 0.0 and not w > 1.0:
            raise InvalidArgumentError(f"support_widening: expected 0 (off) or a factor > 1, got {w}")
        st.support_widening = w
        if self.query_scale is not None:
            st.query_scale = as_float_array(self.query_scale, "query_scale").ravel()
        if isinstance(self.bandwidth_neighbours, str):
            if self.bandwidth_neighbours != "loo":
                raise InvalidArgumentError(
                    f"bandwidth_neighbours: expected an int >= 1 or 'loo', got {self.bandwidth_neighbours!r}"
                )
            st.bandwidth_neighbours = 0
        else:
            st.bandwidth_neighbours = check_int(self.bandwidth_neighbours, "bandwidth_neighbours", minimum=1)
        if self.bandwidth_candidates is not None:
            st.bandwidth_candidates = [
                check_int(k, "bandwidth_candidates", minimum=1) for k in self.bandwidth_candidates
            ]
        corr = check_choice(self.end_correction, "end_correction", END_CORRECTIONS)
        st.end_correction = (
            _core.learning.EndCorrection.Projection
            if corr == "projection"
            else _core.learning.EndCorrection.LinearBlend
        )
        res = check_choice(self.residual_correction, "residual_correction", RESIDUAL_CORRECTIONS)
        st.residual_correction = (
            _core.learning.ResidualCorrection.None_ if res == "none" else _core.learning.ResidualCorrection.Exact
        )
        return st

    def fit(self, X, y=None, durations=None, features=None) -> MovementLibrary:
        """Build the library from examples.

        Parameters
        ----------
        X : list of array-like (T_i, D)
            The example trajectories (T_i >= N samples each), or one 3-D array.
        y : ignored
        durations : array-like (n_examples,) or None
            T_i > 0 of each example, in the unit the queries use; None: T_i - 1 (sample intervals).
        features : array-like (n_examples, F) or None
            User-defined query features of each example, appended to the query (seed 002: "reasonable query
            points" for other actions).

        Raises
        ------
        InvalidArgumentError
            Naming the argument: an empty library, mixed D, non-finite values, examples too short for N, two
            examples with the same query (a_i = 0), or a bad parameter.
        """
        st = self._settings()
        if isinstance(X, (list, tuple)) and len(X) == 0:
            raise InvalidArgumentError("X: expected at least one example (the library is empty)")
        seqs = as_sequences(X, arg="X")
        if durations is None:
            T = np.array([s.shape[0] - 1.0 for s in seqs])
        else:
            T = as_float_array(durations, "durations").ravel()
            if T.size != len(seqs):
                raise InvalidArgumentError(f"durations: expected {len(seqs)} values (one per example), got {T.size}")
        F = None if features is None else as_float_array(features, "features").reshape(len(seqs), -1)
        self.library_ = _core.learning.MovementLibrary(seqs, T, F, st)
        self._set_fitted()
        return self

    def _set_fitted(self) -> None:
        lib = self.library_
        self.n_basis_ = int(lib.n_basis)
        self.n_features_in_ = int(lib.dim)
        self.queries_ = lib.queries
        self.bandwidths_ = lib.bandwidths
        self.cv_error_ = dict(zip(lib.cv_candidates, lib.cv_error))
        self.bandwidth_neighbours_ = int(lib.bandwidth_neighbours)
        self.bandwidth_cv_error_ = dict(zip(lib.bandwidth_cv_candidates, lib.bandwidth_cv_error))

    def _require(self):
        if not hasattr(self, "library_"):
            raise NotFittedError("MovementLibrary: call fit (or load) first")
        return self.library_

    def make_query(self, x_start, x_end, duration, features=None) -> np.ndarray:
        """q = [x_start, x_end, T, features] (seed 002 eq. 4.11)."""
        lib = self._require()
        parts = [
            as_float_array(x_start, "x_start").ravel(),
            as_float_array(x_end, "x_end").ravel(),
            np.array([float(duration)]),
        ]
        for name, p in (("x_start", parts[0]), ("x_end", parts[1])):
            if p.size != lib.dim:
                raise InvalidArgumentError(f"{name}: expected {lib.dim} values, got {p.size}")
        if features is not None:
            parts.append(as_float_array(features, "features").ravel())
        return np.concatenate(parts)

    def query(self, query) -> dict:
        """The coefficients b(q) (N x D), the examples' weights K(d_i(q)), the widening s(q) and T for a query
        point q (length 2 D + 1 + F). InvalidArgumentError("query") for a wrong length, NaN, T <= 0, or (with
        ``support_widening=0``) a query outside every example's support."""
        return self._require().query(as_float_array(query, "query").ravel())

    def generate(self, x_start, x_end, duration, features=None, n_samples: Optional[int] = None) -> np.ndarray:
        """M(q; t) for q = [x_start, x_end, duration, features], sampled at ``n_samples`` equally spaced times over
        [0, duration] (default: round(duration) + 1, one sample per unit of time as with the default durations).
        Returns an (n_samples, D) array whose first row is x_start and last row x_end."""
        lib = self._require()
        q = self.make_query(x_start, x_end, duration, features)
        if n_samples is None:
            if not (math.isfinite(q[2 * lib.dim]) and q[2 * lib.dim] > 0):
                raise InvalidArgumentError(f"duration: expected a finite T > 0, got {q[2 * lib.dim]}")
            n_samples = max(2, int(round(q[2 * lib.dim])) + 1)
        n = check_int(n_samples, "n_samples", minimum=2)
        return lib.generate(q, n)

    def generate_query(self, query, n_samples: int) -> np.ndarray:
        """M(q; t) for a full query point q (as ``query``) at ``n_samples`` times over [0, T]."""
        return self._require().generate(
            as_float_array(query, "query").ravel(), check_int(n_samples, "n_samples", minimum=2)
        )

    # --- files ---
    def save(self, path) -> None:
        """Write the fitted library as a versioned JSON file ("type": "movement_library"), atomically: the
        parameters, every example's coefficients and query point."""
        lib = self._require()
        params = self.get_params()
        if params["query_scale"] is not None:
            params["query_scale"] = [float(v) for v in np.ravel(params["query_scale"])]
        for key in ("cv_candidates", "bandwidth_candidates"):
            if params[key] is not None:
                params[key] = [int(v) for v in params[key]]
        write_document(
            path,
            "movement_library",
            FORMAT_VERSION,
            {
                "params": params,
                "n_basis": self.n_basis_,
                "coef": [c.tolist() for c in lib.coefficients],
                "queries": lib.queries.tolist(),
            },
        )

    @classmethod
    def load(cls, path) -> MovementLibrary:
        """Read a file written by save(); ModelFileError (naming the file) for a bad one."""
        path = check_path(path)
        doc = read_document(path, "movement_library", FORMAT_VERSION)
        params = doc.get("params")
        if not isinstance(params, dict):
            raise ModelFileError(f"{path}: 'params': expected an object")
        try:
            out = cls(**params)
            st = out._settings()
            coef = [np.asarray(c, dtype=np.float64) for c in doc["coef"]]
            queries = np.asarray(doc["queries"], dtype=np.float64)
            out.library_ = _core.learning.MovementLibrary.from_coefficients(coef, queries, st)
        except (InvalidArgumentError, TypeError, ValueError, KeyError) as e:
            raise ModelFileError(f"{path}: {e}") from None
        out._set_fitted()
        return out


REFERENCES = ("linear", "minimum_jerk")


class PathAdaptation(BaseEstimator):
    """Learn a movement relative to its straight start-end path and reproduce it for a new start and end (seed 002
    sec. 4.5.1, Fig. 4.4).

    Each demonstration (T x D, D = 2 or 3) is time-normalised and expressed in its own frame: origin at its start,
    first axis towards its end, lengths divided by the start-end distance. The mean difference to the reference path
    in that frame is learned; a new start and end get the reference path between them plus the difference, mapped
    back ("a similar path into a different direction"), starting and ending there exactly.

    Parameters
    ----------
    n_samples : int, default=200
        Normalised samples of the learned difference.
    reference : {"linear", "minimum_jerk"}, default="linear"
        The path the difference is taken against: the straight line traversed uniformly in time (seed 002, literal),
        or the same line with a minimum-jerk time profile (the "human-like" reference the paper suggests, VITE-like).

    Attributes
    ----------
    difference_ : ndarray (n_samples, D)
        The learned difference in the normalised frame.
    """

    def __init__(self, n_samples: int = 200, reference: str = "linear"):
        self.n_samples = n_samples
        self.reference = reference

    def _settings(self):
        st = _core.trajectory.PathAdaptationSettings()
        st.n_samples = check_int(self.n_samples, "n_samples", minimum=2)
        if self.reference not in REFERENCES:
            raise InvalidArgumentError(f"reference: expected one of {REFERENCES}, got {self.reference!r}")
        st.reference = (
            _core.trajectory.ReferencePath.Linear
            if self.reference == "linear"
            else _core.trajectory.ReferencePath.MinimumJerk
        )
        return st

    def fit(self, X, y=None) -> PathAdaptation:
        """Learn the difference from demonstrations X (a list of T_i x D arrays, D = 2 or 3, start != end)."""
        st = self._settings()
        self.model_ = _core.trajectory.PathAdaptation(as_sequences(X, arg="X"), st)
        self.difference_ = self.model_.difference
        return self

    def _require(self):
        if not hasattr(self, "model_"):
            raise NotFittedError("PathAdaptation: call fit (or load) first")
        return self.model_

    def generate(self, x_start, x_end, n_samples: int) -> np.ndarray:
        """The movement from x_start to x_end, ``n_samples`` samples (n_samples x D)."""
        return self._require().reproduce(
            as_float_array(x_start, "x_start").ravel(),
            as_float_array(x_end, "x_end").ravel(),
            check_int(n_samples, "n_samples", minimum=2),
        )

    def normalise(self, y) -> np.ndarray:
        """A demonstration in its normalised frame (n_samples x D)."""
        return self._require().normalise(as_float_array(y, "y"))

    def save(self, path) -> None:
        """Write the parameters and the learned difference as versioned JSON ("type": "path_adaptation"),
        atomically."""
        m = self._require()
        write_document(
            path, "path_adaptation", FORMAT_VERSION, {"params": self.get_params(), "difference": m.difference.tolist()}
        )

    @classmethod
    def load(cls, path) -> PathAdaptation:
        """Read a file written by save(); ModelFileError (naming the file) for a bad one."""
        path = check_path(path)
        doc = read_document(path, "path_adaptation", FORMAT_VERSION)
        try:
            out = cls(**doc["params"])
            out.model_ = _core.trajectory.PathAdaptation.from_difference(
                np.asarray(doc["difference"], dtype=np.float64), out._settings()
            )
        except (InvalidArgumentError, TypeError, ValueError, KeyError) as e:
            raise ModelFileError(f"{path}: {e}") from None
        out.difference_ = out.model_.difference
        return out


# --- key points and common key points (seed 002 sec. 4.4) -------------------------------------------------------


def _key_point_settings(velocity_fraction, angle_deg, window, min_separation):
    st = _core.trajectory.KeyPointSettings()
    st.velocity_fraction = check_float(velocity_fraction, "velocity_fraction", minimum=0.0)
    st.angle_deg = check_float(angle_deg, "angle_deg", minimum=0.0)
    st.window = check_int(window, "window", minimum=1)
    st.min_separation = check_int(min_separation, "min_separation", minimum=1)
    return st


def detect_key_points(
    y,
    dt: float = 1.0,
    velocity_fraction: float = 0.2,
    angle_deg: float = 45.0,
    window: int = 5,
    min_separation: int = 5,
):
    """The key points of one demonstration (seed 002 sec. 4.4; the rule: docs/notes/movement.md).

    Parameters
    ----------
    y : array-like (T, D)
        The demonstration (TCP position, orientation angles or joint angles), sampled every ``dt``.
    dt : float, default=1.0
        The sampling period.
    velocity_fraction, angle_deg, window, min_separation
        The detector's thresholds (``_core.trajectory.KeyPointSettings``).

    Returns
    -------
    index : ndarray of int
        Increasing sample indices (the first is 0, the last T - 1).
    kind : ndarray of int
        Bits of each: 1 start, 2 end, 4 velocity minimum, 8 direction change.
    """
    st = _key_point_settings(velocity_fraction, angle_deg, window, min_separation)
    r = _core.trajectory.detect_key_points(as_float_array(y, "y"), check_float(dt, "dt"), st)
    return np.asarray(r["index"], dtype=np.int64), np.asarray(r["kind"], dtype=np.int64)


def orientation_angles(rotations) -> np.ndarray:
    """A TCP orientation path as three angles per frame (seed 002 sec. 4.4: "described by three angles").

    Parameters
    ----------
    rotations : array-like (T, 3, 3) or (T, 4)
        Rotation matrices, or unit quaternions as (w, x, y, z).

    Returns
    -------
    ndarray (T, 3)
        Roll, pitch, yaw (extrinsic x-y-z, R = Rz(yaw) Ry(pitch) Rx(roll)) in radians, unwrapped along time so that
        the path has no 2 pi jumps.
    """
    R = as_float_array(rotations, "rotations")
    if R.ndim == 2 and R.shape[1] == 4:
        q = R / np.linalg.norm(R, axis=1, keepdims=True)
        w, x, y, z = q.T
        R = np.stack(
            [
                np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
            ],
            1,
        )
    if R.ndim != 3 or R.shape[1:] != (3, 3):
        raise InvalidArgumentError(f"rotations: expected (T, 3, 3) matrices or (T, 4) quaternions, got {R.shape}")
    roll = np.arctan2(R[:, 2, 1], R[:, 2, 2])
    pitch = np.arcsin(np.clip(-R[:, 2, 0], -1.0, 1.0))
    yaw = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    return np.unwrap(np.stack([roll, pitch, yaw], 1), axis=0)


class KeyPointHMM(BaseEstimator):
    """One channel of seed 002 sec. 4.4: the key points of each demonstration, an HMM trained on the key-point
    sequences (Baum-Welch for multiple observations), the common key points (the states that the Viterbi paths of
    every, or almost every, demonstration visit) and the reproduction through them.

    The computation is C++ (``_core.trajectory.detect_key_points``, ``_core.learning.common_key_points``;
    cpp/include/hmmotion/{trajectory,learning}/key_points.hpp). Each key point is [value, normalised time], so the
    HMM's output has D + 1 dimensions; the HMM is left-to-right with skips and diagonal Gaussians.

    Parameters
    ----------
    n_states : int, default=0
        K (>= 2), or 0 for the length of the longest key-point sequence, capped so that the shortest can still pass
        from the first to the last state: min(longest, (shortest - 1) (skip + 1) + 1).
    skip : int, default=2
        States a transition may skip (a demonstration may lack some key points).
    min_fraction : float, default=1.0
        The fraction of demonstrations whose Viterbi path must visit a state for it to be common (1: "every",
        the literal reading; lower: "almost every").
    n_iter : int, default=50
        Baum-Welch iterations at most.
    var_floor_rel : float, default=1e-3
        Variance floor relative to the global variance of the key points.
    velocity_fraction, angle_deg, window, min_separation
        The key-point detector's thresholds (see :func:`detect_key_points`).

    Attributes
    ----------
    key_points_ : list of ndarray of int
        Each demonstration's key-point sample indices.
    sequences_ : list of ndarray (n_d, D + 1)
        The training sequences [value, normalised time].
    means_, variances_ : ndarray (K, D + 1)
        The trained HMM's state Gaussians.
    transmat_ : ndarray (K, K)
    startprob_ : ndarray (K,)
    paths_ : list of ndarray of int
        The Viterbi state path of each sequence.
    common_states_ : ndarray of int
        The common states, increasing.
    common_points_ : ndarray (n_common, D)
        The common key points (the mean of the key points the paths assign to each common state).
    common_times_ : ndarray (n_common,)
        Their normalised times.
    history_ : list of float
        Baum-Welch log-likelihoods.
    """

    def __init__(
        self,
        n_states: int = 0,
        skip: int = 2,
        min_fraction: float = 1.0,
        n_iter: int = 50,
        var_floor_rel: float = 1e-3,
        velocity_fraction: float = 0.2,
        angle_deg: float = 45.0,
        window: int = 5,
        min_separation: int = 5,
    ):
        self.n_states = n_states
        self.skip = skip
        self.min_fraction = min_fraction
        self.n_iter = n_iter
        self.var_floor_rel = var_floor_rel
        self.velocity_fraction = velocity_fraction
        self.angle_deg = angle_deg
        self.window = window
        self.min_separation = min_separation

    def _settings(self):
        st = _core.learning.CommonKeyPointSettings()
        n = check_int(self.n_states, "n_states", minimum=0)
        if n == 1:
            raise InvalidArgumentError("n_states: expected 0 or at least 2, got 1")
        st.n_states = n
        st.skip = check_int(self.skip, "skip", minimum=0)
        f = check_float(self.min_fraction, "min_fraction", minimum=0.0)
        if not 0.0 < f <= 1.0:
            raise InvalidArgumentError(f"min_fraction: expected a fraction in (0, 1], got {f}")
        st.min_fraction = f
        st.n_iter = check_int(self.n_iter, "n_iter", minimum=0)
        st.var_floor_rel = check_float(self.var_floor_rel, "var_floor_rel", minimum=0.0)
        return st

    def fit(self, X, y=None, dt: float = 1.0) -> KeyPointHMM:
        """Detect the key points of every demonstration, train the HMM and find the common key points.

        Parameters
        ----------
        X : list of array-like (T_d, D)
            The demonstrations of one channel (TCP positions, orientation angles or joint angles).
        y : ignored
        dt : float, default=1.0
            The sampling period (the speed of the velocity-minimum rule).

        Raises
        ------
        InvalidArgumentError
            Naming the argument: no demonstrations, mixed D, non-finite values, a bad parameter.
        """
        st = self._settings()
        kst = _key_point_settings(self.velocity_fraction, self.angle_deg, self.window, self.min_separation)
        seqs = as_sequences(X, arg="X")
        dt = check_float(dt, "dt")
        self.key_points_, self.sequences_ = [], []
        for s in seqs:
            r = _core.trajectory.detect_key_points(s, dt, kst)
            idx = np.asarray(r["index"], dtype=np.int64)
            self.key_points_.append(idx)
            self.sequences_.append(np.asarray(_core.trajectory.key_point_sequence(s, [int(i) for i in idx])))
        if st.n_states == 0:
            lens = [len(k) for k in self.key_points_]
            st.n_states = max(2, min(max(lens), (min(lens) - 1) * (st.skip + 1) + 1))
        r = _core.learning.common_key_points(self.sequences_, st)
        self.n_features_in_ = int(seqs[0].shape[1])
        self.means_ = np.asarray(r["means"])
        self.variances_ = np.asarray(r["variances"])
        self.transmat_ = np.asarray(r["transmat"])
        self.startprob_ = np.asarray(r["startprob"])
        self.paths_ = [np.asarray(p, dtype=np.int64) for p in r["paths"]]
        self.common_states_ = np.asarray(r["common_states"], dtype=np.int64)
        pts = np.asarray(r["points"])
        self.common_points_ = pts[:, :-1]
        self.common_times_ = pts[:, -1]
        self.history_ = list(r["history"])
        return self

    def _require(self):
        if not hasattr(self, "common_points_"):
            raise NotFittedError("KeyPointHMM: call fit first")

    def reproduce(self, n_samples: int) -> np.ndarray:
        """The movement through the common key points (monotone cubic Hermite in time, seed 002's "smooth
        interpolation"), ``n_samples`` samples from the first common key point's time to the last one's.

        Raises
        ------
        InvalidArgumentError
            Fewer than two common key points (lower ``min_fraction``), or ``n_samples`` < 2.
        """
        self._require()
        n = check_int(n_samples, "n_samples", minimum=2)
        if len(self.common_times_) < 2:
            raise InvalidArgumentError(
                f"min_fraction: only {len(self.common_times_)} common key point(s); lower min_fraction "
                "(states in almost every demonstration) to reproduce"
            )
        return np.asarray(_core.trajectory.interpolate_through(self.common_points_, self.common_times_, n))


CHANNELS = ("position", "orientation", "joints")


class ArmActionModel(BaseEstimator):
    """Seed 002 sec. 4.4's three HMMs per arm: the TCP position (3-D), the TCP orientation (three angles, see
    :func:`orientation_angles`) and the joint angles, each a :class:`KeyPointHMM` over its own key points.

    Parameters
    ----------
    channel : KeyPointHMM or None, default=None
        The template of every channel (cloned per channel; None: ``KeyPointHMM()``).

    Attributes
    ----------
    channels_ : dict
        Channel name ("position", "orientation", "joints") -> fitted KeyPointHMM, for the channels given to fit.
    """

    def __init__(self, channel: Optional[KeyPointHMM] = None):
        self.channel = channel

    def fit(self, position=None, orientation=None, joints=None, dt: float = 1.0) -> ArmActionModel:
        """Train one KeyPointHMM per given channel (each a list of T_d x D demonstrations of one arm).

        Raises
        ------
        InvalidArgumentError
            No channel given, or one channel's error (naming it).
        """
        template = self.channel if self.channel is not None else KeyPointHMM()
        if not isinstance(template, KeyPointHMM):
            raise InvalidArgumentError(f"channel: expected a KeyPointHMM or None, got {type(template).__name__}")
        given = {"position": position, "orientation": orientation, "joints": joints}
        self.channels_ = {}
        for name in CHANNELS:
            if given[name] is None:
                continue
            m = KeyPointHMM(**template.get_params(deep=False))
            try:
                m.fit(given[name], dt=dt)
            except InvalidArgumentError as e:
                raise InvalidArgumentError(f"{name}: {e}") from None
            self.channels_[name] = m
        if not self.channels_:
            raise InvalidArgumentError("position: expected at least one channel (position, orientation or joints)")
        return self

    def reproduce(self, n_samples: int) -> dict:
        """Channel name -> its reproduction through its common key points (``n_samples`` x D each)."""
        if not hasattr(self, "channels_"):
            raise NotFittedError("ArmActionModel: call fit first")
        return {k: m.reproduce(n_samples) for k, m in self.channels_.items()}
