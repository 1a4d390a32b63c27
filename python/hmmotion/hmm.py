"""Gaussian hidden Markov models with the hmmlearn API, on hmmotion's compiled core.

Differences from hmmlearn that users asked for: left-to-right topologies (with skips and an end state) and
user masks whose zero transitions stay zero; HTK-style segmental k-means initialisation; a variance floor
relative to the data's global variance that keeps every covariance positive definite; per-sequence weights;
scoring on a subset of the dimensions; validated, symmetric parameter getters and setters; versioned JSON
model files.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from hmmotion import _core
from hmmotion._core import InvalidArgumentError, ModelFileError
from hmmotion import limits
from hmmotion._files import as_float, check_path, dumps
from hmmotion._validation import (INT32_MAX, as_float_array, as_sequences, check_bool, check_choice, check_float,
                                  check_int, fresh_seed, seed_from)

__all__ = ["GaussianHMM", "ConvergenceMonitor"]

_TOPOLOGIES = ("left-to-right", "ergodic")


@dataclass
class ConvergenceMonitor:
    """What Baum-Welch did: `history[i]` is the (weighted) log-likelihood of the parameters entering
    iteration i; it never decreases (up to rounding)."""

    tol: float
    n_iter: int
    history: List[float] = field(default_factory=list)
    iter: int = 0
    converged: bool = False
    init_passes: int = 0
    init_converged: bool = False


class GaussianHMM:
    """Hidden Markov model with one Gaussian per state.

    Parameters
    ----------
    n_states : int
        Number of states K.
    topology : "left-to-right", "ergodic" or a (K, K) 0/1 array
        Allowed transitions. Zero transitions stay zero through training.
    covariance_type : "diag" or "full"
    n_iter : int
        Maximum number of Baum-Welch iterations.
    tol : float
        Stop when the log-likelihood improves by less than this (absolute, as hmmlearn); float("-inf")
        runs exactly n_iter iterations.
    init : "htk", "random" or "given"
        "htk": uniform segmentation then Viterbi re-segmentation (HTK's HInit, deterministic); "random":
        random frames as means, seeded by `random_state`; "given": start from the parameters already set.
    var_floor : float
        Variance floor as a fraction of the data's global variance per dimension (HTK's -v / vFloor).
        0 disables it.
    skip : int
        Left-to-right only: a state may skip this many following states.
    require_end : bool
        Left-to-right only: sequences must end in the last state (as HTK's exit state).
    algorithm : "scaling" or "log"
        Forward-backward implementation; "scaling" falls back to "log" by itself where it would underflow.
    params : str
        Which parameters training updates: letters of "stmc" (startprob, transmat, means, covars).
    random_state : None, int or numpy Generator
    verbose : bool
        Show a progress bar (tqdm) while training.
    """

    def __init__(self, n_states: int = 1, topology="left-to-right", covariance_type: str = "diag",
                 n_iter: int = 100, tol: float = 1e-2, init: str = "htk", var_floor: float = 1e-3,
                 skip: int = 0, require_end: bool = True, algorithm: str = "scaling", params: str = "stmc",
                 init_iter: int = 20, random_state=None, verbose: bool = False):
        self.n_states = check_int(n_states, "n_states", 1)
        _check_model_bytes(self.n_states)
        if isinstance(topology, str):
            check_choice(topology, "topology", _TOPOLOGIES)
            self.topology = topology
        else:
            mask = as_float_array(topology, "topology")
            if mask.shape != (self.n_states, self.n_states):
                raise InvalidArgumentError(
                    f"topology: expected a ({self.n_states}, {self.n_states}) 0/1 mask, got shape {mask.shape}")
            self.topology = mask
        self.covariance_type = check_choice(covariance_type, "covariance_type", ("diag", "full"))
        self.n_iter = check_int(n_iter, "n_iter", 0, INT32_MAX)
        if tol == float("-inf"):
            self.tol = tol  # run exactly n_iter iterations
        else:
            self.tol = check_float(tol, "tol", 0.0)
        self.init = check_choice(init, "init", ("htk", "random", "given"))
        self.var_floor = check_float(var_floor, "var_floor", 0.0)
        self.skip = check_int(skip, "skip", 0)
        self.require_end = check_bool(require_end, "require_end")
        self.algorithm = check_choice(algorithm, "algorithm", ("scaling", "log"))
        if not isinstance(params, str) or any(c not in "stmc" for c in params):
            raise InvalidArgumentError(f"params: expected letters from 'stmc', got {params!r}")
        self.params = params
        self.init_iter = check_int(init_iter, "init_iter", 0, INT32_MAX)
        seed_from(random_state)  # validates
        self.random_state = random_state
        self.verbose = check_bool(verbose, "verbose")
        self._model: Optional[_core.HMMModel] = None
        self.durations_: Optional[np.ndarray] = None
        self.feature_layout_: Optional[dict] = None
        self.monitor_: Optional[ConvergenceMonitor] = None

    # ---- construction of the compiled model -----------------------------------------------------------
    def _new_model(self, n_dims: int) -> "_core.HMMModel":
        return _core.HMMModel(self.n_states, n_dims, self.covariance_type, self.topology, self.skip, self.require_end)

    def _require(self) -> "_core.HMMModel":
        if self._model is None:
            raise InvalidArgumentError("model: not fitted yet; call fit() first (or set means_ to define the dimension)")
        return self._model

    @property
    def n_features(self) -> Optional[int]:
        return None if self._model is None else self._model.n_dims

    @property
    def min_length(self) -> int:
        """The fewest frames a sequence needs under this topology."""
        if self._model is None and isinstance(self.topology, str):
            return _ltr_min_length(self.n_states, self.skip, self.require_end) if self.topology == "left-to-right" else 1
        return self._new_model(1).min_length if self._model is None else self._model.min_length

    def _check_data(self, seqs, d: int, training: bool) -> None:
        """Before any allocation: the states the data supports and the memory the call needs (hmmotion.limits)."""
        K = self.n_states
        longest = max(s.shape[0] for s in seqs)
        total = sum(s.shape[0] for s in seqs)
        if training and self._model is None and isinstance(self.topology, str) and self.topology == "left-to-right":
            need = _ltr_min_length(K, self.skip, self.require_end)
            if longest < need:
                raise InvalidArgumentError(
                    f"n_states: the longest sequence ({longest} frames) is shorter than the {need} frames a "
                    f"left-to-right model of {K} states (skip={self.skip}, require_end={self.require_end}) needs; "
                    f"use fewer states, a larger skip or require_end=False")
        _check_model_bytes(K, d, self.covariance_type)
        full = self.covariance_type == "full"
        limits.check_bytes("X", _call_bytes(K, d, full, longest, total, len(seqs), training),
                           f"{'training' if training else 'inference'} on {len(seqs)} sequence(s) of up to {longest} "
                           f"frames ({total} in all) with {K} states")

    # ---- learned parameters (validated on set; getters and setters use the same shapes) ------------------
    @property
    def startprob_(self) -> np.ndarray:
        """Initial state probabilities, shape (K,)."""
        return self._require().startprob

    @startprob_.setter
    def startprob_(self, value):
        self._require().startprob = value

    @property
    def transmat_(self) -> np.ndarray:
        """Transition probabilities, shape (K, K); zero outside the topology."""
        return self._require().transmat

    @transmat_.setter
    def transmat_(self, value):
        self._require().transmat = value

    @property
    def means_(self) -> np.ndarray:
        """State means, shape (K, D)."""
        return self._require().means

    @means_.setter
    def means_(self, value):
        value = as_float_array(value, "means_")
        if self._model is None:
            if value.ndim != 2 or value.shape[0] != self.n_states:
                raise InvalidArgumentError(f"means_: expected shape ({self.n_states}, D), got {value.shape}")
            self._model = self._new_model(value.shape[1])
        self._model.means = value

    @property
    def covars_(self) -> np.ndarray:
        """State covariances: shape (K, D) of variances for "diag", (K, D, D) for "full"."""
        return self._require().covars

    @covars_.setter
    def covars_(self, value):
        self._require().covars = as_float_array(value, "covars_")

    @property
    def var_floor_(self) -> np.ndarray:
        """The absolute variance floor applied by training, shape (D,)."""
        return self._require().var_floor

    def expected_durations(self) -> np.ndarray:
        """Expected duration 1 / (1 - a_ii) of each state, in frames, shape (K,) (1e300 for an absorbing state)."""
        return self._require().expected_durations()

    # ---- training ------------------------------------------------------------------------------------
    def fit(self, X, lengths=None, weights=None, feature_layout: Optional[dict] = None) -> "GaussianHMM":
        """Train on sequences: a list of (T_i, D) arrays, or one array with `lengths` as hmmlearn.

        `weights` (one non-negative number per sequence) scales each sequence's statistics (seed 000,
        reference-point-weighted EM). `feature_layout` describes which columns are static and which are
        dynamic features (see hmmotion.dynamic_features); it is kept with the model and used by generate().
        """
        seqs = as_sequences(X, lengths)
        w = None if weights is None else as_float_array(weights, "weights")
        d = seqs[0].shape[1]
        self._check_data(seqs, d, training=True)
        if self.init == "given":
            model = self._require()
            if model.n_dims != d:
                raise InvalidArgumentError(f"X: expected {model.n_dims} columns for the given parameters, got {d}")
        else:
            model = self._new_model(d)
        monitor = ConvergenceMonitor(tol=self.tol, n_iter=self.n_iter)
        callback = None
        bar = None
        if self.verbose:
            from tqdm.auto import tqdm
            bar = tqdm(total=self.n_iter, desc="Baum-Welch", unit="it")

            def callback(it, ll):
                bar.update(1)
                bar.set_postfix(loglik=f"{ll:.4g}")
                return True
        seed = seed_from(self.random_state) if self.init == "random" else 0
        try:
            # one compiled call: variance floor, initialisation, Baum-Welch, Viterbi durations
            history, n_done, converged, passes, init_converged, durations = model.train(
                seqs, w, self.var_floor, self.init, self.init_iter, seed, self.n_iter, self.tol, self.algorithm,
                self.params, callback)
        finally:
            if bar is not None:
                bar.close()
        if self.init == "htk":
            monitor.init_passes, monitor.init_converged = passes, init_converged
        monitor.history, monitor.iter, monitor.converged = list(history), n_done, converged
        self._model = model
        self.monitor_ = monitor
        self.durations_ = durations
        if feature_layout is not None:
            self.feature_layout_ = _check_layout(feature_layout, d)
        return self

    # ---- inference ----------------------------------------------------------------------------------
    def _checked(self, seqs):
        self._check_data(seqs, seqs[0].shape[1], training=False)
        return seqs

    def _scoring_model(self, dims):
        model = self._require()
        if dims is None:
            return model
        dims = [check_int(int(j) if isinstance(j, np.integer) else j, "dims") for j in dims]
        return model.marginal(dims)

    def score(self, X, lengths=None, dims: Optional[Sequence[int]] = None) -> float:
        """Total log-likelihood log p(X | model) over all sequences. With `dims`, X holds only those columns
        of the model's dimensions and is scored under the marginal Gaussians (partial observation)."""
        model = self._scoring_model(dims)
        return float(np.sum(model.score_many(self._checked(as_sequences(X, lengths)), self.algorithm)))

    def score_many(self, sequences, dims: Optional[Sequence[int]] = None) -> np.ndarray:
        """Log-likelihood of each sequence, shape (N,)."""
        model = self._scoring_model(dims)
        return model.score_many(self._checked(as_sequences(sequences)), self.algorithm)

    @staticmethod
    def score_models(models: Sequence["GaussianHMM"], sequences, dims: Optional[Sequence[int]] = None) -> np.ndarray:
        """Log-likelihood of each sequence under each model, shape (N sequences, M models), in one compiled call
        (a classifier's scoring). Equal to stacking `m.score_many(sequences, dims)` for the models m."""
        models = list(models)
        if not models:
            raise InvalidArgumentError("models: expected at least one GaussianHMM, got an empty list")
        for i, m in enumerate(models):
            if not isinstance(m, GaussianHMM):
                raise InvalidArgumentError(f"models[{i}]: expected a GaussianHMM, got {type(m).__name__}")
        seqs = as_sequences(sequences, arg="sequences")
        if len({m.algorithm for m in models}) > 1:  # one algorithm per call: score model by model
            return np.stack([m.score_many(seqs, dims=dims) for m in models], axis=1)
        return _core.HMMModel.score_models([m._scoring_model(dims) for m in models], seqs, models[0].algorithm)

    def score_samples(self, X, lengths=None) -> Tuple[float, np.ndarray]:
        """(total log-likelihood, state posteriors of shape (sum T_i, K)) as hmmlearn."""
        model = self._require()
        total, post = 0.0, []
        for s in self._checked(as_sequences(X, lengths)):
            ll, gamma, _, _ = model.posteriors(s, self.algorithm)
            total += ll
            post.append(gamma)
        return total, np.concatenate(post)

    def posteriors(self, x) -> Tuple[float, np.ndarray, np.ndarray]:
        """For one sequence (T, D): (log-likelihood, state posteriors gamma (T, K), expected transition counts
        sum_t xi_t (K, K)) from forward-backward (seed 000 eqs. A.1-A.6)."""
        ll, gamma, xi, _ = self._require().posteriors(self._checked(as_sequences(x, arg="x"))[0], self.algorithm)
        return ll, gamma, xi

    def predict_proba(self, X, lengths=None) -> np.ndarray:
        return self.score_samples(X, lengths)[1]

    def decode(self, X, lengths=None, algorithm: str = "viterbi") -> Tuple[float, np.ndarray]:
        """(log-probability, state sequence): "viterbi" gives the best path and log p(X, path); "map" the
        per-frame most likely states and log p(X)."""
        check_choice(algorithm, "algorithm", ("viterbi", "map"))
        model = self._require()
        total, states = 0.0, []
        for s in self._checked(as_sequences(X, lengths)):
            if algorithm == "viterbi":
                lp, path = model.viterbi(s)
            else:
                lp, gamma, _, _ = model.posteriors(s, self.algorithm)
                path = gamma.argmax(axis=1)
            total += lp
            states.append(path)
        return total, np.concatenate(states)

    def predict(self, X, lengths=None) -> np.ndarray:
        return self.decode(X, lengths)[1]

    def sample(self, n_samples: int = 1, random_state=None) -> Tuple[np.ndarray, np.ndarray]:
        """(observations (n, D), states (n,)) drawn from the model."""
        n = check_int(n_samples, "n_samples", 1)
        model = self._require()
        # the (n, D) observations and (n,) states, and their copies into numpy
        limits.check_bytes("n_samples", 2.0 * 8.0 * n * (model.n_dims + 1), f"sampling {n} frames")
        rs = self.random_state if random_state is None else random_state
        # random_state=None (here and on the model) draws fresh randomness as hmmlearn does (numpy's global state)
        seed = fresh_seed() if rs is None else seed_from(rs)
        return model.sample(n, seed)

    def marginal(self, dims: Sequence[int]) -> "GaussianHMM":
        """The same model over a subset of the dimensions (marginal Gaussians)."""
        out = self._clone_hyper()
        out._model = self._scoring_model(list(dims))
        out.durations_ = None if self.durations_ is None else self.durations_.copy()
        return out

    def generate(self, n_frames: Optional[int] = None, durations=None, start=None, end=None, via=None) -> np.ndarray:
        """The maximum-likelihood static trajectory (MLPG, seed 000 section 3.2) for a model trained on
        dynamic features (fit(..., feature_layout=...)). See hmmotion.trajectory.generate."""
        from hmmotion import trajectory
        return trajectory.generate(self, n_frames=n_frames, durations=durations, start=start, end=end, via=via)

    # ---- files ----------------------------------------------------------------------------------------
    def _hyper(self) -> dict:
        return {
            "n_states": self.n_states,
            "topology": self.topology if isinstance(self.topology, str) else np.asarray(self.topology).tolist(),
            "covariance_type": self.covariance_type, "n_iter": self.n_iter, "tol": self.tol, "init": self.init,
            "var_floor": self.var_floor, "skip": self.skip, "require_end": self.require_end,
            "algorithm": self.algorithm, "params": self.params, "init_iter": self.init_iter,
        }

    def _clone_hyper(self) -> "GaussianHMM":
        h = self._hyper()
        return GaussianHMM(**h, random_state=self.random_state)

    def to_json(self) -> str:
        """The model as a versioned JSON document (the format of save())."""
        return self._require().to_json(self.durations_, dumps(self._metadata()))

    def _metadata(self) -> dict:
        md = {"hyperparameters": self._hyper(), "feature_layout": self.feature_layout_}
        if self.monitor_ is not None:
            md["history"] = [float(v) for v in self.monitor_.history]
            md["converged"] = bool(self.monitor_.converged)
        return md

    def save(self, path) -> None:
        """Write the model to `path` as versioned JSON, atomically (a temporary file renamed into place)."""
        path = check_path(path)
        self._require().save(path, self.durations_, dumps(self._metadata()))

    @classmethod
    def load(cls, path) -> "GaussianHMM":
        """Read a model written by save() (from Python or C++); raises ModelFileError for a bad file."""
        path = check_path(path)
        model, durations, md = _core.HMMModel.load(path)
        return cls._from_parts(model, durations, md, path)

    @classmethod
    def from_json(cls, text: str) -> "GaussianHMM":
        model, durations, md = _core.HMMModel.from_json(text)
        return cls._from_parts(model, durations, md, "<string>")

    @classmethod
    def _from_parts(cls, model, durations, md_text, origin) -> "GaussianHMM":
        md = json.loads(md_text)
        if not isinstance(md, dict):
            raise ModelFileError(f"{origin}: metadata: expected an object")
        if not isinstance(md.get("hyperparameters") or {}, dict):
            raise ModelFileError(f"{origin}: metadata.hyperparameters: expected an object")
        history = md.get("history", [])
        try:
            if not isinstance(history, list):
                raise TypeError("not a list")
            history = [as_float(v) for v in history]
        except (TypeError, ValueError):
            raise ModelFileError(f"{origin}: metadata.history: expected a list of numbers") from None
        hyper = dict(md.get("hyperparameters") or {})
        if isinstance(hyper.get("tol"), str):  # "-inf" (run every iteration), as dumps() writes it
            try:
                hyper["tol"] = as_float(hyper["tol"])
            except ValueError as e:
                raise ModelFileError(f"{origin}: metadata.hyperparameters.tol: {e}") from None
        hyper.setdefault("n_states", model.n_states)
        hyper.setdefault("covariance_type", model.covariance_type)
        if hyper.get("n_states") != model.n_states or hyper.get("covariance_type") != model.covariance_type:
            raise ModelFileError(f"{origin}: metadata.hyperparameters disagree with the model")
        if isinstance(hyper.get("topology"), list) or "topology" not in hyper:
            hyper["topology"] = model.topology_mask
        try:
            out = cls(**hyper)
        except (InvalidArgumentError, TypeError, ValueError, OverflowError) as e:
            raise ModelFileError(f"{origin}: metadata.hyperparameters: {e}") from None
        out._model = model
        out.durations_ = durations
        out.feature_layout_ = md.get("feature_layout")
        if "history" in md:
            out.monitor_ = ConvergenceMonitor(tol=out.tol, n_iter=out.n_iter, history=history,
                                              iter=len(md["history"]), converged=bool(md.get("converged")))
        return out

    def __repr__(self) -> str:
        topo = self.topology if isinstance(self.topology, str) else "mask"
        return (f"GaussianHMM(n_states={self.n_states}, topology={topo!r}, covariance_type={self.covariance_type!r}, "
                f"n_features={self.n_features})")


