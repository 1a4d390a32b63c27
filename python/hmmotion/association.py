"""Seed 003: associate unobserved dimensions from observed ones, recognise from partial observation (offline and
online), find key body parts and timing, adapt the speed, reshape the key state by a natural actor-critic.

The C++ is ``cpp/include/hmmotion/learning/{association,online_recognition,key_features,speed_adaptation,nac}.hpp``;
what is implemented, equation by equation, is in docs/papers.md (seed 003) and docs/notes/association.md.

Models are :class:`hmmotion.GaussianHMM` with ``covariance_type="full"`` (association needs the cross-covariances).
A model trained on dynamic features (``fit(X, feature_layout=layout)``) is associated over its static dimensions
and smoothed by MLPG with its windows; a model without a layout is treated as static features only (one window).
"""

from __future__ import annotations

import json
from typing import List, Mapping, Sequence

import numpy as np

from hmmotion import _core
from hmmotion._base import BaseEstimator, NotFittedError, clone
from hmmotion._core import InvalidArgumentError, ModelFileError
from hmmotion._files import check_path, read_document, write_document
from hmmotion._validation import as_float_array, check_bool, check_choice, check_float, check_int
from hmmotion.hmm import GaussianHMM

__all__ = [
    "AssociationSettings",
    "KeyFeatures",
    "NACSettings",
    "NaturalActorCritic",
    "OnlineRecognizer",
    "adapt_speed",
    "associate",
    "associate_chain",
    "condition_states",
    "observed_feature_dims",
    "observed_state_durations",
    "prediction_errors",
    "recognise",
    "reshape_whole_body",
    "speed_scale",
]

FORMAT_VERSION = 1
AssociationSettings = _core.association.AssociationSettings
NACSettings = _core.association.NACSettings
NaturalActorCritic = _core.association.NaturalActorCritic


def _layout(model: GaussianHMM):
    """(windows, dt, static_dim) of a fitted model."""
    core = model._require()
    lay = getattr(model, "feature_layout_", None)
    if lay is None:
        return [[1.0]], 1.0, core.n_dims
    return [list(map(float, w)) for w in lay["windows"]], float(lay.get("dt", 1.0)), int(lay["static_dim"])


def _dims(dims, arg: str) -> List[int]:
    if isinstance(dims, (int, np.integer)):
        dims = [dims]
    out = [check_int(d, arg, 0) for d in dims]
    if not out:
        raise InvalidArgumentError(f"{arg}: expected at least one dimension")
    return out


def _observation(x, arg: str) -> np.ndarray:
    x = as_float_array(x, arg)
    return x[:, None] if x.ndim == 1 else x


def observed_feature_dims(observed_static: Sequence[int], static_dim: int, n_windows: int) -> List[int]:
    """The model dimensions j * static_dim + d (window-major) of the observed static dimensions."""
    return [j * static_dim + d for j in range(n_windows) for d in observed_static]


def condition_states(model: GaussianHMM, observed: Sequence[int]) -> dict:
    """Per-state conditioning of the other model dimensions on the model dimensions `observed`.

    Returns
    -------
    dict
        observed, unobserved (lists), mean_o (K, Do), mean_u (K, Du), gain (K arrays Du x Do,
        Sigma_uo Sigma_oo^-1), cov (K arrays Du x Du, the Schur complement).
    """
    return _core.association.condition_states(model._require(), _dims(observed, "observed"))


def _association_settings(model: GaussianHMM, settings, states, smooth):
    """The AssociationSettings of a call: `settings` (copied) or the keywords with the model's kernels."""
    if settings is None:
        check_choice(states, "states", ("viterbi", "posterior"))
        return AssociationSettings(states=states, smooth=check_bool(smooth, "smooth"), kernels=model._kernels)
    if not isinstance(settings, AssociationSettings):
        raise InvalidArgumentError(f"settings: expected an AssociationSettings or None, got {type(settings).__name__}")
    if states != "viterbi" or smooth is not True:
        raise InvalidArgumentError("settings: give states and smooth either as keywords or in settings, not both")
    return AssociationSettings(states=settings.states, smooth=settings.smooth, kernels=settings.kernels)


