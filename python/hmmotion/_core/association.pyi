"""
Seed 003: association, recognition from partial observation, key features, speed adaptation, natural actor-critic (cpp/include/hmmotion/learning)
"""

from __future__ import annotations
import collections.abc
import hmmotion._core
import numpy
import numpy.typing
import typing

__all__: list[str] = [
    "AssociationSettings",
    "NACSettings",
    "NaturalActorCritic",
    "OnlineRecognizer",
    "adapt_speed",
    "associate",
    "associate_chain",
    "condition_states",
    "key_features",
    "observed_state_durations",
    "recognise_partial",
    "speed_scale",
]

class AssociationSettings:
    """
    Settings of associate and associate_chain (C++ learning::AssociationSettings, learning/association.hpp). Fields are checked when set (a bad value raises InvalidArgument naming the field).
    """
    @typing.overload
    def __init__(self) -> None: ...
    @typing.overload
    def __init__(self, states: str = "viterbi", smooth: bool = True, kernels: str = "auto") -> None: ...
    def __repr__(self) -> str: ...
    @property
    def kernels(self) -> str:
        """
        "auto", "reference", "scalar" or "avx2" (hmm/kernels.hpp)
        """
    @kernels.setter
    def kernels(self, arg1: str) -> None: ...
    @property
    def smooth(self) -> bool:
        """
        MLPG over the unobserved static and dynamic features (True) or the per-frame conditional means
        """
    @smooth.setter
    def smooth(self, arg0: bool) -> None: ...
    @property
    def states(self) -> str:
        """
        "viterbi" (each frame its Viterbi state's conditional) or "posterior" (the moment-matched mixture)
        """
    @states.setter
    def states(self, arg1: str) -> None: ...

class OnlineRecognizer:
    """
    Frame-by-frame recognition from partial observation; one per stream.
    """
    def __init__(
        self,
        models: collections.abc.Sequence[hmmotion._core.HMMModel],
        observed: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex],
        log_prior: typing.Any = None,
    ) -> None: ...
    def push(self, frame: typing.Any) -> dict:
        """
        Advance by one frame; dict n_frames, log_prefix, log_complete, posterior, best, confidence.
        """
    def reset(self) -> None: ...
    @property
    def n_models(self) -> int: ...
    @property
    def n_observed(self) -> int: ...
    @property
    def step(self) -> dict: ...

class NACSettings:
    """
    Settings of NaturalActorCritic (learning/nac.hpp).
    """
    def __init__(self) -> None: ...
    @property
    def alpha(self) -> float:
        """
        learning rate of seed 003 eq. 8
        """
    @alpha.setter
    def alpha(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def angle_tol(self) -> float:
        """
        radians
        """
    @angle_tol.setter
    def angle_tol(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def baseline(self) -> bool:
        """
        regress on [phi; 1] (named extension)
        """
    @baseline.setter
    def baseline(self, arg0: bool) -> None: ...
    @property
    def beta(self) -> float:
        """
        forgetting of seed 003 eqs. 9-10, [0, 1]
        """
    @beta.setter
    def beta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def context_baseline(self) -> bool:
        """
        regress on [phi; 1; e; e e'] (named extension)
        """
    @context_baseline.setter
    def context_baseline(self, arg0: bool) -> None: ...
    @property
    def gamma(self) -> float:
        """
        discount of seed 003 eq. 7, (0, 1]
        """
    @gamma.setter
    def gamma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def min_episodes(self) -> int:
        """
        episodes since the last update before w is solved
        """
    @min_episodes.setter
    def min_episodes(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def seed(self) -> int:
        """
        exploration seed
        """
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def w_max(self) -> float:
        """
        upper limit on |w|
        """
    @w_max.setter
    def w_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def window(self) -> int:
        """
        episodes over which w must have converged
        """
    @window.setter
    def window(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...

class NaturalActorCritic:
    """
    Episodic NAC on the key state's mean (seed 003 eqs. 1-10); one per thread.
    """
    def __init__(
        self,
        n_context: typing.SupportsInt | typing.SupportsIndex,
        key_mean: typing.Any,
        key_var: typing.Any,
        settings: NACSettings = ...,
    ) -> None: ...
    def key_mean(self, e: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Seed 003 eq. 1.
        """
    def observe(
        self, e: typing.Any, x_mod: typing.Any, penalty: typing.SupportsFloat | typing.SupportsIndex
    ) -> dict: ...
    def sample(
        self, e: typing.Any, n_frames: typing.SupportsInt | typing.SupportsIndex
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def theta(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @theta.setter
    def theta(self, arg1: typing.Any) -> None: ...

def adapt_speed(
    model: hmmotion._core.HMMModel, s: typing.SupportsFloat | typing.SupportsIndex, clamp: bool = False
) -> numpy.typing.NDArray[numpy.float64]:
    """
    Seed 003 eq. 12: the adapted transition matrix (K x K).
    """

def associate(
    model: hmmotion._core.HMMModel,
    windows: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]],
    dt: typing.SupportsFloat | typing.SupportsIndex,
    observed_static: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex],
    x_observed: typing.Any,
    settings: AssociationSettings = ...,
) -> dict:
    """
    Associate the unobserved static dimensions from the observed ones (learning/association.hpp).
    """

def associate_chain(
    te_model: hmmotion._core.HMMModel,
    te_windows: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]],
    te_dt: typing.SupportsFloat | typing.SupportsIndex,
    te_object: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex],
    te_effector: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex],
    body_model: hmmotion._core.HMMModel,
    body_windows: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]],
    body_dt: typing.SupportsFloat | typing.SupportsIndex,
    body_effector: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex],
    x_object: typing.Any,
    settings: AssociationSettings = ...,
) -> tuple[dict, dict]:
    """
    Object -> effector (TE-HMM) -> whole body (B-HMM), seed 003 Fig. 2: (effector dict, body dict).
    """

def condition_states(
    model: hmmotion._core.HMMModel, observed: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]
) -> dict:
    """
    Per-state Gaussian conditioning of the other model dimensions on `observed`: dict with observed, unobserved, mean_o (K x Do), mean_u (K x Du), gain (K of Du x Do), cov (K of Du x Du).
    """

def key_features(
    part_models: collections.abc.Sequence[hmmotion._core.HMMModel],
    threshold: typing.SupportsFloat | typing.SupportsIndex = 0.02,
    measure: str = "variance",
    dims: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = [],
) -> dict:
    """
    Seed 003 sec. III step 3 (learning/key_features.hpp).
    """

def observed_state_durations(
    path: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex],
    n_states: typing.SupportsInt | typing.SupportsIndex,
) -> numpy.typing.NDArray[numpy.float64]: ...
def recognise_partial(
    models: collections.abc.Sequence[hmmotion._core.HMMModel],
    observed: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex],
    x: typing.Any,
    log_prior: typing.Any = None,
    kernels: str = "auto",
) -> dict:
    """
    Offline recognition from partial observation (learning/online_recognition.hpp).
    """

def speed_scale(
    model: hmmotion._core.HMMModel, observed_durations: typing.Any, i: typing.SupportsInt | typing.SupportsIndex = 1
) -> float:
    """
    Seed 003 eq. 11.
    """
