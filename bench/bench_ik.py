"""Constrained-IK benchmark, peers in the same run. Writes bench/results/ik.md.

1. TRAC-IK's own protocol (Beeson & Ames 2015; trac_ik_examples/ik_tests.cpp): N random reachable poses (forward
   kinematics of joint vectors drawn uniformly inside the limits), tolerance 1e-5 per twist component, a 5 ms
   budget, seeded at the joint-range midpoint, for the Panda (7-DOF, fingers removed) and the xArm7.
   - hmmotion PoseIK from C++ (the program hmmotion_ik_bench) and from Python (one call per pose);
   - KDL ChainIkSolverPos_NR_JL (C++, hmmotion's KDL backend, TRAC-IK's timed loop) when KDL is built;
   - TRAC-IK (pip pytracik, "Speed" mode), one call per pose through its raw binding;
   - mink (differential IK on MuJoCo, daqp QP), iterated until the pose is within the tolerance or the budget
     is spent, on the first --mink-n poses (each failure costs the full 5 ms in Python).
   A solution counts only if hmmotion's forward kinematics of the returned joint vector is within the tolerance
   of the target on every component (m, rad) and the joints are inside the limits.
2. Whole body: Talos (example-robot-data talos_reduced, free-flyer) tracks a right-hand path with both feet fixed
   (6-D equalities) and the CoM over the support polygon: tracking error, constraint violation, time per frame.

3. `--cpu-check`: PoseIK without a time budget (at most --max-iterations iterations per solve, so the run is
   deterministic) on the Panda, the xArm7 and the Kinova Jaco2 (three continuous joints, nq 9, nv 6): CPU time per
   solve (time.process_time), the solved share and a sha256 of every returned q. Two builds give the same digest when
   their results are bit-identical; alternate them to compare CPU times on a shared machine.

    python bench/bench_ik.py [--n 10000] [--mink-n 500] [--out bench/results/ik.md]
    python bench/bench_ik.py --cpu-check [--n 2000] [--max-iterations 300]
"""

from __future__ import annotations

import argparse
import datetime
import glob
import os
import platform
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _common import cpu_name, write_table  # noqa: E402

TOL = 1e-5
BUDGET = 0.005
ARMS = {
    # name: (robots.load name, base link, tip link)
    "panda": ("panda", "panda_link0", "panda_hand_tcp"),
    "xarm7": ("xarm7", "world", "link_eef"),
}


def find_cpp_bench():
    root = os.path.dirname(HERE)
    hits = sorted(
        glob.glob(os.path.join(root, "build*", "**", "hmmotion_ik_bench"), recursive=True), key=os.path.getmtime
    )
    return hits[-1] if hits else None


def run_cpp(path, n, seed):
    if not path:
        return {}, "not found (build with HMMOTION_BUILD_DEMOS=ON)"
    out = subprocess.run([path, str(n), str(BUDGET), str(seed)], capture_output=True, text=True, check=True).stdout
    res = {}
    for line in out.splitlines():
        robot, solver, count, pct, med, mean, p99, mx = line.split()
        res[(robot, solver)] = dict(
            n=int(count), pct=float(pct), median=float(med), mean=float(mean), p99=float(p99), max=float(mx)
        )
    return res, path


def log3(R):
    c = np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)
    th = np.arccos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2
    if th < 1e-6:
        return w
    if np.pi - th < 1e-6:  # not expected for converged solutions; any large value marks a miss
        return np.full(3, np.pi)
    return w * th / np.sin(th)


def pose_ok(robot, tip, q, target, lo, hi):
    if q is None or not np.all(np.isfinite(q)) or np.any(q < lo - 1e-12) or np.any(q > hi + 1e-12):
        return False
    p, R = robot.frame_pose(np.asarray(q, dtype=float), tip)
    e = np.concatenate([target[0] - p, log3(target[1] @ R.T)])
    return bool(np.abs(e).max() <= TOL * (1 + 1e-6))


def stats(times_us, ok):
    t = np.asarray(times_us)
    return dict(
        n=len(t),
        pct=100.0 * np.mean(ok),
        median=float(np.median(t)),
        mean=float(t.mean()),
        p99=float(np.percentile(t, 99)),
        max=float(t.max()),
    )


def quat_xyzw(R):
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_quat()  # x y z w


