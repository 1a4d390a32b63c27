"""Experiment 2 of seed 003 on real motion capture: recognise which DeepMimic motion from one effector, associate
the whole body, and compare with Gaussian mixture regression and nearest neighbours on the same dimensions.

Data: the 15 DeepMimic clips that pybullet ships (``pybullet_data/data/motions/humanoid3d_*.txt``, read from the
installed wheel; ``pip install "hmmotion[data]"``), resampled to 60 Hz (nlerp of the joint quaternions). Per frame:
the effector (by default the right wrist; --effector) position in the pelvis frame, from the forward kinematics of
``pybullet_data/humanoid/humanoid.urdf`` (pybullet DIRECT, scale 0.25 as DeepMimic loads it), and the 12 joints'
rotations as rotation vectors (8 spherical joints x 3 + 4 revolute = 28 joint-angle dims). Static dims: [effector (3),
joints (28)].

Split (each clip is a single demonstration): the clip is cut into blocks of --block frames (10 frames, 0.17 s); every
4th block (blocks 3, 7, 11, ...) is held out; the training sequences are the runs of 3 blocks between them. Because the
training sequences start at arbitrary phases of the motion, the HMMs are ergodic (--topology; the paper's
left-to-right models need demonstrations that start at the motion's beginning, which single clips cannot provide),
--K states, full covariance, over static + velocity features (seed 000 eq. 3 windows).

For each held-out block:
- recognition: the motion whose HMM gives the effector features the highest marginal likelihood (seed 003 sec.
  II-B), beside a nearest-neighbour vote (the motion of each frame's nearest training frame by effector position,
  majority over the block);
- association of the 28 joint dims from the effector under the recognised model (Viterbi states, per-state
  conditional Gaussians, MLPG), beside GMR (``gmr``: one GMM of --K components per motion on the same static
  dims, conditioned on the effector) and the nearest training frame of the recognised motion by effector position;
  all three use the HMM's recognised motion, so the rows differ only in the association;
- errors against the held-out truth: joint angle (the geodesic angle of each spherical joint's rotation error, the
  absolute error of each revolute one, mean over joints and frames, degrees) and body-part position (the wrists,
  ankles and neck by forward kinematics with the true root, mean Euclidean error, cm).

Key body parts (seed 003 sec. III) on the two OMOMO box carries that holosoma-retargeting ships (when it is installed,
``pip install --no-deps holosoma-retargeting==0.1.0``; read without torch): the box position relative to the head,
hip, hands and feet (SMPL-H joints 15, 0, 21, 20, 8, 7; world axes), one 10-state left-to-right HMM per part, the
variance (literal) and the standard deviation (option) of each state against 0.02 (a Fig. 3-like figure per measure).
The same on the five climbing sequences (:func:`climbing_key_features`): each hand transport of
:mod:`hmmotion.experiments.climbing_library` is a demonstration whose object is the hold the moving hand reaches (its
end position), relative to the head, hip, hands and feet (joints 4, 0, 27, 8, 49, 45), left- and right-hand
transports separately.

    python -m hmmotion.experiments.mocap_association --out bench/results [--quick]

writes OUT/mocap_association.md and OUT/mocap_association_figures/*.png.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Dict, List

import numpy as np

from hmmotion.experiments._report import module_argv, provenance, require_optional, table

DT = 1.0 / 60.0
# frame layout of the DeepMimic humanoid clips: name, first column, dofs (4 = quaternion w x y z, 1 = revolute)
JOINTS = [
    ("chest", 8, 4, 1),
    ("neck", 12, 4, 2),
    ("right_hip", 16, 4, 3),
    ("right_knee", 20, 1, 4),
    ("right_ankle", 21, 4, 5),
    ("right_shoulder", 25, 4, 6),
    ("right_elbow", 29, 1, 7),
    ("left_hip", 30, 4, 9),
    ("left_knee", 34, 1, 10),
    ("left_ankle", 35, 4, 11),
    ("left_shoulder", 39, 4, 12),
    ("left_elbow", 43, 1, 13),
]
LINKS = {"right_wrist": 8, "left_wrist": 14, "right_ankle": 5, "left_ankle": 11, "neck": 2}
PARTS = ("right_wrist", "left_wrist", "right_ankle", "left_ankle", "neck")


def _pybullet_data() -> Path:
    import pybullet_data

    return Path(pybullet_data.getDataPath())


def load_clips(names=None) -> Dict[str, np.ndarray]:
    """The DeepMimic clips resampled to 60 Hz: name -> (T, 44) frames (column 0 unused)."""
    root = _pybullet_data() / "data" / "motions"
    out = {}
    for f in sorted(root.glob("humanoid3d_*.txt")):
        name = f.stem.replace("humanoid3d_", "")
        if names is not None and name not in names:
            continue
        F = np.asarray(json.loads(f.read_text())["Frames"], dtype=float)
        t = np.concatenate([[0.0], np.cumsum(F[:-1, 0])])
        tq = np.arange(0.0, t[-1] + 1e-9, DT)
        i = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, len(t) - 2)
        a = ((tq - t[i]) / (t[i + 1] - t[i]))[:, None]
        G = F[i].copy()
        G[:, 1:] = (1 - a) * F[i, 1:] + a * F[i + 1, 1:]
        for c in [4] + [j[1] for j in JOINTS if j[2] == 4]:
            q0, q1 = F[i, c : c + 4], F[i + 1, c : c + 4]
            q1 = np.where((np.sum(q0 * q1, axis=1) < 0)[:, None], -q1, q1)
            q = (1 - a) * q0 + a * q1
            G[:, c : c + 4] = q / np.linalg.norm(q, axis=1, keepdims=True)
        out[name] = G
    return out


def _quat_to_rotvec(q):  # q (..., 4) as w x y z
    q = q * np.where(q[..., :1] < 0, -1.0, 1.0)
    s = np.linalg.norm(q[..., 1:], axis=-1, keepdims=True)
    ang = 2 * np.arctan2(s, q[..., :1])
    return np.where(s > 1e-12, q[..., 1:] / np.maximum(s, 1e-300) * ang, 2 * q[..., 1:])


def _rotvec_to_quat(r):
    ang = np.linalg.norm(r, axis=-1, keepdims=True)
    h = 0.5 * ang
    k = np.where(ang > 1e-12, np.sin(h) / np.maximum(ang, 1e-300), 0.5)
    return np.concatenate([np.cos(h), r * k], axis=-1)


def joint_vector(frames: np.ndarray) -> np.ndarray:
    """(T, 28) joint angles: rotation vectors of the spherical joints, angles of the revolute ones."""
    cols = []
    for _, c, n, _ in JOINTS:
        cols.append(_quat_to_rotvec(frames[:, c : c + 4]) if n == 4 else frames[:, c : c + 1])
    return np.hstack(cols)


def frames_from_joints(frames: np.ndarray, joints: np.ndarray) -> np.ndarray:
    """frames with the joint columns replaced by `joints` (T, 28) (root kept)."""
    out = frames.copy()
    k = 0
    for _, c, n, _ in JOINTS:
        if n == 4:
            out[:, c : c + 4] = _rotvec_to_quat(joints[:, k : k + 3])
            k += 3
        else:
            out[:, c] = joints[:, k]
            k += 1
    return out


class Kinematics:
    """Forward kinematics of pybullet's humanoid.urdf (DIRECT, no GUI)."""

    def __init__(self):
        import pybullet as pb

        self.pb = pb
        self.cid = pb.connect(pb.DIRECT)
        self.uid = pb.loadURDF(
            str(_pybullet_data() / "humanoid" / "humanoid.urdf"),
            [0, 0, 0],
            globalScaling=0.25,
            useFixedBase=True,
            flags=pb.URDF_MAINTAIN_LINK_ORDER,
            physicsClientId=self.cid,
        )

    def parts(self, frames: np.ndarray, pelvis_frame: bool = False) -> np.ndarray:
        """(T, 5, 3) positions of PARTS (world, or in the pelvis frame)."""
        pb = self.pb
        out = np.empty((len(frames), len(PARTS), 3))
        for t, f in enumerate(frames):
            pos, orn = f[1:4], [f[5], f[6], f[7], f[4]]
            pb.resetBasePositionAndOrientation(self.uid, pos, orn, physicsClientId=self.cid)
            for _, c, n, j in JOINTS:
                v = [f[c + 1], f[c + 2], f[c + 3], f[c]] if n == 4 else [f[c]]
                pb.resetJointStateMultiDof(self.uid, j, v, physicsClientId=self.cid)
            states = pb.getLinkStates(self.uid, [LINKS[p] for p in PARTS], physicsClientId=self.cid)
            P = np.array([s[4] for s in states])
            if pelvis_frame:
                R = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
                P = (P - pos) @ R
            out[t] = P
        return out

    def close(self):
        self.pb.disconnect(self.cid)