def _ltr_min_length(n_states: int, skip: int, require_end: bool) -> int:
    """Frames a left-to-right path needs from state 0 to the last state, moving at most skip + 1 states a frame."""
    if not require_end:
        return 1
    return 1 + -(-(n_states - 1) // (skip + 1))


def _check_model_bytes(n_states: int, n_dims: int = 1, covariance_type: str = "diag") -> None:
    """A model's own memory: the K x K transitions (a few copies: mask, probabilities, logs, counts) and K
    Gaussians."""
    K, D = float(n_states), float(n_dims)
    per_state = D * (3.0 if covariance_type == "diag" else 2.0 + D)
    limits.check_bytes("n_states", 8.0 * (4.0 * K * K + 2.0 * K * per_state), f"a model of {n_states} states")


#: bytes per frame of one sequence's forward-backward workspace: 6 K + 6 doubles (emissions, scaled emissions,
#: alpha, beta, gamma, back-pointers, scales); see docs/reliability.md, "Memory per frame"
def _call_bytes(K: int, D: int, full: bool, longest: int, total: int, n_seqs: int, training: bool) -> float:
    """An upper estimate of what one call allocates (the sequences themselves excluded)."""
    K, D = float(K), float(D)
    F = D + (D * (D + 1) / 2 if full else D)  # frame features [x, x^2] / [x, x x'] of the training statistics
    per_frame = 8.0 * (6.0 * K + 6.0)
    out = longest * per_frame + longest * 8.0 * (K + 1.0)  # workspace, and the (T, K) results returned
    if training:
        # the lockstep E-step: 4 lanes of (2 K + 1) doubles per frame for the longest group, and the
        # interleaved features of every sequence (F doubles a frame)
        out += 4.0 * longest * 8.0 * (2.0 * K + 1.0) + 8.0 * F * (total + 4.0 * longest)
    return out


def _check_layout(layout: dict, n_dims: int) -> dict:
    if not isinstance(layout, dict) or "static_dim" not in layout or "windows" not in layout:
        raise InvalidArgumentError("feature_layout: expected a dict with 'static_dim', 'windows' and 'dt'")
    static = check_int(layout["static_dim"], "feature_layout['static_dim']", 1)
    windows = [list(map(float, w)) for w in layout["windows"]]
    if static * len(windows) != n_dims:
        raise InvalidArgumentError(
            f"feature_layout: static_dim {static} x {len(windows)} windows = {static * len(windows)} columns, "
            f"but the data has {n_dims}")
    out = dict(layout)
    out["static_dim"], out["windows"] = static, windows
    if "dt" in out:
        out["dt"] = check_float(out["dt"], "feature_layout['dt']", 0.0)
    return out
