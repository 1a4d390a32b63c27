"""One HMM per label: classification of whole sequences by maximum likelihood (seed 000 eq. 12)."""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from hmmotion import _core
from hmmotion._base import BaseEstimator, ClassifierMixin, NotFittedError, PerLabelMixin, clone
from hmmotion._core import InvalidArgumentError, ModelFileError
from hmmotion._files import check_path, dumps, read_document, write_document
from hmmotion._validation import as_sequences, check_bool, check_int
from hmmotion.hmm import ConvergenceMonitor, GaussianHMM

__all__ = ["HMMClassifier"]


#: the per-label GaussianHMM's parameters, as the classifier takes them (same names and defaults)
HMM_PARAMS = (
    "n_states",
    "topology",
    "covariance_type",
    "n_iter",
    "tol",
    "init",
    "var_floor",
    "skip",
    "require_end",
    "implementation",
    "params",
    "init_iter",
    "random_state",
    "n_init",
)

FORMAT_VERSION = 1


class HMMClassifier(ClassifierMixin, PerLabelMixin, BaseEstimator):
    """One GaussianHMM per label; a sequence gets the label whose model scores it highest (seed 000 eq. 12).

    Parameters
    ----------
    n_states, topology, covariance_type, n_iter, tol, init, var_floor, skip, require_end, implementation, params, \
init_iter, random_state, n_init
        The parameters of every label's GaussianHMM (see GaussianHMM; same defaults).
    n_jobs : int, default 1
        Labels are trained (and sequences scored) on this many threads; the compiled core releases the GIL,
        so threads run in parallel. With 1 (and no progress bar, HTK initialisation) every label's model trains
        in one compiled call whose E-steps run the sequences of all labels together, four per vector pass.
        Results do not depend on n_jobs (to rounding).
    verbose : bool, default False
        Show a progress bar over labels.
    scheduler : optional
        Where the labels' models are trained, one grid cell per label: None (default: this process, as
        n_jobs says), "serial", "processes[:N]", "dask-local[:N]" (a local Dask cluster), a Dask scheduler address or a
        ``distributed.Client``
        (hmmotion.parallel). Every scheduler gives the same bytes: each label trains on its own (as with
        n_jobs > 1), a Generator random_state is drawn from once and each label seeded from its name
        (hmmotion.parallel.derived_seed); an int or None is passed to every label unchanged.
    checkpoint : path-like, optional
        A directory keeping every finished label (hmmotion.parallel); a rerun resumes. Only with a scheduler.

    Attributes
    ----------
    classes_ : numpy.ndarray of object
        The labels, sorted.
    models_ : dict
        Label -> fitted GaussianHMM.

    Examples
    --------
    >>> import numpy as np
    >>> from hmmotion import HMMClassifier
    >>> rng = np.random.default_rng(0)
    >>> X = [np.cumsum(rng.normal(loc=s, size=(40, 2)), axis=0) for s in (-1, -1, 1, 1)]
    >>> clf = HMMClassifier(n_states=3, n_iter=5).fit(X, ["down", "down", "up", "up"])
    >>> clf.score(X, ["down", "down", "up", "up"])
    1.0
    """

    def __init__(
        self,
        n_states: int = 1,
        topology="left-to-right",
        covariance_type: str = "diag",
        n_iter: int = 100,
        tol: float = 1e-2,
        init: str = "auto",
        var_floor: float = 1e-3,
        skip: int = 0,
        require_end: bool = True,
        implementation: str = "scaling",
        params: str = "stmc",
        init_iter: int = 20,
        random_state=None,
        n_init: int = 1,
        n_jobs: int = 1,
        verbose: bool = False,
        scheduler=None,
        checkpoint=None,
    ):
        self.n_states = n_states
        self.topology = topology
        self.covariance_type = covariance_type
        self.n_iter = n_iter
        self.tol = tol
        self.init = init
        self.var_floor = var_floor
        self.skip = skip
        self.require_end = require_end
        self.implementation = implementation
        self.params = params
        self.init_iter = init_iter
        self.random_state = random_state
        self.n_init = n_init
        self.n_jobs = n_jobs
        self.verbose = verbose
        self.scheduler = scheduler
        self.checkpoint = checkpoint

    # fitted attributes: class-level None until fit (scikit-learn's convention: not set by __init__)
    classes_: np.ndarray = None  # type: ignore[assignment]
    models_: Dict[object, GaussianHMM] = None  # type: ignore[assignment]

    _per_label = (GaussianHMM, HMM_PARAMS)

    @property
    def hmm_params(self) -> dict:
        """Deprecated: the per-label model's parameters are the classifier's own (``get_params()``)."""
        return self._deprecated_params_view("hmm_params")

    def fit(self, sequences, labels) -> HMMClassifier:
        """Train one GaussianHMM per label on that label's sequences.

        Parameters
        ----------
        sequences : list of arrays of shape (T_i, D), or an object array of them
        labels : sequence of hashable labels, one per sequence

        Returns
        -------
        self

        Raises
        ------
        InvalidArgumentError
            For a bad parameter (named), bad sequences or a label count that does not match.
        """
        n_jobs = check_int(self.n_jobs, "n_jobs", 1)
        verbose = check_bool(self.verbose, "verbose")
        template = self._template()
        if self.scheduler is None and self.checkpoint is not None:
            raise InvalidArgumentError("checkpoint: needs a scheduler (e.g. scheduler='serial')")
        if self.scheduler is not None:
            from hmmotion import parallel

            parallel.check_scheduler(self.scheduler)
        seqs = as_sequences(sequences, arg="sequences")
        labels = list(labels)
        if len(labels) != len(seqs):
            raise InvalidArgumentError(f"labels: expected one label per sequence ({len(seqs)}), got {len(labels)}")
        classes = sorted(set(labels), key=lambda c: (str(type(c)), c))
        groups: Dict[object, List[np.ndarray]] = {c: [] for c in classes}
        for s, l in zip(seqs, labels):
            groups[l].append(s)

        if self.scheduler is not None:
            self.models_ = dict(zip(classes, self._fit_cells(template, classes, groups, verbose)))
        elif n_jobs == 1 and not verbose and template._validate_params()["init"] == "htk":
            # every label's model in one compiled call, their sequences sharing the lockstep E-step's lanes
            self.models_ = dict(zip(classes, self._fit_together(template, [groups[c] for c in classes])))
        else:

            def train(c):
                return c, clone(template).fit(groups[c])

            self.models_ = dict(self._map(train, classes, desc="training HMMs"))
        self.classes_ = np.array(classes, dtype=object)
        return self

    def _fit_cells(self, template: GaussianHMM, classes, groups, verbose: bool) -> List[GaussianHMM]:
        """One grid cell per label on the scheduler's executor (hmmotion.parallel); models in `classes` order."""
        from hmmotion.parallel import Cell, derived_seed, draw_entropy, run_grid

        params = template.get_params(deep=False)
        rs = params.get("random_state")
        entropy = draw_entropy(rs) if isinstance(rs, (np.random.Generator, np.random.RandomState)) else None
        cells = []
        for c in classes:
            q = dict(params)
            if entropy is not None:
                q["random_state"] = derived_seed(entropy, ("label", repr(c)))
            cells.append(Cell(("label", c), _label_cell, (q, groups[c])))
        texts = run_grid(cells, self.scheduler, desc="training HMMs", progress=verbose, checkpoint=self.checkpoint)
        return [GaussianHMM.from_json(t) for t in texts]

    def _fit_together(self, template: GaussianHMM, groups: List[List[np.ndarray]]) -> List[GaussianHMM]:
        """GaussianHMM.fit for every group at once (hmmotion._core.train_many): the same models as fitting each
        group on its own, to rounding."""
        p = template._validate_params()
        ests = [clone(template) for _ in groups]
        d = groups[0][0].shape[1]
        models = [est._new_model(d, p) for est in ests]
        results = self._train_many(models, groups, p)
        for est, model, (history, n_done, converged, passes, init_converged, durations) in zip(ests, models, results):
            monitor = ConvergenceMonitor(tol=p["tol"], n_iter=p["n_iter"])
            monitor.init_passes, monitor.init_converged = passes, init_converged
            monitor.history, monitor.iter, monitor.converged = list(history), n_done, converged
            est._model, est.monitor_, est.durations_ = model, monitor, durations
        return ests

    @staticmethod
    def _train_many(models, groups, p: dict):
        """The one compiled call that trains every label's model (GaussianHMM._train for many)."""
        return _core.train_many(
            models,
            groups,
            p["var_floor"],
            p["init"],
            p["init_iter"],
            p["n_iter"],
            p["tol"],
            p["implementation"],
            p["params"],
        )

    def _map(self, fn, items, desc):
        bar = None
        n_jobs = check_int(self.n_jobs, "n_jobs", 1)
        if check_bool(self.verbose, "verbose"):
            from hmmotion._progress import bar as progress_bar

            bar = progress_bar(True, len(items), desc, "label")
        try:
            if n_jobs == 1:
                out = []
                for it in items:
                    out.append(fn(it))
                    if bar is not None:
                        bar.update(1)
                return out
            with ThreadPoolExecutor(n_jobs) as pool:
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
            raise NotFittedError("classifier: not fitted yet; call fit() first")

    def score_per_label(self, sequences, dims: Optional[Sequence[int]] = None) -> np.ndarray:
        """Log-likelihood of each sequence under each label's model.

        Parameters
        ----------
        sequences : list of arrays of shape (T_i, D)
        dims : sequence of int, optional
            The sequences hold only these dimensions of the models (partial observation, marginal Gaussians).

        Returns
        -------
        numpy.ndarray of shape (N, n_labels)
            Columns in `classes_` order.
        """
        self._require()
        seqs = as_sequences(sequences, arg="sequences")
        if check_int(self.n_jobs, "n_jobs", 1) == 1 and not check_bool(
            self.verbose, "verbose"
        ):  # one compiled call for every label's model
            return GaussianHMM.score_models([self.models_[c] for c in self.classes_], seqs, dims=dims)
        cols = self._map(lambda c: self.models_[c].score_many(seqs, dims=dims), list(self.classes_), desc="scoring")
        return np.stack(cols, axis=1)

    def predict_proba(self, sequences, dims=None) -> np.ndarray:
        """Posterior over labels with equal priors, shape (N, n_labels), columns in `classes_` order."""
        ll = self.score_per_label(sequences, dims)
        ll = ll - ll.max(axis=1, keepdims=True)
        p = np.exp(ll)
        return p / p.sum(axis=1, keepdims=True)

    def predict(self, sequences, dims=None) -> np.ndarray:
        """The label of each sequence (its model's log-likelihood is the largest), shape (N,)."""
        ll = self.score_per_label(sequences, dims)
        return self.classes_[ll.argmax(axis=1)]

    def rank(self, sequence, top_k: Optional[int] = None, dims=None) -> List[Tuple[object, float]]:
        """The labels of one sequence, best first.

        Parameters
        ----------
        sequence : array of shape (T, D)
        top_k : int, optional
            Keep the best top_k.
        dims : sequence of int, optional
            As in ``score_per_label``.

        Returns
        -------
        list of (label, float)
            Label and log-likelihood.
        """
        ll = self.score_per_label([sequence], dims)[0]
        order = np.argsort(-ll, kind="stable")
        if top_k is not None:
            order = order[: check_int(top_k, "top_k", 1)]
        return [(self.classes_[i], float(ll[i])) for i in order]

    # ---- files ------------------------------------------------------------------------------------------
    def save(self, path) -> None:
        """Write the classifier as one versioned JSON file ("type": "hmm_classifier"), atomically.

        Each label's model is stored as a GaussianHMM document (the format of GaussianHMM.save). Labels must be
        JSON values: str, int, float or bool.

        Raises
        ------
        NotFittedError
            Before fit.
        InvalidArgumentError
            For a label JSON cannot hold.
        """
        path = check_path(path)
        self._require()
        labels: List[Any] = []
        for c in self.classes_:
            if isinstance(c, (bool, np.bool_)):
                labels.append(bool(c))
            elif isinstance(c, (int, np.integer)):
                labels.append(int(c))
            elif isinstance(c, (float, np.floating)):
                labels.append(float(c))
            elif isinstance(c, str):
                labels.append(c)
            else:
                raise InvalidArgumentError(
                    f"classes_: label {c!r} ({type(c).__name__}) cannot be saved; "
                    f"expected str, int, float or bool labels"
                )
        params = self.get_params(deep=False)
        params.pop("random_state", None)  # not JSON (a Generator); not needed to use the models
        params.pop("scheduler", None)  # where it was trained (a Client is not JSON); not part of the model
        params.pop("checkpoint", None)
        if not isinstance(params["topology"], str):
            params["topology"] = np.asarray(params["topology"], dtype=float).tolist()
        write_document(
            path,
            "hmm_classifier",
            FORMAT_VERSION,
            {
                "params": params,
                "classes": labels,
                "models": [json.loads(self.models_[c].to_json()) for c in self.classes_],
            },
        )

    @classmethod
    def load(cls, path) -> HMMClassifier:
        """Read a file written by save(); ModelFileError (naming the file) for a bad one."""
        path = check_path(path)
        doc = read_document(path, "hmm_classifier", FORMAT_VERSION)
        classes, models = doc.get("classes"), doc.get("models")
        if not isinstance(classes, list) or not isinstance(models, list) or not classes or len(classes) != len(models):
            raise ModelFileError(f"{path}: expected non-empty lists 'classes' and 'models' of one length")
        params = doc.get("params") or {}
        if not isinstance(params, dict):
            raise ModelFileError(f"{path}: 'params': expected an object")
        try:
            out = cls(**params)
            out._template()
        except (InvalidArgumentError, TypeError, ValueError) as e:
            raise ModelFileError(f"{path}: params: {e}") from None
        fitted = {}
        for i, (c, sub) in enumerate(zip(classes, models)):
            try:
                fitted[c] = GaussianHMM.from_json(dumps(sub))
            except (ModelFileError, InvalidArgumentError, TypeError) as e:
                raise ModelFileError(f"{path}: models[{i}] (label {c!r}): {e}") from None
        out.models_ = fitted
        out.classes_ = np.array(list(classes), dtype=object)
        return out


def _label_cell(params: dict, sequences) -> str:
    """Grid cell ("label", c) of HMMClassifier.fit: that label's GaussianHMM, as its model file's JSON text."""
    return GaussianHMM(**params).fit(sequences).to_json()
