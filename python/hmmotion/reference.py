"""Reference-point-dependent HMMs (seed 000): learn which object a motion is relative to, generate and recognise.

A motion such as "place-on" is a trajectory described in an intrinsic coordinate system C_k(x^r) whose
reference point x^r is not given: it may be any static object of the scene (C1, C2), the trajector's first
position (C3) or the scene centre (C4). ReferencePointHMM learns, from a few demonstrations of one motion,

- per coordinate-system type k, an HMM over [x, x', x''] in that frame together with a weight per
  demonstration over its candidate landmarks (reference-point-weighted EM, seed 000 eq. 8 and eqs. A.7-A.13;
  C++ hmmotion::learning::reference_em),
- the type k by the largest objective of seed 000 eq. 9 (brute force over the types, compared per frame),
- the number of states by leave-one-out cross-validation over a grid (seed 000 sec. 3.1, default {6, 10, 14, 18}),

and then generates the maximum-likelihood trajectory (MLPG, seed 000 sec. 3.2) from a start point for a new scene,
or scores an observed one. MotionRecognizer holds one per motion label and ranks (label, reference object)
pairs for an observation (seed 000 eqs. 12-13).

Frame types are the builtin "C1".."C4" (see hmmotion._core.frames and cpp/include/hmmotion/frames/frames.hpp
for their exact definitions, 2-D and 3-D) or user-defined FrameType objects.
"""

from __future__ import annotations

import json
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from hmmotion import _core
from hmmotion._base import BaseEstimator, ClassifierMixin, NotFittedError, PerLabelMixin, clone
from hmmotion._core import InvalidArgumentError, ModelFileError
from hmmotion._files import as_float, check_path, dumps, read_document, write_document
from hmmotion._validation import INT32_MAX, check_choice, check_float, check_int
from hmmotion.hmm import GaussianHMM
from hmmotion.scenes import Demonstration, LandmarkScene, as_scene, check_index
from hmmotion.trajectory import STANDARD_WINDOWS

_frames = _core.frames
_learning = _core.learning

BUILTIN_FRAME_TYPES = ("C1", "C2", "C3", "C4")
FORMAT_VERSION = 1


@dataclass(frozen=True)
class FrameType:
    """A type of intrinsic coordinate system (seed 000 section 2.2).

    Parameters
    ----------
    name : str
        Unique name (the builtins are "C1".."C4").
    uses_landmark : bool
        True if the frame depends on a static object of the scene (the learner then weighs every candidate
        object per demonstration); False if it is fixed by x(0) and the scene centre.
    make : callable
        make(landmark (d,) or None, x0 (d,), centre (d,)) -> (origin (d,), axes (d, d)), axes orthonormal with
        column j = axis j in scene coordinates.
    """

    name: str
    uses_landmark: bool
    make: Callable

    def frame(self, landmark, x0, centre) -> Tuple[np.ndarray, np.ndarray]:
        """(origin (d,), axes (d, d)) from ``make``, checked (InvalidArgumentError for a bad frame)."""
        origin, axes = self.make(landmark, x0, centre)
        origin = np.ascontiguousarray(origin, dtype=np.float64).reshape(-1)
        axes = np.ascontiguousarray(axes, dtype=np.float64)
        try:
            _frames.check_frame(origin, axes)
        except InvalidArgumentError as e:
            raise InvalidArgumentError(f"frame_types[{self.name!r}]: make() returned a bad frame ({e})") from None
        return origin, axes


def builtin_frame_type(name: str) -> FrameType:
    """The FrameType of a builtin "C1".."C4" (cpp/include/hmmotion/frames/frames.hpp defines them).

    Parameters
    ----------
    name : str
        "C1".."C4" (any case).

    Returns
    -------
    FrameType
    """
    name = check_choice(str(name).upper(), "frame_type", BUILTIN_FRAME_TYPES)

    def make(landmark, x0, centre, _n=name):
        return _frames.make_frame(_n, landmark, x0, centre)

    return FrameType(name, bool(_frames.uses_landmark(name)), make)


def _frame_types(frame_types) -> List[FrameType]:
    if isinstance(frame_types, (str, FrameType)):
        frame_types = [frame_types]
    try:
        items = list(frame_types)
    except TypeError:
        raise InvalidArgumentError(
            f'frame_types: expected a list of "C1".."C4" or FrameType, got {frame_types!r}'
        ) from None
    if not items:
        raise InvalidArgumentError("frame_types: expected at least one frame type")
    out = []
    for i, t in enumerate(items):
        if isinstance(t, FrameType):
            if not callable(t.make):
                raise InvalidArgumentError(f"frame_types[{i}]: make must be callable")
            out.append(t)
        elif isinstance(t, str):
            try:
                out.append(builtin_frame_type(t))
            except InvalidArgumentError:
                raise InvalidArgumentError(
                    f"frame_types[{i}]: expected one of {BUILTIN_FRAME_TYPES} or a FrameType, got {t!r}"
                ) from None
        else:
            raise InvalidArgumentError(f"frame_types[{i}]: expected a name or a FrameType, got {type(t).__name__}")
    names = [t.name for t in out]
    if len(set(names)) != len(names):
        raise InvalidArgumentError(f"frame_types: names must be unique, got {names}")
    return out


def _check_demos(demos, arg: str = "demos") -> List[Demonstration]:
    if isinstance(demos, Demonstration):
        demos = [demos]
    try:
        demos = list(demos)
    except TypeError:
        raise InvalidArgumentError(f"{arg}: expected a list of Demonstration, got {type(demos).__name__}") from None
    if not demos:
        raise InvalidArgumentError(f"{arg}: expected at least one demonstration")
    for i, d in enumerate(demos):
        if not isinstance(d, Demonstration):
            raise InvalidArgumentError(f"{arg}[{i}]: expected a Demonstration, got {type(d).__name__}")
        if d.dim != demos[0].dim:
            raise InvalidArgumentError(f"{arg}[{i}]: expected {demos[0].dim}-D positions like {arg}[0], got {d.dim}-D")
    return demos


