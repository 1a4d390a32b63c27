"""Seed 003 Experiment 1 (issue 15): ball catching, simulated in MuJoCo.

``python -m hmmotion.experiments.ball_catching --out DIR`` (``--quick`` for the CI smoke run). The data, the
humanoid and the robot's execution are :mod:`hmmotion.experiments._catching_sim`; the readings are in
docs/notes/association.md ("Ball catching"). Steps, in the paper's order:

1. **Data**: the paper's set (4 under, 5 over, 2 side catches at 5 ms) from the scripted demonstrator; one under
   catch is held out (Table I), the other ten train one TE-HMM ([ball, catching point], world axes, static +
   delta features, 10 states, left-to-right, full covariance) and one B-HMM ([catching point, 30 joints]) per
   catch type.
2. **Key features** (seed 003 sec. III, Fig. 3): one HMM per body part on the ball relative to it, over all 11
   patterns; the key part and key state. **Recognition** of the catch type from the first 30% of the ball's flight
   (``OnlineRecognizer``) on held-out throws.
3. **NAC reshaping** (seed 003 eqs. 1-10, Table I, Fig. 8): the context e = x_err of states 2-3 (the ball,
   observed minus a stochastically generated expected motion), the key state's catching-point mean moved by
   eq. 1, the penalty of eqs. 2-3 from the key features (the ball relative to the key part at the key state, minus
   that state's mean relative position). The literal run (the 3 training observations, eqs. 5-6 without a
   baseline) and the extension (``--policy-observations`` new training throws, ``context_baseline``) are both
   reported; 10 trials on the held-out under catch with and without the policy.
4. **Speed adaptation** (seed 003 eqs. 11-12, Fig. 10) on a fast and a slow over catch: s* of eq. 11 as written
   (Viterbi durations of states 1-2 at the trigger) and the extension "arrival" (``Catcher.speed_arrival``: the
   ball's predicted time to the key state over the TE-HMM's expected time to it).
5. **Whole-body reshaping by constrained IK** (seed 003 sec. IV-D, :func:`hmmotion.association.reshape_whole_body`).
6. **Execution** by Talos in MuJoCo over new throws: reshaped + speed-adapted (literal), the extensions
   "reshaped+timed" (s* from the arrival, the adapted durations in the executed plan with the key state at the
   predicted arrival, ``Catcher.plan_hand_timed``), "reshaped+timed+path" (the key mean moved onto the predicted
   ball path) and "reshaped+prediction", association only, and a plain baseline (IK of the hand to the
   ballistically predicted ball); the catch rate and whether the ball touches the hand. Fig. 9 snapshots when
   MuJoCo can render offscreen.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Dict, List

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported: Fig. 9 renders offscreen

import numpy as np  # noqa: E402

from hmmotion import GaussianHMM, trajectory  # noqa: E402
from hmmotion import association as A  # noqa: E402
from hmmotion.experiments import _catching_sim as S  # noqa: E402
from hmmotion.experiments._catching_sim import CATCH_TYPES, DT, PARTS  # noqa: E402

BALL = [0, 1, 2]
HAND_DIMS = [3, 4, 5]
N_STATES = 10
WINDOWS = trajectory.feature_layout(6, DT)["windows"][:2]
PREDICTION_STATES = (1, 2)  # the paper's 2nd and 3rd states
#: seed 003 Table I
PAPER_TABLE_I = {
    "with": [0.397136, 0.247843, 0.392468, 0.279734, 0.466914, 0.452610, 0.503462, 0.379811, 0.193874, 0.710112],
    "without": [0.710987, 0.707972, 0.710516, 0.719023, 0.714592, 0.712177, 0.714383, 0.716159, 0.724841, 0.716237],
}
#: the TE-HMMs' variance floor (fraction of the data's variance): chosen on throws of generator seed 1, 20 per type
#: (1e-3: 44/60 recognised from 30% of the flight, 1e-2: 57/60, 3e-2: 59/60, 1e-1: 59/60); the test uses other seeds
TE_VAR_FLOOR = 0.03
BODY_VAR_FLOOR = 1e-3


# --- models -------------------------------------------------------------------------------------------------------


def te_static(d: S.Demonstration) -> np.ndarray:
    """The TE-HMM's static dimensions: [ball (3), catching point (3)], world axes (the robot stands at the origin)."""
    return np.hstack([d.ball, d.hand])


def body_joint_index(human: S.Humanoid):
    """The B-HMM's joints (all but the grippers and the head): names and their q indices."""
    r = human.robot
    names = [n for n in human.joint_names if "gripper" not in n and "head" not in n]
    return names, np.array([r.joint_q_index[r.joint_names.index(n)] for n in names])


def fit_hmm(seqs: List[np.ndarray], var_floor: float, seed: int = 0) -> GaussianHMM:
    layout = trajectory.feature_layout(seqs[0].shape[1], DT, windows=WINDOWS)
    feats = [trajectory.dynamic_features(x, DT, windows=WINDOWS) for x in seqs]
    m = GaussianHMM(n_states=N_STATES, covariance_type="full", n_iter=30, var_floor=var_floor, random_state=seed)
    return m.fit(feats, feature_layout=layout)