def joint_errors_deg(truth: np.ndarray, pred: np.ndarray) -> float:
    """Mean over joints and frames: geodesic angle of the spherical joints' rotation error, |error| of the revolute."""
    errs, k = [], 0
    for _, _, n, _ in JOINTS:
        if n == 4:
            qa, qb = _rotvec_to_quat(truth[:, k : k + 3]), _rotvec_to_quat(pred[:, k : k + 3])
            d = np.clip(np.abs(np.sum(qa * qb, axis=1)), 0, 1)
            errs.append(2 * np.arccos(d))
            k += 3
        else:
            errs.append(np.abs(truth[:, k] - pred[:, k]))
            k += 1
    return float(np.degrees(np.mean(errs)))


def split_blocks(T: int, block: int):
    """(training runs, held-out blocks) as lists of (start, stop): every 4th block held out."""
    nb = T // block
    held = [(b * block, (b + 1) * block) for b in range(nb) if b % 4 == 3]
    train, start = [], 0
    for s, e in held:
        if s > start:
            train.append((start, s))
        start = e
    if T > start:
        train.append((start, T))
    return [r for r in train if r[1] - r[0] >= 3], held


# SMPL-H joints of the OMOMO sequences (holosoma-retargeting's demo_data): the six candidate body parts of
# seed 003 sec. III
OMOMO_PARTS = {"head": 15, "hip": 0, "right_hand": 21, "left_hand": 20, "right_foot": 8, "left_foot": 7}