def bench_arm(name, n, mink_n, seed):
    from hmmotion import ik, robots

    rname, base, tip = ARMS[name]
    robot = robots.load(rname)
    solver = ik.PoseIK(robot, tip, tolerance=TOL, budget_s=BUDGET)
    lo, hi = solver.lower, solver.upper
    mid = solver.midpoint
    rng = np.random.default_rng(seed)
    targets = []
    for _ in range(n):
        q = lo + rng.random(robot.nq) * (hi - lo)
        targets.append(robot.frame_pose(q, tip))
    rows = {}

    # hmmotion from Python: one call per pose, timed around the call
    times, ok = [], []
    solve = solver.solve
    for t in targets:
        t0 = time.perf_counter()
        r = solve(t, mid)
        times.append((time.perf_counter() - t0) * 1e6)
        ok.append(r.status == "solved" and pose_ok(robot, tip, r.q, t, lo, hi))
    rows["hmmotion (Python)"] = stats(times, ok)

    # TRAC-IK through pytracik's raw binding (its Python wrapper's quaternion conversion is kept out of the timing)
    try:
        import pytracik
        from trac_ik import TracIK

        tr = TracIK(base, tip, robots.urdf_path(rname), timeout=BUDGET, epsilon=TOL, solver_type="Speed")
        assert tr.dof == robot.nq
        # pytracik 0.0.3 reads the Panda URDF's limits as 0 (all but panda_joint4's upper): give it the URDF's
        tr.joint_limits = (lo, hi)
        tl, tu = tr.joint_limits
        assert np.allclose(tl, lo) and np.allclose(tu, hi), "TRAC-IK has other joint limits"
        quats = [quat_xyzw(R) for _, R in targets]
        h = tr._ik_solver
        times, ok = [], []
        for (p, R), qt in zip(targets, quats):
            t0 = time.perf_counter()
            res = pytracik.ik(h, mid, p[0], p[1], p[2], qt[0], qt[1], qt[2], qt[3])
            times.append((time.perf_counter() - t0) * 1e6)
            ok.append(res[0] >= 0 and pose_ok(robot, tip, np.asarray(res[1:]), (p, R), lo, hi))
        rows["TRAC-IK (pytracik, Python)"] = stats(times, ok)
    except ImportError:
        rows["TRAC-IK (pytracik, Python)"] = None

    # mink: differential IK iterated to convergence within the budget
    try:
        rows["mink (Python, first %d poses)" % mink_n] = bench_mink(robot, rname, tip, targets[:mink_n], mid, lo, hi)  # noqa: UP031
    except ImportError:
        rows["mink (Python)"] = None
    return rows


def bench_mink(robot, rname, tip, targets, mid, lo, hi):
    import mink
    import mujoco

    from hmmotion import robots
    from hmmotion.sim import urdf_for_mujoco

    spec = mujoco.MjSpec.from_string(urdf_for_mujoco(robots.urdf_path(rname), robots.spec(rname).locked_joints))
    model = spec.compile()
    assert model.nq == robot.nq
    cfg = mink.Configuration(model)
    task = mink.FrameTask(frame_name=tip, frame_type="body", position_cost=1.0, orientation_cost=1.0, lm_damping=1e-6)
    limits = [mink.ConfigurationLimit(model)]
    dt = 1.0  # one full Gauss-Newton step per iteration; the configuration limit scales with dt
    times, ok = [], []
    for p, R in targets:
        t0 = time.perf_counter()
        cfg.update(mid.copy())
        wxyz = np.roll(quat_xyzw(R), 1)
        task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3(wxyz), p))
        done = False
        while time.perf_counter() - t0 < BUDGET:
            err = task.compute_error(cfg)
            if np.abs(err).max() <= TOL:
                done = True
                break
            v = mink.solve_ik(cfg, [task], dt, solver="daqp", damping=1e-12, limits=limits)
            cfg.integrate_inplace(v, dt)
        times.append((time.perf_counter() - t0) * 1e6)
        q = np.clip(cfg.q.copy(), lo, hi) if done else cfg.q.copy()
        ok.append(done and pose_ok(robot, tip, q, (p, R), lo, hi))
    return stats(times, ok)


CPU_ARMS = {
    # name: (a robots.load name or a URDF below example-robot-data's robots folder, tip frame)
    "panda": ("panda", "panda_hand_tcp"),
    "xarm7": ("xarm7", "link_eef"),
    "jaco2": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),
}


def random_configuration(robot, rng):
    """A configuration drawn uniformly inside the limits: one uniform per joint (bounded joints in their limits,
    a continuous joint's angle in [-pi, pi] as (cos, sin)), so nq == nv arms draw exactly as before."""
    q = robot.neutral()
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    qi = list(robot.joint_q_index) + [robot.nq]
    for k in range(len(robot.joint_names)):
        i, nq_k = qi[k], qi[k + 1] - qi[k]
        if nq_k == 2:
            a = -np.pi + 2 * np.pi * rng.random()
            q[i], q[i + 1] = np.cos(a), np.sin(a)
        else:
            lo_i = lo[i] if abs(lo[i]) < 1e300 else -np.pi
            hi_i = hi[i] if abs(hi[i]) < 1e300 else np.pi
            q[i] = lo_i + rng.random() * (hi_i - lo_i)
    return q


