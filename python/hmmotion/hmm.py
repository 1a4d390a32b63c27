"""Gaussian hidden Markov models with the hmmlearn API, on hmmotion's compiled core.

Differences from hmmlearn that users asked for: left-to-right topologies (with skips and an end state) and
user masks whose zero transitions stay zero; HTK-style segmental k-means initialisation; a variance floor
relative to the data's global variance that keeps every covariance positive definite; per-sequence weights;
scoring on a subset of the dimensions; validated, symmetric parameter getters and setters; versioned JSON
model files.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from hmmotion import _core, limits
from hmmotion._base import BaseEstimator, NotFittedError, clone
from hmmotion._core import InvalidArgumentError, ModelFileError
from hmmotion._files import as_float, check_path, dumps
from hmmotion._validation import (
    INT32_MAX,
    as_float_array,
    as_sequences,
    check_bool,
    check_choice,
    check_float,
    check_int,
    check_random_state,
    fresh_seed,
    seed_from,
)

__all__ = ["GaussianHMM", "ConvergenceMonitor"]

_TOPOLOGIES = ("left-to-right", "ergodic")
_IMPLEMENTATIONS = ("scaling", "log")
_DECODERS = ("viterbi", "map")
_KERNELS = ("auto", "reference", "scalar", "avx2")


@dataclass
class ConvergenceMonitor:
    """What Baum-Welch did (GaussianHMM.monitor_).

    Attributes
    ----------
    tol, n_iter : float, int
        The stopping rule used.
    history : list of float
        `history[i]` is the (weighted) log-likelihood of the parameters entering iteration i; it never
        decreases (up to rounding).
    iter : int
        Iterations run.
    converged : bool
        Whether the gain fell below tol before n_iter.
    init_passes, init_converged : int, bool
        Viterbi re-segmentation passes of the "htk" initialisation, and whether they converged.
    """

    tol: float
    n_iter: int
    history: List[float] = field(default_factory=list)
    iter: int = 0
    converged: bool = False
    init_passes: int = 0
    init_converged: bool = False


class GaussianHMM(BaseEstimator):
    """Hidden Markov model with one Gaussian per state (hmmlearn's API, scikit-learn's estimator conventions).

    Parameters are stored unchanged by ``__init__`` and checked by ``fit`` (and by the methods that use them),
    so ``get_params`` / ``set_params`` / ``sklearn.base.clone`` and ``GridSearchCV`` work (docs/notes/python_api.md).

    Parameters
    ----------
    n_states : int, default 1
        Number of states K.
    topology : {"left-to-right", "ergodic"} or array of shape (K, K), default "left-to-right"
        Allowed transitions (a 0/1 mask for an array). Zero transitions stay zero through training.
    covariance_type : {"diag", "full"}, default "diag"
    n_iter : int, default 100
        Maximum number of Baum-Welch iterations.
    tol : float, default 1e-2
        Stop when the log-likelihood improves by less than this (absolute, as hmmlearn); ``float("-inf")``
        runs exactly ``n_iter`` iterations.
    init : {"auto", "htk", "kmeans", "random", "given"}, default "auto"
        "auto": "htk" for a left-to-right topology, "kmeans" for an ergodic one or a mask (chosen by
        bench/bench_ergodic_init.py on real wrist-IMU gestures; model files record the resolved value).
        "htk": uniform segmentation then Viterbi re-segmentation (HTK's HInit, deterministic); "kmeans":
        k-means++ and Lloyd's iterations on every frame, the clusters' means and variances as the states'
        (ordered by time for a left-to-right topology; as hmmlearn initialises), seeded by `random_state`;
        "random": random frames as means, drawn from `random_state`; "given": start from the parameters
        already set.
    var_floor : float, default 1e-3
        Variance floor as a fraction of the data's global variance per dimension (HTK's -v / vFloor).
        0 disables it.
    skip : int, default 0
        Left-to-right only: a state may skip this many following states.
    require_end : bool, default True
        Left-to-right only: sequences must end in the last state (as HTK's exit state).
    implementation : {"scaling", "log"}, default "scaling"
        Forward-backward implementation, as hmmlearn names it (scaling as Rabiner (1989) eq. 91, or log
        domain); "scaling" falls back to "log" by itself where it would underflow.
    params : str, default "stmc"
        Which parameters training updates: letters of "stmc" (startprob, transmat, means, covars).
    init_iter : int, default 20
        Viterbi re-segmentation passes of the "htk" initialisation.
    random_state : None, int, numpy.random.Generator or numpy.random.RandomState, default None
        Randomness of ``init="random"`` and of ``sample``. An int (>= 0) repeats; a Generator or RandomState
        is drawn from (one seed per call); None: ``init="random"`` uses seed 0 and ``sample`` draws from
        numpy's global state, as hmmlearn.
    verbose : bool, default False
        Show a progress bar (tqdm) while training.
    algorithm : {"viterbi", "map"}, default "viterbi"
        The decoder ``decode`` and ``predict`` use, as hmmlearn. (Before issue 14 this parameter named the
        forward-backward implementation; "scaling" / "log" still work for one release, with a
        DeprecationWarning: pass them as `implementation`.)
    kernels : {"auto", "reference", "scalar", "avx2"}, default "auto"
        Which implementation of the HMM algorithms runs (C++ ``hmm::Kernels``, docs/notes/hmm.md): "auto" the
        fastest the CPU and the problem allow, "reference" the textbook log-domain algorithms every fast path is
        tested against (slow), "scalar" the fast paths without SIMD, "avx2" as "auto" but an error on a CPU
        without AVX2+FMA. Results agree to rounding whichever runs. Not saved in model files.
    n_init : int, default 1
        Training runs from different initialisations (``init="kmeans"`` or ``"random"``, each seeded from
        `random_state` and the run's index); the one with the largest training log-likelihood is kept.

    Attributes
    ----------
    startprob_, transmat_, means_, covars_ : numpy.ndarray
        The learned parameters (see the properties).
    durations_ : numpy.ndarray of shape (K,)
        Mean frames per visit to each state along the Viterbi alignment of the training data (seed 000
        seed 000 sec. 4.2), the default durations of ``generate``.
    feature_layout_ : dict or None
        The layout of static and dynamic feature columns given to ``fit`` (hmmotion.trajectory).
    monitor_ : ConvergenceMonitor
        What Baum-Welch did.

    Examples
    --------
    >>> import numpy as np
    >>> from hmmotion import GaussianHMM
    >>> X = [np.cumsum(np.random.default_rng(i).normal(size=(50, 2)), axis=0) for i in range(4)]
    >>> m = GaussianHMM(n_states=3, n_iter=5).fit(X)
    >>> m.predict(X[0]).shape
    (50,)
    """

    def __init__(
        self,
        n_states: int = 1,
        topology="left-to-right",
        covariance_type: str = "diag",
        n_iter: int = 100,
        tol: float = 1e-2,
        init: str = "auto",
        var_floor: float = 1e-3,
        skip: int = 0,
        require_end: bool = True,
        implementation: str = "scaling",
        params: str = "stmc",
        init_iter: int = 20,
        random_state=None,
        verbose: bool = False,
        algorithm: str = "viterbi",
        kernels: str = "auto",
        n_init: int = 1,
    ):
        self.n_states = n_states
        self.topology = topology
        self.covariance_type = covariance_type
        self.n_iter = n_iter
        self.tol = tol
        self.init = init
        self.var_floor = var_floor
        self.skip = skip
        self.require_end = require_end
        self.implementation = implementation
        self.params = params
        self.init_iter = init_iter
        self.random_state = random_state
        self.verbose = verbose
        self.algorithm = algorithm
        self.kernels = kernels
        self.n_init = n_init
        self._model: Optional[_core.HMMModel] = None

    # fitted attributes: class-level None until fit sets them on the instance (scikit-learn's check_is_fitted
    # looks at the instance's own attributes ending in "_")
    durations_: np.ndarray = None  # type: ignore[assignment]
    feature_layout_: Optional[dict] = None
    monitor_: ConvergenceMonitor = None  # type: ignore[assignment]

    # ---- parameters (checked where they are used, never in __init__) ---------------------------------------
    def _validate_params(self) -> dict:
        """The parameters checked and normalised (ints as int, the mask as an array, the implementation and
        decoder resolved); raises InvalidArgumentError naming the first bad one."""
        p: Dict[str, Any] = {"n_states": check_int(self.n_states, "n_states", 1)}
        _check_model_bytes(p["n_states"])
        if isinstance(self.topology, str):
            p["topology"] = check_choice(self.topology, "topology", _TOPOLOGIES)
        else:
            mask = as_float_array(self.topology, "topology")
            if mask.shape != (p["n_states"], p["n_states"]):
                raise InvalidArgumentError(
                    f"topology: expected a ({p['n_states']}, {p['n_states']}) 0/1 mask, got shape {mask.shape}"
                )
            p["topology"] = mask
        p["covariance_type"] = check_choice(self.covariance_type, "covariance_type", ("diag", "full"))
        p["n_iter"] = check_int(self.n_iter, "n_iter", 0, INT32_MAX)
        # float("-inf") runs exactly n_iter iterations
        p["tol"] = self.tol if self.tol == float("-inf") else check_float(self.tol, "tol", 0.0)
        p["init"] = check_choice(self.init, "init", ("auto", "htk", "kmeans", "random", "given"))
        if p["init"] == "auto":  # bench/results/ergodic_init.md: k-means where the chain may return
            p["init"] = "htk" if isinstance(p["topology"], str) and p["topology"] == "left-to-right" else "kmeans"
        p["n_init"] = check_int(self.n_init, "n_init", 1, 10_000)
        if p["n_init"] > 1 and p["init"] in ("htk", "given"):
            raise InvalidArgumentError(
                f"n_init: restarts need a random initialisation (init='kmeans' or 'random'), got init={p['init']!r}"
            )
        p["var_floor"] = check_float(self.var_floor, "var_floor", 0.0)
        p["skip"] = check_int(self.skip, "skip", 0)
        p["require_end"] = check_bool(self.require_end, "require_end")
        p["implementation"], p["algorithm"] = self._implementation_and_decoder()
        if not isinstance(self.params, str) or any(c not in "stmc" for c in self.params):
            raise InvalidArgumentError(f"params: expected letters from 'stmc', got {self.params!r}")
        p["params"] = self.params
        p["init_iter"] = check_int(self.init_iter, "init_iter", 0, INT32_MAX)
        check_random_state(self.random_state)
        p["verbose"] = check_bool(self.verbose, "verbose")
        p["kernels"] = check_choice(self.kernels, "kernels", _KERNELS)
        return p

    def _implementation_and_decoder(self) -> Tuple[str, str]:
        """(forward-backward implementation, decoder); the old algorithm="scaling"/"log" spelling warns."""
        impl = check_choice(self.implementation, "implementation", _IMPLEMENTATIONS)
        algo = self.algorithm
        if algo in _IMPLEMENTATIONS:
            warnings.warn(
                f"GaussianHMM(algorithm={algo!r}) is deprecated: the forward-backward choice is "
                f"implementation={algo!r} (algorithm names the decoder, 'viterbi' or 'map', as hmmlearn)",
                DeprecationWarning,
                stacklevel=4,
            )
            return algo, "viterbi"
        return impl, check_choice(algo, "algorithm", _DECODERS)

    @property
    def _impl(self) -> str:
        return self._implementation_and_decoder()[0]

    @property
    def _kernels(self) -> str:
        return check_choice(self.kernels, "kernels", _KERNELS)

    # ---- construction of the compiled model -----------------------------------------------------------
    def _new_model(self, n_dims: int, p: Optional[dict] = None) -> _core.HMMModel:
        p = self._validate_params() if p is None else p
        return _core.HMMModel(p["n_states"], n_dims, p["covariance_type"], p["topology"], p["skip"], p["require_end"])

    def _require(self) -> _core.HMMModel:
        if self._model is None:
            raise NotFittedError("model: not fitted yet; call fit() first (or set means_ to define the dimension)")
        return self._model

    @property
    def n_features(self) -> Optional[int]:
        """The data's dimension D (None before fit)."""
        return None if self._model is None else self._model.n_dims

    @property
    def n_features_in_(self) -> int:
        """The data's dimension D seen by fit (scikit-learn's name); NotFittedError before fit."""
        return self._require().n_dims

    @property
    def min_length(self) -> int:
        """The fewest frames a sequence needs under this topology."""
        if self._model is not None:
            return self._model.min_length
        p = self._validate_params()
        if isinstance(p["topology"], str):
            return (
                _ltr_min_length(p["n_states"], p["skip"], p["require_end"]) if p["topology"] == "left-to-right" else 1
            )
        return self._new_model(1, p).min_length

    def _check_data(self, seqs, d: int, training: bool, p: Optional[dict] = None) -> None:
        """Before any allocation: the states the data supports and the memory the call needs (hmmotion.limits).
        `p`: the validated parameters (training); inference reads the fitted model's sizes."""
        if p is None:
            model = self._require()
            K, cov = model.n_states, model.covariance_type
        else:
            K, cov = p["n_states"], p["covariance_type"]
        longest = max(s.shape[0] for s in seqs)
        total = sum(s.shape[0] for s in seqs)
        if (
            training
            and p is not None
            and self._model is None
            and isinstance(p["topology"], str)
            and p["topology"] == "left-to-right"
        ):
            need = _ltr_min_length(K, p["skip"], p["require_end"])
            if longest < need:
                raise InvalidArgumentError(
                    f"n_states: the longest sequence ({longest} frames) is shorter than the {need} frames a "
                    f"left-to-right model of {K} states (skip={p['skip']}, require_end={p['require_end']}) needs; "
                    f"use fewer states, a larger skip or require_end=False"
                )
        _check_model_bytes(K, d, cov)
        full = cov == "full"
        limits.check_bytes(
            "X",
            _call_bytes(K, d, full, longest, total, len(seqs), training),
            f"{'training' if training else 'inference'} on {len(seqs)} sequence(s) of up to {longest} "
            f"frames ({total} in all) with {K} states",
        )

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
            p = self._validate_params()
            if value.ndim != 2 or value.shape[0] != p["n_states"]:
                raise InvalidArgumentError(f"means_: expected shape ({p['n_states']}, D), got {value.shape}")
            self._model = self._new_model(value.shape[1], p)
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

    def expected_state_durations(self) -> np.ndarray:
        """Expected frames per visit to each state from the transitions alone, 1 / (1 - a_ii) (the mean of the
        geometric duration distribution, Rabiner (1989) section II-A).

        Returns
        -------
        numpy.ndarray of shape (K,)
            Frames; 1e300 for an absorbing state.

        Raises
        ------
        NotFittedError
            Before fit.
        """
        return self._require().expected_state_durations()

    def expected_durations(self) -> np.ndarray:
        """Deprecated name of :meth:`expected_state_durations`."""
        warnings.warn(
            "GaussianHMM.expected_durations() is deprecated; use expected_state_durations()",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.expected_state_durations()

    # ---- training ------------------------------------------------------------------------------------
    def fit(self, X, lengths=None, weights=None, feature_layout: Optional[dict] = None) -> GaussianHMM:
        """Train by Baum-Welch (Rabiner (1989) section III-C; weighted as seed 000 eqs. A.7-A.13).

        Parameters
        ----------
        X : list of arrays of shape (T_i, D), an object array of them, or one array (sum T_i, D) with `lengths`
            The training sequences.
        lengths : array of int, optional
            Sequence lengths when X is one concatenated array, as hmmlearn. (scikit-learn's ``Pipeline`` and
            ``GridSearchCV`` pass ``y=None`` here, which is what they mean.)
        weights : array of float, optional
            One non-negative number per sequence; scales each sequence's statistics (seed 000,
            reference-point-weighted EM).
        feature_layout : dict, optional
            Which columns are static and which dynamic features (hmmotion.trajectory.feature_layout); kept as
            `feature_layout_` and used by ``generate``.

        Returns
        -------
        self

        Raises
        ------
        InvalidArgumentError
            For a bad parameter (named) or bad data.
        """
        p = self._validate_params()
        seqs = as_sequences(X, lengths)
        w = None if weights is None else as_float_array(weights, "weights")
        d = seqs[0].shape[1]
        self._check_data(seqs, d, training=True, p=p)
        if p["init"] == "given":
            model = self._require()
            if model.n_dims != d:
                raise InvalidArgumentError(f"X: expected {model.n_dims} columns for the given parameters, got {d}")
        else:
            model = self._new_model(d, p)
        monitor = ConvergenceMonitor(tol=p["tol"], n_iter=p["n_iter"])
        callback = None
        bar = None
        if p["verbose"]:
            from hmmotion._progress import bar as progress_bar

            bar = progress_bar(True, p["n_iter"] * p["n_init"], "Baum-Welch", "it")

            def callback(it, ll):
                bar.update(1)
                bar.set_postfix(loglik=f"{ll:.4g}")
                return True

        seed = seed_from(self.random_state) if p["init"] in ("random", "kmeans") else 0
        best = None
        try:
            for restart in range(p["n_init"]):
                # restart 0 keeps the seed (n_init=1 is the single run); the others derive theirs from it
                s_r = (
                    seed
                    if restart == 0
                    else int(np.random.SeedSequence([seed, restart]).generate_state(1, np.uint64)[0])
                )
                m_r = model if restart == 0 else self._new_model(d, p)
                p_r = p
                if p["init"] == "kmeans":
                    from hmmotion._kmeans import initial_gaussians

                    ltr = isinstance(p["topology"], str) and p["topology"] == "left-to-right"
                    means, covars = initial_gaussians(
                        seqs, p["n_states"], p["covariance_type"], ltr, p["var_floor"], np.random.default_rng(s_r)
                    )
                    m_r.means, m_r.covars = means, covars
                    p_r = {**p, "init": "given"}
                out = self._train(m_r, seqs, w, p_r, s_r, callback)
                # the restart with the largest training log-likelihood wins (the first on a tie)
                if best is None or (len(out[0]) and (not len(best[1][0]) or out[0][-1] > best[1][0][-1])):
                    best = (m_r, out)
        finally:
            if bar is not None:
                bar.close()
        assert best is not None  # n_init >= 1
        model, (history, n_done, converged, passes, init_converged, durations) = best
        if p["init"] == "htk":
            monitor.init_passes, monitor.init_converged = passes, init_converged
        monitor.history, monitor.iter, monitor.converged = list(history), n_done, converged
        self._model = model
        self.monitor_ = monitor
        self.durations_ = durations
        if feature_layout is not None:
            self.feature_layout_ = _check_layout(feature_layout, d)
        return self

    @staticmethod
    def _train(model, seqs, w, p: dict, seed: int, callback):
        """The one compiled training call: variance floor, initialisation, Baum-Welch, Viterbi durations.
        Returns (history, n_done, converged, init passes, init converged, durations)."""
        return model.train(
            seqs,
            w,
            p["var_floor"],
            p["init"],
            p["init_iter"],
            seed,
            p["n_iter"],
            p["tol"],
            p["implementation"],
            p["params"],
            callback,
            kernels=p["kernels"],
        )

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
        """Total log-likelihood log p(X | model) over all sequences (Rabiner (1989) eq. 21).

        Parameters
        ----------
        X, lengths
            As in ``fit``. (scikit-learn's ``GridSearchCV`` passes ``y=None`` as `lengths`.)
        dims : sequence of int, optional
            X holds only these columns of the model's dimensions, scored under the marginal Gaussians
            (partial observation).

        Returns
        -------
        float

        Raises
        ------
        NotFittedError
            Before fit.
        """
        model = self._scoring_model(dims)
        return float(np.sum(model.score_many(self._checked(as_sequences(X, lengths)), self._impl, self._kernels)))

    def score_many(self, sequences, dims: Optional[Sequence[int]] = None) -> np.ndarray:
        """Log-likelihood of each sequence.

        Parameters
        ----------
        sequences : list of arrays of shape (T_i, D)
        dims : sequence of int, optional
            As in ``score``.

        Returns
        -------
        numpy.ndarray of shape (N,)
        """
        model = self._scoring_model(dims)
        return model.score_many(self._checked(as_sequences(sequences)), self._impl, self._kernels)

    @staticmethod
    def score_models(models: Sequence[GaussianHMM], sequences, dims: Optional[Sequence[int]] = None) -> np.ndarray:
        """Log-likelihood of each sequence under each model, in one compiled call (a classifier's scoring).

        Parameters
        ----------
        models : sequence of GaussianHMM
        sequences : list of arrays of shape (T_i, D)
        dims : sequence of int, optional
            As in ``score``.

        Returns
        -------
        numpy.ndarray of shape (N sequences, M models)
            Equal to stacking ``m.score_many(sequences, dims)`` for the models m.
        """
        models = list(models)
        if not models:
            raise InvalidArgumentError("models: expected at least one GaussianHMM, got an empty list")
        for i, m in enumerate(models):
            if not isinstance(m, GaussianHMM):
                raise InvalidArgumentError(f"models[{i}]: expected a GaussianHMM, got {type(m).__name__}")
        seqs = as_sequences(sequences, arg="sequences")
        impls = {(m._impl, m._kernels) for m in models}
        if len(impls) > 1:  # one implementation per call: score model by model
            return np.stack([m.score_many(seqs, dims=dims) for m in models], axis=1)
        impl, kernels = impls.pop()
        return _core.HMMModel.score_models([m._scoring_model(dims) for m in models], seqs, impl, kernels=kernels)

    def score_samples(self, X, lengths=None) -> Tuple[float, np.ndarray]:
        """Log-likelihood and state posteriors, as hmmlearn.

        Returns
        -------
        (float, numpy.ndarray of shape (sum T_i, K))
            The total log-likelihood and the posteriors gamma (Rabiner (1989) eq. 27).
        """
        model, impl, kernels = self._require(), self._impl, self._kernels
        total, post = 0.0, []
        for s in self._checked(as_sequences(X, lengths)):
            ll, gamma, _, _ = model.posteriors(s, impl, kernels)
            total += ll
            post.append(gamma)
        return total, np.concatenate(post)

    def posteriors(self, x) -> Tuple[float, np.ndarray, np.ndarray]:
        """Forward-backward statistics of one sequence (seed 000 eqs. A.1-A.6).

        Parameters
        ----------
        x : array of shape (T, D)

        Returns
        -------
        (float, numpy.ndarray of shape (T, K), numpy.ndarray of shape (K, K))
            The log-likelihood, the state posteriors gamma and the expected transition counts sum_t xi_t.
        """
        ll, gamma, xi, _ = self._require().posteriors(
            self._checked(as_sequences(x, arg="x"))[0], self._impl, self._kernels
        )
        return ll, gamma, xi

    def predict_proba(self, X, lengths=None) -> np.ndarray:
        """State posteriors gamma of every frame, shape (sum T_i, K) (Rabiner (1989) eq. 27)."""
        return self.score_samples(X, lengths)[1]

    def decode(self, X, lengths=None, algorithm: Optional[str] = None) -> Tuple[float, np.ndarray]:
        """The most likely states.

        Parameters
        ----------
        X, lengths
            As in ``fit``.
        algorithm : {"viterbi", "map"}, optional
            "viterbi" (Rabiner (1989) eqs. 32-35): the best path and log p(X, path); "map": the per-frame most
            likely states and log p(X). Default: the model's `algorithm` parameter.

        Returns
        -------
        (float, numpy.ndarray of shape (sum T_i,))
            The log-probability and the state of every frame.
        """
        impl, default = self._implementation_and_decoder()
        algorithm = default if algorithm is None else check_choice(algorithm, "algorithm", _DECODERS)
        model, kernels = self._require(), self._kernels
        total, states = 0.0, []
        for s in self._checked(as_sequences(X, lengths)):
            if algorithm == "viterbi":
                lp, path = model.viterbi(s, kernels)
            else:
                lp, gamma, _, _ = model.posteriors(s, impl, kernels)
                path = gamma.argmax(axis=1)
            total += lp
            states.append(path)
        return total, np.concatenate(states)

    def predict(self, X, lengths=None) -> np.ndarray:
        """The decoded state of every frame, shape (sum T_i,) (``decode`` with the model's `algorithm`)."""
        return self.decode(X, lengths)[1]

    def sample(self, n_samples: int = 1, random_state=None) -> Tuple[np.ndarray, np.ndarray]:
        """Draw a sequence from the model.

        Parameters
        ----------
        n_samples : int, default 1
            Frames.
        random_state : None, int, numpy.random.Generator or RandomState, optional
            Default: the model's `random_state`; None there too draws from numpy's global state, as hmmlearn.

        Returns
        -------
        (numpy.ndarray of shape (n, D), numpy.ndarray of shape (n,))
            The observations and their states.
        """
        n = check_int(n_samples, "n_samples", 1)
        model = self._require()
        # the (n, D) observations and (n,) states, and their copies into numpy
        limits.check_bytes("n_samples", 2.0 * 8.0 * n * (model.n_dims + 1), f"sampling {n} frames")
        rs = self.random_state if random_state is None else random_state
        # random_state=None (here and on the model) draws fresh randomness as hmmlearn does (numpy's global state)
        seed = fresh_seed() if rs is None else seed_from(rs)
        return model.sample(n, seed)

    def marginal(self, dims: Sequence[int]) -> GaussianHMM:
        """The same model over a subset of the dimensions (marginal Gaussians).

        Parameters
        ----------
        dims : sequence of int

        Returns
        -------
        GaussianHMM
            A fitted model over len(dims) dimensions, with this model's parameters and durations.
        """
        out = clone(self)
        out._model = self._scoring_model(list(dims))
        out.durations_ = None if self.durations_ is None else self.durations_.copy()
        return out

    def generate(self, n_frames: Optional[int] = None, durations=None, start=None, end=None, via=None) -> np.ndarray:
        """The maximum-likelihood static trajectory (MLPG, seed 000 section 3.2) for a model trained on
        dynamic features (``fit(..., feature_layout=...)``).

        Parameters and returns as hmmotion.trajectory.generate (without return_states).
        """
        from hmmotion import trajectory

        return trajectory.generate(self, n_frames=n_frames, durations=durations, start=start, end=end, via=via)

    # ---- files ----------------------------------------------------------------------------------------
    def _hyper(self) -> dict:
        """The parameters a model file keeps (metadata.hyperparameters), checked and JSON-ready."""
        p = self._validate_params()
        p["topology"] = p["topology"] if isinstance(p["topology"], str) else np.asarray(p["topology"]).tolist()
        del p["verbose"], p["kernels"]  # how to compute, not what the model is
        if p["n_init"] == 1:
            del p["n_init"]  # the default: model files stay as before n_init existed
        return p

    def to_json(self) -> str:
        """The model as a versioned JSON document (the format of ``save``).

        Returns
        -------
        str
        """
        return self._require().to_json(self.durations_, dumps(self._metadata()))

    def _metadata(self) -> dict:
        md: Dict[str, Any] = {"hyperparameters": self._hyper(), "feature_layout": self.feature_layout_}
        if self.monitor_ is not None:
            md["history"] = [float(v) for v in self.monitor_.history]
            md["converged"] = bool(self.monitor_.converged)
        return md

    def save(self, path) -> None:
        """Write the model as versioned JSON, atomically (a temporary file renamed into place).

        Parameters
        ----------
        path : str or os.PathLike

        Raises
        ------
        NotFittedError
            Before fit.
        ModelFileError
            When the file cannot be written (naming it); an old file stays intact.
        """
        path = check_path(path)
        self._require().save(path, self.durations_, dumps(self._metadata()))

    @classmethod
    def load(cls, path) -> GaussianHMM:
        """Read a model written by ``save`` (from Python or C++, any earlier hmmotion version).

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        GaussianHMM
            Fitted, with the parameters it was trained with.

        Raises
        ------
        ModelFileError
            For a missing, malformed or newer-format file.
        """
        path = check_path(path)
        model, durations, md = _core.HMMModel.load(path)
        return cls._from_parts(model, durations, md, path)

    @classmethod
    def from_json(cls, text: str) -> GaussianHMM:
        """A model from the text ``to_json`` gives (as ``load``)."""
        model, durations, md = _core.HMMModel.from_json(text)
        return cls._from_parts(model, durations, md, "<string>")

    @classmethod
    def _from_parts(cls, model, durations, md_text, origin) -> GaussianHMM:
        """A fitted GaussianHMM from a model file's parts (the compiled model, durations, metadata text)."""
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
        if "implementation" not in hyper and hyper.get("algorithm") in _IMPLEMENTATIONS:
            # files before issue 14: "algorithm" was the forward-backward implementation
            hyper["implementation"] = hyper.pop("algorithm")
        try:
            out = cls(**hyper)
            out._validate_params()
        except (InvalidArgumentError, TypeError, ValueError, OverflowError) as e:
            raise ModelFileError(f"{origin}: metadata.hyperparameters: {e}") from None
        out._model = model
        out.durations_ = durations
        out.feature_layout_ = md.get("feature_layout")
        if "history" in md:
            out.monitor_ = ConvergenceMonitor(
                tol=out.tol,
                n_iter=out.n_iter,
                history=history,
                iter=len(md["history"]),
                converged=bool(md.get("converged")),
            )
        return out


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
    K, D = float(K), float(D)  # type: ignore[assignment]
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
            f"but the data has {n_dims}"
        )
    out = dict(layout)
    out["static_dim"], out["windows"] = static, windows
    if "dt" in out:
        out["dt"] = check_float(out["dt"], "feature_layout['dt']", 0.0)
    return out