def _model_dt(demos) -> float:
    """The frame period a model learned from ``demos`` generates at: their median sampling period (each
    demonstration's features use its own period, so recordings at different rates train one model)."""
    return float(np.median([float(d.dt) for d in demos]))


def _candidates(ft: FrameType, scene: LandmarkScene, trajector: int, y: np.ndarray, x0=None):
    """(reference indices, features in each candidate frame) of one demonstration or observation."""
    x0 = scene.objects[trajector] if x0 is None else x0
    refs: List[Optional[int]]
    if ft.uses_landmark:
        refs = [int(k) for k in scene.landmarks(trajector)]
        frames = [ft.frame(scene.objects[k], x0, scene.centre) for k in refs]
    else:
        refs = [None]
        frames = [ft.frame(None, x0, scene.centre)]
    return refs, [_frames.to_frame(o, R, y) for o, R in frames]


class ReferencePointHMM(BaseEstimator):
    """A motion learned with its reference point and intrinsic coordinate system (seed 000).

    Parameters are stored unchanged by ``__init__`` and checked by ``fit`` (scikit-learn's convention).

    Parameters
    ----------
    frame_types : list of str or FrameType, optional
        Names "C1".."C4" and/or FrameType objects; None = every builtin type that applies to the data (C1 and
        C2 need at least one object besides the trajector in every scene).
    n_states : int or sequence of int, default (6, 10, 14, 18)
        A state count, or a grid searched by leave-one-out cross-validation (seed 000 section 3.1).
    select_n_states : int, optional
        The state count used to compare the frame types (seed 000 eq. 9); default the grid's middle.
    covariance_type : {"diag", "full"}, default "diag"
    n_iter : int, default 30
        EM stops after n_iter iterations ...
    tol : float, default 1e-4
        ... or when the objective (seed 000 eq. 8) gains less than tol per frame.
    var_floor : float, default 1e-3
        Variance floor relative to the data's global variance (HTK's vFloor).
    prune : float, default 1e-20
        Candidates whose weight falls below this are dropped for good (0 = exact EM over all); below 1e-3.
    init_iter : int, default 20
        Viterbi re-segmentation passes of the HTK-style initialisation.
    n_starts : int, default 2
        Besides the paper's uniform initial weights, EM also starts from this many hard landmark assignments
        that make the demonstrations most alike (a k-means search over time-normalised paths in each candidate
        frame); the run with the largest objective wins. 0 = the paper's uniform start only.
    n_jobs : int, default 1
        Threads for the cross-validation folds (the C++ EM releases the GIL). Results do not depend on it.
    verbose : bool, default False
        Show progress (tqdm).
    scheduler : optional
        Where the model-selection grid's cells (one per frame type, then one per state count x left-out
        demonstration) run: None (default, this process, threads with n_jobs), "serial", "processes[:N]", a
        Dask scheduler address or a ``distributed.Client`` (hmmotion.parallel). Results do not depend on it.
    checkpoint : path-like, optional
        A directory keeping every finished cell (hmmotion.parallel); a rerun of the same fit resumes from it.
        Only with a scheduler.

    Attributes
    ----------
    hmm_ : GaussianHMM
        The motion's HMM over [x, x', x''] in its intrinsic frame.
    frame_type_ : str
        The selected coordinate-system type (seed 000 eq. 9).
    n_states_ : int
        The selected state count.
    type_scores_, cv_scores_ : dict
        Objective per frame type, cross-validated log-likelihood per frame per state count.
    reference_weights_ : list of numpy.ndarray
        Per demonstration, the weight of each candidate landmark (seed 000 eq. A.8).
    landmarks_ : list of int or None
        The landmark each demonstration was found relative to (None for C3/C4).
    """

    def __init__(
        self,
        frame_types=None,
        n_states=(6, 10, 14, 18),
        select_n_states: Optional[int] = None,
        covariance_type: str = "diag",
        n_iter: int = 30,
        tol: float = 1e-4,
        var_floor: float = 1e-3,
        prune: float = 1e-20,
        init_iter: int = 20,
        n_starts: int = 2,
        n_jobs: int = 1,
        verbose: bool = False,
        scheduler=None,
        checkpoint=None,
    ):
        self.frame_types = frame_types
        self.n_states = n_states
        self.select_n_states = select_n_states
        self.covariance_type = covariance_type
        self.n_iter = n_iter
        self.tol = tol
        self.var_floor = var_floor
        self.prune = prune
        self.init_iter = init_iter
        self.n_starts = n_starts
        self.n_jobs = n_jobs
        self.verbose = verbose
        self.scheduler = scheduler
        self.checkpoint = checkpoint

    #: the fitted model: class-level None until fit (scikit-learn's convention: not set by __init__)
    hmm_: GaussianHMM = None  # type: ignore[assignment]

    # ---- parameters ---------------------------------------------------------------------------------------
    def _validate_params(self) -> dict:
        """The parameters checked and normalised (frame types as FrameType objects, the state grid as a sorted
        tuple); InvalidArgumentError naming the first bad one."""
        p: Dict[str, Any] = {"frame_types": None if self.frame_types is None else _frame_types(self.frame_types)}
        n_states = self.n_states
        grid = [n_states] if isinstance(n_states, (int, np.integer)) else list(n_states)
        if not grid:
            raise InvalidArgumentError("n_states: expected a state count or a non-empty grid of them")
        p["n_states"] = tuple(
            sorted({check_int(int(n) if isinstance(n, np.integer) else n, "n_states", 1) for n in grid})
        )
        p["select_n_states"] = (
            None if self.select_n_states is None else check_int(self.select_n_states, "select_n_states", 1)
        )
        p["covariance_type"] = check_choice(self.covariance_type, "covariance_type", ("diag", "full"))
        p["n_iter"] = check_int(self.n_iter, "n_iter", 0, INT32_MAX)
        p["tol"] = self.tol if self.tol == float("-inf") else check_float(self.tol, "tol", 0.0)
        p["var_floor"] = check_float(self.var_floor, "var_floor", 0.0)
        p["prune"] = check_float(self.prune, "prune", 0.0)
        if p["prune"] >= 1e-3:
            raise InvalidArgumentError(f"prune: expected a weight threshold below 1e-3, got {p['prune']}")
        p["init_iter"] = check_int(self.init_iter, "init_iter", 0, INT32_MAX)
        p["n_starts"] = check_int(self.n_starts, "n_starts", 0, 10**6)
        p["n_jobs"] = check_int(self.n_jobs, "n_jobs", 1)
        p["verbose"] = bool(self.verbose)
        return p

    def _params(self) -> dict:
        """The checked parameters as a model file keeps them (metadata.reference_point.params)."""
        return self._validate_params()

    # ---- learning ---------------------------------------------------------------------------------------
    def _em_once(self, cands, n_states: int, weights):
        """One reference-point-weighted EM run (seed 000 eq. 8, eqs. A.7-A.13); see _em_once below."""
        return _em_once(self._p, cands, n_states, weights)

    def _em(self, ft_data, idx, n_states: int, starts=None):
        """Weighted EM for one frame type on the demonstrations `idx`; see _em_best below."""
        return _em_best(self._p, [ft_data[i] for i in idx], self._dim, n_states, starts)

    def fit(self, demos: Sequence[Demonstration], y=None) -> ReferencePointHMM:
        """Learn from demonstrations of one motion (seed 000 section 3.1).

        Stages: the frame type by the largest objective (seed 000 eq. 9), the state count by leave-one-out
        cross-validation, the final model on every demonstration.

        Parameters
        ----------
        demos : list of Demonstration
            All of the same dimension. Each may have its own sampling period ``dt`` (real recordings do): its
            velocities and accelerations are computed with it, and the model generates at the median period.
        y : ignored
            For scikit-learn's API.

        Returns
        -------
        self

        Raises
        ------
        InvalidArgumentError
            For a bad parameter (named), bad demonstrations, or a frame type the scenes cannot support.
        """
        self._p = self._validate_params()
        ex = self._executor()
        try:
            return self._fit(demos, ex)
        finally:
            if ex is not None and ex is not self.scheduler:
                ex.close()

    def _fit(self, demos, ex) -> ReferencePointHMM:
        """fit() on the executor `ex` (None: this process, as before issue 18)."""
        p = self._p
        grid_run = None
        if ex is not None:
            verbose, checkpoint = bool(self.verbose), self.checkpoint

            def grid_run(cells, desc):
                return ex.map(cells, desc=desc, progress=verbose, checkpoint=checkpoint)

        demos = _check_demos(demos)
        types = self._usable_frame_types(demos, p["frame_types"])
        T_min = min(d.n_frames for d in demos)
        grid = [n for n in p["n_states"] if n <= T_min]
        if not grid:
            raise InvalidArgumentError(
                f"n_states: every state count in {p['n_states']} exceeds the shortest demonstration ({T_min} frames)"
            )
        self._dim = demos[0].dim
        data = self._candidate_features(demos, types)
        frames_total = float(sum(d.n_frames for d in demos))
        n_sel = p["select_n_states"] if p["select_n_states"] is not None else grid[(len(grid) - 1) // 2]
        n_sel = min(n_sel, T_min)
        L = len(demos)
        bar = _progress(
            p["verbose"], len(types) + (len(grid) * L if len(grid) > 1 and L > 1 else 0) + 1, "reference-point HMM"
        )
        try:
            best, fits, scores, histories = self._select_frame_type(types, data, n_sel, frames_total, bar, grid_run)
            zs = data[best.name][1]
            # the landmark assignment found with every demonstration: a start for the CV folds and the final fit
            found = tuple(int(np.argmax(w)) for w in fits[best.name][1]["weights"])
            n_best, cv = self._select_n_states(demos, zs, grid, n_sel, found, bar, grid_run)
            if n_best == n_sel:
                model, res = fits[best.name]
            else:
                model, res = self._em(zs, list(range(L)), n_best, starts=[found])
                histories[best.name] = _history(res, frames_total)
            bar.update(1)
        finally:
            bar.close()
        self._set_fitted(demos, best, data[best.name][0], zs, model, res, int(n_best), scores, cv, histories)
        return self

    @staticmethod
    def _usable_frame_types(demos, types) -> List[FrameType]:
        """The frame types to compare: the given ones, or every builtin the scenes support."""
        no_landmark = [i for i, d in enumerate(demos) if len(d.scene.landmarks(d.trajector)) == 0]
        if types is None:
            types = [builtin_frame_type(t) for t in BUILTIN_FRAME_TYPES]
            if no_landmark:
                types = [t for t in types if not t.uses_landmark]
        elif no_landmark and any(t.uses_landmark for t in types):
            i = no_landmark[0]
            name = next(t.name for t in types if t.uses_landmark)
            raise InvalidArgumentError(
                f"demos[{i}].scene: frame type {name} needs at least one static object besides the trajector; "
                f"the scene has {demos[i].scene.n_objects} object(s)"
            )
        return types

    @staticmethod
    def _candidate_features(demos, types) -> Dict[str, Tuple[list, list]]:
        """Per frame type name: (candidate references per demonstration, features in each candidate frame)."""
        feats = [d.features() for d in demos]
        data = {}
        for ft in types:
            refs, zs = [], []
            for d, y in zip(demos, feats):
                r, z = _candidates(ft, d.scene, d.trajector, y, x0=d.positions[0])
                refs.append(r)
                zs.append(z)
            data[ft.name] = (refs, zs)
        return data

    def _executor(self):
        """None (this process, today's loops) or the hmmotion.parallel executor ``scheduler`` names (opened once
        per fit); checks scheduler and checkpoint."""
        if self.scheduler is None:
            if self.checkpoint is not None:
                raise InvalidArgumentError("checkpoint: needs a scheduler (e.g. scheduler='serial')")
            return None
        from hmmotion import parallel

        return parallel.get_executor(self.scheduler)

    def _select_frame_type(self, types, data, n_sel: int, frames_total: float, bar, grid_run=None):
        """Stage 1: every frame type at one state count; the best by seed 000 eq. 9 (brute force).
        Returns (best type, {name: (model, result)}, {name: objective per frame}, {name: history})."""
        everyone = list(range(len(next(iter(data.values()))[1])))
        fits, scores, histories = {}, {}, {}
        cell_fits = None
        if grid_run is not None:
            from hmmotion.parallel import Cell

            q = _em_params(self._p)
            cells = [
                Cell(("frame_type", ft.name), _frame_type_cell, (q, data[ft.name][1], self._dim, n_sel)) for ft in types
            ]
            cell_fits = [(_core.HMMModel.from_json(text)[0], res) for text, res in grid_run(cells, "frame types")]
        for k, ft in enumerate(types):
            model, res = self._em(data[ft.name][1], everyone, n_sel) if cell_fits is None else cell_fits[k]
            fits[ft.name] = (model, res)
            scores[ft.name] = float(res["history"][-1]) / frames_total
            histories[ft.name] = _history(res, frames_total)
            bar.update(1)
        best = max(types, key=lambda t: scores[t.name])
        return best, fits, scores, histories

    def _select_n_states(self, demos, zs, grid, n_sel: int, found, bar, grid_run=None) -> Tuple[int, Dict[int, float]]:
        """Stage 2: the state count by leave-one-out cross-validation (seed 000 section 3.1).
        Returns (state count, {state count: held-out log-likelihood per frame})."""
        L = len(demos)
        if not (len(grid) > 1 and L > 1):
            return (grid[0] if len(grid) == 1 else n_sel), {}
        everyone = list(range(L))

        def fold(args):
            n, j = args
            rest = [i for i in everyone if i != j]
            model, _ = self._em(zs, rest, n, starts=[tuple(found[i] for i in rest)])
            ll, _ = _learning.reference_log_likelihood(model, [zs[j]], None)
            return n, float(ll) / demos[j].n_frames

        jobs = [(n, j) for n in grid for j in everyone]
        if grid_run is not None:
            from hmmotion.parallel import Cell

            q = _em_params(self._p)
            cells = [
                Cell(("n_states", n, "fold", j), _fold_cell, (q, zs, self._dim, n, j, tuple(found), demos[j].n_frames))
                for n, j in jobs
            ]
            results = list(zip([n for n, _ in jobs], grid_run(cells, "state counts x folds")))
            bar.update(len(jobs))
        elif self._p["n_jobs"] > 1:
            with ThreadPoolExecutor(self._p["n_jobs"]) as ex:
                results = list(ex.map(fold, jobs))
        else:
            results = []
            for job in jobs:
                results.append(fold(job))
                bar.update(1)
        cv = {n: float(np.mean([v for m, v in results if m == n])) for n in grid}
        return max(grid, key=lambda n: cv[n]), cv

    def _set_fitted(self, demos, best: FrameType, refs, zs, model, res, n_best: int, scores, cv, histories) -> None:
        """Stage 3: the fitted attributes from the final model (its Viterbi durations on each demonstration's
        most likely candidate)."""
        p = self._p
        weights = [np.asarray(w, dtype=np.float64) for w in res["weights"]]
        best_z = [z[int(np.argmax(w))] for z, w in zip(zs, weights)]
        hmm = GaussianHMM(
            n_best,
            covariance_type=p["covariance_type"],
            n_iter=p["n_iter"],
            var_floor=p["var_floor"],
            init_iter=p["init_iter"],
        )
        hmm._model = model
        hmm.durations_ = self._mean_viterbi_durations(model, best_z)
        hmm.feature_layout_ = {
            "static_dim": demos[0].dim,
            "windows": [list(w) for w in STANDARD_WINDOWS],
            "dt": _model_dt(demos),
        }
        self.hmm_ = hmm
        self.frame_type_ = best.name
        self._frame_type = best
        self.n_states_ = n_best
        self.dim_ = demos[0].dim
        self.dt_ = _model_dt(demos)
        self.type_scores_ = scores
        self.cv_scores_ = cv
        self.candidates_ = [np.asarray([] if r == [None] else r, dtype=np.int64) for r in refs]
        self.reference_weights_ = weights
        self.landmarks_ = [None if not best.uses_landmark else int(r[int(np.argmax(w))]) for r, w in zip(refs, weights)]
        self.history_ = histories[best.name]
        self.histories_ = histories
        self.converged_ = bool(res["converged"])

    @staticmethod
    def _mean_viterbi_durations(model, sequences) -> np.ndarray:
        """Mean frames per visit to each state along the Viterbi alignment (compiled)."""
        return model.mean_viterbi_durations(sequences, None)

    # ---- use ------------------------------------------------------------------------------------------
    def _require(self):
        if self.hmm_ is None:
            raise NotFittedError("model: not fitted yet; call fit() first")

    @property
    def uses_landmark(self) -> bool:
        """Whether the learned frame type depends on a landmark (C1/C2)."""
        self._require()
        return self._frame_type.uses_landmark

    def frame(self, scene, trajector: int, reference: Optional[int] = None, x0=None):
        """This motion's intrinsic frame in a scene.

        Parameters
        ----------
        scene : LandmarkScene or array of shape (n_objects, d)
        trajector : int
            Index of the moving object.
        reference : int, optional
            Index of the reference object (required for a landmark frame type, C1/C2).
        x0 : array of shape (d,), optional
            The trajector's start; default its position in the scene.

        Returns
        -------
        (numpy.ndarray of shape (d,), numpy.ndarray of shape (d, d))
            Origin and axes (column j = axis j in scene coordinates).
        """
        self._require()
        scene = as_scene(scene)
        if scene.dim != self.dim_:
            raise InvalidArgumentError(
                f"scene: expected {self.dim_}-D objects like the training data, got {scene.dim}-D"
            )
        trajector = check_index(trajector, scene.n_objects, "trajector")
        x0 = scene.objects[trajector] if x0 is None else x0
        if self._frame_type.uses_landmark:
            if reference is None:
                raise InvalidArgumentError(
                    f"reference: this motion is relative to a landmark ({self.frame_type_}); give the object index"
                )
            reference = check_index(reference, scene.n_objects, "reference")
            if reference == trajector:
                raise InvalidArgumentError("reference: expected an object other than the trajector")
            return self._frame_type.frame(scene.objects[reference], x0, scene.centre)
        return self._frame_type.frame(None, x0, scene.centre)

    def generate(
        self, scene, trajector: int, reference: Optional[int] = None, n_frames: Optional[int] = None, durations=None
    ) -> np.ndarray:
        """The maximum-likelihood trajectory (MLPG, seed 000 section 3.2) of the trajector in a scene.

        Parameters
        ----------
        scene, trajector, reference
            As in ``frame`` (reference is ignored for C3/C4).
        n_frames : int, optional
            Length (default: the mean Viterbi state durations of the training data).
        durations : optional
            As in hmmotion.trajectory.generate.

        Returns
        -------
        numpy.ndarray of shape (T, d)
            Positions in the scene frame, starting exactly at the trajector's position.
        """
        o, R = self.frame(scene, trajector, reference)
        scene = as_scene(scene)
        start = (scene.objects[trajector] - o) @ R
        z = self.hmm_.generate(n_frames=n_frames, durations=durations, start=start)
        return z @ R.T + o

    def _features_in(self, demo: Demonstration, reference: Optional[int]):
        o, R = self.frame(demo.scene, demo.trajector, reference, x0=demo.positions[0])
        return _frames.to_frame(o, R, demo.features())

    def score(self, demo: Demonstration, reference: Optional[int] = None) -> float:
        """log P(Y | r, k, lambda) of an observed demonstration seen from object `reference` (seed 000 eq. 13).

        Parameters
        ----------
        demo : Demonstration
        reference : int, optional
            The reference object (for C1/C2).

        Returns
        -------
        float
        """
        self._require()
        if not isinstance(demo, Demonstration):
            raise InvalidArgumentError(f"demo: expected a Demonstration, got {type(demo).__name__}")
        return float(self.hmm_._require().score(self._features_in(demo, reference), "scaling"))

    def score_references(self, demo: Demonstration) -> List[Tuple[Optional[int], float]]:
        """The log-likelihood of a demonstration from every candidate reference (seed 000 eq. 13).

        Returns
        -------
        list of (int or None, float)
            (reference object, log-likelihood); one entry with None for C3/C4; -inf for a demonstration shorter
            than the model's minimum length.
        """
        self._require()
        if not isinstance(demo, Demonstration):
            raise InvalidArgumentError(f"demo: expected a Demonstration, got {type(demo).__name__}")
        if demo.dim != self.dim_:
            raise InvalidArgumentError(
                f"demo: expected {self.dim_}-D positions like the training data, got {demo.dim}-D"
            )
        refs, zs = _candidates(self._frame_type, demo.scene, demo.trajector, demo.features(), x0=demo.positions[0])
        if not refs:
            return []
        if demo.n_frames < self.hmm_.min_length:
            return [(r, float("-inf")) for r in refs]
        ll = self.hmm_._require().score_many(zs, "scaling")
        return list(zip(refs, (float(v) for v in ll)))

    # ---- files ------------------------------------------------------------------------------------------
    def _document(self) -> dict:
        self._require()
        md = self.hmm_._metadata()
        md["reference_point"] = {
            "version": FORMAT_VERSION,
            "frame_type": self.frame_type_,
            "uses_landmark": self._frame_type.uses_landmark,
            "n_states": self.n_states_,
            "dim": self.dim_,
            "dt": self.dt_,
            "type_scores": self.type_scores_,
            "cv_scores": {str(k): v for k, v in self.cv_scores_.items()},
            "training_landmarks": self.landmarks_,
            "params": {k: v for k, v in self._params().items() if k != "frame_types"},
        }
        return json.loads(self.hmm_._require().to_json(self.hmm_.durations_, dumps(md)))

    def to_json(self) -> str:
        """The model as the JSON text ``save`` writes."""
        return dumps(self._document())

    def save(self, path) -> None:
        """Write the model as a versioned hmmotion HMM file (JSON), atomically.

        metadata.reference_point holds the frame type, the selection results and the parameters; C++ reads the
        file with io::load_hmm.

        Parameters
        ----------
        path : str or os.PathLike

        Raises
        ------
        NotFittedError
            Before fit.
        ModelFileError
            When the file cannot be written.
        """
        path = check_path(path)
        self._require()
        self.hmm_._require().save(path, self.hmm_.durations_, dumps(self._document()["metadata"]))

    @classmethod
    def load(cls, path, frame_types: Sequence[FrameType] = ()) -> ReferencePointHMM:
        """Read a file written by ``save``.

        Parameters
        ----------
        path : str or os.PathLike
        frame_types : sequence of FrameType, optional
            The user-defined frame type the model uses, if any (matched by name).

        Returns
        -------
        ReferencePointHMM

        Raises
        ------
        ModelFileError
            For a bad file or an unknown frame type.
        """
        path = check_path(path)
        model, durations, md = _core.HMMModel.load(path)
        return cls._from_parts(model, durations, md, path, frame_types)

    @classmethod
    def from_json(cls, text: str, frame_types: Sequence[FrameType] = ()) -> ReferencePointHMM:
        """A model from the text ``to_json`` gives (as ``load``)."""
        model, durations, md = _core.HMMModel.from_json(text)
        return cls._from_parts(model, durations, md, "<string>", frame_types)

    @classmethod
    def _from_parts(cls, model, durations, md_text, origin, frame_types) -> ReferencePointHMM:
        hmm = GaussianHMM._from_parts(model, durations, md_text, origin)
        rp = json.loads(md_text).get("reference_point")
        if not isinstance(rp, dict):
            raise ModelFileError(f"{origin}: not a reference-point HMM (metadata.reference_point is missing)")
        try:
            if int(rp["version"]) > FORMAT_VERSION:
                raise ModelFileError(
                    f"{origin}: metadata.reference_point.version {rp['version']} is newer than "
                    f"this hmmotion reads ({FORMAT_VERSION}); upgrade hmmotion"
                )
            name = str(rp["frame_type"])
            user = {t.name: t for t in frame_types}
            if name in user:
                ft = user[name]
            elif name in BUILTIN_FRAME_TYPES:
                ft = builtin_frame_type(name)
            else:
                raise ModelFileError(f"{origin}: frame type {name!r} is user-defined; pass it in frame_types=")
            params = dict(rp.get("params") or {})
            if isinstance(params.get("tol"), str):  # "-inf", as dumps() writes it
                params["tol"] = as_float(params["tol"])
            if isinstance(params.get("n_states"), list):
                params["n_states"] = tuple(params["n_states"])
            out = cls(**params)
            out._validate_params()
            dim, dt = int(rp["dim"]), float(rp["dt"])
            if hmm.feature_layout_ is None or int(hmm.feature_layout_["static_dim"]) != dim or model.n_dims != 3 * dim:
                raise ModelFileError(f"{origin}: metadata.feature_layout does not match a {dim}-D motion")
            out.hmm_ = hmm
            out._frame_type = ft
            out.frame_type_ = name
            out.n_states_ = int(rp["n_states"])
            out.dim_, out.dt_ = dim, dt
            out.type_scores_ = {str(k): as_float(v) for k, v in dict(rp.get("type_scores") or {}).items()}
            out.cv_scores_ = {int(k): as_float(v) for k, v in dict(rp.get("cv_scores") or {}).items()}
            out.landmarks_ = list(rp.get("training_landmarks") or [])
            out.candidates_ = out.reference_weights_ = out.history_ = out.histories_ = None  # type: ignore[assignment]
            out.converged_ = None  # type: ignore[assignment]
        except ModelFileError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError, OverflowError, InvalidArgumentError) as e:
            raise ModelFileError(f"{origin}: metadata.reference_point: {e}") from None
        return out