def marginal_log_densities(model: GaussianHMM, x_static: np.ndarray, dims=BALL, static_only: bool = False):
    """(T, K) log densities (up to a constant) of the observed static dimensions `dims` and their dynamic features
    under each state's marginal Gaussian."""
    feats = trajectory.dynamic_features(x_static, DT, windows=WINDOWS)
    layout = model.feature_layout_ or {}
    mdims = A.observed_feature_dims(dims, int(layout["static_dim"]), len(WINDOWS))
    if static_only:
        mdims, feats = mdims[: len(dims)], feats[:, : len(dims)]
    mu, cov = model.means_[:, mdims], model.covars_[:, mdims][:, :, mdims]
    logb = np.empty((len(feats), len(mu)))
    for k in range(len(mu)):
        L = np.linalg.cholesky(cov[k])
        z = np.linalg.solve(L, (feats - mu[k]).T)
        logb[:, k] = -0.5 * (z * z).sum(0) - np.log(np.diag(L)).sum()
    return logb


def viterbi_prefix(model: GaussianHMM, x_static: np.ndarray, dims=BALL, static_only: bool = False) -> np.ndarray:
    """The Viterbi path of a prefix of the observed static dimensions `dims` under the model's marginal, ending in any
    state (the motion is still going; the library's decoders require the end state)."""
    logb = marginal_log_densities(model, x_static, dims, static_only)
    T, K = logb.shape
    with np.errstate(divide="ignore"):
        logA, lp = np.log(model.transmat_), np.log(model.startprob_) + logb[0]
    back = np.zeros((T, K), dtype=int)
    for t in range(1, T):
        s = lp[:, None] + logA
        back[t] = s.argmax(0)
        lp = s.max(0) + logb[t]
    path = np.empty(T, dtype=int)
    path[-1] = int(lp.argmax())
    for t in range(T - 1, 0, -1):
        path[t - 1] = back[t, path[t]]
    return path


def sampled_durations(model: GaussianHMM, rng: np.random.Generator) -> np.ndarray:
    """State durations drawn from the self-transitions (geometric); the last state's is its mean training duration."""
    a = np.diag(model.transmat_)
    return np.array(
        [rng.geometric(1 - a[k]) if a[k] < 1 else max(1, int(round(model.durations_[k]))) for k in range(len(a))]
    )


def expected_motion(model: GaussianHMM, rng=None, durations=None):
    """A motion generated from the TE-HMM (MLPG) with its state sequence: sampled durations ("generated in a
    stochastic way", seed 003 sec. V-B) with `rng`, the mean durations without."""
    if durations is None:
        durations = sampled_durations(model, rng) if rng is not None else np.maximum(np.round(model.durations_), 1)
    durations = np.asarray(durations, dtype=int)
    G = model.generate(durations=durations)
    q = np.repeat(np.arange(len(durations)), durations)[: len(G)]
    return G, q


