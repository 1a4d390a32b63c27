"""
Reference-point-weighted EM of seed 000 (cpp/include/hmmotion/learning)
"""

from __future__ import annotations
import hmmotion._core
import numpy
import numpy.typing
import typing

__all__: list[str] = [
    "MovementLibrary",
    "MovementLibrarySettings",
    "init_reference",
    "reference_em",
    "reference_log_likelihood",
]

class MovementLibrarySettings:
    """
    Settings of MovementLibrary (cpp/include/hmmotion/learning/movement_library.hpp).
    """
    def __init__(self) -> None: ...
    @property
    def constrain_ends(self) -> bool:
        """
        impose seed 002 eq. 4.14
        """
    @constrain_ends.setter
    def constrain_ends(self, arg0: bool) -> None: ...
    @property
    def ends_from_samples(self) -> bool:
        """
        q_i's ends from the recorded samples (True) or from the fitted spline (False, literal)
        """
    @ends_from_samples.setter
    def ends_from_samples(self, arg0: bool) -> None: ...
    @property
    def fit(self) -> typing.Any:
        """
        the B-spline fit (a trajectory.BSplineFitSettings, bound in place)
        """
    @fit.setter
    def fit(self, arg1: typing.Any) -> None: ...
    @property
    def query_scale(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        per query component weights (empty: ones)
        """
    @query_scale.setter
    def query_scale(self, arg1: typing.Any) -> None: ...
    @property
    def support_widening(self) -> float:
        """
        0: literal (no support -> error); rho > 1: widen the kernels to reach the nearest example
        """
    @support_widening.setter
    def support_widening(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class MovementLibrary:
    """
    Locally weighted regression over B-spline coefficients (seed 002 eqs. 4.10-4.18); queries are const and run without the GIL.
    """
    @staticmethod
    def from_coefficients(
        coef: typing.Any, queries: typing.Any, settings: MovementLibrarySettings = ...
    ) -> MovementLibrary: ...
    @staticmethod
    def tricube(d: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        K(d) of seed 002 eq. 4.17.
        """
    def __init__(
        self,
        examples: typing.Any,
        durations: typing.Any,
        features: typing.Any = None,
        settings: MovementLibrarySettings = ...,
    ) -> None: ...
    def distance(self, i: typing.SupportsInt | typing.SupportsIndex, query: typing.Any) -> float:
        """
        d_i(q) of seed 002 eq. 4.16.
        """
    def generate(
        self, query: typing.Any, n: typing.SupportsInt | typing.SupportsIndex
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        M(q; t) at n equally spaced times over [0, T] (n x D).
        """
    def query(self, query: typing.Any) -> dict:
        """
        dict(coef N x D, weights, scale, duration) for q = [x_start, x_end, T, features].
        """
    @property
    def bandwidths(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def coefficients(self) -> list: ...
    @property
    def cv_candidates(self) -> list[int]: ...
    @property
    def cv_error(self) -> list[float]: ...
    @property
    def dim(self) -> int: ...
    @property
    def fit_rms(self) -> float: ...
    @property
    def n_basis(self) -> int: ...
    @property
    def n_examples(self) -> int: ...
    @property
    def n_features(self) -> int: ...
    @property
    def queries(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def query_size(self) -> int: ...

def init_reference(
    model: hmmotion._core.HMMModel,
    candidates: typing.Any,
    weights: typing.Any = None,
    var_floor: typing.SupportsFloat | typing.SupportsIndex = 0.001,
    max_iter: typing.SupportsInt | typing.SupportsIndex = 20,
) -> None:
    """
    HTK-style initialisation from every candidate sequence weighted by `weights`.
    """

def reference_em(
    model: hmmotion._core.HMMModel,
    candidates: typing.Any,
    weights: typing.Any = None,
    n_iter: typing.SupportsInt | typing.SupportsIndex = 50,
    tol: typing.SupportsFloat | typing.SupportsIndex = 0.0001,
    prune: typing.SupportsFloat | typing.SupportsIndex = 1e-20,
    algorithm: str = "scaling",
    update_weights: bool = True,
    callback: typing.Any = None,
    kernels: str = "auto",
) -> dict:
    """
    Reference-point-weighted EM (seed 000 eq. 8, A.7-A.13) from the model's parameters; returns a dict with weights, weight_history, history (objective per iteration), n_iter, converged, log_likelihoods (last E-step, per demonstration and candidate; -inf for pruned candidates).
    """

def reference_log_likelihood(
    model: hmmotion._core.HMMModel,
    candidates: typing.Any,
    weights: typing.Any = None,
    algorithm: str = "scaling",
    kernels: str = "auto",
) -> tuple[float, list[list[float]]]:
    """
    (objective of seed 000 eq. 8, log P(z_{l,r}) per demonstration and candidate).
    """
