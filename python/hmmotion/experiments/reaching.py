"""Reaching with a 7-DOF arm from a movement library, the redundancy resolved by the
joint-angle HMM (seed 002 sec. 4.5 and Fig. 4.3: "the joint trajectory ... could be used to solve the problem of the
redundancy in computing the inverse kinematics").

The demonstrator: the Panda (example-robot-data URDF, fingers locked) in MuJoCo reaches from its ready posture to a
target in front of it along a human-like path (minimum-jerk from start to goal with a sin-shaped lift of --lift m),
the gripper pointing down. Its joint trajectory comes from the differential IK (hmmotion.ik.DifferentialIK: the TCP
pose as the priority-0 task) with its own redundancy style, a priority-1 posture task towards ``STYLE`` (the
elbow-rotation joints 1, 3 and 5 turned), and is executed in MuJoCo by computed-torque control (MuJoCo's mass
matrix and bias forces);
the recorded TCP (the scene's tool site) and joint angles are the demonstrations.

Learned from --demos demonstrations: a movement library of the TCP paths (hmmotion.MovementLibrary with the named
extensions: widening 2, k by leave-one-out, linear end correction; q = [x_start, x_end, T]) and a GaussianHMM of the
joint angles ([q, q', q''], left-to-right, MLPG). For each of --targets new targets: the library generates the TCP
path, and the differential IK executes it with the TCP path as the task and, as the posture task,

- "hmm": the joint-angle HMM's MLPG trajectory (from the start posture) -- seed 002 Fig. 4.3;
- "home": the start posture held (the usual redundancy resolution without a demonstration);

and the joint trajectory runs in MuJoCo. Reported against what the demonstrator itself does for that target: the TCP
error at the goal (MuJoCo, after --settle s), the path similarity (seed 000 eq. 14's D between the executed and the
demonstrator's TCP path, mm) and the joint-space distance to the demonstrator's joint trajectory (RMS over time and
joints, degrees).

    python -m hmmotion.experiments.reaching --out bench/results [--quick]

writes OUT/reaching.md and OUT/reaching_figures/reaching.png.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import hmmotion
from hmmotion.experiments._report import module_argv, provenance, table
from hmmotion.metrics import generation_error
from hmmotion.movement import MovementLibrary

HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
#: the demonstrator's redundancy style: its posture task's target
STYLE = HOME + np.array([-0.4, 0.0, 0.7, 0.0, -0.5, 0.0, 0.0])
TCP = "panda_hand_tcp"
LOW, HIGH = np.array([0.40, -0.30, 0.15]), np.array([0.65, 0.30, 0.40])
KP = 400.0  # s^-2: the closed loop of every joint, critically damped


def human_path(p0, goal, n, lift):
    """Minimum-jerk from p0 to goal with a sin-shaped lift (n x 3)."""
    s = np.linspace(0.0, 1.0, n)
    m = s**3 * (10 - 15 * s + 6 * s * s)
    P = p0 + m[:, None] * (goal - p0)
    P[:, 2] += lift * np.sin(np.pi * s)
    return P


def ik_track(robot, P, R, postures, dt, weight=0.1):
    """Joint trajectory (n x 7) with the TCP pose (P, R) at priority 0 and the posture task (per-frame targets
    ``postures``, n x 7) at priority 1."""
    from hmmotion import ik

    d = ik.DifferentialIK(robot, dt=dt)
    t = d.add(ik.FrameTask(TCP, (P[0], R), priority=0))
    pt = d.add(ik.PostureTask(postures[0], weight=weight, priority=1))
    out = d.track_path(
        t, P, np.repeat(R[None], len(P), 0), HOME, max_steps=20, tol=1e-6, postures=postures, posture_task=pt
    )
    return np.asarray(out["q"]), float(np.max(out["position_error"]))


def full_mass_matrix(model, data, out):
    """MuJoCo's dense mass matrix into ``out`` (nv x nv): mj_fullM(m, d, dst) from MuJoCo 4, (m, dst, qM) before."""
    import mujoco

    if hasattr(data, "qM"):
        mujoco.mj_fullM(model, out, data.qM)
    else:
        mujoco.mj_fullM(model, data, out)