class Catcher:
    """The learned models of one run: TE-HMMs, B-HMMs, key features, the NAC policies."""

    def __init__(
        self,
        human: S.Humanoid,
        train: Dict[str, List[S.Demonstration]],
        all_patterns,
        measure: str,
        seed: int,
        te_var_floor: float = 1e-3,
    ):
        self.human = human
        names, idx = body_joint_index(human)
        Q = np.vstack([d.q[:, idx] for v in train.values() for d in v])
        moving = Q.std(axis=0) > 1e-3  # joints the demonstrator never moves are held at the ready stance
        self.joint_names, self.jidx = [n for n, k in zip(names, moving) if k], idx[moving]
        # the TE-HMMs (a variance floor that generalises across throws: recognition, NAC, speed, generation) and, for
        # the association of the catching point from a predicted ball, TE-HMMs with a small floor, which keeps the
        # ball-hand cross-covariance of the hold state (with 0.03 the associated hand is pulled to the state mean)
        self.te = {k: fit_hmm([te_static(d) for d in v], TE_VAR_FLOOR, seed) for k, v in train.items()}
        self.te_assoc = {k: fit_hmm([te_static(d) for d in v], te_var_floor, seed) for k, v in train.items()}
        self.body = {
            k: fit_hmm([np.hstack([d.hand, d.q[:, self.jidx]]) for d in v], BODY_VAR_FLOOR, seed)
            for k, v in train.items()
        }
        rel = {p: [d.ball - d.parts[p] for d in all_patterns] for p in PARTS}  # world axes, as the reward's
        self.key_features = A.KeyFeatures(n_states=N_STATES, dims=[0, 1, 2], measure=measure, random_state=seed).fit(
            rel
        )
        self.key_part = self.key_features.best_part_
        self.key = self.key_features.best_state_
        self.mu_rel = self.key_features.models_[self.key_part].means_[self.key, :3]
        self.policies: Dict[str, A.NaturalActorCritic] = {}
        self.smooth_hand = False
        self.train = train

    # seed 003 sec. IV-B.2: context, penalty
    def observed_path(self, kind: str, d: S.Demonstration) -> np.ndarray:
        return np.asarray(A.associate(self.te[kind], d.ball, BALL, smooth=False)["path"])

    def context(self, kind: str, ball: np.ndarray, path: np.ndarray, rng=None) -> np.ndarray:
        """x_err of the prediction states: observed minus expected ball means (seed 003 Steps 1-3)."""
        G, q = expected_motion(self.te[kind], rng)
        return A.prediction_errors(ball, path, G[:, :3], q, PREDICTION_STATES)

    def penalty(self, ball: np.ndarray, path: np.ndarray, x_mod: np.ndarray) -> float:
        """Seed 003 eqs. 2-3 from the key features: the mean over the key state's frames of |(ball - x_mod) -
        mu_rel|, x_mod the generated catching point, mu_rel the key part's mean relative ball position there."""
        kt = path == self.key
        return float(np.linalg.norm(ball[kt] - x_mod - self.mu_rel, axis=1).mean())

    def learn_policy(self, kind: str, observations, episodes: int, settings, seed: int, progress=None):
        m = self.te[kind]
        mu, var = m.means_[self.key, HAND_DIMS], np.diag(m.covars_[self.key])[HAND_DIMS]
        nac = A.NaturalActorCritic(2 * 3, mu, var, settings)
        rng = np.random.default_rng(seed)
        paths = [self.observed_path(kind, d) for d in observations]
        hist = np.empty(episodes)
        for ep in range(episodes):
            i = int(rng.integers(len(observations)))
            d, path = observations[i], paths[i]
            e = self.context(kind, d.ball, path, rng)
            x = nac.sample(e, int((path == self.key).sum()))
            hist[ep] = self.penalty(d.ball, path, x)
            nac.observe(e, x, hist[ep])
            if progress is not None:
                progress.update(1)
        return nac, hist

    def table_i(self, kind: str, nac, d: S.Demonstration, trials: int, seed: int):
        """Penalty of `trials` stochastic expected motions with the policy's mean (seed 003 eq. 1) and without."""
        rng = np.random.default_rng(seed)
        path = self.observed_path(kind, d)
        mu = self.te[kind].means_[self.key, HAND_DIMS]
        w, wo = [], []
        for _ in range(trials):
            e = self.context(kind, d.ball, path, rng)
            w.append(self.penalty(d.ball, path, nac.key_mean(e)))
            wo.append(self.penalty(d.ball, path, mu))
        return np.array(w), np.array(wo)

    # --- online: recognition, speed, the plan -----------------------------------------------------------------
    def recognise_online(self, ball_prefix: np.ndarray) -> dict:
        models = [self.te[k] for k in CATCH_TYPES]
        obs = A.observed_feature_dims(BALL, 6, len(WINDOWS))
        r = A.OnlineRecognizer(models, obs)
        feats = trajectory.dynamic_features(ball_prefix, DT, windows=WINDOWS)
        st: dict = {}
        for f in feats:
            st = r.push(f)
        return st

    def decision_frame(self, ball: np.ndarray, start: int = 10, max_frame: int = 60):
        """The first frame at which the best model's prefix path has left the prediction states (the robot has seen
        states 1-3), with the recognised type and that path."""
        for t in range(start, max_frame):
            st = self.recognise_online(ball[:t])
            kind = CATCH_TYPES[int(st["best"])]
            path = viterbi_prefix(self.te[kind], ball[:t])
            if path[-1] > max(PREDICTION_STATES):
                return t, kind, path
        return max_frame, kind, path

    def speed(self, kind: str, path: np.ndarray) -> float:
        """Seed 003 eq. 11 from the observed prefix path (states 1 and 2, i = 1)."""
        D = A.observed_state_durations(path, N_STATES)
        return float(A.speed_scale(self.te[kind], D, 1))

    def plan_hand(self, kind: str, ball: np.ndarray, n_dec: int, path: np.ndarray, reshape: bool, adapt: bool):
        """The catching point's path from the TE-HMM: observed durations up to the decision, then the model's own
        (seed 003 eq. 12 speed-adapted with `adapt`), the key state's mean reshaped by the policy with `reshape`
        (seed 003 eq. 1); MLPG. Returns (hand path from frame 0, s*)."""
        m = self.te[kind]
        s = self.speed(kind, path) if adapt else 1.0
        model = A.adapt_speed(m, s, clamp=True) if adapt else m
        if reshape:
            e = self.context(kind, ball[:n_dec], path)
            means = model.means_.copy()
            means[self.key, HAND_DIMS] = self.policies[kind].key_mean(e)
            model.means_ = means
        dur = np.maximum(np.round(model.durations_), 1).astype(int)
        obs = A.observed_state_durations(path, N_STATES).astype(int)
        last = int(path[-1])
        dur[:last] = obs[:last]
        dur[last] = max(dur[last], obs[last] + 1)
        G = model.generate(durations=dur)
        return G[:, HAND_DIMS], s

    def postures(self, kind: str, hand: np.ndarray) -> np.ndarray:
        """B-HMM association (seed 003 sec. II-B) of the whole body from the catching point: (T, nq) postures."""
        a = A.associate(self.body[kind], hand, [0, 1, 2], states="posterior", smooth=False)
        Q = np.repeat(self.human.q_rest[None], len(hand), axis=0)
        Q[:, self.jidx] = _smooth(np.asarray(a["trajectory"])[:, 3:])
        return Q

    def arrival(self, kind: str, ball_prefix: np.ndarray, n_total: int, target=None) -> int:
        """The frame at which the ball's path, fitted ballistically to the observed prefix and extrapolated, passes
        closest to `target` (default: the key state's catching-point mean), searched after the prefix."""
        m = self.te[kind]
        target = m.means_[self.key, HAND_DIMS] if target is None else np.asarray(target)
        n = len(ball_prefix)
        p0, v, g = ballistic_fit(ball_prefix)
        t = np.arange(n, max(n_total, n + 1)) * DT
        pred = p0 + v * t[:, None] + 0.5 * g * t[:, None] ** 2
        return n + int(np.argmin(np.linalg.norm(pred - target, axis=1)))

    def speed_arrival(self, kind: str, ball_prefix: np.ndarray, n_total: int = 200, target=None) -> float:
        """Extension of seed 003 eq. 11 (named "arrival"): s* = the ball's predicted time to the key state (frames
        from the release to `arrival`) over the TE-HMM's expected time to it, sum_{j < key} 1 / (1 - a_jj); eq. 11
        applies the same ratio to the observed durations of states 1-2."""
        a = np.diag(self.te[kind].transmat_)[: self.key]
        expected = float(np.sum(1.0 / (1.0 - np.minimum(a, 1 - 1e-12))))
        return self.arrival(kind, ball_prefix, n_total, target) / expected

    def plan_hand_timed(
        self, kind: str, ball: np.ndarray, n_dec: int, path: np.ndarray, n_total: int, key_on_path: bool = False
    ):
        """Extension (named "reshaped+timed"; "reshaped+timed+path" with `key_on_path`): reshaping (the key state's
        mean from the policy, seed 003 eq. 1) and speed adaptation (seed 003 eq. 12 with s* from `speed_arrival`),
        the speed-adapted durations in the executed plan: the states already observed keep their observed
        durations, the remaining states before the key state are the adapted durations rescaled so that the key
        state starts at the predicted arrival at the policy's catching point; MLPG constrained (``via``) through
        the key mean at the arrival frame and the one before (the demonstrator's hand waits one frame). With
        `key_on_path` the key state's mean is the ballistically predicted ball at that arrival (the policy's point
        moved onto the ball's predicted path). Returns (hand path from frame 0, s*)."""
        m = self.te[kind]
        e = self.context(kind, ball[:n_dec], path)
        target = self.policies[kind].key_mean(e)
        k = self.arrival(kind, ball[:n_dec], n_total, target)
        s = self.speed_arrival(kind, ball[:n_dec], n_total, target)
        model = A.adapt_speed(m, s, clamp=True)
        means = model.means_.copy()
        if key_on_path:
            p0, v, g = ballistic_fit(ball[:n_dec])
            target = p0 + v * (k * DT) + 0.5 * g * (k * DT) ** 2
        # the ball is held in the hand in the key state: its mean moves with the catching point's (else the
        # full-covariance MLPG trades the moved hand mean against the ball's old one)
        means[self.key, BALL] += target - means[self.key, HAND_DIMS]
        means[self.key, HAND_DIMS] = target
        model.means_ = means
        dur = np.maximum(np.round(model.durations_), 1).astype(float)
        obs = A.observed_state_durations(path, N_STATES).astype(int)
        last = min(int(path[-1]), self.key - 1)
        dur[:last] = obs[:last]
        dur[last] = max(dur[last], obs[last] + 1)
        left = max(k - obs[:last].sum(), self.key - last)  # frames from the current state's start to the catch
        rest = dur[last : self.key]
        scaled = np.maximum(np.round(rest * left / rest.sum()), 1)
        scaled[0] = max(scaled[0], obs[last] + 1)
        dur[last : self.key] = scaled
        # MLPG through the key mean as the key state begins (the ball in the hand): without it the key state's few
        # frames and its delta features leave the generated hand centimetres short of the moved mean
        via = {f: np.concatenate([target, target]) for f in (k - 1, k) if 0 < f < int(dur.sum())}
        G = model.generate(durations=dur.astype(int), via=via)
        return G[:, HAND_DIMS], s

    def plan_hand_predicted(self, kind: str, ball: np.ndarray, n_dec: int, path: np.ndarray, n_total: int):
        """Extension (named "reshaped+prediction"): the ball's future predicted ballistically from the prefix; the
        catch where the predicted path passes closest to the policy's key-state catching point (seed 003 eq. 1),
        the ball held there for the hold frames; the TE-HMM's association (seed 003 sec. II-B) of the catching
        point from that ball trajectory. Returns (hand path from frame 0, the predicted catch frame / the model's
        mean catch frame, a speed ratio)."""
        m = self.te[kind]
        e = self.context(kind, ball[:n_dec], path)
        target = self.policies[kind].key_mean(e)
        p0, v, g = ballistic_fit(ball[:n_dec])
        t = np.arange(n_total) * DT
        pred = p0 + v * t[:, None] + 0.5 * g * t[:, None] ** 2
        pred[:n_dec] = ball[:n_dec]
        k = n_dec + int(np.argmin(np.linalg.norm(pred[n_dec:] - target, axis=1)))
        obs = np.vstack([pred[: k + 1], np.repeat(pred[k : k + 1], S.HOLD_FRAMES, axis=0)])
        a = A.associate(self.te_assoc[kind], obs, BALL, smooth=self.smooth_hand)
        mean_catch = float(np.sum(np.round(m.durations_[: self.key])))
        return np.asarray(a["trajectory"])[:, HAND_DIMS], k / max(mean_catch, 1.0)


