"""
Dynamic features, MLPG, resampling (cpp/include/hmmotion/trajectory)
"""

from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing

__all__: list[str] = [
    "BSplineFitSettings",
    "DeltaWindows",
    "KEY_POINT_DIRECTION_CHANGE",
    "KEY_POINT_END",
    "KEY_POINT_START",
    "KEY_POINT_VELOCITY_MINIMUM",
    "KeyPointSettings",
    "MLPGWorkspace",
    "PathAdaptation",
    "PathAdaptationSettings",
    "ReferencePath",
    "bspline_basis",
    "bspline_evaluate",
    "detect_key_points",
    "dynamic_features",
    "fit_bsplines",
    "generation_error",
    "interpolate_through",
    "key_point_sequence",
    "mlpg",
    "mlpg_diag",
    "resample",
    "state_frame_counts",
    "state_sequence",
    "window_orders",
]

class MLPGWorkspace:
    """
    Scratch memory for mlpg(); reuse one across calls of the same size to avoid allocation. Calls sharing one workspace from several threads take turns; give each thread its own to run them in parallel.
    """
    def __init__(self) -> None: ...

class DeltaWindows:
    """
    Checked delta windows scaled by dt (C++ DeltaWindows); build once and reuse: mlpg_windows()
    """
    def __init__(
        self,
        windows: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]],
        dt: typing.SupportsFloat | typing.SupportsIndex,
    ) -> None: ...
    @property
    def size(self) -> int: ...

