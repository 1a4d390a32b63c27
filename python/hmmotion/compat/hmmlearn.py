"""hmmlearn's ``GaussianHMM`` on hmmotion's compiled core: change the import, keep the code.

    # from hmmlearn.hmm import GaussianHMM
    from hmmotion.compat.hmmlearn import GaussianHMM

The class follows hmmlearn 0.3.3 (``hmmlearn.hmm.GaussianHMM``): the same constructor and defaults, the same
attributes with the same shapes and meanings (``startprob_`` (K,), ``transmat_`` (K, K), ``means_`` (K, D),
``covars_`` always in full form (K, D, D) and ``_covars_`` in the stored form, (K, D) for "diag"), parameters
settable before ``fit`` (a parameter already set is kept unless its letter is in ``init_params``, with
hmmlearn's warning), ``params`` naming what EM updates, hmmlearn's Dirichlet / normal / inverse-gamma /
inverse-Wishart priors in the M-step, ``monitor_`` with hmmlearn's ``ConvergenceMonitor`` semantics
(``converged`` is True when ``n_iter`` is reached), ``aic`` / ``bic``, ``get_stationary_distribution``,
``sample(currstate=...)`` and ``decode(algorithm="map")`` returning the sum of the per-frame maximum
posteriors.

What runs where (docs/notes/compat.md):

* On the core (C++): every forward-backward pass (scaling or log domain, ``implementation``), Viterbi,
  ``score``; and the whole of Baum-Welch when the priors are neutral (``startprob_prior`` and
  ``transmat_prior`` 1, ``means_weight`` 0, ``covars_prior`` 0 and ``covars_weight`` <= 1 for "diag",
  <= D for "full"); ``sample`` without ``currstate``.
* In numpy: the M-step with hmmlearn's priors (the default ``covars_prior=1e-2`` is one), because the core's
  M-step has no priors (its E-step statistics come from the core's posteriors); the k-means initialisation
  (scikit-learn's ``KMeans``, as hmmlearn); ``sample(currstate=...)`` (the core's sampler starts from
  ``startprob_``).
* Not supported: ``covariance_type`` "spherical" and "tied" (the core has diagonal and full Gaussians only;
  ``_check`` raises ValueError naming the type).
"""

from __future__ import annotations

import logging
import sys
from collections import deque
from typing import Any, Dict, List, Tuple

import numpy as np

from hmmotion import _core
from hmmotion._base import BaseEstimator

__all__ = ["GaussianHMM", "ConvergenceMonitor", "COVARIANCE_TYPES"]

_log = logging.getLogger(__name__)

#: The covariance types hmmlearn has; the core runs the first two.
COVARIANCE_TYPES = frozenset(("diag", "full", "spherical", "tied"))
_SUPPORTED = ("diag", "full")
DECODER_ALGORITHMS = frozenset(("viterbi", "map"))


def _check_random_state(seed) -> np.random.RandomState:
    """scikit-learn's check_random_state: None -> numpy's global RandomState, int -> a new RandomState,
    a RandomState -> itself."""
    if seed is None or seed is np.random:
        return np.random.mtrand._rand
    if isinstance(seed, (int, np.integer)):
        return np.random.RandomState(seed)
    if isinstance(seed, np.random.RandomState):
        return seed
    raise ValueError(f"random_state: {seed!r} cannot be used to seed a numpy.random.RandomState instance")


def _normalize(a: np.ndarray, axis=None) -> None:
    """hmmlearn.utils.normalize: make `a` sum to 1 along `axis`, in place (zero sums left as they are)."""
    a_sum = a.sum(axis)
    if axis is not None and a.ndim > 1:
        a_sum[a_sum == 0] = 1
        shape = list(a.shape)
        shape[axis] = 1
        a_sum.shape = shape
    a /= a_sum