#: the per-label ReferencePointHMM's parameters, as MotionRecognizer takes them (same names and defaults)
RPH_PARAMS = (
    "frame_types",
    "n_states",
    "select_n_states",
    "covariance_type",
    "n_iter",
    "tol",
    "var_floor",
    "prune",
    "init_iter",
    "n_starts",
    "verbose",
)


class MotionRecognizer(ClassifierMixin, PerLabelMixin, BaseEstimator):
    """One ReferencePointHMM per motion label; recognises (label, reference object) of an observation
    (seed 000 eqs. 12-13).

    Parameters
    ----------
    frame_types, n_states, select_n_states, covariance_type, n_iter, tol, var_floor, prune, init_iter, n_starts, \
verbose
        The parameters of every label's ReferencePointHMM (see ReferencePointHMM; same defaults).
    n_jobs : int, default 1
        Labels are learned on this many threads (each label's model on one).
    scheduler : optional
        Where the labels' model selections run, one grid cell per label: None (default, threads with n_jobs),
        "serial", "processes[:N]", "dask-local[:N]" (a local Dask cluster), a Dask scheduler address or a
        ``distributed.Client`` (hmmotion.parallel).
        The models do not depend on it (the same bytes).
    checkpoint : path-like, optional
        A directory keeping every finished label (hmmotion.parallel); a rerun resumes. Only with a scheduler.

    Attributes
    ----------
    models_ : dict
        Label (str) -> fitted ReferencePointHMM.
    classes_ : numpy.ndarray of object
        The labels, sorted.
    """

    def __init__(
        self,
        frame_types=None,
        n_states=(6, 10, 14, 18),
        select_n_states: Optional[int] = None,
        covariance_type: str = "diag",
        n_iter: int = 30,
        tol: float = 1e-4,
        var_floor: float = 1e-3,
        prune: float = 1e-20,
        init_iter: int = 20,
        n_starts: int = 2,
        verbose: bool = False,
        n_jobs: int = 1,
        scheduler=None,
        checkpoint=None,
    ):
        self.frame_types = frame_types
        self.n_states = n_states
        self.select_n_states = select_n_states
        self.covariance_type = covariance_type
        self.n_iter = n_iter
        self.tol = tol
        self.var_floor = var_floor
        self.prune = prune
        self.init_iter = init_iter
        self.n_starts = n_starts
        self.verbose = verbose
        self.n_jobs = n_jobs
        self.scheduler = scheduler
        self.checkpoint = checkpoint

    #: label -> fitted ReferencePointHMM: class-level None until fit (not set by __init__)
    models_: Dict[str, ReferencePointHMM] = None  # type: ignore[assignment]

    _per_label = (ReferencePointHMM, RPH_PARAMS)

    @property
    def kwargs(self) -> dict:
        """Deprecated: the per-label model's parameters are the recognizer's own (``get_params()``)."""
        return self._deprecated_params_view("kwargs")

    def fit(self, demos: Sequence[Demonstration], labels: Optional[Sequence] = None) -> MotionRecognizer:
        """Learn one ReferencePointHMM per label.

        Parameters
        ----------
        demos : list of Demonstration
        labels : sequence, optional
            One label per demonstration (made str); default each demonstration's `label`.

        Returns
        -------
        self
        """
        n_jobs = check_int(self.n_jobs, "n_jobs", 1)
        template = self._template()
        if self.scheduler is None and self.checkpoint is not None:
            raise InvalidArgumentError("checkpoint: needs a scheduler (e.g. scheduler='serial')")
        if self.scheduler is not None:
            from hmmotion import parallel

            parallel.check_scheduler(self.scheduler)
        demos = _check_demos(demos)
        if labels is None:
            labels = [d.label for d in demos]
            if any(l is None for l in labels):
                raise InvalidArgumentError("labels: give one label per demonstration, or set Demonstration.label")
        labels = [str(l) for l in labels]
        if len(labels) != len(demos):
            raise InvalidArgumentError(f"labels: expected {len(demos)} labels, got {len(labels)}")
        groups: Dict[str, List[Demonstration]] = {}
        for d, l in zip(demos, labels):
            groups.setdefault(l, []).append(d)

        def one(label):
            return label, clone(template).fit(groups[label])

        if self.scheduler is not None:
            from hmmotion.parallel import Cell, run_grid

            params = template.get_params(deep=False)
            user_types = template._validate_params()["frame_types"] or []
            names = sorted(groups)
            inner = {**params, "verbose": False}  # the grid's bar (one tick per label) replaces the per-fit bars
            cells = [Cell(("label", l), _label_cell, (inner, groups[l])) for l in names]
            outs = run_grid(
                cells, self.scheduler, desc="labels", progress=bool(self.verbose), checkpoint=self.checkpoint
            )
            self.models_ = {l: _from_label_cell(o, params, user_types) for l, o in zip(names, outs)}
        elif n_jobs > 1:
            with ThreadPoolExecutor(n_jobs) as ex:
                self.models_ = dict(ex.map(one, sorted(groups)))
        else:
            self.models_ = dict(one(l) for l in sorted(groups))
        return self

    @property
    def labels_(self) -> List[str]:
        """The learned labels, sorted."""
        self._require()
        return sorted(self.models_)

    @property
    def classes_(self) -> np.ndarray:
        """The learned labels, sorted (scikit-learn's name); NotFittedError before fit."""
        self._require()
        return np.array(self.labels_, dtype=object)

    def _require(self):
        if not self.models_:
            raise NotFittedError("model: not fitted yet; call fit() first")

    def recognize(self, demo: Demonstration, top_k: Optional[int] = None) -> List[Tuple[str, Optional[int], float]]:
        """Every learned motion and candidate reference, best first (seed 000 eqs. 12-13).

        Returns
        -------
        list of (label, reference object index or None, log-likelihood)
        """
        self._require()
        if not isinstance(demo, Demonstration):
            raise InvalidArgumentError(f"demo: expected a Demonstration, got {type(demo).__name__}")
        out = []
        for label in self.labels_:
            for ref, ll in self.models_[label].score_references(demo):
                out.append((label, ref, ll))
        out.sort(key=lambda t: -t[2])
        if top_k is not None:
            out = out[: check_int(top_k, "top_k", 1)]
        return out

    def predict_reference(self, demo: Demonstration) -> Tuple[str, Optional[int]]:
        """The best (label, reference object index or None) for one demonstration."""
        label, ref, _ = self.recognize(demo, top_k=1)[0]
        return label, ref

    def predict(self, demos) -> Any:
        """The best label of each demonstration, shape (N,) (a list of Demonstration).

        A single Demonstration still gives its (label, reference) pair, deprecated: use predict_reference.
        """
        self._require()
        if isinstance(demos, Demonstration):
            warnings.warn(
                "MotionRecognizer.predict(demo) for one Demonstration is deprecated; use "
                "predict_reference(demo) for (label, reference), predict([demos]) for labels",
                DeprecationWarning,
                stacklevel=2,
            )
            return self.predict_reference(demos)
        return np.array([self.predict_reference(d)[0] for d in _check_demos(demos)], dtype=object)

    def save(self, path) -> None:
        """One versioned JSON file holding every motion's model and the parameters; written atomically."""
        path = check_path(path)
        self._require()
        params = self._template()._params()
        params.pop("frame_types")
        params["n_jobs"] = check_int(self.n_jobs, "n_jobs", 1)
        write_document(
            path,
            "motion_recognizer",
            FORMAT_VERSION,
            {"params": params, "models": {l: m._document() for l, m in self.models_.items()}},
        )

    @classmethod
    def load(cls, path, frame_types: Sequence[FrameType] = ()) -> MotionRecognizer:
        """Read a file written by save(); user-defined frame types must be passed in `frame_types` (by name)."""
        path = check_path(path)
        doc = read_document(path, "motion_recognizer", FORMAT_VERSION)
        models = doc.get("models")
        if not isinstance(models, dict) or not models:
            raise ModelFileError(f"{path}: expected a non-empty object 'models'")
        params = dict(doc.get("params") or {})  # files before issue 14 have none: the defaults
        try:
            if isinstance(params.get("tol"), str):
                params["tol"] = as_float(params["tol"])
            if isinstance(params.get("n_states"), list):
                params["n_states"] = tuple(params["n_states"])
            out = cls(**params)
            out._template()
        except (InvalidArgumentError, TypeError, ValueError) as e:
            raise ModelFileError(f"{path}: params: {e}") from None
        out.models_ = {}
        for label, sub in models.items():
            try:
                out.models_[str(label)] = ReferencePointHMM.from_json(dumps(sub), frame_types)
            except ModelFileError as e:
                raise ModelFileError(f"{path}: models[{label!r}]: {e}") from None
        return out