def cpu_check(n, seed, max_iterations):
    """Deterministic PoseIK runs (no time budget, ``max_iterations`` iterations at most per solve): CPU time
    (time.process_time) per solve, solved share and a sha256 of every returned q, per arm. Two builds give the same
    digest when their results are bit-identical; run them interleaved to compare CPU times."""
    import hashlib

    from hmmotion import ik, robots

    lines = []
    for name, (src, tip) in CPU_ARMS.items():
        robot = robots.load(src) if src in robots.names() else robots.Robot(os.path.join(robots.robots_dir(), src))
        try:
            solver = ik.PoseIK(robot, tip, tolerance=TOL, budget_s=0.0, max_iterations=max_iterations)
        except ValueError as e:  # a build without continuous-joint support refuses the Jaco2
            lines.append(f"{name:6s} not supported: {str(e)[:80]}")
            print(lines[-1], flush=True)
            continue
        rng = np.random.default_rng(seed)
        targets = [robot.frame_pose(random_configuration(robot, rng), tip) for _ in range(n)]
        mid = solver.midpoint
        solve = solver.solve
        digest = hashlib.sha256()
        solved = 0
        c0 = time.process_time()
        results = [solve(t, mid) for t in targets]
        cpu = time.process_time() - c0
        for r in results:
            digest.update(np.ascontiguousarray(r.q).tobytes())
            solved += r.status == "solved"
        lines.append(
            f"{name:6s} nq {robot.nq} nv {robot.nv}: {n} poses, {100.0 * solved / n:.2f}% solved, "
            f"{1e6 * cpu / n:.1f} µs CPU per solve, q sha256 {digest.hexdigest()[:16]}"
        )
        print(lines[-1], flush=True)
    return lines


