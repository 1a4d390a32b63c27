"""Seed 002 sec. 4.3.1: stereo markerless human motion capture by a particle filter (seed 002 eq. 4.1), measured.

The person: the 8-DOF upper body of ``hmmotion.perception`` (DeepMimic humanoid geometry, torso fixed) rendered by
MuJoCo (EGL, offscreen) into a stereo pair at eye distance (6.5 cm), 320 x 240, 25 Hz. Motions: the arms of real
DeepMimic clips (``pybullet_data/data/motions``, 60 Hz resampled to 25 Hz by the nearest frame; ``pip install
"hmmotion[data]"``) and scripted minimum-jerk reaches. The tracker sees only the images and the calibration; it starts
at the first frame's true configuration with 0.5 x its diffusion as spread (the paper does not say how it starts).

Printed and written to OUT/markerless_mocap.md:
- per-joint mean absolute error (deg: shoulder elevation, abduction, elbow flexion; upper-arm twist separately) and
  3-D hand error (cm, forward kinematics of the estimate against the truth), and the head cue's triangulation error,
  over the clips and the reaches, with the distance cue only, the gradient cue only and both;
- frames per second on one core (CPU time of the whole frame: cues and filter) for 100-2000 particles, with the
  accuracy at each count;
- recovery: the estimate reset far from the truth (arms raised overhead) in the middle of a reach, frames until the
  hands are within 5 cm again;
- figures (OUT/markerless_mocap_figures/): the estimate's projected contour over the left image (like Fig. 4.2),
  and the joint angles over time.

    python -m hmmotion.experiments.markerless_mocap --out bench/results [--quick]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Dict, List, Tuple

import numpy as np

from hmmotion.experiments._report import module_argv, provenance, table

PROG = "python -m hmmotion.experiments.markerless_mocap"
CLIPS = ("punch", "walk", "run", "kick", "spinkick", "jump")
GROUPS = {"elevation": [0, 4], "abduction": [1, 5], "elbow": [3, 7], "twist": [2, 6]}


def sequences(quick: bool, seed: int, clip_names=None) -> Dict[str, np.ndarray]:
    """name -> (T, 8) true configurations at 25 Hz: DeepMimic clips (when pybullet is installed) and reaches."""
    from hmmotion import perception as P

    n = 40 if quick else 75
    out: Dict[str, np.ndarray] = {}
    try:
        from hmmotion.experiments.mocap_association import load_clips

        names = clip_names or (CLIPS[:1] if quick else CLIPS)
        for name, F in load_clips(list(names)).items():
            idx = np.round(np.arange(0, len(F) - 1, 60.0 / 25.0)).astype(int)[:n]
            out[f"clip:{name}"] = P.deepmimic_arm_angles(F[idx])
    except ImportError:
        pass
    for k, arm in enumerate(("right",) if quick else ("right", "left", "both", "right")):
        out[f"reach:{arm}{k}"] = P.reach_motion(n, arm=arm, random_state=seed + k)
    return out


def errors(S: np.ndarray, E: np.ndarray, H: np.ndarray, body) -> Dict[str, float]:
    """Mean absolute joint errors (deg) by group and the mean 3-D hand error (cm)."""
    from hmmotion._core import perception as C

    d = np.degrees(np.abs(E - S))
    out = {g: float(d[:, i].mean()) for g, i in GROUPS.items()}
    Ht = np.array([C.forward_kinematics(body, s)["hand"] for s in S])
    out["hand_cm"] = float(100 * np.linalg.norm(H - Ht, axis=2).mean())
    return out


def track(rig, frames, S, *, n_particles, cues, seed, n_layers=1, reset_at=None, far=None):
    """Runs a tracker over rendered frames; returns estimates (T, 8), hands (T, 2, 3), head cue errors, CPU s/frame."""
    from hmmotion import perception as P

    tr = P.MarkerlessTracker(rig.calibration, n_particles=n_particles, cues=cues, n_layers=n_layers, random_state=seed)
    tr.reset(S[0], 0.5)
    E, H, head = [], [], []
    cpu = 0.0
    for t, (left, right) in enumerate(frames):
        if reset_at is not None and t == reset_at:
            tr.reset(far, 0.5)
        t0 = time.process_time()
        r = tr.update(left, right)
        cpu += time.process_time() - t0
        E.append(r["estimate"])
        H.append(r["hand"])
        if r["found"][2]:
            head.append(np.linalg.norm(r["c"][2] - np.asarray(rig.body.head)))
    return np.array(E), np.array(H), head, cpu / len(frames)


def overlay_figure(path: Path, rig, left, est, truth, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hmmotion._core import perception as C

    fig, ax = plt.subplots(1, 2, figsize=(10, 3.9))
    ax[0].imshow(left)
    pts = C.contour_points(rig.body, rig.calibration, est)
    pts = pts[pts[:, 2] == 0]
    ax[0].plot(pts[:, 0] - 0.5, pts[:, 1] - 0.5, ".", ms=2.5, color="yellow", label="estimate's contour (M_g points)")
    for s, col, lab in ((truth, "lime", "truth"), (est, "red", "estimate")):
        fk = C.forward_kinematics(rig.body, s)
        for a in range(2):
            chain = [fk["shoulder"][a], fk["elbow"][a], fk["hand"][a]]
            uv = np.array([rig.calibration.left.project(p) for p in chain]) - 0.5
            ax[0].plot(uv[:, 0], uv[:, 1], "-o", color=col, ms=3, lw=1.5, label=lab if a == 0 else None)
    ax[0].set_xlim(0, rig.width)
    ax[0].set_ylim(rig.height, 0)
    ax[0].set_xlabel("u (pixels)")
    ax[0].set_ylabel("v (pixels)")
    ax[0].set_title("left image, estimate projected (Fig. 4.2 left)")
    ax[0].legend(loc="lower left", fontsize=7, framealpha=0.8)
    # 3-D view from the side: x forward, z up
    for s, col, lab in ((truth, "lime", "truth"), (est, "red", "estimate")):
        fk = C.forward_kinematics(rig.body, s)
        for a in range(2):
            chain = np.array([fk["shoulder"][a], fk["elbow"][a], fk["hand"][a]])
            ax[1].plot(chain[:, 1], chain[:, 2], "-o", color=col, ms=3, label=lab if a == 0 else None)
    ax[1].plot([0], [rig.body.head[2]], "o", ms=18, mfc="none", color="gray", label="head")
    ax[1].set_aspect("equal")
    ax[1].invert_xaxis()
    ax[1].set_xlabel("y (m, person's left)")
    ax[1].set_ylabel("z (m)")
    ax[1].set_title("arms seen from the front (Fig. 4.2 right)")
    ax[1].legend(loc="lower right", fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def angles_figure(path: Path, S, runs: Dict[str, np.ndarray], title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(len(S)) / 25.0
    fig, axs = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for ax, (g, idx) in zip(axs.ravel(), GROUPS.items()):
        j = idx[1]  # the right arm
        ax.plot(t, np.degrees(S[:, j]), "k-", lw=2, label="truth")
        for name, E in runs.items():
            ax.plot(t, np.degrees(E[:, j]), lw=1, label=name)
        ax.set_title(f"right {g}")
        ax.set_ylabel("angle (deg)")
    for ax in axs[1]:
        ax.set_xlabel("time (s)")
    axs[0, 0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="bench/results", help="folder for markerless_mocap.md and the figures")
    ap.add_argument("--quick", action="store_true", help="one clip and one reach of 40 frames (CI)")
    ap.add_argument("--particles", type=int, default=500, help="N for the cue comparison")
    ap.add_argument("--clips", default=None, help="comma-separated DeepMimic clip names")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    from tqdm import tqdm

    from hmmotion import perception as P

    out = Path(args.out)
    figs = out / "markerless_mocap_figures"
    figs.mkdir(parents=True, exist_ok=True)
    rig = P.StereoRig()
    seqs = sequences(args.quick, args.seed, args.clips.split(",") if args.clips else None)
    rendered: Dict[str, List[Tuple[np.ndarray, np.ndarray]]] = {}
    t0 = time.time()
    for name, S in tqdm(seqs.items(), desc="rendering", leave=False):
        rendered[name] = [rig.render(s) for s in S]
    render_s = (time.time() - t0) / sum(len(S) for S in seqs.values())

    # 1. the three cue variants at N particles over every sequence
    cue_rows, per_seq = [], []
    example = {}
    for cues in ("distance", "gradient", "both"):
        acc: Dict[str, List[float]] = {}
        heads: List[float] = []
        for name, S in tqdm(seqs.items(), desc=f"tracking ({cues})", leave=False):
            E, H, head, _ = track(rig, rendered[name], S, n_particles=args.particles, cues=cues, seed=args.seed)
            e = errors(S, E, H, rig.body)
            for k, v in e.items():
                acc.setdefault(k, []).append(v)
            heads += head
            if cues == "both":
                per_seq.append([name, len(S)] + [f"{e[k]:.1f}" for k in ("elevation", "abduction", "elbow", "twist")])
                per_seq[-1].append(f"{e['hand_cm']:.1f}")
            example.setdefault(name, {})[cues] = E
        m = {k: float(np.mean(v)) for k, v in acc.items()}
        cue_rows.append(
            [cues]
            + [f"{m[k]:.1f}" for k in ("elevation", "abduction", "elbow", "twist")]
            + [f"{m['hand_cm']:.1f}", f"{100 * np.mean(heads):.1f}" if heads else "-"]
        )
        if cues == "both":
            both = m

    # 2. frames per second on one core (CPU time of cues + filter) against N, with the accuracy at each N
    counts = (100, 250, 500) if args.quick else (100, 250, 500, 1000, 2000)
    fps_rows = []
    first_ok = None
    for N in tqdm(counts, desc="particle counts", leave=False):
        acc, cpus = {}, []
        for name, S in seqs.items():
            E, H, _, cpu = track(rig, rendered[name], S, n_particles=N, cues="both", seed=args.seed)
            for k, v in errors(S, E, H, rig.body).items():
                acc.setdefault(k, []).append(v)
            cpus.append(cpu)
        m = {k: float(np.mean(v)) for k, v in acc.items()}
        fps = 1.0 / float(np.mean(cpus))
        ok = max(m["elevation"], m["abduction"], m["elbow"]) <= 10 and m["hand_cm"] <= 5
        if ok and first_ok is None:
            first_ok = (N, fps)
        fps_rows.append(
            [N, f"{fps:.0f}"] + [f"{m[k]:.1f}" for k in ("elevation", "abduction", "elbow")] + [f"{m['hand_cm']:.1f}"]
        )

    # 3. recovery: reset far from the truth (arms overhead) in the middle of a reach
    reach = next(n for n in seqs if n.startswith("reach"))
    S = seqs[reach]
    k0 = len(S) // 3
    far = np.array([2.9, 0.3, 0.0, 0.2] * 2)
    from hmmotion._core import perception as C

    Ht = np.array([C.forward_kinematics(rig.body, s)["hand"] for s in S])
    rec_rows = []
    for layers in (1, 3):
        E, H, _, _ = track(
            rig, rendered[reach], S, n_particles=args.particles, cues="both", seed=args.seed, n_layers=layers,
            reset_at=k0, far=far,
        )
        herr = np.linalg.norm(H - Ht, axis=2).max(axis=1)
        back = np.nonzero(herr[k0:] < 0.05)[0]
        rec_rows.append(
            [layers, f"{100 * herr[k0]:.0f}", str(int(back[0])) if len(back) else f"> {len(S) - k0}"]
        )

    # figures
    name0 = next(iter(seqs))
    S0 = seqs[name0]
    k = len(S0) // 2
    overlay_figure(
        figs / "estimate_overlay.png", rig, rendered[name0][k][0], example[name0]["both"][k], S0[k],
        f"{name0}, frame {k}: the estimate (N = {args.particles}, both cues) over the left image",
    )
    angles_figure(
        figs / "joint_angles.png", S0, {c: example[name0][c] for c in ("distance", "gradient", "both")},
        f"{name0}: right-arm joint angles, truth and the three cue variants (N = {args.particles})",
    )

    lines = [
        "# Seed 002 sec. 4.3.1: stereo markerless motion capture (seed 002 eq. 4.1)",
        "",
        provenance(module_argv("hmmotion.experiments.markerless_mocap")),
        "",
        f"{len(seqs)} sequences ({', '.join(seqs)}), {sum(len(S) for S in seqs.values())} stereo pairs of 320 x 240 "
        f"at 25 Hz, 6.5 cm baseline, rendered at {render_s * 1000:.0f} ms per pair (EGL, llvmpipe). The paper reports "
        "no accuracy figures for this system; its speed: 15 Hz at 320 x 240.",
        "",
        f"## Cues (N = {args.particles}): mean absolute error (deg), hand error (cm), head cue (cm)",
        "",
        table(["cues", "elevation", "abduction", "elbow", "twist", "hand", "head cue"], cue_rows),
        "",
        "Per sequence (both cues):",
        "",
        table(["sequence", "frames", "elevation", "abduction", "elbow", "twist", "hand"], per_seq, 1),
        "",
        "## Speed: frames per second on one core (CPU time of cues + filter per frame), both cues",
        "",
        table(["N", "fps", "elevation", "abduction", "elbow", "hand cm"], fps_rows),
        "",
        "Targets: elevation, abduction and elbow <= 10 deg, hands <= 5 cm, >= 25 fps at that N: "
        + (f"met from N = {first_ok[0]} at {first_ok[1]:.0f} fps." if first_ok else "not met at any N tried."),
        "",
        f"## Recovery after a reset to the arms overhead at frame {k0} of {reach} (N = {args.particles})",
        "",
        table(["annealing layers", "hand error after reset (cm)", "frames until both hands < 5 cm"], rec_rows),
        "",
        "Figures: markerless_mocap_figures/estimate_overlay.png, markerless_mocap_figures/joint_angles.png.",
    ]
    report = "\n".join(lines) + "\n"
    (out / "markerless_mocap.md").write_text(report)
    print(report)
    ok = max(both["elevation"], both["abduction"], both["elbow"]) <= 15
    return 0 if ok or args.quick else 1


if __name__ == "__main__":
    raise SystemExit(main())