#: the checked parameters the EM needs (what a grid cell gets; no frame types, which may hold closures)
_EM_KEYS = ("covariance_type", "n_iter", "tol", "var_floor", "prune", "init_iter", "n_starts")


def _em_params(p: dict) -> dict:
    return {k: p[k] for k in _EM_KEYS}


def _em_once(p: dict, cands, n_states: int, weights):
    """One reference-point-weighted EM run (seed 000 eq. 8, eqs. A.7-A.13) from HTK-style initial
    parameters; returns (model, result dict)."""
    model = _core.HMMModel(n_states, cands[0][0].shape[1], p["covariance_type"], "left-to-right", 0, True)
    _learning.init_reference(model, cands, weights, p["var_floor"], p["init_iter"])
    res = _learning.reference_em(model, cands, weights, p["n_iter"], p["tol"], p["prune"])
    return model, res


def _em_best(p: dict, cands, dim: int, n_states: int, starts=None):
    """Weighted EM for one frame type on the demonstrations' candidates `cands`; returns (model, result dict).

    EM from the paper's uniform weights can settle in a local optimum where some demonstrations keep a
    wrong landmark. So it also runs from the few most consistent hard assignments (`starts`, or those of
    _assignment_starts) and keeps the run with the largest objective (seed 000 eq. 8): never worse than
    uniform."""
    best = _em_once(p, cands, n_states, None)
    if all(len(c) == 1 for c in cands):
        return best
    if starts is None:
        starts = _assignment_starts(cands, dim, p["n_starts"])
    for a in starts:
        run = _em_once(p, cands, n_states, _soft_weights(cands, a))
        if run[1]["history"][-1] > best[1]["history"][-1]:
            best = run
    return best


