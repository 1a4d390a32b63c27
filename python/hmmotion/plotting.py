"""Figures of models, demonstrations, trajectories and rankings (matplotlib, Agg; what ``hmmotion plot`` draws).

Every function draws on a new figure, saves it as PNG at ``dpi`` (150 by default) with a title, axis labels and a
legend outside the data, and returns the path. The data's own units are used on the axes (LASA and the seed 000
scenes have none given, so the labels say "data units").
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from hmmotion._core import InvalidArgumentError

__all__ = ["DPI", "plot_demonstrations", "plot_model", "plot_ranking", "plot_trajectories", "state_ellipse"]

#: the resolution of every figure hmmotion saves
DPI = 150
_UNITS = "data units"


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def state_ellipse(mean, cov, n_std: float = 2.0, n_points: int = 64) -> np.ndarray:
    """(n_points, 2) outline of the ``n_std``-sigma ellipse of a 2-D Gaussian (a full 2 x 2 covariance, or the
    two variances of a diagonal one)."""
    mean = np.asarray(mean, dtype=float).reshape(2)
    cov = np.asarray(cov, dtype=float)
    if cov.shape == (2,):
        cov = np.diag(cov)
    if cov.shape != (2, 2) or not np.all(np.isfinite(cov)):
        raise InvalidArgumentError(f"cov: expected a finite (2, 2) covariance or (2,) variances, got shape {cov.shape}")
    w, V = np.linalg.eigh(0.5 * (cov + cov.T))
    t = np.linspace(0.0, 2.0 * np.pi, n_points)
    circle = np.stack([np.cos(t), np.sin(t)], axis=1)
    return mean + n_std * (circle * np.sqrt(np.maximum(w, 0.0))) @ V.T


def _covariance_2d(covars: np.ndarray, k: int, dims) -> np.ndarray:
    c = covars[k]
    if c.ndim == 1:  # diagonal
        return c[list(dims)]
    return c[np.ix_(dims, dims)]


def _draw_states(ax, means, covars, dims=(0, 1), color="C3", label="states (2 sigma)"):
    for k in range(means.shape[0]):
        e = state_ellipse(means[k, list(dims)], _covariance_2d(covars, k, dims))
        ax.plot(e[:, 0], e[:, 1], color=color, lw=1.2, label=label if k == 0 else None)
        ax.text(means[k, dims[0]], means[k, dims[1]], str(k + 1), color=color, fontsize=7, ha="center", va="center")


def _save(fig, ax, out, dpi: int) -> Path:
    out = Path(out)
    handles, labels = ax.get_legend_handles_labels() if ax is not None else ([], [])
    if handles:
        # below the axes: a legend never covers the data
        fig.legend(handles, labels, loc="lower center", ncol=min(4, len(handles)), fontsize=8, frameon=False)
        fig.tight_layout(rect=(0, 0.08, 1, 1))
    else:
        fig.tight_layout()
    fig.savefig(out, dpi=dpi)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return out


def _frame_coordinates(model, demo) -> np.ndarray:
    """A demonstration's positions in a ReferencePointHMM's intrinsic frame (its annotated landmark, or the
    best-scoring one)."""
    ref = None
    if model.uses_landmark:
        ref = demo.landmark
        if ref is None:
            ref = max(model.score_references(demo), key=lambda r: r[1])[0]
    origin, axes = model.frame(demo.scene, demo.trajector, ref, x0=demo.positions[0])
    return np.linalg.solve(np.asarray(axes), (np.asarray(demo.positions) - origin).T).T


def plot_model(model, out, demos=None, sequences=None, dims=(0, 1), dpi: int = DPI, title: Optional[str] = None):
    """The state Gaussians of a model as 2-sigma ellipses over its training data (seed 000 Fig. 5 style).

    Parameters
    ----------
    model : GaussianHMM, ReferencePointHMM or MotionRecognizer
        A fitted model; a recogniser gets one panel per label, a reference-point model is drawn in its
        intrinsic frame.
    out : path-like
        The PNG file to write.
    demos : sequence of Demonstration, optional
        Drawn in each reference-point model's frame (only those of the panel's label for a recogniser).
    sequences : sequence of arrays, optional
        For a GaussianHMM: data drawn under the ellipses (the same columns ``dims``).
    dims : pair of int
        The two model dimensions drawn (a reference-point model's first two are the position in its frame).

    Returns
    -------
    pathlib.Path
    """
    from hmmotion.hmm import GaussianHMM
    from hmmotion.reference import MotionRecognizer, ReferencePointHMM

    plt = _pyplot()
    dims = tuple(int(d) for d in dims)
    if len(dims) != 2:
        raise InvalidArgumentError(f"dims: expected two dimensions, got {dims!r}")
    panels: list
    if isinstance(model, MotionRecognizer):
        panels = [(label, model.models_[label]) for label in model.labels_]
    elif isinstance(model, (ReferencePointHMM, GaussianHMM)):
        panels = [(title or type(model).__name__, model)]
    else:
        raise InvalidArgumentError(
            f"model: expected a GaussianHMM, ReferencePointHMM or MotionRecognizer, got {type(model).__name__}"
        )
    n = len(panels)
    cols = min(4, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(max(5.0, 3.6 * cols), 3.6 * rows + 0.8), squeeze=False)
    first = None
    for ax, (label, m) in zip(axes.ravel(), panels):
        hmm = m.hmm_ if isinstance(m, ReferencePointHMM) else m
        means, covars = np.asarray(hmm.means_), np.asarray(hmm.covars_)
        if max(dims) >= means.shape[1]:
            raise InvalidArgumentError(f"dims: the model has {means.shape[1]} dimensions, got {dims!r}")
        if isinstance(m, ReferencePointHMM):
            for j, d in enumerate(x for x in (demos or ()) if n == 1 or x.label == label):
                z = _frame_coordinates(m, d)
                ax.plot(z[:, dims[0]], z[:, dims[1]], color="0.55", lw=0.8, label="demonstrations" if j == 0 else None)
            ax.set_title(f"{label}: {m.frame_type_}, {m.n_states_} states", fontsize=9)
            ax.set_xlabel(f"intrinsic axis {dims[0] + 1} ({_UNITS})")
            ax.set_ylabel(f"intrinsic axis {dims[1] + 1} ({_UNITS})")
        else:
            for j, x in enumerate(sequences or ()):
                x = np.asarray(x, dtype=float)
                ax.plot(x[:, dims[0]], x[:, dims[1]], color="0.55", lw=0.8, label="sequences" if j == 0 else None)
            ax.set_title(f"{label}: {means.shape[0]} states, {hmm.covariance_type}", fontsize=9)
            ax.set_xlabel(f"dimension {dims[0]} ({_UNITS})")
            ax.set_ylabel(f"dimension {dims[1]} ({_UNITS})")
        _draw_states(ax, means, covars, dims)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        first = first or ax
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    fig.suptitle("State Gaussians: 2-sigma ellipses, numbered in time order", fontsize=10)
    return _save(fig, first, out, dpi)


def plot_demonstrations(demos, out, dpi: int = DPI):
    """Each label's demonstrations in their scenes: the paths, the objects, the start and the landmark.

    Parameters
    ----------
    demos : sequence of Demonstration
    out : path-like

    Returns
    -------
    pathlib.Path
    """
    plt = _pyplot()
    demos = list(demos)
    if not demos:
        raise InvalidArgumentError("demos: expected at least one demonstration")
    labels = sorted({str(d.label) for d in demos})
    cols = min(4, len(labels))
    rows = (len(labels) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(max(5.0, 3.6 * cols), 3.6 * rows + 0.8), squeeze=False)
    first = None
    for ax, label in zip(axes.ravel(), labels):
        own = [d for d in demos if str(d.label) == label]
        for j, d in enumerate(own):
            p = np.asarray(d.positions)
            objs = np.asarray(d.scene.objects)
            ax.plot(p[:, 0], p[:, 1], color=f"C{j % 10}", lw=1.0, label="paths" if j == 0 else None)
            ax.scatter(objs[:, 0], objs[:, 1], s=12, color="0.4", marker="s", label="objects" if j == 0 else None)
            ax.scatter(p[0, 0], p[0, 1], s=16, color="k", marker="o", label="start" if j == 0 else None)
            if d.landmark is not None:
                lm = objs[d.landmark]
                ax.scatter(lm[0], lm[1], s=40, facecolors="none", edgecolors="C3", label="landmark" if j == 0 else None)
        ax.set_title(f"{label} ({len(own)} demonstrations)", fontsize=9)
        ax.set_xlabel(f"x ({_UNITS})")
        ax.set_ylabel(f"y ({_UNITS})")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        first = first or ax
    for ax in axes.ravel()[len(labels) :]:
        ax.set_visible(False)
    fig.suptitle("Demonstrations", fontsize=10)
    return _save(fig, first, out, dpi)


def plot_trajectories(trajectories: Sequence, out, names: Optional[Sequence[str]] = None, dpi: int = DPI):
    """2-D (or the first two columns of) trajectories, e.g. generated ones, with their start and end marked.

    Parameters
    ----------
    trajectories : sequence of arrays of shape (T, >= 2)
    out : path-like
    names : sequence of str, optional
        One legend entry per trajectory.

    Returns
    -------
    pathlib.Path
    """
    plt = _pyplot()
    trajectories = [np.asarray(x, dtype=float) for x in trajectories]
    if not trajectories or any(x.ndim != 2 or x.shape[1] < 2 or len(x) < 1 for x in trajectories):
        raise InvalidArgumentError("trajectories: expected arrays of shape (T, >= 2)")
    names = list(names) if names is not None else [f"trajectory {i + 1}" for i in range(len(trajectories))]
    fig, ax = plt.subplots(figsize=(5.0, 4.6))
    for i, (x, name) in enumerate(zip(trajectories, names)):
        ax.plot(x[:, 0], x[:, 1], color=f"C{i % 10}", lw=1.4, label=name)
        ax.scatter(*x[0, :2], color=f"C{i % 10}", marker="o", s=18)
        ax.scatter(*x[-1, :2], color=f"C{i % 10}", marker="x", s=24)
    ax.set_title("Trajectories (o start, x end)", fontsize=10)
    ax.set_xlabel(f"x ({_UNITS})")
    ax.set_ylabel(f"y ({_UNITS})")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    return _save(fig, ax, out, dpi)


def plot_ranking(ranked, out, title: str = "Recognition ranking", dpi: int = DPI):
    """A recogniser's ranking as horizontal bars of log-likelihood, best at the top.

    Parameters
    ----------
    ranked : sequence of (label, [reference,] log-likelihood)
        What ``MotionRecognizer.recognize`` or ``HMMClassifier.rank`` return.
    out : path-like

    Returns
    -------
    pathlib.Path
    """
    plt = _pyplot()
    ranked = list(ranked)
    if not ranked:
        raise InvalidArgumentError("ranked: expected at least one entry")
    names = [f"{r[0]} (reference {'-' if r[1] is None else r[1]})" if len(r) == 3 else str(r[0]) for r in ranked]
    ll = np.array([float(r[-1]) for r in ranked])
    gap = ll - ll.max()  # <= 0: how far below the best
    fig, ax = plt.subplots(figsize=(6.4, 0.45 * len(ranked) + 1.5))
    y = np.arange(len(ranked))[::-1]
    ax.barh(y, gap, color=["C2"] + ["C0"] * (len(ranked) - 1))
    ax.set_yticks(y, [f"{n}: {v:.1f}" for n, v in zip(names, ll)], fontsize=8)
    ax.set_xlabel("log-likelihood minus the best one (nats); labels: log-likelihood")
    if np.all(gap == 0):
        ax.set_xlim(-1.0, 0.1)
    ax.set_title(title, fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    return _save(fig, None, out, dpi)