class ConvergenceMonitor:
    """hmmlearn's ConvergenceMonitor: the last log-likelihoods of EM and the stopping rule.

    Parameters
    ----------
    tol : float
        EM has converged when the log-likelihood gain between two consecutive iterations is below tol ...
    n_iter : int
        ... or when n_iter iterations were run (``converged`` is then True, as hmmlearn).
    verbose : bool
        Print "iteration, log-likelihood, gain" to stderr at every iteration.

    Attributes
    ----------
    history : collections.deque of float
        The log-likelihood of the parameters entering each iteration.
    iter : int
        Iterations run.
    """

    _template = "{iter:>10d} {log_prob:>16.8f} {delta:>+16.8f}"

    def __init__(self, tol, n_iter, verbose):
        self.tol = tol
        self.n_iter = n_iter
        self.verbose = verbose
        self.history: deque = deque()
        self.iter = 0

    def __repr__(self):
        params = sorted(dict(vars(self), history=list(self.history)).items())
        return f"{type(self).__name__}(\n" + "".join(f"    {k}={v},\n" for k, v in params) + ")"

    def _reset(self):
        self.iter = 0
        self.history.clear()

    def report(self, log_prob):
        """Record one iteration's log-likelihood (printing it when verbose; warning when it decreased)."""
        if self.verbose:
            delta = log_prob - self.history[-1] if self.history else np.nan
            print(self._template.format(iter=self.iter + 1, log_prob=log_prob, delta=delta), file=sys.stderr)
        precision = np.finfo(float).eps ** (1 / 2)
        if self.history and (log_prob - self.history[-1]) < -precision:
            delta = log_prob - self.history[-1]
            _log.warning(
                f"Model is not converging.  Current: {log_prob} is not greater than {self.history[-1]}. "
                f"Delta is {delta}"
            )
        self.history.append(log_prob)
        self.iter += 1

    @property
    def converged(self) -> bool:
        """True when n_iter iterations were run or the last gain was below tol."""
        return self.iter == self.n_iter or (len(self.history) >= 2 and self.history[-1] - self.history[-2] < self.tol)