def associate(
    model: GaussianHMM,
    x_observed,
    observed: Sequence[int],
    states: str = "viterbi",
    smooth: bool = True,
    settings: AssociationSettings | None = None,
) -> dict:
    """The whole static trajectory from an observation of some static dimensions (seed 003 sec. II-B).

    Parameters
    ----------
    model : GaussianHMM
        Fitted, ``covariance_type="full"``.
    x_observed : array of shape (T, len(observed))
        The observed static dimensions.
    observed : sequence of int
        Their static dimension indices.
    states : {"viterbi", "posterior"}
        The state sequence: the Viterbi path (each frame its state's conditional) or the posteriors (the
        moment-matched mixture of the states' conditionals).
    smooth : bool
        MLPG over the unobserved static and dynamic features (a model with dynamic features); False gives the
        per-frame conditional means.
    settings : AssociationSettings, optional
        The same options as one object (its ``kernels`` used as given); with it, leave `states` and `smooth` at
        their defaults.

    Returns
    -------
    dict
        trajectory (T, static_dim), conditional_means / conditional_vars (T, Du), gamma (T, K), path (T),
        log_likelihood, observed_dims, unobserved_dims.
    """
    windows, dt, _ = _layout(model)
    x = _observation(x_observed, "x_observed")
    st = _association_settings(model, settings, states, smooth)
    return _core.association.associate(model._require(), windows, dt, _dims(observed, "observed"), x, st)


def associate_chain(
    te_model: GaussianHMM,
    body_model: GaussianHMM,
    x_object,
    te_object: Sequence[int],
    te_effector: Sequence[int],
    body_effector: Sequence[int],
    states: str = "viterbi",
    smooth: bool = True,
    settings: AssociationSettings | None = None,
):
    """Object -> effector (TE-HMM) -> whole body (B-HMM), seed 003 Fig. 2.

    The TE-HMM's static dimensions `te_effector` associated from the object's `te_object` become the observation of
    the B-HMM's static dimensions `body_effector` (same order). Returns (effector dict, body dict) as
    :func:`associate` (`states`, `smooth` and `settings` too).
    """
    tw, tdt, _ = _layout(te_model)
    bw, bdt, _ = _layout(body_model)
    x = _observation(x_object, "x_object")
    st = _association_settings(te_model, settings, states, smooth)
    return _core.association.associate_chain(
        te_model._require(),
        tw,
        tdt,
        _dims(te_object, "te_object"),
        _dims(te_effector, "te_effector"),
        body_model._require(),
        bw,
        bdt,
        _dims(body_effector, "body_effector"),
        x,
        st,
    )


def _features(models: Sequence[GaussianHMM], x, observed: Sequence[int]):
    """The observed model dimensions and the features of x under the models' common layout."""
    from hmmotion import trajectory

    lays = [_layout(m) for m in models]
    windows, dt, static = lays[0]
    for i, (w, d, s) in enumerate(lays):
        if w != windows or d != dt or s != static:
            raise InvalidArgumentError(f"models: model {i} has another feature layout than model 0")
    x = _observation(x, "x")
    obs = _dims(observed, "observed")
    feats = x if len(windows) == 1 else trajectory.dynamic_features(x, dt, windows=windows)
    return observed_feature_dims(obs, static, len(windows)), np.ascontiguousarray(feats)


def recognise(models: Sequence[GaussianHMM], x, observed: Sequence[int], log_prior=None) -> dict:
    """Which model best explains an observation of some static dimensions (marginal likelihoods, seed 003 sec.
    II-B). Every model must share one feature layout; x is the static observation (T, len(observed)).

    Returns
    -------
    dict
        log_likelihoods (M,), posterior (M,), best (int).
    """
    if len(models) == 0:
        raise InvalidArgumentError("models: expected at least one model")
    dims, feats = _features(models, x, observed)
    return _core.association.recognise_partial([m._require() for m in models], dims, feats, log_prior)


