"""k-means initialisation of a Gaussian HMM (``GaussianHMM(init="kmeans")``): k-means++ seeding and Lloyd's
iterations on every training frame, the clusters' means and (co)variances as the states' Gaussians. For a
left-to-right topology the clusters are ordered by the mean normalised time of their frames, so that the chain
follows the motion; the start and transition probabilities stay the model's uniform ones over its topology."""

from __future__ import annotations

from typing import List, Tuple

import numpy as np


def kmeans(X: np.ndarray, k: int, rng: np.random.Generator, n_iter: int = 100, tol: float = 1e-8):
    """(centroids (k, D), labels (N,)) of k-means++ seeding then Lloyd's iterations; an empty cluster takes the
    frame farthest from its centroid. N >= k distinct frames are not required (duplicates give equal centroids)."""
    N = len(X)
    C = np.empty((k, X.shape[1]))
    C[0] = X[rng.integers(N)]
    d2 = np.sum((X - C[0]) ** 2, axis=1)
    for j in range(1, k):
        total = d2.sum()
        i = int(rng.integers(N)) if not total > 0 else int(np.searchsorted(np.cumsum(d2), rng.random() * total))
        C[j] = X[min(i, N - 1)]
        d2 = np.minimum(d2, np.sum((X - C[j]) ** 2, axis=1))
    labels = np.zeros(N, dtype=np.int64)
    for _ in range(n_iter):
        D = np.sum(X**2, axis=1)[:, None] - 2.0 * X @ C.T + np.sum(C**2, axis=1)[None, :]
        labels = np.argmin(D, axis=1)
        newC = C.copy()
        counts = np.bincount(labels, minlength=k)
        for j in range(k):
            if counts[j]:
                newC[j] = X[labels == j].mean(axis=0)
            else:  # an empty cluster: the frame worst explained by its own centroid
                far = int(np.argmax(D[np.arange(N), labels]))
                newC[j] = X[far]
                labels[far] = j
        shift = float(np.max(np.abs(newC - C)))
        C = newC
        if shift <= tol * (1.0 + float(np.max(np.abs(C)))):
            break
    return C, labels


def initial_gaussians(
    seqs: List[np.ndarray], k: int, covariance_type: str, left_to_right: bool, var_floor: float, rng
) -> Tuple[np.ndarray, np.ndarray]:
    """(means (k, D), covars) from k-means on every frame of ``seqs``: (k, D) variances for "diag", (k, D, D)
    for "full", each floored at ``var_floor`` times the data's variance per dimension (1e-12 at least)."""
    X = np.concatenate(seqs, axis=0)
    with np.errstate(over="ignore", invalid="ignore"):
        means, covs = _initial_gaussians(X, seqs, k, covariance_type, left_to_right, var_floor, rng)
    if not (np.all(np.isfinite(means)) and np.all(np.isfinite(covs))):
        from hmmotion._core import InvalidArgumentError

        raise InvalidArgumentError(
            f"X: values up to {float(np.max(np.abs(X))):.3g} overflow the variances of the k-means "
            "initialisation; rescale the data"
        )
    return means, covs


def _initial_gaussians(X, seqs, k, covariance_type, left_to_right, var_floor, rng):
    # k-means on the data centred and divided by one scale (the same Euclidean geometry; no overflow in the
    # squared distances of data near the double range)
    centre = X.mean(axis=0)
    scale = float(np.max(np.abs(X - centre)))
    scale = scale if scale > 0 and np.isfinite(scale) else 1.0
    C, labels = kmeans((X - centre) / scale, k, rng)
    C = C * scale + centre
    if left_to_right:
        t = np.concatenate([np.linspace(0.0, 1.0, len(s)) if len(s) > 1 else np.zeros(1) for s in seqs])
        mean_t = np.array([t[labels == j].mean() if np.any(labels == j) else 2.0 for j in range(k)])
        order = np.argsort(mean_t, kind="stable")
        C = C[order]
        labels = np.argsort(order)[labels]
    var = X.var(axis=0)
    # the floor the compiled training applies (var_floor x the data's variance, x 1 where that is 0), so the
    # first M-step does not raise a variance the initialisation left below it
    floor = np.maximum(var_floor * np.where(var > 0, var, 1.0), 1e-12)
    D = X.shape[1]
    if covariance_type == "diag":
        cov = np.empty((k, D))
        for j in range(k):
            m = X[labels == j]
            cov[j] = np.maximum(m.var(axis=0) if len(m) > 1 else var, floor)
    else:
        cov = np.empty((k, D, D))
        for j in range(k):
            m = X[labels == j]
            c = np.cov(m, rowvar=False, bias=True).reshape(D, D) if len(m) > D else np.diag(var)
            cov[j] = c + np.diag(floor)
    return C, cov