class GaussianHMM(BaseEstimator):
    """Hidden Markov model with Gaussian emissions, hmmlearn's ``GaussianHMM`` on hmmotion's core.

    Parameters
    ----------
    n_components : int, default 1
        Number of states K.
    covariance_type : {"diag", "full"}, default "diag"
        "spherical" and "tied" (hmmlearn's other two) are refused by ``_check`` / ``fit``.
    min_covar : float, default 1e-3
        Added to the diagonal of the data covariance that initialises ``covars_`` (init_params "c").
    startprob_prior, transmat_prior : float or array, default 1.0
        Dirichlet prior parameters of ``startprob_`` (K,) and of each row of ``transmat_`` (K, K).
    means_prior, means_weight : float or array, default 0
        Mean and precision of the normal prior of ``means_``.
    covars_prior, covars_weight : float or array, default 1e-2, 1
        Inverse-gamma ("diag") or inverse-Wishart ("full") prior of ``covars_``. As hmmlearn, the M-step is
        covars = (covars_prior + S) / (max(covars_weight - 1, 0) + N) for "diag" and
        (covars_prior + S) / (max(covars_weight - D, 0) + N) for "full" (a scalar covars_prior is added to
        every entry of the matrix), S the weighted scatter, N the state's occupancy.
    algorithm : {"viterbi", "map"}, default "viterbi"
        The decoder of ``decode`` and ``predict``.
    random_state : None, int or numpy.random.RandomState, default None
        Randomness of the initialisation (Dirichlet startprob / transmat, k-means) and of ``sample``.
    n_iter : int, default 10
        Maximum EM iterations.
    tol : float, default 1e-2
        EM stops when the log-likelihood gains less than this.
    verbose : bool, default False
        Per-iteration report to stderr (``monitor_``).
    params, init_params : str, default "stmc"
        Letters of the parameters EM updates (``params``) and that ``fit`` initialises (``init_params``):
        s startprob, t transmat, m means, c covars. A parameter that is not set is initialised whatever
        ``init_params`` says.
    implementation : {"log", "scaling"}, default "log"
        The forward-backward pass (log domain, or scaled as Rabiner (1989) eq. 91). The core's scaled pass
        re-runs a sequence in the log domain where scaling would underflow, so "scaling" never raises
        where hmmlearn's raises ValueError.

    Attributes
    ----------
    n_features : int
        D, set by ``fit`` / ``_init`` (or by the user).
    monitor_ : ConvergenceMonitor
        Made by ``__init__`` with the constructor's tol, n_iter and verbose (as hmmlearn), reset by ``fit``.
    startprob_ : numpy.ndarray of shape (K,)
    transmat_ : numpy.ndarray of shape (K, K)
    means_ : numpy.ndarray of shape (K, D)
    covars_ : numpy.ndarray of shape (K, D, D)
        Full covariance matrices for every covariance type; the stored form is ``_covars_``: (K, D) variances
        for "diag", (K, D, D) for "full". Set ``covars_`` in the stored form.

    Examples
    --------
    >>> import numpy as np
    >>> from hmmotion.compat.hmmlearn import GaussianHMM
    >>> X = np.concatenate([np.random.RandomState(0).normal(m, 1, (50, 2)) for m in (0, 5, 0)])
    >>> h = GaussianHMM(2, init_params="", n_iter=5)
    >>> h.startprob_ = np.array([1.0, 0.0]); h.transmat_ = np.array([[0.9, 0.1], [0.1, 0.9]])
    >>> h.means_ = np.array([[0.0, 0.0], [5.0, 5.0]]); h.covars_ = np.ones((2, 2))
    >>> h.fit(X).covars_.shape
    (2, 2, 2)
    """

    def __init__(
        self,
        n_components=1,
        covariance_type="diag",
        min_covar=1e-3,
        startprob_prior=1.0,
        transmat_prior=1.0,
        means_prior=0,
        means_weight=0,
        covars_prior=1e-2,
        covars_weight=1,
        algorithm="viterbi",
        random_state=None,
        n_iter=10,
        tol=1e-2,
        verbose=False,
        params="stmc",
        init_params="stmc",
        implementation="log",
    ):
        self.n_components = n_components
        self.covariance_type = covariance_type
        self.min_covar = min_covar
        self.startprob_prior = startprob_prior
        self.transmat_prior = transmat_prior
        self.means_prior = means_prior
        self.means_weight = means_weight
        self.covars_prior = covars_prior
        self.covars_weight = covars_weight
        self.algorithm = algorithm
        self.random_state = random_state
        self.n_iter = n_iter
        self.tol = tol
        self.verbose = verbose
        self.params = params
        self.init_params = init_params
        self.implementation = implementation
        # as hmmlearn: the monitor exists before fit (users replace it by a subclass with their own rule)
        self.monitor_ = ConvergenceMonitor(self.tol, self.n_iter, self.verbose)

    # ---- covariances: full form out, stored form in ---------------------------------------------------
    @property
    def covars_(self) -> np.ndarray:
        """Covariance matrices, shape (K, D, D), whatever the covariance type (hmmlearn's meaning)."""
        c = self._covars_
        if self.covariance_type == "diag":
            return np.array([np.diag(v) for v in c])
        return c

    @covars_.setter
    def covars_(self, covars):
        covars = np.array(covars, dtype=float, copy=True)
        _validate_covars(covars, self.covariance_type, self.n_components)
        self._covars_ = covars

    # ---- hmmlearn's protected API (tests and subclasses use it) -----------------------------------------
    def _get_n_fit_scalars_per_param(self) -> Dict[str, int]:
        nc, nf = self.n_components, self.n_features
        return {
            "s": nc - 1,
            "t": nc * (nc - 1),
            "m": nc * nf,
            "c": {"spherical": nc, "diag": nc * nf, "full": nc * nf * (nf + 1) // 2, "tied": nf * (nf + 1) // 2}[
                self.covariance_type
            ],
        }

    def _needs_init(self, code: str, name: str) -> bool:
        if code in self.init_params:
            if hasattr(self, name):
                _log.warning(
                    "Even though the %r attribute is set, it will be overwritten during initialization because "
                    "'init_params' contains %r",
                    name,
                    code,
                )
            return True
        return not hasattr(self, name)

    n_features: int  # set by _init / _check (or by the user), as hmmlearn; no class-level value (hasattr)

    def _check_and_set_n_features(self, X: np.ndarray) -> None:
        n_features = X.shape[1]
        if hasattr(self, "n_features"):
            if self.n_features != n_features:
                raise ValueError(f"Unexpected number of dimensions, got {n_features} but expected {self.n_features}")
        else:
            self.n_features = n_features

    def _init(self, X, lengths=None) -> None:
        """Initialise the parameters whose letters are in init_params (or that are not set), as hmmlearn:
        startprob_ and transmat_ from a Dirichlet(1/K), means_ by k-means (scikit-learn's KMeans, n_init=10),
        covars_ from the data covariance plus min_covar on the diagonal."""
        X = _check_array(X)
        self._check_and_set_n_features(X)
        K = self.n_components
        init = 1.0 / K
        random_state = _check_random_state(self.random_state)
        if self._needs_init("s", "startprob_"):
            self.startprob_ = random_state.dirichlet(np.full(K, init))
        if self._needs_init("t", "transmat_"):
            self.transmat_ = random_state.dirichlet(np.full(K, init), size=K)
        n_fit = self._get_n_fit_scalars_per_param()
        n_fit_scalars = sum(n_fit[p] for p in self.params)
        if X.size < n_fit_scalars:
            _log.warning(
                "Fitting a model with %d free scalar parameters with only %d data points will result in a "
                "degenerate solution.",
                n_fit_scalars,
                X.size,
            )
        if self._needs_init("m", "means_"):
            try:
                from sklearn import cluster
            except ImportError:  # pragma: no cover - scikit-learn comes with hmmlearn's users
                raise ImportError(
                    "init_params 'm': the k-means initialisation of means_ uses scikit-learn (pip install "
                    "scikit-learn), as hmmlearn; or set means_ and leave 'm' out of init_params"
                ) from None
            kmeans = cluster.KMeans(n_clusters=K, random_state=self.random_state, n_init=10)
            kmeans.fit(X)
            self.means_ = kmeans.cluster_centers_
        if self._needs_init("c", "covars_"):
            cv = np.cov(X.T) + self.min_covar * np.eye(X.shape[1])
            if not cv.shape:
                cv.shape = (1, 1)
            if self.covariance_type == "diag":
                self.covars_ = np.tile(np.diag(cv), (K, 1))
            elif self.covariance_type == "full":
                self.covars_ = np.tile(cv, (K, 1, 1))
            else:
                self._check_covariance_type()

    def _check_covariance_type(self) -> None:
        if self.covariance_type not in COVARIANCE_TYPES:
            raise ValueError(f"covariance_type must be one of {sorted(COVARIANCE_TYPES)}")
        if self.covariance_type not in _SUPPORTED:
            raise ValueError(
                f"covariance_type: {self.covariance_type!r} is not supported by hmmotion's core (it has 'diag' "
                f"and 'full' Gaussians); use 'diag' or 'full'"
            )

    def _check(self) -> None:
        """Validate the parameters (hmmlearn's checks), raising ValueError."""
        self._check_covariance_type()
        self.startprob_ = np.asarray(self.startprob_, dtype=float)
        if len(self.startprob_) != self.n_components:
            raise ValueError("startprob_ must have length n_components")
        _check_sum_1(self.startprob_, "startprob_")
        self.transmat_ = np.asarray(self.transmat_, dtype=float)
        if self.transmat_.shape != (self.n_components, self.n_components):
            raise ValueError("transmat_ must have shape (n_components, n_components)")
        _check_sum_1(self.transmat_, "transmat_")
        self.means_ = np.asarray(self.means_, dtype=float)
        self.n_features = self.means_.shape[1]

    # ---- the compiled model -------------------------------------------------------------------------
    def _core_model(self) -> _core.HMMModel:
        """hmmotion's compiled model with these parameters (ergodic mask: zeros stay zeros, as in hmmlearn)."""
        self._check()
        K, D = self.n_components, self.n_features
        m = _core.HMMModel(K, D, self.covariance_type, "ergodic", 0, False)
        m.var_floor = np.zeros(D)
        m.startprob = self.startprob_
        m.transmat = self.transmat_
        m.means = self.means_
        covars = self._covars_
        if self.covariance_type == "full":
            covars = np.array(covars, dtype=float, copy=True)
            for k, cv in enumerate(covars):
                # as hmmlearn's density (hmmlearn.stats): a matrix whose Cholesky factorisation fails is used
                # with 1e-7 added to its diagonal (the stored covars_ are left as they are)
                try:
                    np.linalg.cholesky(cv)
                except np.linalg.LinAlgError:
                    covars[k] = cv + 1e-7 * np.eye(D)
        try:
            m.covars = covars
        except _core.InvalidArgumentError as e:
            raise ValueError(f"covars_: 'covars' must be symmetric, positive-definite ({e})") from None
        return m

    def _impl(self) -> str:
        if self.implementation not in ("scaling", "log"):
            raise ValueError(f"implementation: expected 'scaling' or 'log', got {self.implementation!r}")
        return self.implementation

    # ---- inference ----------------------------------------------------------------------------------
    def score_samples(self, X, lengths=None) -> Tuple[float, np.ndarray]:
        """Log-likelihood of X and the state posteriors, shape (n_samples, K) (on the core)."""
        model, impl = self._core_model(), self._impl()
        total, post = 0.0, []
        for s in _split(X, lengths):
            ll, gamma, _, _ = model.posteriors(s, impl)
            total += ll
            post.append(gamma)
        return total, np.concatenate(post)

    def score(self, X, lengths=None) -> float:
        """Log-likelihood log p(X) summed over the sequences (on the core)."""
        model = self._core_model()
        return float(np.sum(model.score_many(_split(X, lengths), self._impl())))

    def predict_proba(self, X, lengths=None) -> np.ndarray:
        """State posteriors, shape (n_samples, K)."""
        return self.score_samples(X, lengths)[1]

    def decode(self, X, lengths=None, algorithm=None) -> Tuple[float, np.ndarray]:
        """Most likely states: "viterbi" gives log p(X, best path); "map" the per-frame most likely states and
        the sum over frames of their posterior probability (hmmlearn's value, not a log-probability)."""
        algorithm = algorithm or self.algorithm
        if algorithm not in DECODER_ALGORITHMS:
            raise ValueError(f"Unknown decoder {algorithm!r}")
        model = self._core_model()
        impl = self._impl()
        log_prob, states = 0.0, []
        for s in _split(X, lengths):
            if algorithm == "viterbi":
                lp, path = model.viterbi(s)
            else:
                _, gamma, _, _ = model.posteriors(s, impl)
                lp, path = float(gamma.max(axis=1).sum()), gamma.argmax(axis=1)
            log_prob += lp
            states.append(np.asarray(path, dtype=int))
        return log_prob, np.concatenate(states)

    def predict(self, X, lengths=None) -> np.ndarray:
        """The decoded state of every frame (``decode`` with ``algorithm``)."""
        return self.decode(X, lengths)[1]

    def sample(self, n_samples=1, random_state=None, currstate=None) -> Tuple[np.ndarray, np.ndarray]:
        """Draw n_samples frames and their states; from state `currstate` when given.

        Without currstate the core draws (seeded from `random_state`, default the model's); with currstate
        numpy draws, exactly as hmmlearn does (so hmmlearn's and this class's samples agree for the same
        RandomState only then).
        """
        self._check()
        rs = _check_random_state(self.random_state if random_state is None else random_state)
        if currstate is None:
            model = self._core_model()
            X, states = model.sample(int(n_samples), int(rs.randint(0, 2**31 - 1)))
            return np.atleast_2d(X), np.asarray(states, dtype=int)
        transmat_cdf = np.cumsum(self.transmat_, axis=1)
        covars = self.covars_
        state_sequence = [int(currstate)]
        frames = [rs.multivariate_normal(self.means_[currstate], covars[currstate])]
        for _ in range(n_samples - 1):
            currstate = int((transmat_cdf[currstate] > rs.rand()).argmax())
            state_sequence.append(currstate)
            frames.append(rs.multivariate_normal(self.means_[currstate], covars[currstate]))
        return np.atleast_2d(frames), np.array(state_sequence, dtype=int)

    def get_stationary_distribution(self) -> np.ndarray:
        """The stationary distribution of the chain: the left eigenvector of transmat_ for eigenvalue 1."""
        from scipy import linalg

        eigvals, eigvecs = linalg.eig(self.transmat_.T)
        eigvec = np.real_if_close(eigvecs[:, np.argmax(eigvals)])
        return eigvec / eigvec.sum()

    def aic(self, X, lengths=None) -> float:
        """Akaike information criterion, -2 log p(X) + 2 n_params (n_params counts every letter of params)."""
        n_params = sum(self._get_n_fit_scalars_per_param().values())
        return -2 * self.score(X, lengths=lengths) + 2 * n_params

    def bic(self, X, lengths=None) -> float:
        """Bayesian information criterion, -2 log p(X) + n_params log(n_samples)."""
        n_params = sum(self._get_n_fit_scalars_per_param().values())
        return -2 * self.score(X, lengths=lengths) + n_params * np.log(len(X))

    # ---- training -----------------------------------------------------------------------------------
    def _neutral_priors(self) -> bool:
        """Whether every prior leaves the maximum-likelihood M-step unchanged (the core's M-step)."""
        D = self.n_features
        w_max = 1 if self.covariance_type == "diag" else D
        return bool(
            np.all(np.asarray(self.startprob_prior) == 1)
            and np.all(np.asarray(self.transmat_prior) == 1)
            and np.all(np.asarray(self.means_weight) == 0)
            and np.all(np.asarray(self.covars_prior) == 0)
            and np.all(np.asarray(self.covars_weight) <= w_max)
        )

    def fit(self, X, lengths=None) -> GaussianHMM:
        """Estimate the parameters by EM (initialisation as init_params says, then up to n_iter iterations).

        With neutral priors the whole of EM runs in one compiled call (hmmotion's Baum-Welch); otherwise each
        iteration's E-step runs on the core and the M-step with hmmlearn's priors in numpy.
        """
        X = _check_array(X)
        if lengths is None:
            lengths = np.asarray([X.shape[0]])
        self._init(X, lengths)
        self._check()
        self.monitor_._reset()
        seqs = _split(X, lengths)
        if self.n_iter > 0 and self._neutral_priors() and self._core_fit(seqs):
            return self
        for _ in range(self.n_iter):
            stats, curr_logprob = self._do_estep(seqs)
            self._do_mstep(stats)
            self.monitor_.report(curr_logprob)
            if self.monitor_.converged:
                break
            if (self.transmat_.sum(axis=1) == 0).any():
                _log.warning(
                    "Some rows of transmat_ have zero sum because no transition from the state was ever observed."
                )
        return self

    def _core_fit(self, seqs: List[np.ndarray]) -> bool:
        """Baum-Welch on the core (maximum-likelihood M-step) with hmmlearn's stopping rule; False when the core
        cannot run it as hmmlearn would (then the caller runs the numpy M-step)."""
        if (
            self.monitor_.n_iter != self.n_iter
            or self.monitor_.tol != self.tol
            or type(self.monitor_) is not (ConvergenceMonitor)
        ):
            return False  # a monitor with its own rule (or hmmlearn's constructor-time n_iter / tol) decides
        model = self._core_model()
        try:
            history, n_done, _ = model.fit(
                seqs, None, int(self.n_iter), float(self.tol), self._impl(), "".join(sorted(set(self.params)))
            )
        except (_core.NumericalError, _core.InvalidArgumentError):
            return False
        self.startprob_, self.transmat_ = model.startprob, model.transmat
        self.means_, self._covars_ = model.means, model.covars
        for ll in history[:n_done]:
            self.monitor_.report(float(ll))
        return True

    def _do_estep(self, seqs: List[np.ndarray]):
        """hmmlearn's sufficient statistics from the core's posteriors."""
        model, impl = self._core_model(), self._impl()
        K, D = self.n_components, self.n_features
        stats: Dict[str, Any] = {"nobs": 0, "start": np.zeros(K), "trans": np.zeros((K, K)), "post": np.zeros(K)}
        stats["obs"] = np.zeros((K, D))
        stats["obs**2"] = np.zeros((K, D))
        if self.covariance_type == "full":
            stats["obs*obs.T"] = np.zeros((K, D, D))
        curr_logprob = 0.0
        for s in seqs:
            ll, gamma, xi_sum, _ = model.posteriors(s, impl)
            curr_logprob += ll
            stats["nobs"] += 1
            if "s" in self.params:
                stats["start"] += gamma[0]
            if "t" in self.params and len(s) > 1:
                stats["trans"] += xi_sum
            if "m" in self.params or "c" in self.params:
                stats["post"] += gamma.sum(axis=0)
                stats["obs"] += gamma.T @ s
            if "c" in self.params:
                if self.covariance_type == "diag":
                    stats["obs**2"] += gamma.T @ (s**2)
                else:
                    stats["obs*obs.T"] += np.einsum("ij,ik,il->jkl", gamma, s, s)
        return stats, curr_logprob

    def _do_mstep(self, stats) -> None:
        """hmmlearn's M-step with its priors (Huang, Acero, Hon (2001) pp. 443-445, as hmmlearn cites)."""
        if "s" in self.params:
            startprob_ = np.maximum(self.startprob_prior - 1 + stats["start"], 0)
            self.startprob_ = np.where(self.startprob_ == 0, 0, startprob_)
            _normalize(self.startprob_)
        if "t" in self.params:
            transmat_ = np.maximum(self.transmat_prior - 1 + stats["trans"], 0)
            self.transmat_ = np.where(self.transmat_ == 0, 0, transmat_)
            _normalize(self.transmat_, axis=1)
        means_prior: Any = self.means_prior
        means_weight: Any = self.means_weight
        denom = stats["post"][:, None]
        if "m" in self.params:
            self.means_ = (means_weight * means_prior + stats["obs"]) / (means_weight + denom)
        if "c" in self.params:
            covars_prior: Any = self.covars_prior
            covars_weight: Any = self.covars_weight
            meandiff = self.means_ - means_prior
            if self.covariance_type == "diag":
                c_n = means_weight * meandiff**2 + stats["obs**2"] - 2 * self.means_ * stats["obs"]
                c_n = c_n + self.means_**2 * denom
                c_d = max(covars_weight - 1, 0) + denom
                self._covars_ = (covars_prior + c_n) / np.maximum(c_d, 1e-5)
            else:
                K, D = self.n_components, self.n_features
                c_n = np.empty((K, D, D))
                for c in range(K):
                    obsmean = np.outer(stats["obs"][c], self.means_[c])
                    c_n[c] = (
                        means_weight * np.outer(meandiff[c], meandiff[c])
                        + stats["obs*obs.T"][c]
                        - obsmean
                        - obsmean.T
                        + np.outer(self.means_[c], self.means_[c]) * stats["post"][c]
                    )
                cvweight = max(covars_weight - D, 0)
                self._covars_ = (covars_prior + c_n) / (cvweight + stats["post"][:, None, None])