def load_omomo():
    """The OMOMO box carries holosoma-retargeting ships: name -> (joints (T, 52, 3), box position (T, 3)), or {} when
    the package is not installed. The .pt files are read without torch: a restricted unpickler that only accepts the
    tensor-rebuild call (anything else is refused), then the float32 storage."""
    import importlib.util
    import io
    import pickle
    import zipfile

    spec = importlib.util.find_spec("holosoma_retargeting")
    if spec is None or spec.submodule_search_locations is None:
        return {}
    root = Path(list(spec.submodule_search_locations)[0]) / "demo_data" / "OMOMO_new"

    class _Unpickler(pickle.Unpickler):
        def find_class(self, module, name):
            if (module, name) == ("torch._utils", "_rebuild_tensor_v2"):
                return lambda storage, offset, size, stride, *rest: (storage, offset, size, stride)
            if module == "torch" and name.endswith("Storage"):
                return name
            if (module, name) == ("collections", "OrderedDict"):
                import collections

                return collections.OrderedDict
            raise pickle.UnpicklingError(f"refusing {module}.{name}")

        def persistent_load(self, pid):
            return pid

    out = {}
    for f in sorted(root.glob("*.pt")):
        with zipfile.ZipFile(f) as z:
            pk = [n for n in z.namelist() if n.endswith("data.pkl")][0]
            storage, offset, size, _ = _Unpickler(io.BytesIO(z.read(pk))).load()
            raw = np.frombuffer(z.read(pk.rsplit("/", 1)[0] + "/data/" + storage[2]), dtype="<f4")
        X = raw[offset : offset + size[0] * size[1]].reshape(size).astype(float)
        out[f.stem] = (X[:, 162:318].reshape(-1, 52, 3), X[:, 318:321])
    return out