def _frame_type_cell(p: dict, cands, dim: int, n_sel: int):
    """Grid cell ("frame_type", name): EM on every demonstration at n_sel states; (model JSON, result dict)."""
    model, res = _em_best(p, cands, dim, n_sel)
    return model.to_json(), res


def _fold_cell(p: dict, zs, dim: int, n: int, j: int, found: tuple, n_frames_j: int) -> float:
    """Grid cell ("n_states", n, "fold", j): EM without demonstration j (started from the assignment found with
    everyone), then j's held-out log-likelihood per frame (seed 000 sec. 3.1)."""
    rest = [i for i in range(len(zs)) if i != j]
    model, _ = _em_best(p, [zs[i] for i in rest], dim, n, starts=[tuple(found[i] for i in rest)])
    ll, _ = _learning.reference_log_likelihood(model, [zs[j]], None)
    return float(ll) / n_frames_j


def _label_cell(params: dict, demos) -> dict:
    """Grid cell ("label", name) of MotionRecognizer: one label's ReferencePointHMM, as plain data."""
    m = ReferencePointHMM(**params).fit(demos)
    return {
        "json": m.to_json(),
        "candidates": m.candidates_,
        "reference_weights": m.reference_weights_,
        "history": m.history_,
        "histories": m.histories_,
        "converged": m.converged_,
    }