class OnlineRecognizer:
    """Frame-by-frame recognition from partial observation: an incremental forward recursion per model.

    Parameters
    ----------
    models : sequence of GaussianHMM
    observed : sequence of int
        The observed *model* dimensions (for models with dynamic features, the feature columns, e.g. from
        :func:`observed_feature_dims`); each pushed frame holds these entries.
    log_prior : array of shape (M,), optional

    Notes
    -----
    After each :meth:`push`, ``step`` holds n_frames, log_prefix (log p(x_1..t | m), any state), log_complete (ending
    in an allowed end state: equal to the offline score after the last frame), posterior, best, confidence.
    """

    def __init__(self, models: Sequence[GaussianHMM], observed: Sequence[int], log_prior=None):
        self._r = _core.association.OnlineRecognizer(
            [m._require() for m in models], _dims(observed, "observed"), log_prior
        )

    def push(self, frame) -> dict:
        return self._r.push(as_float_array(frame, "frame").ravel())

    def reset(self) -> None:
        self._r.reset()

    @property
    def step(self) -> dict:
        return self._r.step


def observed_state_durations(path, n_states: int) -> np.ndarray:
    """Frames per state along a state path (seed 003 sec. IV-C's D_i)."""
    return _core.association.observed_state_durations([int(s) for s in np.asarray(path).ravel()], n_states)


def speed_scale(model: GaussianHMM, observed_durations, i: int = 1) -> float:
    """Seed 003 eq. 11: s* = (D_{i-1} + D_i) / (1/(1 - a_{i-1,i-1}) + 1/(1 - a_ii)); i = 1 (states from 0) is the
    paper's trigger, the transition from the first to the second state."""
    return _core.association.speed_scale(model._require(), as_float_array(observed_durations, "observed_durations"), i)


def adapt_speed(model: GaussianHMM, s: float, clamp: bool = False) -> GaussianHMM:
    """Seed 003 eq. 12: a copy of the model whose expected state durations are s times the original's
    (a*_jj = 1 - (1 - a_jj) / s, a*_{j,j+1} = 1 - a*_jj); ``durations_`` (for ``generate``) scaled by s too.
    clamp=True clamps a*_jj at 0 where s < 1 - a_jj (literal: an error)."""
    s = check_float(s, "s", 0.0)
    T = _core.association.adapt_speed(model._require(), s, bool(clamp))
    out = clone(model)
    out._model = model._scoring_model(list(range(model._require().n_dims)))
    out.feature_layout_ = getattr(model, "feature_layout_", None)
    out.transmat_ = T
    d = getattr(model, "durations_", None)
    out.durations_ = None if d is None else np.asarray(d) * s
    return out


def prediction_errors(observed_x, observed_states, expected_x, expected_states, states: Sequence[int]) -> np.ndarray:
    """Seed 003 sec. IV-B.2 Steps 1-3: x_err,j = mean of the observation over its frames in state j minus the mean of
    the generated motion over its frames in state j, for each prediction state j; stacked (len(states) * D).
    A state absent from either sequence raises InvalidArgumentError."""
    ox, ex = as_float_array(observed_x, "observed_x"), as_float_array(expected_x, "expected_x")
    oq, eq = np.asarray(observed_states).ravel(), np.asarray(expected_states).ravel()
    out = []
    for j in states:
        a, b = oq == j, eq == j
        if not a.any() or not b.any():
            raise InvalidArgumentError(f"states: state {j} is not visited by both sequences")
        out.append(ox[a].mean(axis=0) - ex[b].mean(axis=0))
    return np.concatenate(out)