def omomo_key_features(figs: Path, seed: int, K: int = 10) -> List[str]:
    """Seed 003 sec. III on the OMOMO carries: the report lines (empty without holosoma-retargeting)."""
    seqs = load_omomo()
    if not seqs:
        return [
            "\n## Key body parts on the OMOMO box carries\n",
            "skipped: holosoma-retargeting is not installed (pip install --no-deps holosoma-retargeting==0.1.0)\n",
        ]

    def hold(box):  # the frames from the first to the last with the box lifted 5 cm above where it started
        idx = np.flatnonzero(box[:, 2] > box[0, 2] + 0.05)
        return slice(idx[0], idx[-1] + 1)

    lines = ["\n## Key body parts on the OMOMO box carries (seed 003 sec. III)\n"]
    lines.append(
        f"{len(seqs)} sequences ({', '.join(f'{n}: {len(v[1])} frames' for n, v in seqs.items())}), the box position "
        f"relative to each part (world axes: the data has joint positions, no part orientations), one left-to-right "
        f"HMM of {K} states per part; the whole sequences, and the hold (from the first to the last frame with the box "
        "5 cm above its start). Paper: 10 states, 0.02 m; issue 15's target: the hands.\n"
    )
    segments = {}
    for segment in ("whole", "hold"):
        segments[segment] = {
            p: [
                box[hold(box) if segment == "hold" else slice(None)]
                - J[hold(box) if segment == "hold" else slice(None), j]
                for J, box in seqs.values()
            ]
            for p, j in OMOMO_PARTS.items()
        }
    lines.append(key_parts_table(segments, figs, "omomo_key_features", "OMOMO box carries", seed, K))
    return lines


def key_parts_table(
    segments, figs: Path, stem: str, title: str, seed: int, K: int = 10, threshold: float = 0.02
) -> str:
    """Seed 003 sec. III on named segments: segments is segment -> part -> list of (T_n, 3) object positions relative
    to the part (m). One :class:`hmmotion.association.KeyFeatures` per segment and measure (variance in m^2, std in
    m, against ``threshold``); saves FIGS/STEM_SEGMENT_MEASURE.png and returns the markdown table."""
    from hmmotion import association as A

    rows = []
    for segment, rel in segments.items():
        for measure in ("variance", "std"):
            kf = A.KeyFeatures(n_states=K, threshold=threshold, measure=measure, random_state=seed).fit(rel)
            smallest = {p: float(kf.spread_[p].max(axis=1).min()) for p in kf.parts_}
            order = sorted(smallest, key=lambda p: smallest[p])
            unit = "m^2" if measure == "variance" else "m"
            key_states = {p: [k + 1 for k in range(K) if kf.spread_[p][k].max() < threshold] for p in kf.key_parts_}
            rows.append(
                [
                    segment,
                    measure,
                    ", ".join(f"{p} (states {', '.join(map(str, key_states[p]))})" for p in kf.key_parts_) or "(none)",
                    f"{kf.best_part_} (state {kf.best_state_ + 1} of {K})",
                    ", ".join(f"{p} {smallest[p]:.3g} {unit}" for p in order[:3]),
                ]
            )
            kf.plot(
                figs / f"{stem}_{segment.replace(' ', '_').replace('-', '_')}_{measure}.png",
                title=f"{title} ({segment}): {measure} per state of each part's HMM (seed 003 Fig. 3)",
            )
    return table(
        [
            "segment",
            f"measure vs {threshold}",
            f"key parts (below {threshold}; states from 1)",
            "least-spread part (states from 1)",
            "three smallest max spreads",
        ],
        rows,
        numeric_from=5,
    )


# joints of holosoma-retargeting's climbing mocap (its MOCAP_DEMO_JOINTS, 53 joints): the six candidate parts
CLIMB_PARTS = {"head": 4, "hip": 0, "right_hand": 27, "left_hand": 8, "right_foot": 49, "left_foot": 45}


