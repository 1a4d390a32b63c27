"""
Reference-point-weighted EM of seed 000 (cpp/include/hmmotion/learning)
"""

from __future__ import annotations
import collections.abc
import hmmotion._core
import numpy
import numpy.typing
import typing

__all__: list[str] = [
    "CommonKeyPointSettings",
    "EndCorrection",
    "MovementLibrary",
    "MovementLibrarySettings",
    "ResidualCorrection",
    "common_key_points",
    "init_reference",
    "reference_em",
    "reference_log_likelihood",
]

class EndCorrection:
    """
    How MovementLibrary imposes seed 002 eq. 4.14.

    Members:

      Projection

      LinearBlend
    """

    LinearBlend: typing.ClassVar[EndCorrection]
    Projection: typing.ClassVar[EndCorrection]
    __members__: typing.ClassVar[dict[str, EndCorrection]]
    @typing.overload
    def __eq__(self, other: EndCorrection) -> bool: ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool: ...
    def __getstate__(self) -> int: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __int__(self) -> int: ...
    @typing.overload
    def __ne__(self, other: EndCorrection) -> bool: ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __str__(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class ResidualCorrection:
    """
    Whether MovementLibrary makes every example reproduce itself for k > 1.

    Members:

      None_

      Exact
    """

    Exact: typing.ClassVar[ResidualCorrection]
    None_: typing.ClassVar[ResidualCorrection]
    __members__: typing.ClassVar[dict[str, ResidualCorrection]]
    @typing.overload
    def __eq__(self, other: ResidualCorrection) -> bool: ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool: ...
    def __getstate__(self) -> int: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __int__(self) -> int: ...
    @typing.overload
    def __ne__(self, other: ResidualCorrection) -> bool: ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __str__(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class MovementLibrarySettings:
    """
    Settings of MovementLibrary (cpp/include/hmmotion/learning/movement_library.hpp).
    """
    def __init__(self) -> None: ...
    @property
    def bandwidth_candidates(self) -> list[int]:
        """
        candidate k for bandwidth_neighbours = 0 (empty: 1 .. min(NumEx - 1, 10))
        """
    @bandwidth_candidates.setter
    def bandwidth_candidates(
        self, arg0: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]
    ) -> None: ...
    @property
    def bandwidth_neighbours(self) -> int:
        """
        k of a_i (1: seed 002 eq. 4.18; k > 1: k-th nearest example; 0: by leave-one-out)
        """
    @bandwidth_neighbours.setter
    def bandwidth_neighbours(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def constrain_ends(self) -> bool:
        """
        impose seed 002 eq. 4.14
        """
    @constrain_ends.setter
    def constrain_ends(self, arg0: bool) -> None: ...
    @property
    def end_correction(self) -> EndCorrection:
        """
        EndCorrection.Projection (literal) or LinearBlend
        """
    @end_correction.setter
    def end_correction(self, arg0: EndCorrection) -> None: ...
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
    def residual_correction(self) -> ResidualCorrection:
        """
        ResidualCorrection.None_ (literal) or Exact (k = 1 interpolation of the k-th-neighbour residuals)
        """
    @residual_correction.setter
    def residual_correction(self, arg0: ResidualCorrection) -> None: ...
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
    def bandwidth_cv_candidates(self) -> list[int]: ...
    @property
    def bandwidth_cv_error(self) -> list[float]: ...
    @property
    def bandwidth_neighbours(self) -> int: ...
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
    @property
    def residuals(self) -> list: ...

class CommonKeyPointSettings:
    """
    Settings of common_key_points (cpp/include/hmmotion/learning/key_points.hpp).
    """
    def __init__(self) -> None: ...
    @property
    def min_fraction(self) -> float:
        """
        fraction of the sequences whose Viterbi path must visit a common state
        """
    @min_fraction.setter
    def min_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def n_iter(self) -> int:
        """
        Baum-Welch iterations at most
        """
    @n_iter.setter
    def n_iter(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def n_states(self) -> int:
        """
        K (0: the longest sequence's length)
        """
    @n_states.setter
    def n_states(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def skip(self) -> int:
        """
        states a transition may skip
        """
    @skip.setter
    def skip(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def var_floor_rel(self) -> float:
        """
        variance floor relative to the global variance
        """
    @var_floor_rel.setter
    def var_floor_rel(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

def common_key_points(sequences: typing.Any, settings: CommonKeyPointSettings = ...) -> dict:
    """
    Baum-Welch over every key-point sequence, the Viterbi path of each and the common key points: dict(means, variances, transmat, startprob, paths, common_states, points, history).
    """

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