def execute(scene, Q, dt, settle):
    """Run the joint trajectory Q (n x 7, every dt s) in MuJoCo by computed-torque control (MuJoCo's mass matrix
    and bias forces, PD gains KP s^-2 and 2 sqrt(KP) s^-1, the torques clamped to the URDF limits), then hold the
    last posture for ``settle`` s: the tool site's positions (n x 3, one per dt), the joint angles (n x 7) and the
    tool site after settling."""
    scene.reset(q=Q[0])
    sub = max(1, int(round(dt / scene.timestep)))
    V = np.gradient(Q, dt, axis=0)
    A = np.gradient(V, dt, axis=0)
    kd = 2.0 * np.sqrt(KP)
    idx = scene.dof_index
    M = np.zeros((scene.model.nv, scene.model.nv))
    tcp, qs = [], []
    for k in range(len(Q) + int(round(settle / dt))):
        qr, vr, ar = (Q[k], V[k], A[k]) if k < len(Q) else (Q[-1], np.zeros(7), np.zeros(7))
        for _ in range(sub):
            full_mass_matrix(scene.model, scene.data, M)
            acc = ar + KP * (qr - scene.q()) + kd * (vr - scene.v())
            scene.set_torques(M[np.ix_(idx, idx)] @ acc + scene.data.qfrc_bias[idx])
            scene.step(1)
        if k < len(Q):
            tcp.append(scene.data.site("tool_site").xpos.copy())
            qs.append(scene.q().copy())
    return np.array(tcp), np.array(qs), scene.data.site("tool_site").xpos.copy()


def demonstrate(robot, scene, p0, R, goal, n, dt, lift, settle):
    """The demonstrator's reach to ``goal``: its TCP path and joint angles as recorded in MuJoCo."""
    P = human_path(p0, goal, n, lift)
    Q, _ = ik_track(robot, P, R, np.repeat(STYLE[None], n, 0), dt)
    tcp, qs, _ = execute(scene, Q, dt, settle)
    return tcp, qs


def main(argv=None) -> int:
    """Run the experiment; see the module docstring.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0.
    """
    ap = argparse.ArgumentParser(
        prog="python -m hmmotion.experiments.reaching",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--out", default="bench/results", help="folder for reaching.md and the figure")
    ap.add_argument("--quick", action="store_true", help="10 demonstrations, 3 new targets (CI)")
    ap.add_argument("--demos", type=int, default=None, help="demonstrated reaches (default 30)")
    ap.add_argument("--targets", type=int, default=None, help="new targets (default 15)")
    ap.add_argument("--frames", type=int, default=60, help="frames per reach")
    ap.add_argument("--duration", type=float, default=1.5, help="s per reach")
    ap.add_argument("--lift", type=float, default=0.1, help="the demonstrator's lift (m)")
    ap.add_argument("--settle", type=float, default=0.5, help="s held at the end before the goal error")
    ap.add_argument("--K", type=int, default=8, help="states of the joint-angle HMM")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    from hmmotion import robots
    from hmmotion.sim.scene import robot_scene

    n_demo = a.demos or (10 if a.quick else 30)
    n_new = a.targets or (3 if a.quick else 15)
    n, dt = a.frames, a.duration / (a.frames - 1)
    t0 = time.perf_counter()
    robot = robots.load("panda")
    _, scene = robot_scene("panda")
    p0, R = robot.frame_pose(HOME, TCP)
    p0, R = np.asarray(p0), np.asarray(R)
    rng = np.random.default_rng(a.seed)
    goals = LOW + (HIGH - LOW) * rng.uniform(size=(n_demo + n_new, 3))
    demos = [demonstrate(robot, scene, p0, R, g, n, dt, a.lift, a.settle) for g in goals]
    train, test = demos[:n_demo], demos[n_demo:]
    lib = MovementLibrary(n_basis=12, support_widening=2.0, bandwidth_neighbours="loo", end_correction="linear")
    lib.fit([d[0] for d in train], durations=np.full(n_demo, a.duration))
    feats = [hmmotion.dynamic_features(d[1], dt) for d in train]
    hmm = hmmotion.GaussianHMM(n_states=a.K, n_iter=30, random_state=a.seed)
    hmm.fit(feats, feature_layout=hmmotion.feature_layout(7, dt))
    posture_hmm = hmm.generate(n_frames=n, start=HOME)
    rows: list = []
    results: dict = {"hmm": [], "home": []}
    for k, (tcp_d, q_d) in enumerate(test):
        goal = goals[n_demo + k]
        P = lib.generate(p0, goal, a.duration, n_samples=n)
        for kind, postures in (("hmm", posture_hmm), ("home", np.repeat(HOME[None], n, 0))):
            Q, ik_err = ik_track(robot, P, R, postures, dt)
            tcp, qs, final = execute(scene, Q, dt, a.settle)
            results[kind].append(
                dict(
                    goal_error=1000 * float(np.linalg.norm(final - goal)),
                    path_D=generation_error(1000 * tcp_d, 1000 * tcp),
                    library_D=generation_error(1000 * tcp_d, 1000 * P),
                    joint_rms=float(np.degrees(np.sqrt(np.mean((qs - q_d) ** 2)))),
                    ik_error=1000 * ik_err,
                    tcp=tcp,
                    q=qs,
                    demo=(tcp_d, q_d),
                )
            )
    for kind in ("hmm", "home"):
        r = results[kind]

        def col(key, r=r):
            v = np.array([x[key] for x in r])
            return f"{v.mean():.2f} (max {v.max():.2f})"

        rows.append([kind, col("goal_error"), col("path_D"), col("joint_rms"), col("ik_error")])
    lib_D = np.array([x["library_D"] for x in results["hmm"]])
    elapsed = time.perf_counter() - t0
    text = "\n\n".join(
        [
            "# Reaching with the 7-DOF Panda in MuJoCo: the movement library's TCP path, the redundancy from the "
            "joint-angle HMM (seed 002 sec. 4.5, Fig. 4.3)",
            provenance(module_argv("hmmotion.experiments.reaching")),
            f"{n_demo} demonstrated reaches, {n_new} new targets in the box {LOW.tolist()}-{HIGH.tolist()} m; "
            f"{n} frames over {a.duration} s; library N = 12 (widening 2, k by leave-one-out, k = "
            f"{lib.bandwidth_neighbours_}, linear end correction); joint HMM K = {a.K}; IK: TCP pose at priority 0, "
            f"posture at priority 1 (weight 0.1); MuJoCo computed-torque execution, goal error after {a.settle} s; "
            f"{elapsed:.0f} s. The library's own TCP path against the demonstrator's for the new targets: D = "
            f"{lib_D.mean():.2f} mm mean (max {lib_D.max():.2f}).",
            table(
                [
                    "posture task",
                    "TCP error at the goal (mm)",
                    "path D to the demonstrator (mm)",
                    "joint RMS to the demonstrator (deg)",
                    "IK position error max (mm)",
                ],
                rows,
            ),
        ]
    )
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "reaching.md").write_text(text + "\n")
    plot(results, train, out / "reaching_figures", dt)
    print(text)
    return 0


