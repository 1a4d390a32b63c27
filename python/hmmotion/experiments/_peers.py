"""Peers at their documented recipes, shared by the experiments and the benchmarks (issue 20, "peers at their best").

hmmlearn's documented way to keep a left-to-right model (its tutorial, "Fixing parameters": parameters set by hand,
letters left out of ``init_params`` are not initialised): ``init_params=""``, means and covariances from a uniform
segmentation of each training sequence into K parts (covariances plus hmmlearn's ``min_covar`` on the diagonal, as
its own initialisation), startprob on state 0 and a bidiagonal transmat (0.5 stay / 0.5 move on) set by hand,
``params="stmc"``. The naive recipe is the same template with k-means initialisation of the means and covariances
(``init_params="mc"``). Used by ``bench/bench_hmm.py`` and ``hmmotion.experiments.lasa_scenes``.
"""

from __future__ import annotations

from typing import Sequence, Tuple

import numpy as np

__all__ = ["HMMLEARN_RECIPES", "left_to_right_template", "uniform_segmentation_init", "hmmlearn_left_to_right"]

#: The two hmmlearn recipes and how a table labels them.
HMMLEARN_RECIPES = {
    "best": 'hmmlearn, best: init_params="", uniform segmentation, bidiagonal transmat set by hand, params="stmc"',
    "naive": 'hmmlearn, naive: the same template, k-means init (init_params="mc")',
}


def left_to_right_template(n_states: int) -> Tuple[np.ndarray, np.ndarray]:
    """(startprob (K), transmat (K, K)): start in state 0, stay or move on with 1/2, the last state absorbing."""
    a = np.zeros((n_states, n_states))
    for i in range(n_states):
        a[i, i] = 0.5 if i < n_states - 1 else 1.0
        if i < n_states - 1:
            a[i, i + 1] = 0.5
    return np.eye(n_states)[0], a


def uniform_segmentation_init(h, train: Sequence[np.ndarray]) -> None:
    """hmmlearn's documented left-to-right start, set on the unfitted ``h`` (an hmmlearn GaussianHMM, "diag" or
    "full"): means and covariances of a uniform segmentation of each training sequence into K parts (pooled over
    the sequences), ``h.min_covar`` on the diagonal."""
    K, D = h.n_components, train[0].shape[1]
    parts: list = [[] for _ in range(K)]
    for x in train:
        for k, seg in enumerate(np.array_split(x, K)):
            parts[k].append(seg)
    means = np.empty((K, D))
    covs = np.empty((K, D, D))
    for k in range(K):
        f = np.concatenate(parts[k])
        means[k] = f.mean(axis=0)
        covs[k] = np.atleast_2d(np.cov(f.T)) + h.min_covar * np.eye(D)
    h.means_ = means
    h.covars_ = covs if h.covariance_type == "full" else np.array([np.diag(c) for c in covs])


def hmmlearn_left_to_right(
    n_states: int,
    train: Sequence[np.ndarray],
    recipe: str = "best",
    covariance_type: str = "diag",
    n_iter: int = 20,
    tol: float = 1e-2,
    random_state: int = 0,
    **kwargs,
):
    """An unfitted hmmlearn GaussianHMM at one of :data:`HMMLEARN_RECIPES`, its left-to-right template set and (for
    "best") its uniform-segmentation start from ``train``; ``kwargs`` go to hmmlearn's constructor."""
    from hmmlearn.hmm import GaussianHMM

    if recipe not in HMMLEARN_RECIPES:
        raise ValueError(f"recipe: expected one of {sorted(HMMLEARN_RECIPES)}, got {recipe!r}")
    h = GaussianHMM(
        n_components=n_states,
        covariance_type=covariance_type,
        n_iter=n_iter,
        tol=tol,
        random_state=random_state,
        init_params="" if recipe == "best" else "mc",
        params="stmc",
        **kwargs,
    )
    h.startprob_, h.transmat_ = left_to_right_template(n_states)
    if recipe == "best":
        uniform_segmentation_init(h, train)
    return h