def _smooth(x: np.ndarray, half: int = 4) -> np.ndarray:
    """A centred moving average over 2 half + 1 frames (edges held): the per-frame posterior conditionals of the
    B-HMM change quickly at state changes, which the stiff joint servos would follow."""
    P = np.concatenate([np.repeat(x[:1], half, 0), x, np.repeat(x[-1:], half, 0)])
    c = np.cumsum(np.vstack([np.zeros((1, x.shape[1])), P]), axis=0)
    return (c[2 * half + 1 :] - c[: -2 * half - 1]) / (2 * half + 1)


def _blend(path: np.ndarray, start: np.ndarray, n_dec: int, n_total: int, frames: int = 8) -> np.ndarray:
    """Rest until the decision frame, then onto the plan: the offset to the rest value decays by minimum jerk."""
    out = np.empty((n_total,) + path.shape[1:])
    P = np.concatenate([path, np.repeat(path[-1:], max(n_total - len(path), 0), axis=0)])[:n_total]
    off = start - P[min(n_dec, n_total - 1)]
    for t in range(n_total):
        if t <= n_dec:
            out[t] = start
        else:
            s = min((t - n_dec) / frames, 1.0)
            out[t] = P[t] + off * (1 - (10 * s**3 - 15 * s**4 + 6 * s**5))
    return out


