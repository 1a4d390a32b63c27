"""
The motion generator's branches and start conditioning (cpp/include/hmmotion/learning)
"""

from __future__ import annotations
import hmmotion._core
import numpy
import numpy.typing
import typing

__all__: list[str] = ["condition_on_start", "split_branches"]

def condition_on_start(
    model: hmmotion._core.HMMModel,
    n_start: typing.SupportsInt | typing.SupportsIndex,
    start: typing.Any,
    ridge: typing.SupportsFloat | typing.SupportsIndex = 1.0,
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    Each state of a full-covariance model over [x, x', x'', x(0)] (the last n_start dimensions the start) conditioned on x(0) = start with a ridge r on the start block: (means (K x Da), covariances (K x Da x Da)).
    """

def split_branches(paths: typing.Any, gap: typing.SupportsFloat | typing.SupportsIndex = 4.0) -> dict:
    """
    Average-linkage branches of the demonstrations `paths` (n x F, one flattened time-normalised path per row): dict with branches (lists of row indices), heights (n - 1 merge heights), split (the merge the cut follows, -1 for one branch).
    """
