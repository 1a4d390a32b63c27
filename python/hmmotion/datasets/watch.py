"""Real wrist-IMU recordings of shoulder exercises (seglearn's watch dataset): 7 exercises x 20 recordings of a
smartwatch's 3-axis accelerometer and 3-axis gyroscope at 50 Hz (Burns et al. (2018), "Shoulder physiotherapy
exercise recognition: machine learning the inertial signals from a smartwatch", Physiol. Meas. 39(7)).

The file ships inside the ``seglearn`` wheel (BSD-3-Clause; ``pip install seglearn==1.2.5``, an optional
dependency of hmmotion's benchmarks); it is read from the installed package at run time, never copied. seglearn
itself is not imported (it needs pandas): the file is a NumPy ``.npy`` of a pickled dict, so it is loaded with
``allow_pickle=True`` from that installed, versioned wheel only.
"""

from __future__ import annotations

import importlib.util
import os
from dataclasses import dataclass
from typing import List

import numpy as np

from hmmotion._core import InvalidArgumentError

__all__ = ["WatchDataset", "load_watch", "watch_path"]

#: the sampling rate of the recordings (Hz)
RATE_HZ = 50.0


@dataclass
class WatchDataset:
    """The recordings: ``X[i]`` is (T_i, 6) (acceleration x y z in units of g, gravity included; angular
    velocity x y z, rad/s), ``y[i]`` the exercise index into ``labels``, ``subject[i]`` who performed it."""

    X: List[np.ndarray]
    y: np.ndarray
    labels: List[str]
    subject: np.ndarray
    channels: List[str]


def watch_path() -> str:
    """The installed ``seglearn/data/watch_dataset.npy``; FileNotFoundError naming what to install."""
    spec = importlib.util.find_spec("seglearn")
    if spec is None or not spec.submodule_search_locations:
        raise FileNotFoundError("the watch dataset ships with seglearn: pip install seglearn==1.2.5")
    path = os.path.join(list(spec.submodule_search_locations)[0], "data", "watch_dataset.npy")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path} is missing from the installed seglearn (expected seglearn 1.2.5)")
    return path


def load_watch(downsample: int = 1) -> WatchDataset:
    """The 140 recordings, optionally keeping every ``downsample``-th frame (after a moving average over that
    many frames, so the kept frames are not aliased)."""
    if not isinstance(downsample, (int, np.integer)) or downsample < 1:
        raise InvalidArgumentError(f"downsample: expected an integer >= 1, got {downsample!r}")
    d = np.load(watch_path(), allow_pickle=True).item()
    X = []
    for x in d["X"]:
        x = np.asarray(x, dtype=np.float64)
        if downsample > 1:
            k = np.ones(downsample) / downsample
            x = np.stack([np.convolve(x[:, j], k, mode="valid") for j in range(x.shape[1])], axis=1)[::downsample]
        X.append(np.ascontiguousarray(x))
    return WatchDataset(
        X=X,
        y=np.asarray(d["y"], dtype=np.int64),
        labels=[str(v) for v in d["y_labels"]],
        subject=np.asarray(d["subject"]),
        channels=[str(v) for v in d["X_labels"]],
    )