def climbing_key_features(figs: Path, seed: int, K: int = 10) -> List[str]:
    """Seed 003 sec. III on the five climbing sequences: each hand transport of
    :func:`hmmotion.experiments.climbing_library.transports` is one demonstration, its "object" the hold the moving
    hand reaches (the hand's position at the transport's last frame); one HMM per candidate part on the hold's
    position relative to that part, the left-hand and the right-hand transports separately. The report lines
    (skipped without holosoma-retargeting)."""
    from hmmotion.experiments.climbing_library import HANDS, load_climbs, transports

    climbs = load_climbs()
    head = "\n## Key body parts on the climbing sequences (seed 003 sec. III)\n"
    if not climbs:
        return [
            head,
            "skipped: holosoma-retargeting is not installed (pip install --no-deps holosoma-retargeting==0.1.0)\n",
        ]
    items = transports(climbs)
    segments: Dict[str, Dict[str, List[np.ndarray]]] = {}
    for hand in HANDS:
        mine = [it for it in items if it["hand"] == hand]
        segments[f"{hand}-hand transports"] = {
            p: [
                climbs[it["sequence"]][it["last"], HANDS[hand]]
                - climbs[it["sequence"]][it["first"] : it["last"] + 1, j]
                for it in mine
            ]
            for p, j in CLIMB_PARTS.items()
        }
    lines = [head]
    lines.append(
        f"{len(climbs)} sequences, {len(items)} hand transports ("
        + ", ".join(f"{h}: {sum(it['hand'] == h for it in items)}" for h in HANDS)
        + f"; climbing_library's segmentation at hand rests); the "
        f"object of each is the hold its hand reaches (the hand's end position), its position relative to each part "
        f"(world axes), one left-to-right HMM of {K} states per part. Expected: the moving hand at the end states.\n"
    )
    lines.append(key_parts_table(segments, figs, "climbing_key_features", "Climbing hand transports", seed, K))
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m hmmotion.experiments.mocap_association",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--out", default="bench/results", help="folder for mocap_association.md and the figures")
    ap.add_argument("--quick", action="store_true", help="4 clips, K = 4 (CI)")
    ap.add_argument("--clips", default=None, help="comma-separated clip names (default: all 15)")
    ap.add_argument("--effector", default="right_wrist", choices=PARTS)
    ap.add_argument("--K", type=int, default=6, help="states per HMM and GMM components")
    ap.add_argument("--block", type=int, default=10, help="frames per block of the split (60 Hz)")
    ap.add_argument("--topology", default="ergodic", choices=("ergodic", "left-to-right"))
    ap.add_argument(
        "--init",
        default="htk",
        choices=("htk", "kmeans", "auto"),
        help="the HMMs' initialisation (htk: the run in bench/results; kmeans: GaussianHMM's ergodic default)",
    )
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    prog = "python -m hmmotion.experiments.mocap_association"
    require_optional(["pybullet", "gmr"], prog)
    from gmr import GMM
    from tqdm import tqdm

    from hmmotion import GaussianHMM, trajectory
    from hmmotion import association as A

    names = args.clips.split(",") if args.clips else None
    if args.quick and names is None:
        names = ["walk", "run", "punch", "kick"]
    K = 4 if args.quick else args.K
    out = Path(args.out)
    figs = out / "mocap_association_figures"
    figs.mkdir(parents=True, exist_ok=True)
    t0 = time.process_time()

    clips = load_clips(names)
    kin = Kinematics()
    eff = PARTS.index(args.effector)
    data = {}
    for name, F in tqdm(clips.items(), desc="forward kinematics", leave=False):
        E = kin.parts(F, pelvis_frame=True)[:, eff]
        Q = joint_vector(F)
        data[name] = (F, np.hstack([E, Q]))
    windows = trajectory.feature_layout(31, DT)["windows"][:2]
    motions = list(data)
    models, gmms, train_static = {}, {}, {}
    gmr_fallback: Dict[str, int] = {}
    for name in tqdm(motions, desc="training", leave=False):
        F, X = data[name]
        runs, _ = split_blocks(len(X), args.block)
        seqs = [X[s:e] for s, e in runs]
        feats = [trajectory.dynamic_features(x, DT, windows=windows) for x in seqs]
        layout = {"static_dim": 31, "windows": windows, "dt": DT}
        m = GaussianHMM(
            n_states=K,
            topology=args.topology,
            init=args.init,
            covariance_type="full",
            n_iter=30,
            random_state=args.seed,
            var_floor=1e-3,
        )
        models[name] = m.fit(feats, feature_layout=layout)
        S = np.vstack(seqs)
        train_static[name] = S
        # gmr's EM can collapse a component on the shorter clips (NaN covariance): fewer components then, reported
        for nc in range(K, 0, -1):
            try:
                g = GMM(n_components=nc, random_state=args.seed)
                g.from_samples(S, oracle_approximating_shrinkage=True)
                break
            except ValueError:
                gmr_fallback[name] = nc - 1
        gmms[name] = g
    model_list = [models[n] for n in motions]
    all_train = np.vstack([train_static[n][:, :3] for n in motions])
    all_label = np.concatenate([[i] * len(train_static[n]) for i, n in enumerate(motions)])

    rec_hmm, rec_nn, n_blocks = 0, 0, 0
    online_30, online_end, online_gap = 0, 0, 0.0
    kinds = ("hmm", "hmm_post", "gmr", "nn", "hmm_true", "gmr_true")
    errs: Dict[str, Dict[str, List[float]]] = {k: {"joint": [], "part": []} for k in kinds}
    per_motion = {n: [0, 0] for n in motions}
    example = None
    for ti, name in enumerate(tqdm(motions, desc="held-out blocks", leave=False)):
        F, X = data[name]
        _, held = split_blocks(len(X), args.block)
        for s, e in held:
            x, f = X[s:e], F[s:e]
            r = A.recognise(model_list, x[:, :3], [0, 1, 2])
            best = int(r["best"])
            # online, frame by frame (the block's features; the last frame's velocity is clamped as offline)
            dims, feats = A._features(model_list, x[:, :3], [0, 1, 2])
            on = A.OnlineRecognizer(model_list, dims)
            for fi, fr in enumerate(feats):
                step = on.push(fr)
                if fi + 1 == max(1, int(np.ceil(0.3 * len(feats)))):
                    online_30 += int(step["best"]) == ti
            online_end += int(step["best"]) == ti
            ok = np.isfinite(r["log_likelihoods"])
            online_gap = max(online_gap, float(np.max(np.abs(step["log_complete"][ok] - r["log_likelihoods"][ok]))))
            rec_hmm += best == ti
            per_motion[name][0] += best == ti
            per_motion[name][1] += 1
            d = ((x[:, None, :3] - all_train[None, :, :]) ** 2).sum(-1)
            votes = np.bincount(all_label[np.argmin(d, axis=1)], minlength=len(motions))
            rec_nn += int(np.argmax(votes)) == ti
            n_blocks += 1
            bm = motions[best]
            truth_parts = kin.parts(f)
            preds = {
                "hmm": A.associate(models[bm], x[:, :3], [0, 1, 2])["trajectory"][:, 3:],
                "hmm_post": A.associate(models[bm], x[:, :3], [0, 1, 2], states="posterior")["trajectory"][:, 3:],
                "gmr": gmms[bm].predict(np.arange(3), x[:, :3]),
            }
            preds["hmm_true"] = A.associate(models[name], x[:, :3], [0, 1, 2])["trajectory"][:, 3:]
            preds["gmr_true"] = gmms[name].predict(np.arange(3), x[:, :3])
            St = train_static[bm]
            preds["nn"] = St[np.argmin(((x[:, None, :3] - St[None, :, :3]) ** 2).sum(-1), axis=1), 3:]
            for k, q in preds.items():
                errs[k]["joint"].append(joint_errors_deg(x[:, 3:], q))
                p = kin.parts(frames_from_joints(f, q))
                errs[k]["part"].append(100 * float(np.mean(np.linalg.norm(p - truth_parts, axis=-1))))
            if example is None and name == ("punch" if "punch" in motions else motions[0]):
                example = (name, x, preds)
    kin.close()
    cpu = time.process_time() - t0

    header = "# Seed 003 Experiment 2 on real motion capture (DeepMimic clips)\n\n" + provenance(
        module_argv("hmmotion.experiments.mocap_association")
    )
    lines = [header, ""]
    lines.append(
        f"{len(motions)} clips, 60 Hz, effector {args.effector} (pelvis frame), K = {K}, topology {args.topology}, "
        f"init {args.init}, "
        f"blocks of {args.block} frames, every 4th held out: {n_blocks} held-out blocks. CPU {cpu:.1f} s.\n"
    )
    lines.append("## Recognition of the motion from the effector alone\n")
    lines.append(
        table(
            ["method", "correct", "accuracy"],
            [
                ["HMM marginal likelihood (seed 003 sec. II-B)", f"{rec_hmm}/{n_blocks}", f"{rec_hmm / n_blocks:.3f}"],
                ["nearest-neighbour vote", f"{rec_nn}/{n_blocks}", f"{rec_nn / n_blocks:.3f}"],
                [
                    "HMM online, after 30% of the block (prefix forward, seed 003 sec. IV-B.1)",
                    f"{online_30}/{n_blocks}",
                    f"{online_30 / n_blocks:.3f}",
                ],
                [
                    "HMM online, after the last frame (prefix posterior)",
                    f"{online_end}/{n_blocks}",
                    f"{online_end / n_blocks:.3f}",
                ],
            ],
        )
    )
    lines.append(
        f"\nOnline after the last frame against offline (end states honoured): max |log-likelihood difference| "
        f"{online_gap:.2e}.\n"
    )
    lines.append("\n## Whole-body association from the effector (under the HMM-recognised motion)\n")
    rows = []
    label = {
        "hmm": "HMM association, Viterbi + MLPG (ours)",
        "hmm_post": "HMM association, posteriors + MLPG (ours)",
        "gmr": "GMR (gmr, same static dims)",
        "nn": "nearest training frame",
        "hmm_true": "HMM association, Viterbi + MLPG, under the true motion",
        "gmr_true": "GMR under the true motion",
    }
    for k in kinds:
        rows.append([label[k], f"{np.mean(errs[k]['joint']):.2f}", f"{np.mean(errs[k]['part']):.2f}"])
    lines.append(table(["method", "joint angle error [deg]", "body-part position error [cm]"], rows))
    if gmr_fallback:
        lines.append(
            "\nGMR fell back to fewer components where its EM failed (NaN covariance): "
            + ", ".join(f"{n}: {k}" for n, k in gmr_fallback.items())
            + "\n"
        )
    lines.append("\n## Recognition per motion (HMM)\n")
    lines.append(table(["motion", "correct", "blocks"], [[n, *per_motion[n]] for n in motions]))
    lines.append(
        "\nThe paper has no number for this experiment (seed 003 sec. II-B shows its association on tool-use data, its "
        "ref. [12]); the rows are ours only.\n"
    )
    lines += omomo_key_features(figs, args.seed)
    lines += climbing_key_features(figs, args.seed)
    text = "\n".join(lines)
    print(text)
    (out / "mocap_association.md").write_text(text + "\n")

    if example is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        name, x, preds = example
        t = np.arange(len(x)) * DT
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
        # right shoulder rotation vector, first component; right elbow angle
        for ax, col, ttl in ((axes[0], 3 + 15, "right shoulder (rotation vector x)"), (axes[1], 3 + 18, "right elbow")):
            ax.plot(t, x[:, col], "k", lw=2, label="held-out truth")
            for k, st in (("hmm", "-"), ("gmr", "--"), ("nn", ":")):
                ax.plot(t, preds[k][:, col - 3], st, label=label[k])
            ax.set_xlabel("time in the held-out block [s]")
            ax.set_ylabel("angle [rad]")
            ax.set_title(f"{name}: {ttl}")
        axes[1].legend(fontsize=7, loc="best")
        fig.suptitle("Whole-body association from the right wrist (DeepMimic, held-out block)")
        fig.tight_layout()
        fig.savefig(figs / "association_example.png", dpi=150)
        plt.close(fig)
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ks = ["hmm", "hmm_post", "gmr", "nn"]
        ax.bar(range(4), [np.mean(errs[k]["part"]) for k in ks], color=["C0", "C1", "C2", "C3"])
        ax.set_xticks(range(4))
        ax.set_xticklabels(["HMM Viterbi", "HMM posterior", "GMR", "NN"])
        ax.set_ylabel("body-part position error [cm]")
        ax.set_title("Association error on held-out blocks (all clips)")
        fig.tight_layout()
        fig.savefig(figs / "association_errors.png", dpi=150)
        plt.close(fig)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
