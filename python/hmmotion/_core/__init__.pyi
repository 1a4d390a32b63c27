"""
hmmotion compiled core (Eigen C++17): HMMs, trajectories, robots, control, IK
"""

from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
from . import control
from . import frames
from . import ik
from . import learning
from . import association
from . import generation
from . import limits
from . import perception
from . import robot
from . import trajectory

__all__: list[str] = [
    "HMMModel",
    "InvalidArgumentError",
    "ModelFileError",
    "NumericalError",
    "association",
    "control",
    "frames",
    "generation",
    "ik",
    "learning",
    "limits",
    "perception",
    "robot",
    "train_many",
    "trajectory",
]

class InvalidArgumentError(ValueError):
    pass

class ModelFileError(ValueError):
    pass

class NumericalError(ArithmeticError):
    pass

class HMMModel:
    """
    A Gaussian HMM with its workspace (the compiled half of hmmotion.GaussianHMM).
    """
    @staticmethod
    def from_json(text: str, origin: str = "<string>") -> tuple: ...
    @staticmethod
    def load(path: str) -> tuple:
        """
        Returns (model, durations or None, metadata JSON text).
        """
    @staticmethod
    def score_models(
        models: collections.abc.Sequence[HMMModel],
        sequences: typing.Any,
        algorithm: str = "scaling",
        kernels: str = "auto",
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        Log-likelihood of every sequence under every model, shape (N sequences, M models).
        """
    def __init__(
        self,
        n_states: typing.SupportsInt | typing.SupportsIndex,
        n_dims: typing.SupportsInt | typing.SupportsIndex,
        covariance_type: str = "diag",
        topology: typing.Any = "left-to-right",
        skip: typing.SupportsInt | typing.SupportsIndex = 0,
        require_end: bool = True,
    ) -> None: ...
    def copy(self) -> HMMModel: ...
    def expected_state_durations(self) -> numpy.typing.NDArray[numpy.float64]: ...
    def fit(
        self,
        sequences: typing.Any,
        weights: typing.Any = None,
        n_iter: typing.SupportsInt | typing.SupportsIndex = 100,
        tol: typing.SupportsFloat | typing.SupportsIndex = 0.01,
        algorithm: str = "scaling",
        params: str = "stmc",
        callback: typing.Any = None,
        kernels: str = "auto",
    ) -> tuple[list[float], int, bool]:
        """
        Baum-Welch from the current parameters; returns (log-likelihood history, iterations, converged).
        """
    def global_variance(
        self, sequences: typing.Any, weights: typing.Any = None
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    def init_random(
        self, sequences: typing.Any, weights: typing.Any = None, seed: typing.SupportsInt | typing.SupportsIndex = 0
    ) -> None: ...
    def init_segmental(
        self,
        sequences: typing.Any,
        weights: typing.Any = None,
        max_iter: typing.SupportsInt | typing.SupportsIndex = 20,
    ) -> tuple[int, bool]:
        """
        HTK HInit-style initialisation (uniform segmentation, then Viterbi re-segmentation); returns (passes, converged).
        """
    def log_emissions(self, X: typing.Any, kernels: str = "auto") -> numpy.typing.NDArray[numpy.float64]: ...
    def marginal(self, dims: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> HMMModel: ...
    def mean_viterbi_durations(
        self, sequences: typing.Any, weights: typing.Any = None
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    def posteriors(
        self, X: typing.Any, algorithm: str = "scaling", kernels: str = "auto"
    ) -> tuple[float, numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], bool]:
        """
        Returns (log-likelihood, state posteriors T x K, transition posteriors summed over t K x K, used_log_domain).
        """
    def sample(
        self, n_samples: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex = 0
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int64]]: ...
    def save(self, path: str, durations: typing.Any = None, metadata_json: str = "{}") -> None: ...
    def score(self, X: typing.Any, algorithm: str = "scaling", kernels: str = "auto") -> float: ...
    def score_many(
        self, sequences: typing.Any, algorithm: str = "scaling", kernels: str = "auto"
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    def to_json(self, durations: typing.Any = None, metadata_json: str = "{}") -> str: ...
    def train(
        self,
        sequences: typing.Any,
        weights: typing.Any = None,
        var_floor: typing.SupportsFloat | typing.SupportsIndex = 0.001,
        init: str = "htk",
        init_iter: typing.SupportsInt | typing.SupportsIndex = 20,
        seed: typing.SupportsInt | typing.SupportsIndex = 0,
        n_iter: typing.SupportsInt | typing.SupportsIndex = 100,
        tol: typing.SupportsFloat | typing.SupportsIndex = 0.01,
        algorithm: str = "scaling",
        params: str = "stmc",
        callback: typing.Any = None,
        kernels: str = "auto",
    ) -> tuple[list[float], int, bool, int, bool, numpy.typing.NDArray[numpy.float64]]:
        """
        var floor, initialisation, Baum-Welch and durations in one call; returns (history, iterations, converged, init passes, init converged, durations).
        """
    def validate(self) -> None: ...
    def viterbi(self, X: typing.Any, kernels: str = "auto") -> tuple[float, numpy.typing.NDArray[numpy.int64]]: ...
    @property
    def covariance_type(self) -> str: ...
    @property
    def covars(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @covars.setter
    def covars(self, arg1: typing.Any) -> None: ...
    @property
    def means(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @means.setter
    def means(self, arg1: typing.Any) -> None: ...
    @property
    def min_length(self) -> int: ...
    @property
    def n_dims(self) -> int: ...
    @property
    def n_states(self) -> int: ...
    @property
    def startprob(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @startprob.setter
    def startprob(self, arg1: typing.Any) -> None: ...
    @property
    def topology_end(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def topology_mask(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def topology_start(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def transmat(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @transmat.setter
    def transmat(self, arg1: typing.Any) -> None: ...
    @property
    def var_floor(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @var_floor.setter
    def var_floor(self, arg1: typing.Any) -> None: ...

def train_many(
    models: list,
    sequences: list,
    var_floor: typing.SupportsFloat | typing.SupportsIndex = 0.001,
    init: str = "htk",
    init_iter: typing.SupportsInt | typing.SupportsIndex = 20,
    n_iter: typing.SupportsInt | typing.SupportsIndex = 100,
    tol: typing.SupportsFloat | typing.SupportsIndex = 0.01,
    algorithm: str = "scaling",
    params: str = "stmc",
    kernels: str = "auto",
) -> list:
    """
    HMMModel.train for several models at once (models[i] on sequences[i], weights one): variance floor and initialisation per model, then Baum-Welch with every model's sequences sharing the lockstep passes, then durations; returns one (history, iterations, converged, init passes, init converged, durations) per model.
    """

__version__: str