def plot(results, train, folder: Path, dt):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    fig = plt.figure(figsize=(15, 5))
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    for j, (tcp, _) in enumerate(train):
        ax.plot(tcp[:, 0], tcp[:, 1], tcp[:, 2], color="0.75", lw=0.8, label="demonstrations" if j == 0 else None)
    for k, h in enumerate(results["hmm"][:3]):
        d, e = h["demo"][0], h["tcp"]
        ax.plot(d[:, 0], d[:, 1], d[:, 2], "k", lw=2, label="demonstrator, new target" if k == 0 else None)
        ax.plot(e[:, 0], e[:, 1], e[:, 2], "r--", lw=1.5, label="executed (HMM posture)" if k == 0 else None)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title("TCP paths")
    ax.legend(fontsize=7, loc="upper left")
    t = np.arange(results["hmm"][0]["q"].shape[0]) * dt
    for i, joint in enumerate((0, 2)):
        ax = fig.add_subplot(1, 3, 2 + i)
        h, o = results["hmm"][0], results["home"][0]
        ax.plot(t, np.degrees(h["demo"][1][:, joint]), "k", lw=2, label="demonstrator")
        ax.plot(t, np.degrees(h["q"][:, joint]), "r--", label="posture: joint HMM")
        ax.plot(t, np.degrees(o["q"][:, joint]), "b:", label="posture: start held")
        ax.set_xlabel("time (s)")
        ax.set_ylabel(f"panda_joint{joint + 1} (deg)")
        ax.set_title(f"Redundancy: joint {joint + 1}, new target 0")
        ax.legend(fontsize=7, loc="best")
    fig.suptitle("Reaching from the movement library; the joint-angle HMM resolves the redundancy (seed 002 Fig. 4.3)")
    fig.tight_layout()
    fig.savefig(folder / "reaching.png", dpi=150)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
