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
from hmmotion._validation import as_float_array, as_sequences, check_bool, check_float, check_int

__all__ = ["MovementLibrary", "PathAdaptation"]

FORMAT_VERSION = 1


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
    ):
        self.n_basis = n_basis
        self.cv_candidates = cv_candidates
        self.cv_folds = cv_folds
        self.through_ends = through_ends
        self.constrain_ends = constrain_ends
        self.support_widening = support_widening
        self.query_scale = query_scale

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
        if params["cv_candidates"] is not None:
            params["cv_candidates"] = [int(v) for v in params["cv_candidates"]]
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
