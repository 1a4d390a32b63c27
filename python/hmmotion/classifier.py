"""One HMM per label: classification of whole sequences by maximum likelihood (seed 000, eq. 12)."""
from __future__ import annotations

import copy
from concurrent.futures import ThreadPoolExecutor
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from hmmotion import _core
from hmmotion._core import InvalidArgumentError
from hmmotion._validation import as_sequences, check_int
from hmmotion.hmm import ConvergenceMonitor, GaussianHMM

__all__ = ["HMMClassifier"]


class HMMClassifier:
    """Trains one GaussianHMM per label and labels a sequence with the model that scores it highest.

    Parameters
    ----------
    n_jobs : int
        Labels are trained (and sequences scored) on this many threads; the compiled core releases the GIL,
        so threads run in parallel. With 1 (and no progress bar, HTK initialisation) every label's model trains
        in one compiled call whose E-steps run the sequences of all labels together, four per vector pass.
        Results do not depend on n_jobs (to rounding).
    verbose : bool
        Show a progress bar over labels.
    **hmm_params
        Passed to every GaussianHMM (n_states, topology, covariance_type, n_iter, ...).
    """

    def __init__(self, n_jobs: int = 1, verbose: bool = False, **hmm_params):
        self.n_jobs = check_int(n_jobs, "n_jobs", 1)
        self.verbose = bool(verbose)
        self.hmm_params = dict(hmm_params)
        GaussianHMM(**self.hmm_params)  # validates the parameters now, not at fit time
        self.classes_: Optional[np.ndarray] = None
        self.models_: Dict[object, GaussianHMM] = {}

    def fit(self, sequences, labels) -> "HMMClassifier":
        seqs = as_sequences(sequences, arg="sequences")
        labels = list(labels)
        if len(labels) != len(seqs):
            raise InvalidArgumentError(f"labels: expected one label per sequence ({len(seqs)}), got {len(labels)}")
        classes = sorted(set(labels), key=lambda c: (str(type(c)), c))
        groups = {c: [] for c in classes}
        for s, l in zip(seqs, labels):
            groups[l].append(s)

        if self.n_jobs == 1 and not self.verbose and self.hmm_params.get("init", "htk") == "htk":
            # every label's model in one compiled call, their sequences sharing the lockstep E-step's lanes
            self.models_ = dict(zip(classes, self._fit_together([groups[c] for c in classes])))
        else:
            def train(c):
                return c, GaussianHMM(**self.hmm_params).fit(groups[c])

            self.models_ = dict(self._map(train, classes, desc="training HMMs"))
        self.classes_ = np.array(classes, dtype=object)
        return self

    def _fit_together(self, groups: List[List[np.ndarray]]) -> List[GaussianHMM]:
        """GaussianHMM.fit for every group at once (hmmotion._core.train_many): the same models as fitting each
        group on its own, to rounding."""
        template = GaussianHMM(**self.hmm_params)  # validated once, copied per label
        ests = [copy.copy(template) for _ in groups]
        e = ests[0]
        d = groups[0][0].shape[1]
        models = [est._new_model(d) for est in ests]
        results = _core.train_many(models, groups, e.var_floor, e.init, e.init_iter, e.n_iter, e.tol, e.algorithm,
                                   e.params)
        for est, model, (history, n_done, converged, passes, init_converged, durations) in zip(ests, models, results):
            monitor = ConvergenceMonitor(tol=est.tol, n_iter=est.n_iter)
            monitor.init_passes, monitor.init_converged = passes, init_converged
            monitor.history, monitor.iter, monitor.converged = list(history), n_done, converged
            est._model, est.monitor_, est.durations_ = model, monitor, durations
        return ests

    def _map(self, fn, items, desc):
        bar = None
        if self.verbose:
            from tqdm.auto import tqdm
            bar = tqdm(total=len(items), desc=desc, unit="label")
        try:
            if self.n_jobs == 1:
                out = []
                for it in items:
                    out.append(fn(it))
                    if bar is not None:
                        bar.update(1)
                return out
            with ThreadPoolExecutor(self.n_jobs) as pool:
                out = []
                for r in pool.map(fn, items):
                    out.append(r)
                    if bar is not None:
                        bar.update(1)
                return out
        finally:
            if bar is not None:
                bar.close()

    def _require(self):
        if self.classes_ is None:
            raise InvalidArgumentError("classifier: not fitted yet; call fit() first")

    def score_per_label(self, sequences, dims: Optional[Sequence[int]] = None) -> np.ndarray:
        """Log-likelihood of each sequence under each label's model, shape (N, n_labels), columns in
        `classes_` order. With `dims`, the sequences hold only those dimensions (partial observation)."""
        self._require()
        seqs = as_sequences(sequences, arg="sequences")
        if self.n_jobs == 1 and not self.verbose:  # one compiled call for every label's model
            return GaussianHMM.score_models([self.models_[c] for c in self.classes_], seqs, dims=dims)
        cols = self._map(lambda c: self.models_[c].score_many(seqs, dims=dims), list(self.classes_), desc="scoring")
        return np.stack(cols, axis=1)

    def predict_proba(self, sequences, dims=None) -> np.ndarray:
        """Posterior over labels with equal priors, shape (N, n_labels)."""
        ll = self.score_per_label(sequences, dims)
        ll = ll - ll.max(axis=1, keepdims=True)
        p = np.exp(ll)
        return p / p.sum(axis=1, keepdims=True)

    def predict(self, sequences, dims=None) -> np.ndarray:
        ll = self.score_per_label(sequences, dims)
        return self.classes_[ll.argmax(axis=1)]

    def rank(self, sequence, top_k: Optional[int] = None, dims=None) -> List[Tuple[object, float]]:
        """[(label, log-likelihood), ...] best first for one sequence."""
        ll = self.score_per_label([sequence], dims)[0]
        order = np.argsort(-ll, kind="stable")
        if top_k is not None:
            order = order[: check_int(top_k, "top_k", 1)]
        return [(self.classes_[i], float(ll[i])) for i in order]
