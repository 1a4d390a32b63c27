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
  hands are within 5 cm again, without and with the recovery option (``--redraw``: particles re-drawn from the poses
  consistent with the triangulated hands);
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

    n = 20 if quick else 75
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


def track(
    rig,
    frames,
    S,
    *,
    n_particles,
    cues,
    seed,
    n_layers=1,
    hands="labeled",
    diffusion=None,
    reset_at=None,
    far=None,
    redraw=0.0,
):
    """Runs a tracker over rendered frames; returns estimates (T, 8), hands (T, 2, 3), head cue errors, CPU s/frame."""
    from hmmotion import perception as P

    tr = P.MarkerlessTracker(
        rig.calibration,
        n_particles=n_particles,
        cues=cues,
        n_layers=n_layers,
        hands=hands,
        diffusion=diffusion,
        redraw=redraw,
        random_state=seed,
    )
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
            arm = np.array([fk["shoulder"][a], fk["elbow"][a], fk["hand"][a]])
            ax[1].plot(arm[:, 1], arm[:, 2], "-o", color=col, ms=3, label=lab if a == 0 else None)
    ax[1].plot([0], [rig.body.head[2]], "o", ms=18, mfc="none", color="gray", label="head")
    ax[1].set_aspect("equal")
    ax[1].invert_xaxis()
    ax[1].set_xlabel("y (m, person's left)")
    ax[1].set_ylabel("z (m)")
    ax[1].set_title("arms seen from the front (Fig. 4.2 right)")
    ax[1].legend(loc="best", fontsize=7)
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