class BSplineFitSettings:
    """
    Settings of fit_bsplines (cpp/include/hmmotion/trajectory/bspline.hpp).
    """
    def __init__(self) -> None: ...
    @property
    def candidates(self) -> list[int]:
        """
        candidate N (empty: 4 .. min(40, fit limit))
        """
    @candidates.setter
    def candidates(self, arg0: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None: ...
    @property
    def cv_folds(self) -> int:
        """
        folds (sample s held out in fold s mod cv_folds)
        """
    @cv_folds.setter
    def cv_folds(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def n_basis(self) -> int:
        """
        N >= 4, or 0 to choose N by cross-validation
        """
    @n_basis.setter
    def n_basis(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def through_ends(self) -> bool:
        """
        fit subject to M(0) = first sample, M(1) = last sample
        """
    @through_ends.setter
    def through_ends(self, arg0: bool) -> None: ...

class ReferencePath:
    """
    The path of seed 002 sec. 4.5.1 the difference is taken against.

    Members:

      Linear

      MinimumJerk
    """

    Linear: typing.ClassVar[ReferencePath]
    MinimumJerk: typing.ClassVar[ReferencePath]
    __members__: typing.ClassVar[dict[str, ReferencePath]]
    @typing.overload
    def __eq__(self, other: ReferencePath) -> bool: ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool: ...
    def __getstate__(self) -> int: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __int__(self) -> int: ...
    @typing.overload
    def __ne__(self, other: ReferencePath) -> bool: ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __str__(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class PathAdaptationSettings:
    """
    Settings of PathAdaptation.
    """
    def __init__(self) -> None: ...
    @property
    def n_samples(self) -> int:
        """
        normalised samples of the difference
        """
    @n_samples.setter
    def n_samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def reference(self) -> ReferencePath:
        """
        ReferencePath.Linear or MinimumJerk
        """
    @reference.setter
    def reference(self, arg0: ReferencePath) -> None: ...

class PathAdaptation:
    """
    The difference to the start-end path, learned and reproduced (seed 002 sec. 4.5.1).
    """
    @staticmethod
    def from_difference(difference: typing.Any, settings: PathAdaptationSettings = ...) -> PathAdaptation: ...
    def __init__(self, demonstrations: typing.Any, settings: PathAdaptationSettings = ...) -> None: ...
    def normalise(self, y: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        A demonstration in its normalised frame.
        """
    def reproduce(
        self, x_start: typing.Any, x_end: typing.Any, n: typing.SupportsInt | typing.SupportsIndex
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        The movement for a new start and end (n x D).
        """
    @property
    def difference(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def reference(self) -> numpy.typing.NDArray[numpy.float64]: ...

class KeyPointSettings:
    """
    Thresholds of the key-point detector (cpp/include/hmmotion/trajectory/key_points.hpp).
    """
    def __init__(self) -> None: ...
    @property
    def angle_deg(self) -> float:
        """
        a direction change counts beyond this angle (deg)
        """
    @angle_deg.setter
    def angle_deg(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def min_separation(self) -> int:
        """
        minimum distance between key points (samples)
        """
    @min_separation.setter
    def min_separation(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def velocity_fraction(self) -> float:
        """
        a speed minimum counts below this fraction of the peak speed
        """
    @velocity_fraction.setter
    def velocity_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def window(self) -> int:
        """
        half width of the neighbourhoods (samples)
        """
    @window.setter
    def window(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...

def bspline_basis(
    n_basis: typing.SupportsInt | typing.SupportsIndex, t: typing.Any
) -> numpy.typing.NDArray[numpy.float64]:
    """
    The len(t) x N design matrix [B_k(t_s)] of seed 002 eq. 4.10.
    """

def bspline_evaluate(coef: typing.Any, t: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    M(t) = sum_k b_k B_k(t) for N x D coefficients at times t in [0, 1].
    """

def detect_key_points(
    y: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex, settings: KeyPointSettings = ...
) -> dict:
    """
    Key points of y (T x D): dict(index: increasing sample indices, kind: KEY_POINT_* bits).
    """

def dynamic_features(
    x: typing.Any,
    windows: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]],
    dt: typing.SupportsFloat | typing.SupportsIndex,
) -> numpy.typing.NDArray[numpy.float64]:
    """
    x: T x D -> T x (D J), window-major.
    """

def fit_bsplines(sequences: typing.Any, settings: BSplineFitSettings = ...) -> dict:
    """
    Least-squares uniform cubic B-spline fit of time-normalised sequences, all with the same N (dict: coef, n_basis, rms, candidates, cv_error).
    """

def generation_error(y: typing.Any, y_hat: typing.Any) -> float:
    """
    Seed 000, seed 000 eq. 14.
    """

def interpolate_through(
    points: typing.Any, times: typing.Any, n_out: typing.SupportsInt | typing.SupportsIndex
) -> numpy.typing.NDArray[numpy.float64]:
    """
    A monotone cubic Hermite path through points (n x D) at increasing times, n_out samples over [t_0, t_n-1].
    """

def key_point_sequence(
    y: typing.Any, index: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]
) -> numpy.typing.NDArray[numpy.float64]:
    """
    Rows [y(index_j), index_j / (T - 1)] (n x (D + 1)).
    """

def mlpg(
    means: typing.Any,
    precisions: typing.Any,
    windows: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]],
    dt: typing.SupportsFloat | typing.SupportsIndex,
    constraints: list,
    full: bool = False,
    workspace: MLPGWorkspace | None = None,
) -> numpy.typing.NDArray[numpy.float64]:
    """
    means: T x (D J); precisions: T x (D J) (diag) or T x (D J)^2 (full); constraints: [(frame, point D)].
    """

def mlpg_diag(
    means: typing.Any,
    variances_or_precisions: typing.Any,
    windows: DeltaWindows,
    variances: bool,
    constraints: typing.Any = None,
    workspace: MLPGWorkspace | None = None,
) -> numpy.typing.NDArray[numpy.float64]:
    """
    means, variances (or precisions): T x (D J); constraints: None or [(frame, point D)].
    """

def resample(x: typing.Any, n: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    x: T x D -> n x D, linear over normalised time.
    """

def state_frame_counts(
    durations: typing.Any, n_frames: typing.SupportsInt | typing.SupportsIndex = -1
) -> numpy.typing.NDArray[numpy.int64]:
    """
    K durations (frames) -> K whole counts summing to n_frames.
    """

def state_sequence(order: typing.Any, counts: typing.Any) -> numpy.typing.NDArray[numpy.int64]:
    """
    State order(k) repeated counts(k) times.
    """

def window_orders(
    windows: collections.abc.Sequence[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]],
) -> list[int]:
    """
    Order of each window (its lowest non-vanishing moment); checks the windows.
    """

KEY_POINT_DIRECTION_CHANGE: int
KEY_POINT_END: int
KEY_POINT_START: int
KEY_POINT_VELOCITY_MINIMUM: int