def bench_whole_body(frames=200):
    from hmmotion import ik

    talos = ik.load_talos()
    q0 = ik.talos_half_sitting(talos)
    dik = ik.DifferentialIK(talos, dt=0.01)
    for foot in ("left_sole_link", "right_sole_link"):
        dik.add(ik.FrameConstraint(foot, talos.frame_pose(q0, foot)))
    hand_frame = "arm_right_7_link"
    p0, R0 = talos.frame_pose(q0, hand_frame)
    hand = dik.add(ik.FrameTask(hand_frame, (p0, R0), priority=0))
    posture = dik.add(ik.PostureTask(q0, weight=1e-2, priority=1))
    dik.set_support_polygon(ik.feet_support_polygon(talos, q0), margin=0.02)
    # a reach forward and a circle of 10 cm radius in the y-z plane, 2 s at 100 Hz
    t = np.linspace(0.0, 1.0, frames)
    reach = np.minimum(t / 0.3, 1.0)
    positions = p0 + np.stack(
        [
            0.25 * reach,
            -0.10 * np.sin(2 * np.pi * t) * reach,
            0.10 * (1 - np.cos(2 * np.pi * t)) * reach + 0.05 * reach,
        ],
        axis=1,
    )
    rotations = np.repeat(R0[None], frames, axis=0)
    # per-step constraint residuals over a plain step loop, then the tracking run
    res = []
    q = q0.copy()
    for k in range(20):
        dik.set_target(hand, (positions[k], rotations[k]))
        r = dik.step(q)
        res.append(r.equality_residual)
        q = r.q
    out = ik.track_path(
        dik,
        (positions, rotations),
        q0,
        task=hand,
        max_steps=20,
        tol=1e-6,
        postures=np.repeat(q0[None], frames, axis=0),
        posture_task=posture,
    )
    return dict(
        frames=frames,
        nq=talos.nq,
        nv=talos.nv,
        pos_max=out["position_error"].max(),
        pos_mean=out["position_error"].mean(),
        rot_max=out["rotation_error"].max(),
        feet_max=out["constraint_error"].max(),
        com_min=out["com_margin"].min(),
        steps_mean=out["steps"].mean(),
        ms_per_frame=1e3 * out["time_s"] / frames,
        us_per_step=1e6 * out["time_s"] / out["steps"].sum(),
        eq_res_max=max(res),
        infeasible=int(np.sum(out["status"] == 2)),
        jump=out["max_joint_jump"],
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--mink-n", type=int, default=500)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=os.path.join(HERE, "results", "ik.md"))
    ap.add_argument(
        "--cpu-check",
        action="store_true",
        help="only the deterministic CPU-time check (no time budget, --max-iterations per solve): CPU time per solve "
        "and a digest of every returned q per arm, the Jaco2 (continuous joints) included; for A/B runs of two builds",
    )
    ap.add_argument("--max-iterations", type=int, default=300, help="iterations per solve of --cpu-check")
    args = ap.parse_args()
    if args.cpu_check:
        cpu_check(args.n, args.seed, args.max_iterations)
        return

    import hmmotion

    cpp, cpp_note = run_cpp(find_cpp_bench(), args.n, args.seed)
    sections = []
    header = ["solver", "poses", "solved %", "median µs", "mean µs", "p99 µs", "max µs"]
    for name in ARMS:
        print(f"{name}: Python peers on {args.n} poses ...", flush=True)
        rows = bench_arm(name, args.n, args.mink_n, args.seed)
        table = []
        for label, key in (("hmmotion (C++)", "hmmotion"), ("KDL NR_JL (C++, TRAC-IK's timed loop)", "kdl_nr_jl")):
            s = cpp.get((name, key))
            if s:
                table.append(
                    [
                        label,
                        s["n"],
                        f"{s['pct']:.2f}",
                        f"{s['median']:.1f}",
                        f"{s['mean']:.1f}",
                        f"{s['p99']:.1f}",
                        f"{s['max']:.0f}",
                    ]
                )
        for label, s in rows.items():
            if s is None:
                table.append([label, "-", "not installed", "", "", "", ""])
            else:
                table.append(
                    [
                        label,
                        s["n"],
                        f"{s['pct']:.2f}",
                        f"{s['median']:.1f}",
                        f"{s['mean']:.1f}",
                        f"{s['p99']:.1f}",
                        f"{s['max']:.0f}",
                    ]
                )
        sections.append(
            f"## {name}: TRAC-IK's protocol ({args.n} random reachable poses, tol 1e-5, 5 ms, "
            f"midpoint seed)\n\n" + write_table(header, table, ["---"] + ["---:"] * 6)
        )
        print(sections[-1], flush=True)

    print("whole body (Talos) ...", flush=True)
    wb = bench_whole_body()
    wb_rows = [
        ["right-hand position error, max / mean (m)", f"{wb['pos_max']:.2e} / {wb['pos_mean']:.2e}"],
        ["right-hand rotation error, max (rad)", f"{wb['rot_max']:.2e}"],
        ["feet constraint violation, max over frames (m or rad)", f"{wb['feet_max']:.2e}"],
        ["linearised equality residual per QP step, max", f"{wb['eq_res_max']:.2e}"],
        ["CoM distance inside the support polygon, min (m; margin 0.02)", f"{wb['com_min']:.4f}"],
        ["QP steps per frame, mean", f"{wb['steps_mean']:.2f}"],
        ["time per frame (ms)", f"{wb['ms_per_frame']:.3f}"],
        ["time per QP step (µs)", f"{wb['us_per_step']:.1f}"],
        ["frames with an infeasible step", str(wb["infeasible"])],
        ["largest joint change between frames (rad)", f"{wb['jump']:.3f}"],
    ]
    sections.append(
        f"## Whole body: Talos (nq {wb['nq']}, nv {wb['nv']}) tracks a right-hand path, both feet "
        f"fixed, CoM over the support polygon\n\n{wb['frames']} frames (a 25 cm reach and a 10 cm circle "
        "at 100 Hz); per frame up to 20 QP steps until the hand is within 1e-6 (m, rad) of the path and "
        "the feet within 1e-9 of their start; tasks: right hand (priority 0), posture to half-sitting "
        "(priority 1, weight 0.01); hard: both soles (6-D each); limits: joint positions and velocities "
        "(dt 0.01 s); balance: CoM projection 2 cm inside the feet's convex hull.\n\n"
        + write_table(["quantity", "hmmotion DifferentialIK"], wb_rows, ["---", "---:"])
    )
    print(sections[-1], flush=True)

    import mujoco

    versions = [f"hmmotion {hmmotion.__version__}", f"mujoco {mujoco.__version__}"]
    for mod in ("mink", "qpsolvers", "daqp", "pytracik"):
        try:
            from importlib.metadata import version

            versions.append(f"{mod} {version(mod)}")
        except Exception:
            pass
    text = "\n".join(
        [
            "# Constrained inverse kinematics",
            "",
            f"Command: `python bench/bench_ik.py --n {args.n} --mink-n {args.mink_n}` · "
            f"{datetime.date.today().isoformat()} · {cpu_name()}, {os.cpu_count()} cores, load average "
            f"{os.getloadavg()[0]:.1f} at the start (every peer ran in this same process, one after the other) · Python "  # noqa: E501
            f"{platform.python_version()} · {', '.join(versions)} · C++ program: {cpp_note}.",
            "",
            "Published figures for the Panda, as quoted in hmmotion issue 7: TRAC-IK 99.70 % in 0.38 ms, KDL 61.8 % in "
            "2.14 ms. A pose counts as solved only if hmmotion's forward kinematics of the returned joints is within "
            "1e-5 of the target on each of the 6 components and the joints are inside the limits; times are per call, "
            "measured around the call (Python rows include the binding).",
            "",
            *[s + "\n" for s in sections],
        ]
    )
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as f:
        f.write(text)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