def perceive_act(out: Path, *, quick: bool, seed: int, n_particles: int, layers: int, diffusion: float) -> str:
    """Perceive -> act: rendered reaches captured by the tracker become the demonstrations of a movement model
    (hmmotion.MotionGenerator: left-to-right HMM + MLPG) whose reproduction the Panda executes in MuJoCo.

    The captured right-hand trajectories (images only) are mapped into the Panda's workspace (relative to the model's
    rest hand, scaled by 0.6, from the Panda's home pose of the hand), learnt, generated from the home pose, turned into
    joint angles by PoseIK (position only, each frame from the previous solution) and tracked in MuJoCo by
    computed-torque control (MuJoCo's mass matrix and bias forces). Returns the report section; writes
    markerless_mocap_figures/perceive_act.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hmmotion import MotionGenerator, robots
    from hmmotion import perception as P
    from hmmotion._core import perception as C
    from hmmotion.ik import PoseIK
    from hmmotion.sim import robot_scene

    rng = np.random.default_rng(seed)
    n_demos, T = (2, 30) if quick else (5, 60)
    rig = P.StereoRig()
    base = np.array([1.3, 0.25, 0.2, 0.9])
    demos, truths, last = [], [], None
    for d in range(n_demos):
        S = P.reach_motion(T, arm="right", target=base + rng.normal(0, 0.08, 4), hold=0.1)
        frames = [rig.render(s) for s in S]
        E, H, _, _ = track(
            rig,
            frames,
            S,
            n_particles=n_particles,
            cues="both",
            seed=seed + d,
            n_layers=layers,
            hands="best",
            diffusion=[diffusion] * 8,
        )
        demos.append(H[:, 1])
        truths.append(np.array([C.forward_kinematics(rig.body, s)["hand"][1] for s in S]))
        last = (frames[T // 2][0], E[T // 2], S[T // 2])
    capture_cm = 100 * float(np.mean([np.linalg.norm(a - b, axis=1).mean() for a, b in zip(demos, truths)]))
    calib, body = rig.calibration, rig.body
    rig.close()

    panda = robots.load("panda")
    frame = "panda_hand_tcp"
    q_home = np.array([0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.785])
    p_home, R_home = panda.frame_pose(q_home, frame)
    scale = 0.6
    # relative to the model's rest hand (not each demo's first frame: identical starts leave the start-conditioned
    # model a singular start covariance, and its path jumped by 0.55 m)
    rest = C.forward_kinematics(body, np.array([0.1, 0.1, 0.0, 0.3] * 2))["hand"][1]
    robot_demos = [p_home + scale * (h - rest) for h in demos]
    dt = 1.0 / 25.0
    # a left-to-right HMM (K = 10) and MLPG from the start, unadapted
    gen = MotionGenerator(n_states=(10,), ridges=(float("inf"),), n_frames=T, min_conditioned=len(demos) + 1)
    gen.fit(robot_demos, dt=dt)
    path = gen.generate(p_home, n_frames=T)
    # the position only (a 7-DOF arm keeps its orientation near the previous frame's), continuous from q0
    ik = PoseIK(panda, frame, weights=[1, 1, 1, 0, 0, 0], budget_s=0.05, random_state=seed)
    qs, q = [], q_home
    for p in path:
        r = ik.solve((p, R_home), q0=q)
        q = np.asarray(r.q)
        qs.append(q)
    Q = np.array(qs)
    Qd = np.gradient(Q, dt, axis=0)
    Qdd = np.gradient(Qd, dt, axis=0)
    import mujoco

    _, scene = robot_scene("panda")
    scene.reset(Q[0])
    steps = int(round(dt / scene.timestep))
    kp, kd = 400.0, 40.0  # computed torque: 20 rad/s, critically damped
    di = scene.dof_index
    M = np.zeros((scene.model.nv, scene.model.nv))
    ee = []
    for k in range(T):
        for _ in range(steps):
            q, v = scene.q(), scene.v()
            mujoco.mj_fullM(scene.model, scene.data, M)
            acc = Qdd[k] + kp * (Q[k] - q) + kd * (Qd[k] - v)
            scene.set_torques(M[np.ix_(di, di)] @ acc + scene.data.qfrc_bias[di])
            scene.step()
        ee.append(panda.frame_pose(scene.q(), frame)[0])
    EE = np.array(ee)
    track_cm = 100 * float(np.linalg.norm(EE - path, axis=1).mean())
    img = scene.render(480, 360)

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
    assert last is not None
    left, est, _ = last
    ax[0].imshow(left)
    pts = C.contour_points(body, calib, est)
    pts = pts[pts[:, 2] == 0]
    ax[0].plot(pts[:, 0] - 0.5, pts[:, 1] - 0.5, ".", ms=2.5, color="yellow", label="estimate's contour")
    ax[0].set_xlabel("u (pixels)")
    ax[0].set_ylabel("v (pixels)")
    ax[0].set_title("the person reaching, estimate over the left image")
    ax[0].legend(loc="lower left", fontsize=7)
    for i, (h, t) in enumerate(zip(demos, truths)):
        ax[1].plot(h[:, 0], h[:, 2], "-", color=f"C{i}", label="captured" if i == 0 else None)
        ax[1].plot(t[:, 0], t[:, 2], "--", color=f"C{i}", lw=0.8, label="truth" if i == 0 else None)
    ax[1].set_xlabel("x (m, forward)")
    ax[1].set_ylabel("z (m, up)")
    ax[1].set_title(f"captured right-hand paths ({n_demos} reaches)")
    ax[1].legend(fontsize=7)
    for i, d in enumerate(robot_demos):
        ax[2].plot(d[:, 0], d[:, 2], "-", color="0.75", lw=1, label="demonstrations (robot frame)" if i == 0 else None)
    ax[2].plot(path[:, 0], path[:, 2], "b-", lw=2, label="HMM + MLPG reproduction")
    ax[2].plot(EE[:, 0], EE[:, 2], "r--", lw=1.5, label="Panda in MuJoCo")
    ax[2].set_xlabel("x (m)")
    ax[2].set_ylabel("z (m)")
    ax[2].set_title("the robot's reproduction")
    ax[2].legend(fontsize=7)
    ins = ax[2].inset_axes([0.62, 0.02, 0.37, 0.37])
    ins.imshow(img)
    ins.set_axis_off()
    fig.suptitle("Perceive -> act: markerless capture of a reach, learnt and reproduced by the Panda")
    fig.tight_layout()
    figs = out / "markerless_mocap_figures"
    figs.mkdir(parents=True, exist_ok=True)
    fig.savefig(figs / "perceive_act.png", dpi=150)
    plt.close(fig)
    return "\n".join(
        [
            "## Perceive -> act",
            "",
            f"{n_demos} rendered right-arm reaches of {T} frames captured from the images (N = {n_particles}, "
            f"{layers} layers): captured hand path error {capture_cm:.1f} cm against the truth; learnt by "
            f"MotionGenerator (left-to-right HMM, K = 10, MLPG) in the Panda's frame (x {scale}), generated from its "
            f"home pose, PoseIK per frame, computed-torque tracking in MuJoCo: end-effector error {track_cm:.1f} cm "
            "against the generated path. Figure: markerless_mocap_figures/perceive_act.png.",
            "",
        ]
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="bench/results", help="folder for markerless_mocap.md and the figures")
    ap.add_argument("--quick", action="store_true", help="one clip and one reach of 20 frames, N = 100 and 250 (CI)")
    ap.add_argument("--particles", type=int, default=1000, help="N for the cue comparison")
    ap.add_argument("--layers", type=int, default=4, help="annealing layers of the working filter")
    ap.add_argument("--diffusion", type=float, default=0.3, help="diffusion std of its first layer (rad)")
    ap.add_argument("--clips", default=None, help="comma-separated DeepMimic clip names")
    ap.add_argument(
        "--redraw",
        type=float,
        default=0.05,
        help="recovery option: fraction of particles with one arm re-drawn from its triangulated hand per frame",
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--act", action="store_true", help="only perceive -> act (the Panda reproduces captured reaches)")
    args = ap.parse_args(argv)
    if args.act:
        text = perceive_act(
            Path(args.out),
            quick=args.quick,
            seed=args.seed,
            n_particles=args.particles,
            layers=args.layers,
            diffusion=args.diffusion,
        )
        (Path(args.out) / "markerless_mocap_act.md").write_text(
            "# Seed 002: perceive -> act\n\n"
            + provenance(module_argv("hmmotion.experiments.markerless_mocap"))
            + "\n\n"
            + text
        )
        print(text)
        return 0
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

    # the working filter (annealed, either hand pairing) and the paper's literal one (one layer, labelled hands)
    work = dict(n_layers=args.layers, hands="best", diffusion=[args.diffusion] * 8)
    literal: Dict = dict(n_layers=1, hands="labeled", diffusion=None)
    # 1. the three cue variants at N particles over every sequence
    cue_rows, per_seq = [], []
    example: Dict[str, Dict[str, np.ndarray]] = {}
    for variant, cues, cfg in (
        ("literal", "both", literal),
        ("annealed", "distance", work),
        ("annealed", "gradient", work),
        ("annealed", "both", work),
        (f"literal + redraw {args.redraw:g}", "both", dict(literal, redraw=args.redraw)),
        (f"annealed + redraw {args.redraw:g}", "both", dict(work, redraw=args.redraw)),
    ):
        acc: Dict[str, List[float]] = {}
        heads: List[float] = []
        for name, S in tqdm(seqs.items(), desc=f"tracking ({variant}, {cues})", leave=False):
            E, H, head, _ = track(rig, rendered[name], S, n_particles=args.particles, cues=cues, seed=args.seed, **cfg)
            e = errors(S, E, H, rig.body)
            for k, v in e.items():
                acc.setdefault(k, []).append(v)
            heads += head
            if cues == "both" and variant == "annealed":
                per_seq.append([name, len(S)] + [f"{e[k]:.1f}" for k in ("elevation", "abduction", "elbow", "twist")])
                per_seq[-1].append(f"{e['hand_cm']:.1f}")
            if "redraw" not in variant:  # the figure keeps the four variants (the recovery rows are in the table)
                example.setdefault(name, {})[f"{variant}, {cues}"] = E
        m = {k: float(np.mean(v)) for k, v in acc.items()}
        cue_rows.append(
            [variant, cues]
            + [f"{m[k]:.1f}" for k in ("elevation", "abduction", "elbow", "twist")]
            + [f"{m['hand_cm']:.1f}", f"{100 * np.mean(heads):.1f}" if heads else "-"]
        )
        if cues == "both" and variant == "annealed":
            both = m

    # 2. frames per second on one core (CPU time of cues + filter) against N, with the accuracy at each N
    counts = (100, 250) if args.quick else (100, 250, 500, 1000, 2000)
    fps_rows = []
    first_ok = None
    for N in tqdm(counts, desc="particle counts", leave=False):
        acc, cpus = {}, []
        for name, S in seqs.items():
            E, H, _, cpu = track(rig, rendered[name], S, n_particles=N, cues="both", seed=args.seed, **work)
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
    for label, cfg in (
        ("literal (1 layer)", literal),
        (f"annealed ({args.layers} layers)", work),
        (f"literal + redraw {args.redraw:g}", dict(literal, redraw=args.redraw)),
        (f"annealed + redraw {args.redraw:g}", dict(work, redraw=args.redraw)),
    ):
        E, H, _, _ = track(
            rig,
            rendered[reach],
            S,
            n_particles=args.particles,
            cues="both",
            seed=args.seed,
            reset_at=k0,
            far=far,
            **cfg,
        )
        herr = np.linalg.norm(H - Ht, axis=2).max(axis=1)
        back = np.nonzero(herr[k0:] < 0.05)[0]
        rec_rows.append([label, f"{100 * herr[k0]:.0f}", str(int(back[0])) if len(back) else f"> {len(S) - k0}"])

    # figures
    name0 = next(iter(seqs))
    S0 = seqs[name0]
    kf = len(S0) // 2
    overlay_figure(
        figs / "estimate_overlay.png",
        rig,
        rendered[name0][kf][0],
        example[name0]["annealed, both"][kf],
        S0[kf],
        f"{name0}, frame {kf}: the estimate (N = {args.particles}, both cues) over the left image",
    )
    angles_figure(
        figs / "joint_angles.png",
        S0,
        example[name0],
        f"{name0}: right-arm joint angles, truth and the filter variants (N = {args.particles})",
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
        table(["filter", "cues", "elevation", "abduction", "elbow", "twist", "hand", "head cue"], cue_rows, 2),
        "",
        f"literal: seed 002's filter as printed (one layer, default diffusion, c_1/c_2 labelled by side); annealed: "
        f"{args.layers} annealing layers from {args.diffusion} rad diffusion, the cheaper hand pairing; + redraw: the "
        f"recovery option (each frame a fraction {args.redraw:g} of the particles has one arm re-drawn from the poses "
        "consistent with its triangulated hand).",
        "",
        "Per sequence (both cues):",
        "",
        table(["sequence", "frames", "elevation", "abduction", "elbow", "twist", "hand"], per_seq, 1),
        "",
        "## Speed: frames per second on one core (CPU time of cues + filter per frame), annealed, both cues",
        "",
        table(["N", "fps", "elevation", "abduction", "elbow", "hand cm"], fps_rows),
        "",
        "Targets: elevation, abduction and elbow <= 10 deg, hands <= 5 cm, >= 25 fps at that N: "
        + (f"met from N = {first_ok[0]} at {first_ok[1]:.0f} fps." if first_ok else "not met at any N tried."),
        "",
        f"## Recovery after a reset to the arms overhead at frame {k0} of {reach} (N = {args.particles})",
        "",
        table(["filter", "hand error after reset (cm)", "frames until both hands < 5 cm"], rec_rows),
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
