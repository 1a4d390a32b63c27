"""The command line's tool commands: ``experiment``, ``validate``, ``sample``, ``ik`` and ``plot`` (issue 20), and
the plain-HMM branch of ``generate``. Registered on the parser by :func:`add_tool_commands` (hmmotion.cli)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any, List, Optional

import numpy as np


class CliError(Exception):
    """Bad command-line input; printed as one line by hmmotion.cli.main (exit code 2)."""


# ---- experiment -------------------------------------------------------------------------------------------------
def cmd_experiment(args, extra: List[str]) -> int:
    import importlib

    from hmmotion.experiments import EXPERIMENTS

    if args.name is None:
        print("experiments (hmmotion experiment NAME [--quick] [--out DIR] [options of the experiment]):")
        for name, (module, what) in EXPERIMENTS.items():
            print(f"  {name:<18} {what}  [python -m {module}]")
        return 0
    key = args.name.replace("_", "-")
    if key not in EXPERIMENTS:
        raise CliError(f"experiment: unknown name {args.name!r}; one of {', '.join(EXPERIMENTS)}")
    module, _ = EXPERIMENTS[key]
    argv = ["--out", args.out or str(Path("results") / key)]
    if args.quick:
        argv.append("--quick")
    argv += extra
    mod = importlib.import_module(module)
    saved = sys.argv[0]
    sys.argv[0] = f"hmmotion experiment {key}"  # the experiment's usage line names the command that ran it
    try:
        out = mod.main(argv)
    finally:
        sys.argv[0] = saved
    return out if isinstance(out, int) else 0


# ---- validate ---------------------------------------------------------------------------------------------------
def _n(count: int, word: str) -> str:
    return f"{count} {word}" + ("" if count == 1 else "s")


def _describe(path: str) -> str:
    """One line about a valid hmmotion file; raises (a typed hmmotion error, CliError, OSError) otherwise."""
    from hmmotion import GaussianHMM, HMMClassifier, MotionRecognizer, MovementLibrary, ReferencePointHMM
    from hmmotion.movement import PathAdaptation
    from hmmotion.scenes import load_demonstrations

    raw = Path(path).read_bytes()
    try:
        doc = json.loads(raw)
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise CliError(f"not a JSON document ({e})") from None
    if not isinstance(doc, dict) or doc.get("format") != "hmmotion":
        raise CliError('not an hmmotion file (expected {"format": "hmmotion", "type": ..., "version": ...})')
    kind, version = doc.get("type"), doc.get("version")
    if kind == "GaussianHMM":
        if isinstance(doc.get("metadata"), dict) and "reference_point" in doc["metadata"]:
            m = ReferencePointHMM.load(path)
            return f"ReferencePointHMM v{version}: frame {m.frame_type_}, {m.n_states_} states, {m.dim_}-D"
        h = GaussianHMM.load(path)
        return f"GaussianHMM v{version}: {h.n_states} states, {h.n_features} dims, {h.covariance_type}, {h.topology}"
    if kind == "motion_recognizer":
        rec = MotionRecognizer.load(path)
        return f"MotionRecognizer v{version}: {_n(len(rec.labels_), 'motion')} ({', '.join(rec.labels_)})"
    if kind == "hmm_classifier":
        clf = HMMClassifier.load(path)
        return f"HMMClassifier v{version}: {_n(len(clf.classes_), 'class')}".replace("classs", "classes")
    if kind == "demonstrations":
        demos = load_demonstrations(path)
        labels = sorted({str(d.label) for d in demos})
        return f"demonstrations v{version}: {_n(len(demos), 'demonstration')} of {_n(len(labels), 'label')}"
    if kind == "movement_library":
        lib = MovementLibrary.load(path)
        return f"MovementLibrary v{version}: {_n(len(lib.queries_), 'example')}"
    if kind == "path_adaptation":
        PathAdaptation.load(path)
        return f"PathAdaptation v{version}"
    raise CliError(f"unknown hmmotion file type {kind!r}")


def cmd_validate(args) -> int:
    bad = 0
    for path in args.files:
        try:
            print(f"{path}: valid {_describe(path)}")
        except Exception as e:  # noqa: BLE001 - every failure is reported per file, the exit code says it
            bad += 1
            msg = " ".join(str(e).split()) or type(e).__name__
            print(f"{path}: INVALID: {type(e).__name__}: {msg}")
    return 1 if bad else 0


# ---- sample / generate (plain HMM) --------------------------------------------------------------------------------
def _write_frames(out: Optional[str], x: np.ndarray, header: str) -> None:
    from hmmotion.cli import _check_out, _write_csv

    if out:
        _check_out(out)
        _write_csv(out, x, header)
    else:
        print(header)
        np.savetxt(sys.stdout, x, delimiter=",", fmt="%.6g")


def cmd_sample(args) -> int:
    from hmmotion import GaussianHMM

    m = GaussianHMM.load(args.model)
    if args.frames < 1:
        raise CliError(f"--frames: expected >= 1, got {args.frames}")
    x, states = m.sample(args.frames, random_state=args.random_state)
    cols = [f"x{j}" for j in range(x.shape[1])]
    if args.states:
        x = np.column_stack([x, states])
        cols.append("state")
    _write_frames(args.out, x, ",".join(cols))
    if args.out:
        print(f"sampled {args.frames} frames ({m.n_features} dims) from {args.model}; wrote {args.out}")
    return 0


def generate_plain(args) -> int:
    """``hmmotion generate MODEL`` for a plain GaussianHMM file: the MLPG trajectory (its static features)."""
    from hmmotion import GaussianHMM
    from hmmotion.cli import _point

    m = GaussianHMM.load(args.model)
    start = None if args.start is None else np.asarray(_point(args.start, "--start"))
    end = None if args.end is None else np.asarray(_point(args.end, "--end"))
    x = m.generate(n_frames=args.frames, start=start, end=end)
    _write_frames(args.out, x, ",".join(f"x{j}" for j in range(x.shape[1])))
    if args.out:
        print(f"generated {len(x)} frames (MLPG) from {args.model}; wrote {args.out}")
    return 0


# ---- ik ---------------------------------------------------------------------------------------------------------
def _vector(text: str, n: Optional[int], option: str) -> np.ndarray:
    try:
        v = np.array([float(c) for c in text.split(",")])
    except ValueError:
        v = np.zeros(0)
    if v.size == 0 or (n is not None and v.size != n) or not np.all(np.isfinite(v)):
        want = f"{n} comma-separated numbers" if n else "comma-separated numbers"
        raise CliError(f"{option}: expected {want}, got {text!r}")
    return v


def cmd_ik(args) -> int:
    from hmmotion import robots
    from hmmotion.ik import PoseIK
    from hmmotion.robots import Robot

    if args.robot in robots.names():
        robot = robots.load(args.robot)
        frame = args.frame or robots.spec(args.robot).end_effector
    else:
        if not Path(args.robot).is_file():
            raise CliError(f"robot: expected one of {', '.join(robots.names())} or a URDF file, got {args.robot!r}")
        if not args.frame:
            raise CliError("--frame: a URDF robot needs the frame to place")
        robot, frame = Robot(args.robot), args.frame
    p = _vector(args.position, 3, "--position")
    if args.quaternion:
        q = _vector(args.quaternion, 4, "--quaternion")  # x, y, z, w (Pinocchio's order)
        n = np.linalg.norm(q)
        if n == 0:
            raise CliError("--quaternion: expected a non-zero quaternion")
        x, y, z, w = q / n
        R = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        weights = None
    else:
        R = np.eye(3)
        weights = [1, 1, 1, 0, 0, 0]  # position only
    ik = PoseIK(robot, frame, budget_s=args.budget, weights=weights, random_state=args.random_state)
    q0 = None if args.q0 is None else _vector(args.q0, robot.nq, "--q0")
    r = ik.solve((p, R), q0=q0)
    status = getattr(r.status, "name", str(r.status))
    err = np.asarray(r.error, dtype=float)
    what = f"position error {1e3 * np.linalg.norm(err[:3]):.3g} mm"
    if weights is None:
        what += f", rotation error {np.linalg.norm(err[3:]):.3g} rad"
    print(
        f"{args.robot} {frame}: {status}, {what}, {r.iterations} iterations, {r.restarts} restarts, "
        f"{1e3 * r.time_s:.2f} ms"
    )
    print("q = " + ",".join(f"{v:.6f}" for v in np.asarray(r.q)))
    return 0 if status.lower() in ("converged", "success", "solved") else 1


# ---- plot -------------------------------------------------------------------------------------------------------
def _load_any(path: str):
    """(kind, object) for a model / demonstrations JSON file or a CSV/NPY trajectory."""
    from hmmotion import GaussianHMM, MotionRecognizer, ReferencePointHMM
    from hmmotion.cli import _read_sequences
    from hmmotion.scenes import load_demonstrations

    if path.endswith((".csv", ".npy", ".txt")):
        return "trajectory", _read_sequences([path])[0][1]
    try:
        doc = json.loads(Path(path).read_bytes())
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise CliError(f"{path}: expected an hmmotion JSON file or a CSV/NPY trajectory") from None
    kind = doc.get("type") if isinstance(doc, dict) else None
    if kind == "GaussianHMM":
        if isinstance(doc.get("metadata"), dict) and "reference_point" in doc["metadata"]:
            return "model", ReferencePointHMM.load(path)
        return "model", GaussianHMM.load(path)
    if kind == "motion_recognizer":
        return "model", MotionRecognizer.load(path)
    if kind == "demonstrations":
        return "demos", load_demonstrations(path)
    raise CliError(f"{path}: cannot plot an hmmotion file of type {kind!r}")


def cmd_plot(args) -> int:
    from hmmotion import plotting
    from hmmotion.cli import _check_out, _read_sequences
    from hmmotion.scenes import load_demonstrations

    _check_out(args.out)
    kind, obj = _load_any(args.file)
    demos = load_demonstrations(args.demos) if args.demos else None
    if args.rank is not None:
        if kind != "model" or not hasattr(obj, "recognize"):
            raise CliError("--rank: needs a MotionRecognizer model file")
        pool = load_demonstrations(args.rank)
        if not 0 <= args.index < len(pool):
            raise CliError(f"--index: expected 0..{len(pool) - 1}, got {args.index}")
        d = pool[args.index]
        path = plotting.plot_ranking(
            obj.recognize(d, top_k=args.top), args.out, title=f"Ranking of demonstration {args.index} ({d.label})"
        )
    elif kind == "model":
        seqs = [x for _, x in _read_sequences(args.data)] if args.data else None
        path = plotting.plot_model(obj, args.out, demos=demos, sequences=seqs)
    elif kind == "demos":
        path = plotting.plot_demonstrations(obj, args.out)
    else:
        others = [x for _, x in _read_sequences(args.data)] if args.data else []
        path = plotting.plot_trajectories([obj] + others, args.out, names=[args.file] + list(args.data or []))
    print(f"wrote {path}")
    return 0


# ---- simulate ---------------------------------------------------------------------------------------------------
def _write_frames_out(frames: List[np.ndarray], out: str, fps: int) -> str:
    """PNG frames into a folder, or a video (.mp4 through imageio-ffmpeg, .gif through imageio)."""
    if out.lower().endswith((".mp4", ".gif")):
        try:
            import imageio.v2 as imageio
        except ImportError:
            raise CliError(
                f"--out {out}: a video needs imageio (pip install 'hmmotion[video]'); or give a folder"
            ) from None
        from hmmotion.cli import _check_out

        _check_out(out)
        try:
            io: Any = imageio  # its stubs do not know the per-format writers' methods
            if out.lower().endswith(".mp4"):
                with io.get_writer(out, fps=fps, codec="libx264", quality=7, macro_block_size=8) as w:
                    for f in frames:
                        w.append_data(f)
            else:
                io.mimsave(out, frames, duration=1.0 / fps, loop=0)
        except (ImportError, RuntimeError) as e:
            raise CliError(f"--out {out}: {e} (pip install 'hmmotion[video]' for the ffmpeg writer)") from None
        return f"{out} ({len(frames)} frames at {fps} fps)"
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for i, f in enumerate(frames):
        plt.imsave(folder / f"frame_{i:05d}.png", f)
    return f"{len(frames)} PNG frames in {folder}"


def check_drawing(args) -> None:
    """CliError naming ``models``, ``--kind`` or ``--duration`` when :func:`run_drawing` cannot run them."""
    from hmmotion.experiments import smc_drawing as sd

    models = Path(args.models)
    if not (models / f"hmm_{args.motion}.json").is_file() or not (models / f"controller_{args.motion}.json").is_file():
        raise CliError(
            f"models: {models} has no hmm_{args.motion}.json and controller_{args.motion}.json (write them with "
            "`hmmotion experiment smc-drawing --out DIR`)"
        )
    if args.kind not in sd.KIND_STYLE:
        raise CliError(f"--kind: expected one of {', '.join(sd.KIND_STYLE)}, got {args.kind!r}")
    if not args.duration > 0:
        raise CliError("--duration: expected a positive time")


def run_drawing(args):
    """The drawing experiment's learned controller of ``args.motion`` (``args.kind``) run in MuJoCo on the board
    moved ``args.board_offset`` along its normal, for ``args.duration`` s (``hmmotion simulate`` and ``view``).

    Returns
    -------
    rec : hmmotion.sim.Recording
    center : ndarray, shape (3,)
        The board's centre, m.
    wall : float
        s to simulate.
    q_home : ndarray, shape (7,)
    """
    import hmmotion.sim  # noqa: F401 - sets MUJOCO_GL before mujoco is imported
    from hmmotion.experiments import smc_drawing as sd

    check_drawing(args)
    models = Path(args.models)
    hmm, profile, q_home, k = sd._load_trained(models, args.motion)
    cfg = sd.Settings(contact_stiffness=k)
    if args.kind.endswith("+gentle") and k is None:
        raise CliError("--kind: the +gentle controllers need the contact stiffness the full run records")
    center = np.array([sd.BOARD_X, 0.0, sd.TIP_START[2]]) + args.board_offset * (-sd.NORMAL)
    _, rec, wall = sd.run_trial(args.kind, hmm, q_home, args.duration, center, cfg, args.random_state, 110, profile)
    return rec, center, wall, q_home


def add_drawing_options(p) -> None:
    """The options of :func:`run_drawing` on the parser ``p``."""
    p.add_argument("--motion", default="horizontal", help="horizontal, vertical, diagonal or circle")
    p.add_argument("--kind", default="proposed+gentle", help="the controller (the experiment's kinds)")
    p.add_argument("--board-offset", type=float, default=0.0, help="the board moved along its normal (m, + away)")
    p.add_argument("--duration", type=float, default=11.0, help="simulated time (s)")
    p.add_argument("--random-state", type=int, default=0, help="the controller's particles")


def cmd_simulate(args) -> int:
    from hmmotion.experiments import smc_drawing as sd
    from hmmotion.sim import rendering_available

    check_drawing(args)
    if not args.duration > 0 or args.fps < 1 or args.width < 16 or args.height < 16:
        raise CliError("--duration, --fps, --width, --height: expected positive values (at least 16 pixels)")
    ok, why = rendering_available()
    if not ok:
        raise CliError(f"cannot render: {why}")
    rec, center, wall, _ = run_drawing(args)
    f = sd.board_force(rec)
    touch = f > 1.0
    within = float(np.mean(np.abs(f[touch] - sd.F_DES) < 1.0)) if touch.any() else 0.0
    print(
        f"{args.motion}, {args.kind}, board {100 * args.board_offset:+.1f} cm along its normal: contact "
        f"{touch.mean() * args.duration:.2f} s, peak {f.max():.1f} N, within 1 N of {sd.F_DES:g} N for "
        f"{100 * within:.0f}% of the contact ({wall:.1f} s to simulate)"
    )
    # the recorded motion replayed in the same scene: every video frame is the simulated state at that time
    _, scene = sd.make_scene(center)
    import mujoco

    frames = []
    nq = rec.q.shape[1]
    for t in np.arange(0.0, args.duration + 1e-9, 1.0 / args.fps):
        i = min(int(round(t / (rec.t[1] - rec.t[0]))), len(rec.t) - 1) if len(rec.t) > 1 else 0
        scene.data.qpos[:nq] = rec.q[i]
        mujoco.mj_forward(scene.model, scene.data)
        frames.append(scene.render(args.width, args.height))
    print(f"wrote {_write_frames_out(frames, args.out, args.fps)}")
    return 0


# ---- registration -------------------------------------------------------------------------------------------------
def add_tool_commands(sub, formatter) -> None:
    """Add experiment / validate / sample / ik / plot to the subparsers ``sub``."""
    ex = sub.add_parser(
        "experiment",
        help="run a paper experiment (list them without a name)",
        formatter_class=formatter,
        description="Run one of the seed papers' experiments; options after the name that are not listed here go "
        "to the experiment (see `hmmotion experiment NAME --help`).",
    )
    ex.add_argument("name", nargs="?", default=None, help="the experiment (none: list them)")
    ex.add_argument("--quick", action="store_true", help="the small version (what the smoke tests run)")
    ex.add_argument("--out", default=None, help="output folder (default: results/NAME)")
    ex.set_defaults(fn=cmd_experiment, pass_extra=True)
    va = sub.add_parser("validate", help="check hmmotion model and demonstration files", formatter_class=formatter)
    va.add_argument("files", nargs="+", help="hmmotion JSON files")
    va.set_defaults(fn=cmd_validate)
    sa = sub.add_parser(
        "sample", help="draw a sequence from a saved GaussianHMM (CSV to stdout or --out)", formatter_class=formatter
    )
    sa.add_argument("model", help="a GaussianHMM file (hmmotion fit)")
    sa.add_argument("--frames", type=int, default=100, help="frames to draw")
    sa.add_argument("--random-state", type=int, default=0, help="seed of the draw")
    sa.add_argument("--states", action="store_true", help="add the state sequence as a last column")
    sa.add_argument("--out", default=None, help="CSV file (default: stdout)")
    sa.set_defaults(fn=cmd_sample)
    ik = sub.add_parser("ik", help="joint angles that place a robot's frame at a pose", formatter_class=formatter)
    ik.add_argument("robot", help="panda, xarm7, g1 or a URDF file")
    ik.add_argument("--position", required=True, help="target position 'x,y,z' (m, base frame)")
    ik.add_argument("--quaternion", default=None, help="target orientation 'x,y,z,w' (default: position only)")
    ik.add_argument("--frame", default=None, help="the frame to place (default: the robot's end effector)")
    ik.add_argument("--q0", default=None, help="start joint vector 'q1,...,qn' (default: mid-range)")
    ik.add_argument("--budget", type=float, default=0.05, help="time budget (s), restarts included")
    ik.add_argument("--random-state", type=int, default=0, help="seed of the restarts")
    ik.set_defaults(fn=cmd_ik)
    pl = sub.add_parser(
        "plot",
        help="a PNG of a model, demonstrations, trajectories or a ranking",
        formatter_class=formatter,
        description="A model file: its state Gaussians as 2-sigma ellipses (over --demos or --data); a "
        "demonstrations file: the paths in their scenes; a CSV/NPY trajectory (and --data): the paths; "
        "--rank DEMOS with a recogniser: the ranking of demonstration --index.",
    )
    pl.add_argument("file", help="model or demonstrations JSON, or a CSV/NPY trajectory")
    pl.add_argument("--out", required=True, help="the PNG file")
    pl.add_argument("--demos", default=None, help="demonstrations drawn in a reference-point model's frame")
    pl.add_argument("--data", nargs="+", default=None, help="CSV/NPY sequences drawn under a GaussianHMM")
    pl.add_argument("--rank", default=None, help="demonstrations file: plot the recogniser's ranking of one")
    pl.add_argument("--index", type=int, default=0, help="which demonstration of --rank")
    pl.add_argument("--top", type=int, default=8, help="entries of the ranking")
    pl.set_defaults(fn=cmd_plot)
    si = sub.add_parser(
        "simulate",
        help="run a learned drawing controller (seed 001) on the Panda in MuJoCo, write a video or PNG frames",
        formatter_class=formatter,
    )
    si.add_argument("models", help="a folder of the drawing experiment's trained files (hmm_*.json, controller_*.json)")
    add_drawing_options(si)
    si.add_argument("--out", required=True, help="a .mp4 or .gif file, or a folder for PNG frames")
    si.add_argument("--fps", type=int, default=25, help="frames per second of the output")
    si.add_argument("--width", type=int, default=640, help="pixels")
    si.add_argument("--height", type=int, default=480, help="pixels")
    si.set_defaults(fn=cmd_simulate)