def ballistic_fit(ball_prefix: np.ndarray):
    """Least-squares release point and velocity of a prefix under gravity (the baseline's prediction)."""
    t = np.arange(len(ball_prefix)) * DT
    g = np.array([0.0, 0.0, -9.81])
    Y = ball_prefix - 0.5 * g * t[:, None] ** 2
    X = np.stack([np.ones_like(t), t], 1)
    coef = np.linalg.lstsq(X, Y, rcond=None)[0]
    return coef[0], coef[1], g


def baseline_hand(human: S.Humanoid, ball: np.ndarray, n_dec: int, n_total: int, reach: float = 0.55) -> np.ndarray:
    """No HMM: the first ballistically predicted ball position within `reach` of the right shoulder, reached by a
    minimum-jerk hand path from the decision frame (arriving one frame early, then held)."""
    p0, v, g = ballistic_fit(ball[:n_dec])
    shoulder = human.frame(human.q_rest, "arm_right_1_link")[0]
    t = np.arange(n_total) * DT
    pred = p0 + v * t[:, None] + 0.5 * g * t[:, None] ** 2
    inside = np.nonzero(np.linalg.norm(pred - shoulder, axis=1) <= reach)[0]
    inside = inside[inside > n_dec + 2]
    k = int(inside[0]) if len(inside) else n_total - 1
    target = pred[k]
    out = np.repeat(human.hand_rest[None], n_total, axis=0)
    for i in range(n_dec, n_total):
        s = min((i - n_dec) / max(k - 1 - n_dec, 1), 1.0)
        out[i] = human.hand_rest + (target - human.hand_rest) * (10 * s**3 - 15 * s**4 + 6 * s**5)
    return out


def run_throw(catcher: Catcher, scene: S.CatchScene, d: S.Demonstration, method: str, frames_every: int = 0) -> dict:
    """Plan with `method` from the ball's prefix and execute in MuJoCo."""
    human = catcher.human
    n_total = d.flight_frames + 15
    n_dec, kind, path = catcher.decision_frame(d.ball)
    out = {"kind": kind, "true_kind": d.kind, "n_dec": n_dec, "s": 1.0}
    if method == "baseline":
        hand = baseline_hand(human, d.ball, n_dec, n_total)
        r = A.reshape_whole_body(
            human.robot, S.HAND, hand, np.repeat(human.q_rest[None], n_total, 0), human.q_rest, velocity_scale=2.0
        )
        Q = r["q"]
    else:
        full = method.startswith("reshaped")
        if method == "reshaped+prediction":
            hand, s = catcher.plan_hand_predicted(kind, d.ball, n_dec, path, n_total)
        elif method.startswith("reshaped+timed"):
            hand, s = catcher.plan_hand_timed(kind, d.ball, n_dec, path, n_total, key_on_path=method.endswith("path"))
        else:
            hand, s = catcher.plan_hand(kind, d.ball, n_dec, path, reshape=full, adapt=full)
        out["s"] = s
        hand = _blend(hand, human.hand_rest, n_dec, n_total)
        post = catcher.postures(kind, hand)
        if full:
            r = A.reshape_whole_body(human.robot, S.HAND, hand, post, human.q_rest, velocity_scale=2.0)
            Q = r["q"]
            ok = r["status"] == 0
            out["hand_error"] = float(np.max(r["position_error"][ok])) if ok.any() else np.nan
            out["reachable"] = float(ok.mean())
            out["foot_error"] = float(np.max(r["constraint_error"]))
            out["com_margin"] = float(np.min(r["com_margin"]))
        else:
            Q = _blend(post, human.q_rest, n_dec, n_total)
    ex = scene.execute(Q, d.throw.release, d.throw.velocity, n_frames=n_total, frames_every=frames_every)
    out.update(closest=ex["closest"], touched=ex["touched"], tracking=ex["tracking_error"], states=ex["states"])
    return out


