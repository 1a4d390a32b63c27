"""Object affordances and the success of an action from feature channels (seed 002 sec. 4.3.2, eqs. 4.2-4.9).

A percept is described by feature channels: the *invariant* features F(P) = (f_1 .. f_Nf) that stay fixed while
an action runs (a cup's shape and colour) and the *varying* features G(P) = (g_1 .. g_Ng) that the action
changes (its fill level). Each channel's value is a number or a vector.

:class:`AffordanceModel` learns, from the invariant features of percepts on which the action succeeded, one
extended signature per channel (eq. 4.2: every cluster's centroid c, count w and radius d, the distance from the
centroid to its farthest member), the cluster probabilities p = w / N (eq. 4.3), the channel relevance
R = max p (eq. 4.4) and the inner model of the channels with R > min_relevance (eq. 4.7). A new percept X affords
the action to the degree afford_A(X) = sum_n k_n p_n,r / sum_n R_n (eq. 4.6) over the inner model, where r is the
cluster closest to the channel's value and k_n = 1 if that distance e_r < alpha d_n,r (eq. 4.5).

:class:`SuccessModel` learns, from the varying features of successful executions, the changes
d_n(t) = g_n(t + lag) - g_n(t) mapped to a common time basis (``n_samples`` points over the execution), their
clusters (the expected courses E_n(t), their counts and radii) and relevances, and the inner model of eq. 4.9.

The clustering, which seed 002 leaves open, is centroid-linkage agglomerative clustering with a distance
threshold (deterministic: the two clusters with the closest centroids merge while that distance is below
``cluster_distance``; ties by index). Two decisions the paper states no rule for are named options:
``threshold`` (afford_A(X) >= threshold means the percept affords the action; a new execution with the same
score over the inner model of eq. 4.9 >= threshold is a success) and ``min_radius`` (a floor on the cluster radii
d, 0 = the literal eq. 4.5, under which a single-member cluster can never be matched).
"""

from __future__ import annotations

from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from hmmotion._base import BaseEstimator, NotFittedError
from hmmotion._core import InvalidArgumentError, ModelFileError
from hmmotion._files import check_path, read_document, write_document
from hmmotion._validation import check_float, check_int

__all__ = ["AffordanceModel", "Signature", "SuccessModel", "cluster_channel"]

FORMAT_VERSION = 1


class Signature:
    """An extended signature of one feature channel (seed 002 eq. 4.2) with eq. 4.3's probabilities.

    Attributes
    ----------
    centroids : ndarray (n_clusters, dim)
    counts : ndarray (n_clusters,) of int
        w_n,i, the samples in each cluster.
    radii : ndarray (n_clusters,)
        d_n,i, the distance from each centroid to its farthest member.
    probabilities : ndarray (n_clusters,)
        p_n,i = w_n,i / N (eq. 4.3).
    relevance : float
        R_n = max_i p_n,i (eq. 4.4).
    """

    def __init__(self, centroids, counts, radii, n_total: int):
        self.centroids = np.asarray(centroids, dtype=np.float64).reshape(len(counts), -1)
        self.counts = np.asarray(counts, dtype=np.int64)
        self.radii = np.asarray(radii, dtype=np.float64)
        self.n_total = int(n_total)
        self.probabilities = self.counts / float(self.n_total)
        self.relevance = float(self.probabilities.max())

    def closest(self, value: np.ndarray) -> Tuple[int, float]:
        """(r, e_r): the cluster whose centroid is closest to ``value`` and that distance."""
        e = np.linalg.norm(self.centroids - value.reshape(1, -1), axis=1)
        r = int(np.argmin(e))
        return r, float(e[r])

    def to_dict(self) -> dict:
        return {
            "centroids": self.centroids.tolist(),
            "counts": self.counts.tolist(),
            "radii": self.radii.tolist(),
            "n_total": self.n_total,
        }

    @classmethod
    def from_dict(cls, d: dict) -> Signature:
        return cls(d["centroids"], d["counts"], d["radii"], d["n_total"])