def _from_label_cell(out: dict, params: dict, frame_types) -> ReferencePointHMM:
    """The fitted ReferencePointHMM of a label cell's result, with the recognizer's parameters."""
    m = ReferencePointHMM.from_json(out["json"], frame_types)
    m.set_params(**params)
    m.candidates_ = out["candidates"]
    m.reference_weights_ = out["reference_weights"]
    m.history_ = out["history"]
    m.histories_ = out["histories"]
    m.converged_ = out["converged"]
    return m


def _history(res: dict, frames_total: float) -> dict:
    """An EM run's weights and objective per frame, per iteration (the `history_` of ReferencePointHMM)."""
    return {
        "weights": [[np.asarray(w) for w in it] for it in res["weight_history"]],
        "log_likelihood": [float(v) / frames_total for v in res["history"]],
    }


def _assignment_starts(cands, d: int, n_starts: int, n_points: int = 16) -> List[Tuple[int, ...]]:
    """Up to n_starts hard assignments (one candidate per demonstration) under which the demonstrations are most
    alike: each candidate's positions and velocities are time-normalised to n_points and scored under a Gaussian
    template (a mean and a variance per point and dimension, like a left-to-right HMM with one state per point
    and fixed timing); hard EM (classification EM) over the assignment is started from every candidate of the
    demonstrations with the most candidates. Distinct results are returned best (highest likelihood) first."""
    if n_starts <= 0:
        return []
    V = [np.stack([_resample_rows(z[:, : 2 * d], n_points).ravel() for z in c]) for c in cands]
    L = len(V)
    allv = np.concatenate(V)
    floor = 1e-3 * np.maximum(allv.var(axis=0), 1e-12) + 1e-12
    found = {}
    pivots = sorted(range(L), key=lambda l: -len(V[l]))[:4]
    for p in pivots:
        for c in range(len(V[p])):
            # first pass: nearest to the pivot candidate; then alternate template <-> assignment
            a = tuple(int(np.argmin(((v - V[p][c]) ** 2 / floor).sum(axis=1))) for v in V)
            for _ in range(20):
                X = np.stack([V[l][a[l]] for l in range(L)])
                mu, var = X.mean(axis=0), np.maximum(X.var(axis=0), floor)
                nll = [(((v - mu) ** 2) / var).sum(axis=1) for v in V]
                new = tuple(int(np.argmin(n)) for n in nll)
                if new == a:
                    break
                a = new
            X = np.stack([V[l][a[l]] for l in range(L)])
            var = np.maximum(X.var(axis=0), floor)
            found[a] = float(L * np.log(var).sum())  # -2 log-likelihood at the ML mean and variance (+ const)
    return sorted(found, key=lambda a: found[a])[:n_starts]


def _resample_rows(x: np.ndarray, n: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, x.shape[0])
    u = np.linspace(0.0, 1.0, n)
    return np.stack([np.interp(u, t, x[:, j]) for j in range(x.shape[1])], axis=1)


def _soft_weights(cands, assignment, keep: float = 0.9):
    """Initial weights: `keep` on the assigned candidate, the rest shared (EM must be able to move them)."""
    out = []
    for c, a in zip(cands, assignment):
        n = len(c)
        if n == 1:
            out.append([1.0])
            continue
        w = [(1.0 - keep) / (n - 1)] * n
        w[a] = keep
        out.append(w)
    return out


class _NoBar:
    def update(self, n=1):
        pass

    def close(self):
        pass


def _progress(verbose: bool, total: int, desc: str):
    if not verbose:
        return _NoBar()
    from hmmotion._progress import bar

    return bar(True, total, desc, "fit")