class KeyFeatures(BaseEstimator):
    """Key body parts and key timing (seed 003 sec. III): one left-to-right HMM per candidate body part on the
    object's pose relative to that part; states whose variance is below `threshold` in every tested dimension.

    Parameters
    ----------
    n_states : int, default 10
        States per part's HMM (paper: 10).
    threshold : float, default 0.02
        Paper: 0.02 [m].
    measure : {"variance", "std"}, default "variance"
        What is compared with the threshold: the variance (literal: the paper's "variance in [m]") or the standard
        deviation (a length in m; named option).
    dims : sequence of int or None, default None
        The dimensions tested (e.g. [0, 1, 2] for the relative position when orientation follows); None: all.
    covariance_type : {"diag", "full"}, default "diag"
    n_iter : int, default 30
    var_floor : float, default 1e-4
        As GaussianHMM's (a fraction of the data's global variance).
    random_state : int or None, default 0

    Attributes
    ----------
    parts_ : list of str
    models_ : dict part -> GaussianHMM
    spread_ : dict part -> array (n_states, n_dims_tested)
    key_states_ : dict part -> list of int
    key_parts_ : list of str
    best_part_, best_state_ : the part and state with the smallest spread
    """

    def __init__(
        self,
        n_states: int = 10,
        threshold: float = 0.02,
        measure: str = "variance",
        dims=None,
        covariance_type: str = "diag",
        n_iter: int = 30,
        var_floor: float = 1e-4,
        random_state=0,
    ):
        self.n_states = n_states
        self.threshold = threshold
        self.measure = measure
        self.dims = dims
        self.covariance_type = covariance_type
        self.n_iter = n_iter
        self.var_floor = var_floor
        self.random_state = random_state

    def fit(self, relative: Mapping[str, Sequence[np.ndarray]]) -> KeyFeatures:
        """relative: body part name -> list of demonstrations, each (T_i, D) of the object relative to the part."""
        if not isinstance(relative, Mapping) or not relative:
            raise InvalidArgumentError("relative: expected a dict body part -> list of (T, D) arrays")
        n_states = check_int(self.n_states, "n_states", 1)
        threshold = check_float(self.threshold, "threshold", 0.0)
        measure = check_choice(self.measure, "measure", ("variance", "std"))
        self.parts_ = list(relative)
        self.models_ = {}
        for part in self.parts_:
            m = GaussianHMM(
                n_states=n_states,
                covariance_type=self.covariance_type,
                n_iter=self.n_iter,
                var_floor=self.var_floor,
                random_state=self.random_state,
            )
            self.models_[part] = m.fit([as_float_array(x, f"relative[{part!r}]") for x in relative[part]])
        return self._evaluate(threshold, measure)

    def _evaluate(self, threshold: float, measure: str) -> KeyFeatures:
        dims = [] if self.dims is None else _dims(self.dims, "dims")
        r = _core.association.key_features([self.models_[p]._require() for p in self.parts_], threshold, measure, dims)
        self.spread_ = {p: r["spread"][i] for i, p in enumerate(self.parts_)}
        self.key_states_ = {p: list(r["key_states"][i]) for i, p in enumerate(self.parts_)}
        self.key_parts_ = [self.parts_[i] for i in r["key_parts"]]
        self.best_part_ = self.parts_[r["best_part"]]
        self.best_state_ = int(r["best_state"])
        return self

    def save(self, path) -> None:
        """Write the fitted key features as a versioned JSON file ("type": "key_features"), atomically: the
        parameters and every part's HMM (the results are recomputed from them on load)."""
        self._check_fitted()
        params = self.get_params()
        if params["dims"] is not None:
            params["dims"] = [int(d) for d in params["dims"]]
        if isinstance(params["random_state"], np.integer):
            params["random_state"] = int(params["random_state"])
        models = {p: json.loads(self.models_[p].to_json()) for p in self.parts_}
        write_document(path, "key_features", FORMAT_VERSION, {"params": params, "parts": self.parts_, "models": models})

    @classmethod
    def load(cls, path) -> KeyFeatures:
        """Read a file written by save(); ModelFileError (naming the file) for a bad one."""
        path = check_path(path)
        doc = read_document(path, "key_features", FORMAT_VERSION)
        try:
            out = cls(**doc["params"])
            out.parts_ = [str(p) for p in doc["parts"]]
            out.models_ = {p: GaussianHMM.from_json(json.dumps(doc["models"][p])) for p in out.parts_}
            threshold = check_float(out.threshold, "threshold", 0.0)
            out._evaluate(threshold, check_choice(out.measure, "measure", ("variance", "std")))
        except (InvalidArgumentError, TypeError, ValueError, KeyError) as e:
            raise ModelFileError(f"{path}: {e}") from None
        return out

    def _check_fitted(self):
        if not hasattr(self, "spread_"):
            raise NotFittedError("KeyFeatures: call fit first")

    def plot(self, path, title: str = "Variance per state of each body part's HMM (seed 003 Fig. 3)") -> None:
        """A Fig. 3-like figure: per part, the spread per state and dimension against the threshold."""
        self._check_fitted()
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        n = len(self.parts_)
        cols = 2 if n > 1 else 1
        rows = (n + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 2.6 * rows), squeeze=False, sharey=True)
        unit = "m$^2$" if self.measure == "variance" else "m"
        for i, p in enumerate(self.parts_):
            ax = axes[i // cols][i % cols]
            s = self.spread_[p]
            for d in range(s.shape[1]):
                ax.plot(np.arange(1, s.shape[0] + 1), s[:, d], marker="o", label="xyz"[d] if d < 3 else f"dim {d}")
            ax.axhline(self.threshold, color="k", ls="--", lw=1, label="threshold")
            ax.set_yscale("log")
            ax.set_title(p + (" (key)" if p in self.key_parts_ else ""))
            ax.set_xlabel("state")
            ax.set_ylabel(f"{self.measure} [{unit}]")
        for j in range(n, rows * cols):
            axes[j // cols][j % cols].axis("off")
        axes[0][0].legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=7) if cols == 1 else axes[0][-1].legend(
            loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7
        )
        fig.suptitle(title)
        fig.tight_layout()
        fig.savefig(path, dpi=150)
        plt.close(fig)


def reshape_whole_body(
    robot,
    effector: str,
    effector_path,
    postures,
    q0,
    feet: Sequence[str] = ("left_sole_link", "right_sole_link"),
    support_polygon=None,
    polygon_margin: float = 0.0,
    dt: float = 0.005,
    max_steps: int = 20,
    tol: float = 1e-6,
    posture_weight: float = 1e-2,
    velocity_scale: float = 1.0,
) -> dict:
    """Seed 003 sec. IV-D: the associated whole-body motion reshaped by constrained IK.

    Per frame, one prioritised differential-IK solve (:class:`hmmotion.ik.DifferentialIK`, up to `max_steps` QP
    steps): the feet held at their poses in `q0` (hard equality constraints), the CoM's ground projection inside
    the support polygon (hard), the effector's position on `effector_path` (priority 0: exact where the robot can
    reach it), and the associated B-HMM posture (priority 1, weight `posture_weight`).

    Parameters
    ----------
    robot : hmmotion.robots.Robot
        A floating-base humanoid.
    effector : str
        The frame that follows the path (the key body part).
    effector_path : array of shape (T, 3)
        The reshaped effector positions, world axes (m).
    postures : array of shape (T, nq)
        The associated postures (the B-HMM's joints; the base entries are ignored).
    q0 : array of shape (nq,)
        The start configuration; the feet stay where they are in it.
    feet : sequence of str
        The foot frames held fixed.
    support_polygon : array of shape (k, 2), optional
        Default :func:`hmmotion.ik.feet_support_polygon` at q0 (Talos's sole rectangles).
    polygon_margin : float
        Metres the polygon is shrunk by.
    dt, max_steps, tol, posture_weight, velocity_scale
        As :class:`hmmotion.ik.DifferentialIK` and :func:`hmmotion.ik.track_path`.

    Returns
    -------
    dict
        As :func:`hmmotion.ik.track_path` (q (T, nq), position_error (T, m), constraint_error (T), com_margin (T, m),
        status (T; 0 solved, 1 budget exhausted, 2 infeasible), ...).
    """
    from hmmotion import ik

    path = as_float_array(effector_path, "effector_path")
    post = as_float_array(postures, "postures")
    q0 = as_float_array(q0, "q0")
    if path.ndim != 2 or path.shape[1] != 3:
        raise InvalidArgumentError(f"effector_path: expected shape (T, 3), got {path.shape}")
    if post.shape != (len(path), robot.nq):
        raise InvalidArgumentError(f"postures: expected shape ({len(path)}, {robot.nq}), got {post.shape}")
    dik = ik.DifferentialIK(robot, dt=dt, velocity_scale=velocity_scale)
    for f in feet:
        dik.add(ik.FrameConstraint(f, robot.frame_pose(q0, f)))
    poly = ik.feet_support_polygon(robot, q0, feet) if support_polygon is None else support_polygon
    dik.set_support_polygon(poly, polygon_margin)
    task = dik.add(ik.FrameTask(effector, robot.frame_pose(q0, effector), weights=[1, 1, 1, 0, 0, 0], priority=0))
    post_task = dik.add(ik.PostureTask(post[0], weight=check_float(posture_weight, "posture_weight", 0.0), priority=1))
    rot = np.repeat(np.eye(3)[None], len(path), axis=0)
    return ik.track_path(
        dik, (path, rot), q0, task=task, max_steps=max_steps, tol=tol, postures=post, posture_task=post_task
    )