def cluster_channel(values, cluster_distance: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centroid-linkage agglomerative clustering of one channel's samples with a distance threshold.

    Parameters
    ----------
    values : array-like (N, dim) or (N,)
    cluster_distance : float
        Two clusters merge while their centroids are closer than this (> 0).

    Returns
    -------
    (centroids (M, dim), counts (M,), radii (M,))
        In the order of each cluster's first sample; radius = distance from the centroid to the farthest member.
    """
    X = np.asarray(values, dtype=np.float64)
    if X.ndim == 1:
        X = X[:, None]
    if X.ndim != 2 or len(X) == 0 or not np.all(np.isfinite(X)):
        raise InvalidArgumentError("values: expected a non-empty, finite (N, dim) array")
    if not cluster_distance > 0:
        raise InvalidArgumentError(f"cluster_distance: expected > 0, got {cluster_distance}")
    members: List[List[int]] = [[i] for i in range(len(X))]
    cents = X.copy()
    while len(members) > 1:
        D = np.linalg.norm(cents[:, None, :] - cents[None, :, :], axis=2)
        D[np.tril_indices(len(members))] = np.inf
        a, b = np.unravel_index(int(np.argmin(D)), D.shape)
        if not D[a, b] < cluster_distance:
            break
        members[a] = sorted(members[a] + members[b])
        del members[b]
        cents = np.delete(cents, b, axis=0)
        cents[a] = X[members[a]].mean(axis=0)
    order = np.argsort([m[0] for m in members], kind="stable")
    centroids = np.stack([X[members[i]].mean(axis=0) for i in order])
    counts = np.array([len(members[i]) for i in order], dtype=np.int64)
    radii = np.array([np.linalg.norm(X[members[i]] - centroids[k], axis=1).max() for k, i in enumerate(order)])
    return centroids, counts, radii


def _channel_values(samples: Sequence[Mapping], arg: str) -> Dict[str, np.ndarray]:
    """{channel: (N, dim) array} from a list of {channel: number or vector}; the same channels and sizes."""
    samples = list(samples)
    if not samples:
        raise InvalidArgumentError(f"{arg}: expected at least one sample")
    for i, s in enumerate(samples):
        if not isinstance(s, Mapping) or not s:
            raise InvalidArgumentError(f"{arg}[{i}]: expected a dict of feature channels, got {type(s).__name__}")
    names = list(samples[0])
    out = {}
    for n in names:
        rows: List[np.ndarray] = []
        for i, s in enumerate(samples):
            if n not in s:
                raise InvalidArgumentError(f"{arg}[{i}]: the channel {n!r} of {arg}[0] is missing")
            v = np.atleast_1d(np.asarray(s[n], dtype=np.float64)).ravel()
            if not np.all(np.isfinite(v)) or (rows and v.size != rows[0].size):
                size = rows[0].size if rows else v.size
                raise InvalidArgumentError(f"{arg}[{i}][{n!r}]: expected finite values of size {size}")
            rows.append(v)
        out[str(n)] = np.stack(rows)
    return out


def _distance_for(cluster_distance, channel: str) -> float:
    if isinstance(cluster_distance, Mapping):
        if channel not in cluster_distance:
            raise InvalidArgumentError(f"cluster_distance: no value for the channel {channel!r}")
        return check_float(cluster_distance[channel], f"cluster_distance[{channel!r}]", minimum=0.0)
    return check_float(cluster_distance, "cluster_distance", minimum=0.0)


class _ChannelModel(BaseEstimator):
    """What AffordanceModel and SuccessModel share: signatures per channel, the inner model, the score."""

    _doc_type = ""
    cluster_distance: object
    alpha: float
    min_relevance: float
    threshold: float
    min_radius: float

    def _set_fitted(self) -> None:
        self._fitted = True

    def _require(self) -> None:
        if not getattr(self, "_fitted", False):
            raise NotFittedError(f"{type(self).__name__}: call fit (or load) first")

    def _check(self):
        alpha = check_float(self.alpha, "alpha", minimum=0.0)
        minrel = check_float(self.min_relevance, "min_relevance", minimum=0.0)
        if not minrel < 1.0:
            raise InvalidArgumentError(f"min_relevance: expected in [0, 1), got {minrel}")
        thr = check_float(self.threshold, "threshold", minimum=0.0)
        rmin = check_float(self.min_radius, "min_radius", minimum=0.0)
        return alpha, minrel, thr, rmin

    def _learn(self, values: Dict[str, np.ndarray]) -> None:
        _, minrel, _, _ = self._check()
        self.signatures_ = {}
        for n, X in values.items():
            c, w, d = cluster_channel(X, _distance_for(self.cluster_distance, n))
            self.signatures_[n] = Signature(c, w, d, len(X))
        self.relevance_ = {n: s.relevance for n, s in self.signatures_.items()}
        self.inner_model_ = [n for n in self.signatures_ if self.relevance_[n] > minrel]  # eqs. 4.7 / 4.9
        self.n_samples_seen_ = len(next(iter(values.values())))
        self._set_fitted()

    def _score_values(self, value: Dict[str, np.ndarray]) -> float:
        """sum_n k_n p_n,r / sum_n R_n over the inner model (eq. 4.6, with k_n of eq. 4.5)."""
        self._require()
        alpha, _, _, rmin = self._check()
        if not self.inner_model_:
            return 0.0
        num = den = 0.0
        for n in self.inner_model_:
            s = self.signatures_[n]
            if n not in value:
                raise InvalidArgumentError(f"X: the channel {n!r} of the inner model is missing")
            v = value[n]
            if v.size != s.centroids.shape[1]:
                raise InvalidArgumentError(f"X[{n!r}]: expected {s.centroids.shape[1]} values, got {v.size}")
            r, e = s.closest(v)
            k = 1.0 if e < alpha * max(s.radii[r], rmin) else 0.0
            num += k * s.probabilities[r]
            den += s.relevance
        return num / den

    def _save(self, path, extra: Optional[dict] = None) -> None:
        self._require()
        params = self.get_params()
        if isinstance(params.get("cluster_distance"), Mapping):
            params["cluster_distance"] = {str(k): float(v) for k, v in params["cluster_distance"].items()}
        body = {
            "params": params,
            "signatures": {n: s.to_dict() for n, s in self.signatures_.items()},
            "n_samples_seen": self.n_samples_seen_,
        }
        body.update(extra or {})
        write_document(path, self._doc_type, FORMAT_VERSION, body)

    @classmethod
    def _load(cls, path):
        path = check_path(path)
        doc = read_document(path, cls._doc_type, FORMAT_VERSION)
        try:
            out = cls(**doc["params"])
            _, minrel, _, _ = out._check()
            out.signatures_ = {n: Signature.from_dict(d) for n, d in doc["signatures"].items()}
            out.relevance_ = {n: s.relevance for n, s in out.signatures_.items()}
            out.inner_model_ = [n for n in out.signatures_ if out.relevance_[n] > minrel]
            out.n_samples_seen_ = int(doc["n_samples_seen"])
        except (InvalidArgumentError, TypeError, ValueError, KeyError) as e:
            raise ModelFileError(f"{path}: {e}") from None
        out._set_fitted()
        return out, doc


class AffordanceModel(_ChannelModel):
    """Which percepts afford an action, from the invariant features of percepts it succeeded on (seed 002
    eqs. 4.2-4.7; see the module docstring).

    Parameters
    ----------
    cluster_distance : float or dict of {channel: float}, default 1.0
        Clusters of a channel merge while their centroids are closer than this (in the channel's units).
    alpha : float, default 1.0
        The significance factor of eq. 4.5: a value matches its closest cluster if e_r < alpha d_n,r.
    min_relevance : float, default 0.3
        Channels with R_n <= min_relevance are left out of the inner model (eq. 4.7); in [0, 1).
    threshold : float, default 0.5
        ``predict``: afford_A(X) >= threshold (the paper gives no rule).
    min_radius : float, default 0.0
        A floor on the radii d of eq. 4.5 (0: the paper's literal rule).

    Attributes
    ----------
    signatures_ : dict of {channel: Signature}
    relevance_ : dict of {channel: float}
    inner_model_ : list of str
        The channels with R_n > min_relevance (eq. 4.7).
    """

    _doc_type = "affordance_model"

    def __init__(
        self,
        cluster_distance=1.0,
        alpha: float = 1.0,
        min_relevance: float = 0.3,
        threshold: float = 0.5,
        min_radius: float = 0.0,
    ):
        self.cluster_distance = cluster_distance
        self.alpha = alpha
        self.min_relevance = min_relevance
        self.threshold = threshold
        self.min_radius = min_radius

    def fit(self, percepts: Sequence[Mapping], y=None) -> AffordanceModel:
        """Learn from the invariant features of percepts on which the action succeeded.

        Parameters
        ----------
        percepts : list of dict {channel: number or vector}
            F(P_1) .. F(P_N); every percept has the same channels with the same sizes.
        y : ignored

        Returns
        -------
        AffordanceModel
        """
        self._check()
        self._learn(_channel_values(percepts, "percepts"))
        return self

    def afford(self, X: Mapping) -> float:
        """afford_A(X) of seed 002 eq. 4.6, in [0, 1] (0 when the inner model is empty)."""
        return self._score_values({k: v[0] for k, v in _channel_values([X], "X").items()})

    def predict(self, percepts: Sequence[Mapping]) -> np.ndarray:
        """Whether each percept affords the action: afford_A(X) >= threshold."""
        _, _, thr, _ = self._check()
        return np.array([self.afford(p) >= thr for p in percepts], dtype=bool)

    def save(self, path) -> None:
        """Write the model as versioned JSON ("type": "affordance_model"), atomically."""
        self._save(path)

    @classmethod
    def load(cls, path) -> AffordanceModel:
        """Read a file written by ``save``; ModelFileError naming the file for a bad one."""
        return cls._load(path)[0]


def _changes(g: np.ndarray, lag: int, n_samples: int) -> np.ndarray:
    """d_n(t) = g_n(t + lag) - g_n(t) on a common time basis: ``n_samples`` points over the execution."""
    if len(g) <= lag:
        raise InvalidArgumentError(f"executions: a course of {len(g)} samples is too short for lag {lag}")
    d = g[lag:] - g[:-lag]
    t = np.linspace(0.0, 1.0, len(d))
    u = np.linspace(0.0, 1.0, n_samples)
    return np.stack([np.interp(u, t, d[:, j]) for j in range(d.shape[1])], axis=1).ravel()


class SuccessModel(_ChannelModel):
    """Whether an execution of the action succeeded, from the changes of its varying features (seed 002
    eqs. 4.8-4.9; see the module docstring).

    Parameters
    ----------
    cluster_distance : float or dict of {channel: float}, default 1.0
        Clusters of a channel's normalised change courses merge while their centroids (courses of
        ``n_samples`` x dim values) are closer than this (Euclidean).
    alpha, min_relevance, threshold, min_radius
        As in :class:`AffordanceModel` (eq. 4.9 keeps the channels with R_n > min_relevance).
    lag : int, default 1
        The interval between the two percepts of a change, in samples of the recorded course.
    n_samples : int, default 20
        The common time basis: every d_n(t) is resampled to this many points over its execution.

    Attributes
    ----------
    signatures_ : dict of {channel: Signature}
        The expected courses E_n(t) are the centroids (reshape to (n_samples, dim)).
    """

    _doc_type = "success_model"

    def __init__(
        self,
        cluster_distance=1.0,
        alpha: float = 1.0,
        min_relevance: float = 0.3,
        threshold: float = 0.5,
        min_radius: float = 0.0,
        lag: int = 1,
        n_samples: int = 20,
    ):
        self.cluster_distance = cluster_distance
        self.alpha = alpha
        self.min_relevance = min_relevance
        self.threshold = threshold
        self.min_radius = min_radius
        self.lag = lag
        self.n_samples = n_samples

    def _courses(self, executions: Sequence[Mapping], arg: str) -> Dict[str, np.ndarray]:
        lag = check_int(self.lag, "lag", minimum=1)
        ns = check_int(self.n_samples, "n_samples", minimum=2)
        executions = list(executions)
        if not executions:
            raise InvalidArgumentError(f"{arg}: expected at least one execution")
        rows: Dict[str, list] = {}
        for i, ex in enumerate(executions):
            if not isinstance(ex, Mapping) or not ex:
                raise InvalidArgumentError(f"{arg}[{i}]: expected a dict of varying feature courses")
            for n, g in ex.items():
                g = np.asarray(g, dtype=np.float64)
                g = g[:, None] if g.ndim == 1 else g
                if g.ndim != 2 or not np.all(np.isfinite(g)):
                    raise InvalidArgumentError(f"{arg}[{i}][{n!r}]: expected a finite (T,) or (T, dim) course")
                rows.setdefault(str(n), []).append(_changes(g, lag, ns))
        sizes = {len(v) for v in rows.values()}
        if sizes != {len(executions)}:
            raise InvalidArgumentError(f"{arg}: every execution needs the same channels")
        return {n: np.stack(v) for n, v in rows.items()}

    def fit(self, executions: Sequence[Mapping], y=None) -> SuccessModel:
        """Learn from the varying feature courses of successful executions.

        Parameters
        ----------
        executions : list of dict {channel: array (T_i,) or (T_i, dim)}
            g_n over each execution (any length T_i > lag).
        y : ignored

        Returns
        -------
        SuccessModel
        """
        self._check()
        self._learn(self._courses(executions, "executions"))
        return self

    def expected_course(self, channel: str, cluster: int = 0) -> np.ndarray:
        """E_n(t) of one cluster: (n_samples, dim)."""
        self._require()
        if channel not in self.signatures_:
            raise InvalidArgumentError(f"channel: unknown {channel!r}; one of {', '.join(self.signatures_)}")
        s = self.signatures_[channel]
        return s.centroids[check_int(cluster, "cluster", minimum=0, maximum=len(s.counts) - 1)].reshape(
            check_int(self.n_samples, "n_samples", minimum=2), -1
        )

    def success_score(self, execution: Mapping) -> float:
        """sum_n k_n p_n,r / sum_n R_n over the inner model of eq. 4.9 for one execution's courses, in [0, 1]."""
        return self._score_values({n: v[0] for n, v in self._courses([execution], "execution").items()})

    def predict(self, executions: Sequence[Mapping]) -> np.ndarray:
        """Whether each execution succeeded: success_score >= threshold."""
        _, _, thr, _ = self._check()
        return np.array([self.success_score(e) >= thr for e in executions], dtype=bool)

    def save(self, path) -> None:
        """Write the model as versioned JSON ("type": "success_model"), atomically."""
        self._save(path)

    @classmethod
    def load(cls, path) -> SuccessModel:
        """Read a file written by ``save``; ModelFileError naming the file for a bad one."""
        return cls._load(path)[0]