# --- figures --------------------------------------------------------------------------------------------------------


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def fig8(hists: Dict[str, np.ndarray], path: str) -> None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, h in hists.items():
        w = max(len(h) // 50, 1)
        sm = np.convolve(h, np.ones(w) / w, mode="valid")
        ax.plot(np.arange(len(sm)) + w, sm, label=f"{name} (moving mean of {w})")
    ax.set_xlabel("episode")
    ax.set_ylabel("penalty r_e [m]")
    ax.set_title("NAC policy learning on the under catch (seed 003 Fig. 8)")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def fig10(rows, joint: str, path: str) -> None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    ax2 = ax.twinx()
    for r, ls in zip(rows, ("-", "--")):
        t = np.arange(len(r["ball_x"])) * DT
        ax.plot(t, r["ball_x"], ls, color="tab:blue", label=f"ball x, {r['name']} ball")
        tj = np.arange(len(r["joint"])) * DT
        ax2.plot(tj, np.degrees(r["joint"]), ls, color="tab:red", label=f"{joint}, {r['name']} ball")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("ball x [m]")
    ax2.set_ylabel(f"{joint} [deg]")
    ax.set_title("Speed adaptation on an over catch (seed 003 Fig. 10)")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    fig.legend(h1 + h2, l1 + l2, loc="lower center", ncol=2, fontsize=8)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    fig.savefig(path, dpi=150)
    plt.close(fig)


def fig9(scene: S.CatchScene, runs: Dict[str, dict], path: str) -> bool:
    """Snapshots of the executed motions (rows: methods), rendered by MuJoCo; False without offscreen GL."""
    from hmmotion.sim.rendering import rendering_available

    ok, _ = rendering_available()
    if not ok:
        return False
    plt = _plt()
    import mujoco

    names = list(runs)
    n = min(len(r["states"]) for r in runs.values())
    cols = min(n, 5)
    idx = np.linspace(0, n - 1, cols).astype(int)
    fig, axes = plt.subplots(len(names), cols, figsize=(2.6 * cols, 2.4 * len(names)), squeeze=False)
    s = scene.scene
    s.options.camera = (3.0, 150.0, -10.0, 1.0)
    for i, name in enumerate(names):
        for j, k in enumerate(idx):
            s.data.qpos[:] = runs[name]["states"][k]
            mujoco.mj_forward(s.model, s.data)
            axes[i][j].imshow(s.render(320, 300))
            axes[i][j].set_xticks([])
            axes[i][j].set_yticks([])
            if j == 0:
                axes[i][j].set_ylabel(name)
            axes[i][j].set_title(f"t = {k * 5 * DT:.3f} s", fontsize=8)
    fig.suptitle("Snapshots of the executed catch in MuJoCo (seed 003 Fig. 9)")
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return True


# --- main -------------------------------------------------------------------------------------------------------------


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="ball_catching",
        description="Seed 003 Experiment 1: ball catching in MuJoCo (Table I, Figs. 3, 8, 9, 10, the catch rate).",
    )
    ap.add_argument("--out", default="ball_catching_out", help="output folder for the figures and the report")
    ap.add_argument("--seed", type=int, default=0, help="generator seed of the demonstrations")
    ap.add_argument("--quick", action="store_true", help="small run for CI")
    ap.add_argument("--episodes", type=int, default=4000, help="NAC episodes per policy")
    ap.add_argument(
        "--policy-observations", type=int, default=30, help="new under throws the extended policy learns on"
    )
    ap.add_argument("--recognition-throws", type=int, default=40, help="held-out throws per catch type for recognition")
    ap.add_argument("--catch-throws", type=int, default=60, help="new throws the robot executes (all catch types)")
    ap.add_argument("--measure", default="std", choices=("variance", "std"), help="key-feature spread measure")
    args = ap.parse_args(argv)
    if args.quick:
        args.episodes, args.policy_observations = 600, 8
        args.recognition_throws, args.catch_throws = 3, 3
    os.makedirs(args.out, exist_ok=True)
    from hmmotion._progress import bar as _bar

    t_start = time.process_time()
    lines: List[str] = []

    def say(s=""):
        print(s)
        lines.append(s)

    human = S.Humanoid()
    paper = S.make_demonstrations(S.PAPER_SET, args.seed, human)
    held_out = paper["under"][0]
    train = {k: (v[1:] if k == "under" else v) for k, v in paper.items()}
    all_patterns = [d for v in paper.values() for d in v]
    say(f"# Seed 003 Experiment 1, ball catching (seed {args.seed}{', quick' if args.quick else ''})")
    say("")
    say("## Data")
    for k in CATCH_TYPES:
        n = [d.n_frames for d in paper[k]]
        say(
            f"- {k}: {len(n)} patterns, mean {np.mean(n):.1f} frames (paper {S.PAPER_SET[k]} x {S.PAPER_FRAMES[k]}); "
            f"demonstrator IK: hand error max {max(d.ik_error for d in paper[k]):.2e} m, feet "
            f"{max(d.foot_error for d in paper[k]):.2e} m, CoM margin min {min(d.com_margin for d in paper[k]):.3f} m"
        )
    say(
        f"- mean duration of the 11 patterns: {np.mean([d.n_frames for d in all_patterns]) * DT * 1000:.0f} ms "
        "(paper 341 ms)"
    )

    catcher = Catcher(human, train, all_patterns, args.measure, args.seed)
    kf = catcher.key_features
    say("")
    say("## Key features (seed 003 sec. III, Fig. 3)")
    say(
        f"- measure {args.measure}, threshold 0.02: key parts {kf.key_parts_}; least spread: {kf.best_part_} state "
        f"{kf.best_state_ + 1} of {N_STATES} (paper: the right hand, the 10th state)"
    )
    for p in PARTS:
        say(
            f"  - {p}: smallest per-state max spread {kf.spread_[p].max(1).min():.4f}, key states "
            f"{[s + 1 for s in kf.key_states_[p]]}"
        )
    lit = A.KeyFeatures(n_states=N_STATES, dims=[0, 1, 2], measure="variance", random_state=args.seed).fit(
        {p: [d.ball - d.parts[p] for d in all_patterns] for p in PARTS}
    )
    say(
        f"- literal (variance against 0.02): key parts {lit.key_parts_}; least spread {lit.best_part_} state "
        f"{lit.best_state_ + 1}"
    )
    spread = "Standard deviation" if args.measure == "std" else "Variance"
    kf.plot(
        os.path.join(args.out, "fig3_key_features.png"),
        title=f"{spread} per state of each body part's HMM, ball catching (seed 003 Fig. 3)",
    )

    # recognition from 30% of the flight
    rec = S.make_demonstrations({k: args.recognition_throws for k in CATCH_TYPES}, args.seed + 100, human, spread=1.3)
    conf = np.zeros((3, 3), dtype=int)
    for ki, k in enumerate(CATCH_TYPES):
        for d in rec[k]:
            n0 = int(np.ceil(0.3 * d.flight_frames))
            conf[ki, int(catcher.recognise_online(d.ball[:n0])["best"])] += 1
    say("")
    say("## Catch type from the first 30% of the ball's flight (OnlineRecognizer)")
    say(
        f"- {np.trace(conf)}/{conf.sum()} = {np.trace(conf) / conf.sum():.3f} held-out throws (target >= 0.95); "
        f"confusion (rows true {', '.join(CATCH_TYPES)}): {conf.tolist()}"
    )

    # NAC: Table I
    say("")
    say("## NAC reshaping on the under catch (seed 003 eqs. 1-10, Table I, Fig. 8)")
    say(
        f"- key part {catcher.key_part}, key state {catcher.key + 1}, prediction states "
        f"{[s + 1 for s in PREDICTION_STATES]}, mu_rel {np.round(catcher.mu_rel, 4).tolist()} m"
    )
    more = S.make_demonstrations({"under": args.policy_observations}, args.seed + 200, human)["under"]
    variants = {
        "literal (3 observations, eqs. 5-6)": (train["under"], {}),
        f"extension ({len(more)} observations, context baseline)": (more, {"context_baseline": True}),
    }
    hists, tables, policies = {}, {}, {}
    bar = _bar(True, args.episodes * (len(variants) + 2), "NAC episodes")
    for name, (obs, kw) in variants.items():
        s = A.NACSettings()
        for key, val in kw.items():
            setattr(s, key, val)
        s.seed = args.seed
        nac, h = catcher.learn_policy("under", obs, args.episodes, s, args.seed, bar)
        hists[name] = h
        policies[name] = nac
        tables[name] = catcher.table_i("under", nac, held_out, 10, args.seed + 7)
    say("")
    names = list(variants)
    say(f"| trial | paper with | paper without | {names[0]} with | without | {names[1]} with | without |")
    say("|---|---|---|---|---|---|---|")
    for t in range(10):
        a, b = tables[names[0]], tables[names[1]]
        say(
            f"| {t + 1} | {PAPER_TABLE_I['with'][t]:.3f} | {PAPER_TABLE_I['without'][t]:.3f} | {a[0][t]:.4f} | "
            f"{a[1][t]:.4f} | {b[0][t]:.4f} | {b[1][t]:.4f} |"
        )
    a, b = tables[names[0]], tables[names[1]]
    say(f"| average | 0.402 | 0.715 | {a[0].mean():.4f} | {a[1].mean():.4f} | {b[0].mean():.4f} | {b[1].mean():.4f} |")
    say(
        f"- ratio with / without: paper 0.56; literal {a[0].mean() / a[1].mean():.2f}; extension "
        f"{b[0].mean() / b[1].mean():.2f} (target <= 0.45); penalties in m"
    )
    fig8(hists, os.path.join(args.out, "fig8_policy_learning.png"))

    # speed adaptation
    say("")
    say("## Speed adaptation on an over catch (seed 003 eqs. 11-12, Fig. 10)")
    mean_flight = np.mean([d.flight_frames for d in train["over"]])
    jname = "arm_right_1_joint"
    j_body = catcher.joint_names.index(jname)
    rows = []
    for name, speed in (("fast", 1.25), ("slow", 0.8)):
        d = S.make_demonstrations({"over": 1}, args.seed + 300 + int(speed * 100), human, speed=speed)["over"][0]
        m = catcher.te["over"]
        t = 3
        path = viterbi_prefix(m, d.ball[:t])
        while path[-1] < 2 and t < d.flight_frames:
            t += 1
            path = viterbi_prefix(m, d.ball[:t])
        s_star = catcher.speed("over", path)
        # extension: eq. 11's ratio over every state completed by the decision frame (states 1-3)
        t_dec, _, path_dec = catcher.decision_frame(d.ball)
        D = A.observed_state_durations(path_dec, N_STATES)[: max(int(path_dec[-1]), 1)]
        E = 1.0 / (1.0 - np.minimum(np.diag(m.transmat_)[: len(D)], 1 - 1e-12))
        s_ext = float(D.sum() / E.sum())
        true = d.flight_frames / mean_flight
        s_arr = catcher.speed_arrival("over", d.ball[:t_dec])
        hand, _ = catcher.plan_hand("over", d.ball, t, path, reshape=False, adapt=True)
        a = A.associate(catcher.body["over"], hand, [0, 1, 2], states="posterior", smooth=False)
        rows.append({"name": name, "ball_x": d.ball[:, 0], "joint": np.asarray(a["trajectory"])[:, 3 + j_body]})
        say(
            f"- {name} ball (speed x{speed}): trigger at frame {t} ({t * DT * 1000:.0f} ms), s* = {s_star:.3f}, true "
            f"duration ratio {true:.3f} (flight {d.flight_frames} frames / training mean {mean_flight:.1f}), error "
            f"{abs(s_star - true) / true * 100:.1f}% (target <= 10%); over states 1-3 at the decision frame {t_dec}: "
            f's = {s_ext:.3f}, error {abs(s_ext - true) / true * 100:.1f}%; extension "arrival" (the ball\'s '
            f"predicted time to the key state over the TE-HMM's expected one) at frame {t_dec}: s* = {s_arr:.3f}, "
            f"error {abs(s_arr - true) / true * 100:.1f}%"
        )
    fig10(rows, jname, os.path.join(args.out, "fig10_speed_adaptation.png"))

    # execution
    policy = policies[names[1]]
    catcher.policies["under"] = policy
    for k in ("over", "side"):
        obs = S.make_demonstrations({k: args.policy_observations}, args.seed + 400 + CATCH_TYPES.index(k), human)[k]
        s = A.NACSettings()
        s.context_baseline, s.seed = True, args.seed
        catcher.policies[k], _ = catcher.learn_policy(k, obs, args.episodes, s, args.seed, bar)
    bar.close()
    scene = S.CatchScene(human)
    per = max(args.catch_throws // 3, 1)
    new = S.make_demonstrations({k: per for k in CATCH_TYPES}, args.seed + 500, human, spread=1.2)
    throws = [d for k in CATCH_TYPES for d in new[k]]
    methods = ("reshaped", "reshaped+timed", "reshaped+timed+path", "reshaped+prediction", "association", "baseline")
    res: Dict[str, List[dict]] = {m: [] for m in methods}
    with _bar(True, len(throws), "throws") as tb:
        for i, d in enumerate(throws):
            for mth in methods:
                res[mth].append(run_throw(catcher, scene, d, mth, frames_every=5 if i == 0 else 0))
            tb.update(1)
    say("")
    say(f"## Execution by Talos in MuJoCo: {len(throws)} new throws ({per} per catch type)")
    flight = {k: np.mean([d.flight_frames for d in train[k]]) for k in CATCH_TYPES}
    true_s = np.array([d.flight_frames / flight[d.kind] for d in throws])
    say(
        "| method | catch rate (closest approach < 5 cm) | ball touches the hand | median closest [cm] | type right | "
        "s* within 10% of the true ratio | median s* error |"
    )
    say("|---|---|---|---|---|---|---|")
    for mth in methods:
        r = res[mth]
        c = np.array([x["closest"] for x in r])
        err = np.abs(np.array([x["s"] for x in r]) - true_s) / true_s
        adapted = mth.startswith("reshaped")
        sw, se = (f"{np.mean(err <= 0.1):.3f}", f"{np.median(err) * 100:.1f}%") if adapted else ("-", "-")
        say(
            f"| {mth} | {np.mean(c < 0.05):.3f} | {np.mean([x['touched'] for x in r]):.3f} | "
            f"{np.median(c) * 100:.1f} | "
            f"{np.mean([x['kind'] == x['true_kind'] for x in r]):.3f} | {sw} | {se} |"
        )
    for mth in (m for m in methods if m.startswith("reshaped")):
        rs = res[mth]
        say(
            f"- whole-body IK ({mth}): hand on the path max {np.nanmax([x['hand_error'] for x in rs]):.2e} m over "
            f"the solved frames ({np.mean([x['reachable'] for x in rs]) * 100:.1f}% of the frames), feet max "
            f"{max(x['foot_error'] for x in rs):.2e} m, CoM margin min {min(x['com_margin'] for x in rs):.3f} m; "
            f"joint tracking in MuJoCo max {max(x['tracking'] for x in rs):.3f} rad"
        )
    rendered = fig9(scene, {m: res[m][0] for m in methods}, os.path.join(args.out, "fig9_snapshots.png"))
    if not rendered:
        say("- Fig. 9 not rendered: no offscreen GL")
    say("")
    say(f"CPU time {time.process_time() - t_start:.0f} s")
    with open(os.path.join(args.out, "ball_catching.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