def _check_array(X) -> np.ndarray:
    X = np.asarray(X, dtype=float)
    if X.ndim != 2:
        raise ValueError(f"X: expected a 2-D array (n_samples, n_features), got {X.ndim} dimension(s)")
    if X.shape[0] < 1:
        raise ValueError("X: expected at least one sample")
    if not np.isfinite(X).all():
        raise ValueError("X: contains NaN or infinity")
    return X


def _split(X, lengths) -> List[np.ndarray]:
    """The sequences of X (hmmlearn's split_X_lengths), each C-contiguous."""
    X = _check_array(X)
    if lengths is None:
        return [np.ascontiguousarray(X)]
    cs = np.cumsum(np.asarray(lengths, dtype=int))
    if cs[-1] != len(X):
        raise ValueError(f"lengths array {lengths} doesn't sum to {len(X)} samples")
    return [np.ascontiguousarray(s) for s in np.split(X, cs)[:-1]]


def _check_sum_1(a: np.ndarray, name: str) -> None:
    s = a.sum(axis=-1)
    if not np.allclose(s, 1):
        raise ValueError(
            f"{name} must sum to 1 (got {s:.4f})" if s.ndim == 0 else f"{name} rows must sum to 1 (got row sums of {s})"
        )


def _validate_covars(covars: np.ndarray, covariance_type: str, n_components: int) -> None:
    """hmmlearn's shape and value checks of the stored form."""
    if covariance_type == "diag":
        if covars.ndim != 2:
            raise ValueError("'diag' covars must have shape (n_components, n_dim)")
        if np.any(covars <= 0):
            raise ValueError("'diag' covars must be positive")
    elif covariance_type == "full":
        if covars.ndim != 3 or covars.shape[1] != covars.shape[2]:
            raise ValueError("'full' covars must have shape (n_components, n_dim, n_dim)")
        for n, cv in enumerate(covars):
            if not np.allclose(cv, cv.T) or np.any(np.linalg.eigvalsh(cv) <= 0):
                raise ValueError(f"component {n} of 'full' covars must be symmetric, positive-definite")
    else:
        raise ValueError(
            f"covariance_type: {covariance_type!r} is not supported by hmmotion's core; expected 'diag' or 'full'"
        )
