"""The hmmotion command line: `hmmotion <command> ...` (run `hmmotion --help`)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import List

import numpy as np

MAX_INPUT_BYTES = 256 << 20  # the model-file limit of the C++ reader


from hmmotion._cli_tools import CliError, add_tool_commands, generate_plain  # noqa: E402


class _FORMATTER(argparse.ArgumentDefaultsHelpFormatter):
    """Every command's help shows each option's default (not for required options, flags or unset ones)."""

    def _get_help_string(self, action):
        if action.required or action.default in (None, False) or action.default is argparse.SUPPRESS:
            return action.help
        return super()._get_help_string(action)


def _read_input(p: str) -> bytes:
    path = Path(p)
    try:
        if not path.exists():
            raise CliError(f"{p}: no such file")
        if path.is_dir():
            raise CliError(f"{p}: is a directory, not a data file")
        with open(path, "rb") as f:
            raw = f.read(MAX_INPUT_BYTES + 1)
    except OSError as e:
        raise CliError(f"{p}: cannot read ({e.strerror})") from None
    if len(raw) > MAX_INPUT_BYTES:
        raise CliError(f"{p}: larger than the {MAX_INPUT_BYTES} bytes allowed")
    return raw


def _as_frames(x, where: str) -> np.ndarray:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise CliError(f"{where}: expected a list of frames (rows of numbers of equal length)") from None
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] == 0 or a.shape[1] == 0:
        raise CliError(f"{where}: expected a non-empty 2-D array of frames, got shape {a.shape}")
    return a


def _parse_csv(raw: bytes, p: str) -> np.ndarray:
    """Comma-separated numbers, one frame per row; the first row is a header if (and only if) it does not parse as
    numbers. Blank lines and lines starting with '#' are skipped."""
    if b"\0" in raw:
        raise CliError(f"{p}: a binary file, not a CSV file of numbers")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise CliError(f"{p}: not a text (UTF-8) CSV file") from None
    rows: List[List[float]] = []
    width, header_seen = None, False
    for no, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        fields = line.split(",")
        try:
            values = [float(v) for v in fields]
        except ValueError:
            if not rows and not header_seen:
                header_seen = True  # the header: the first row that is not numbers
                continue
            bad = next(v for v in fields if not _is_number(v))
            sep = "; the values must be separated by commas" if any(c in line for c in ";\t") else ""
            raise CliError(f"{p}: line {no}: {bad.strip()[:40]!r} is not a number{sep}") from None
        if width is None:
            width = len(values)
        elif len(values) != width:
            raise CliError(f"{p}: line {no}: {len(values)} values, but the rows above have {width}")
        rows.append(values)
    if not rows:
        raise CliError(f"{p}: no rows of numbers")
    return np.array(rows, dtype=float)


def _is_number(v: str) -> bool:
    try:
        float(v)
        return True
    except ValueError:
        return False


def _read_sequences(paths: List[str]) -> List[tuple]:
    """[(name, frames)]: CSV (one frame per row, optional header row) or .npy files, one sequence each; or a JSON
    file {"sequences": [...]} (named file[i]). Bad input raises CliError naming the file."""
    seqs = []
    for p in paths:
        raw = _read_input(p)
        suffix = Path(p).suffix.lower()
        if suffix == ".npy":
            import io

            if not raw.startswith(b"\x93NUMPY"):
                raise CliError(f"{p}: not a .npy file (no NumPy header)")
            try:
                x = np.load(io.BytesIO(raw), allow_pickle=False)
            except (ValueError, OSError, EOFError) as e:
                raise CliError(f"{p}: not a readable .npy array ({' '.join(str(e).split())[:120]})") from None
            if not isinstance(x, np.ndarray) or x.dtype.kind not in "fiub":
                raise CliError(f"{p}: expected a numeric array")
            seqs.append((p, _as_frames(x, p)))
        elif suffix == ".json":
            try:
                doc = json.loads(raw)
            except (ValueError, RecursionError) as e:
                raise CliError(f"{p}: not valid JSON ({' '.join(str(e).split())[:120]})") from None
            items = doc.get("sequences") if isinstance(doc, dict) else None
            if not isinstance(items, list) or not items:
                raise CliError(f'{p}: expected a JSON object with a non-empty list "sequences" (of frame lists)')
            seqs += [(f"{p}[{i}]", _as_frames(s, f"{p}: sequences[{i}]")) for i, s in enumerate(items)]
        else:
            seqs.append((p, _parse_csv(raw, p)))
    return seqs


def cmd_quickstart(args) -> int:
    """Train an HMM on a LASA shape, print its fit, and recognise a held-out demo among all 30 shapes."""
    from hmmotion import GaussianHMM, HMMClassifier
    from hmmotion.datasets import lasa_features, lasa_shape_names, load_lasa

    t0 = time.perf_counter()
    data = load_lasa()
    names = lasa_shape_names()
    if args.shape not in names:
        raise CliError(f"--shape: unknown LASA shape {args.shape!r}; one of {', '.join(names)}")
    feats = {n: lasa_features(data[n], n_frames=args.frames) for n in names}
    train = feats[args.shape][: 7 - 1]
    held_out = feats[args.shape][args.test_demo]
    m = GaussianHMM(args.states, covariance_type=args.cov, n_iter=args.iter, tol=1e-4).fit(
        [x for i, x in enumerate(feats[args.shape]) if i != args.test_demo]
    )
    mon = m.monitor_
    print(
        f"LASA '{args.shape}': {len(train)} demos x {args.frames} frames of [x, y, vx, vy, ax, ay] (held out: demo {args.test_demo})"  # noqa: E501
    )
    print(
        f"{args.states}-state left-to-right GaussianHMM ({args.cov}): HTK init {mon.init_passes} passes, "
        f"Baum-Welch {mon.iter} iterations, converged: {mon.converged}"
    )
    print(
        f"  log-likelihood per frame: {mon.history[0] / (6 * args.frames):.3f} -> {mon.history[-1] / (6 * args.frames):.3f}"  # noqa: E501
    )
    print(f"  mean state durations (frames): {np.array2string(m.durations_, precision=1, max_line_width=100)}")
    print(
        f"  held-out demo: log-likelihood {m.score(held_out):.1f}, Viterbi path starts "
        f"{m.predict(held_out)[:12].tolist()} ..."
    )
    clf = HMMClassifier(n_states=args.states, covariance_type=args.cov, n_iter=args.iter, tol=1e-4, n_jobs=args.jobs)
    tr_x, tr_y = [], []
    for n in names:
        for i, x in enumerate(feats[n]):
            if i != args.test_demo:
                tr_x.append(x)
                tr_y.append(n)
    clf.fit(tr_x, tr_y)
    ranked = clf.rank(held_out, top_k=5)
    print(f"recognition of the held-out '{args.shape}' demo among {len(names)} shapes (one HMM each):")
    for i, (label, ll) in enumerate(ranked, 1):
        print(f"  {i}. {label:<16} log-likelihood {ll:12.1f}")
    correct = 0
    for n in names:
        correct += clf.predict([feats[n][args.test_demo]])[0] == n
    print(
        f"all shapes, demo {args.test_demo} held out: {correct}/{len(names)} recognised; "
        f"total time {time.perf_counter() - t0:.2f} s"
    )
    return 0


def cmd_fit(args) -> int:
    from hmmotion import GaussianHMM

    _check_out(args.out)
    seqs = [x for _, x in _read_sequences(args.data)]
    layout = None
    if args.dt is not None:
        from hmmotion import feature_layout

        d = seqs[0].shape[1]
        if not args.dt > 0 or d % 3:
            raise CliError(
                f"--dt: expected a frame period > 0 and [x, v, a] columns (a multiple of 3), got {args.dt} and {d}"
            )
        layout = feature_layout(d // 3, args.dt)
    m = GaussianHMM(
        args.states,
        topology=args.topology,
        covariance_type=args.cov,
        n_iter=args.iter,
        tol=args.tol,
        var_floor=args.var_floor,
        verbose=args.progress,
    ).fit(seqs, feature_layout=layout)
    m.save(args.out)
    print(
        f"trained on {len(seqs)} sequences ({sum(len(x) for x in seqs)} frames, {m.n_features} dims): {m.monitor_.iter} iterations, "  # noqa: E501
        f"log-likelihood {m.monitor_.history[-1]:.3f}, converged {m.monitor_.converged}; wrote {args.out}"
    )
    return 0


def cmd_score(args) -> int:
    from hmmotion import GaussianHMM

    m = GaussianHMM.load(args.model)
    from hmmotion import InvalidArgumentError

    for path, x in _read_sequences(args.data):
        try:
            lp, states = m.decode(x)
        except InvalidArgumentError as e:
            raise CliError(f"{path}: {e}") from None
        line = f"{path}: {len(x)} frames, log-likelihood {m.score(x):.3f}, Viterbi {lp:.3f}"
        print(line + (f", states {states.tolist()}" if args.path else ""))
    return 0


def cmd_info(args) -> int:
    from hmmotion import GaussianHMM

    m = GaussianHMM.load(args.model)
    print(m)
    d = m.expected_state_durations()
    # a state that never leaves (the last of a left-to-right model) has an unbounded duration: the core says 1e300
    shown = ", ".join("unbounded" if not np.isfinite(v) or v >= 1e299 else f"{v:.1f}" for v in d)
    print(f"  min length {m.min_length} frames; expected state durations (frames): {shown}")
    if m.monitor_ is not None and m.monitor_.history:
        print(f"  trained: {m.monitor_.iter} iterations, final log-likelihood {m.monitor_.history[-1]:.3f}")
    return 0


def _check_out(out: str, option: str = "--out") -> None:
    """Refuse an output path whose folder does not exist or that is a directory, before any work is done."""
    import os

    target = os.path.realpath(out)
    folder = os.path.dirname(target)
    if os.path.isdir(target):
        raise CliError(f"{option}: {out} is a directory; give a file name")
    if not os.path.isdir(folder):
        raise CliError(f"{option}: {out}: the folder {folder} does not exist")


def _write_csv(path, x: np.ndarray, header: str) -> None:
    """A CSV file (header row, then one frame per row), written atomically like every hmmotion file."""
    import io

    from hmmotion._files import atomic_write

    buf = io.StringIO()
    np.savetxt(buf, x, delimiter=",", header=header, comments="")
    atomic_write(path, buf.getvalue())


def cmd_export_lasa(args) -> int:
    from hmmotion.datasets import lasa_features, load_lasa

    shape = load_lasa(args.shape)[args.shape]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    feats = lasa_features(shape, n_frames=args.frames, features=args.features)
    for i, x in enumerate(feats):
        cols = [f"{c}{a}" for c in args.features for a in "xy"]
        _write_csv(out / f"{args.shape}_{i}.csv", x, ",".join(cols))
    # each demonstration's own period after resampling (LASA's recordings differ in length): their mean
    periods = [shape.dt * (len(p) - 1) / (len(x) - 1) for p, x in zip(shape.pos, feats)]
    print(f"wrote {shape.n_demos} CSV files to {out} (frame period {np.mean(periods):.4g} s on average)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from hmmotion import __version__

    p = argparse.ArgumentParser(prog="hmmotion", description=__doc__, formatter_class=_FORMATTER)
    p.add_argument("--version", action="version", version=f"hmmotion {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    q = sub.add_parser(
        "quickstart", help="train on a LASA shape, print the fit and a recognition result", formatter_class=_FORMATTER
    )
    q.add_argument("--shape", default="GShape", help="the LASA shape to train on")
    q.add_argument("--states", type=int, default=18, help="states of the left-to-right HMM")
    q.add_argument("--frames", type=int, default=100, help="frames per demonstration (resampled)")
    q.add_argument("--cov", default="diag", choices=["diag", "full"], help="covariance type")
    q.add_argument("--iter", type=int, default=20, help="Baum-Welch iterations at most")
    q.add_argument("--test-demo", type=int, default=6, choices=range(7), help="the held-out demonstration")
    q.add_argument("--jobs", type=int, default=2, help="threads for the 30 per-shape models")
    q.set_defaults(fn=cmd_quickstart)
    f = sub.add_parser(
        "fit", help="train a GaussianHMM on CSV/NPY/JSON sequences and save it", formatter_class=_FORMATTER
    )
    f.add_argument("data", nargs="+", help="one sequence per file (CSV with an optional header row, NPY, JSON)")
    f.add_argument("--out", required=True, help="the model file to write (JSON)")
    f.add_argument("--states", type=int, default=10, help="number of states")
    f.add_argument("--topology", default="left-to-right", choices=["left-to-right", "ergodic"], help="topology")
    f.add_argument("--cov", default="diag", choices=["diag", "full"], help="covariance type")
    f.add_argument("--iter", type=int, default=100, help="Baum-Welch iterations at most")
    f.add_argument("--tol", type=float, default=1e-2, help="stop when the log-likelihood gains less")
    f.add_argument("--var-floor", type=float, default=1e-3, help="variance floor (times the data's variance)")
    f.add_argument(
        "--dt",
        type=float,
        default=None,
        help="frame period (s) of [x, v, a] columns (export-lasa's): stores the feature layout, so that "
        "`hmmotion generate` can run MLPG on the model",
    )
    f.add_argument("--progress", action="store_true", help="a progress bar (on a terminal only)")
    f.set_defaults(fn=cmd_fit)
    s = sub.add_parser(
        "score", help="log-likelihood and Viterbi path of sequences under a saved model", formatter_class=_FORMATTER
    )
    s.add_argument("model", help="a GaussianHMM file")
    s.add_argument("data", nargs="+", help="sequences (CSV/NPY/JSON)")
    s.add_argument("--path", action="store_true", help="print the state path")
    s.set_defaults(fn=cmd_score)
    i = sub.add_parser("info", help="describe a saved model", formatter_class=_FORMATTER)
    i.add_argument("model", help="a GaussianHMM file")
    i.set_defaults(fn=cmd_info)
    e = sub.add_parser("export-lasa", help="write a LASA shape's demos as CSV files", formatter_class=_FORMATTER)
    e.add_argument("shape", help="a LASA shape name (e.g. GShape)")
    e.add_argument("--out", required=True, help="output folder")
    e.add_argument("--frames", type=int, default=None, help="resample to this many frames (default: as recorded)")
    e.add_argument("--features", default="pva", help="p, v, a: position, velocity, acceleration columns")
    e.set_defaults(fn=cmd_export_lasa)
    _add_reference_commands(sub)
    add_tool_commands(sub, _FORMATTER)
    from hmmotion.viz import add_view_command  # the 3-D viewer (viser is imported only when it runs)

    add_view_command(sub, _FORMATTER)
    return p


# ---- reference-point-dependent motions (seed 000): learn / recognize / generate ---------------------------------
def _label_of(d):
    return d.label if d.label is not None else "motion"


def cmd_learn(args) -> int:
    from hmmotion import MotionRecognizer
    from hmmotion.scenes import load_demonstrations

    _check_out(args.out)  # before minutes of learning, not after
    demos = load_demonstrations(args.demos)
    t0 = time.perf_counter()
    rec = MotionRecognizer(
        n_states=tuple(args.states),
        frame_types=args.types,
        covariance_type=args.cov,
        n_jobs=args.jobs,
        verbose=args.progress,
        scheduler=args.scheduler,
        checkpoint=args.checkpoint,
    ).fit(demos, [_label_of(d) for d in demos])
    dt = time.perf_counter() - t0
    print(f"learned {len(rec.models_)} motion(s) from {len(demos)} demonstrations in {dt:.2f} s")
    for label, m in rec.models_.items():
        own = [d for d in demos if _label_of(d) == label]
        truth = [d.landmark for d in own]
        agree = (
            ""
            if all(t is None for t in truth) or not m.uses_landmark
            else f", landmark = annotated in {sum(a == b for a, b in zip(m.landmarks_, truth))}/{len(own)}"
        )
        scores = "  ".join(f"{k} {v:.2f}" for k, v in m.type_scores_.items())
        print(f"  {label}: frame {m.frame_type_}, {m.n_states_} states (per-frame log-likelihood: {scores}){agree}")
    rec.save(args.out)
    print(f"wrote {args.out}")
    return 0


def cmd_recognize(args) -> int:
    from hmmotion import MotionRecognizer
    from hmmotion.scenes import load_demonstrations

    rec = MotionRecognizer.load(args.model)
    demos = load_demonstrations(args.demos)
    right = known = 0
    for i, d in enumerate(demos):
        ranked = rec.recognize(d, top_k=args.top)
        best = ranked[0]
        mark = ""
        if d.label is not None:
            known += 1
            ok = best[0] == d.label and (d.landmark is None or best[1] == d.landmark)
            right += ok
            mark = " correct" if ok else f" WRONG (annotated {d.label}, {d.landmark})"
        print(f"demo {i}:{mark}")
        for label, ref, ll in ranked:
            print(f"    [{label}, {'-' if ref is None else ref}]: {ll:.2f}")
    if known:
        print(f"(label, reference) correct: {right}/{known} ({100.0 * right / known:.1f}%)")
    return 0


def _objects(text: str) -> np.ndarray:
    try:
        rows = [[float(v) for v in p.split(",")] for p in text.split(";") if p.strip()]
    except ValueError:
        rows = None
    if not rows or len({len(r) for r in rows}) != 1 or len(rows[0]) not in (2, 3):
        raise CliError(f"--objects: expected 'x,y;x,y;...' (2-D or 3-D positions), got {text!r}")
    return np.array(rows)


def _point(text: str, name: str) -> List[float]:
    try:
        v = [float(c) for c in text.split(",")]
    except ValueError:
        v = []
    if len(v) not in (2, 3):
        raise CliError(f"{name}: expected 'x,y' (or 'x,y,z'), got {text!r}")
    return v


def cmd_generate(args) -> int:
    from hmmotion import LandmarkScene, MotionRecognizer

    try:
        kind = json.loads(Path(args.model).read_bytes()).get("type")
    except (OSError, ValueError, AttributeError):
        kind = None
    if kind == "GaussianHMM":
        return generate_plain(args)
    for option, value in (("--label", args.label), ("--objects", args.objects), ("--trajector", args.trajector)):
        if value is None:
            raise CliError(f"{option}: required with a recogniser model file")
    objects = _objects(args.objects)
    centre = None if args.centre is None else _point(args.centre, "--centre")
    if args.out:
        _check_out(args.out)
    rec = MotionRecognizer.load(args.model)
    if args.label not in rec.models_:
        raise CliError(f"--label: {args.label!r} is not in the model ({', '.join(rec.labels_)})")
    m = rec.models_[args.label]
    scene = LandmarkScene(objects, centre=None if centre is None else np.asarray(centre, dtype=float))
    x = m.generate(scene, args.trajector, args.reference, n_frames=args.frames)
    cols = ",".join("xyz"[: x.shape[1]])
    if args.out:
        _write_csv(args.out, x, cols)
        print(
            f"{args.label} ({m.frame_type_}): {len(x)} frames from {x[0].round(2).tolist()} to "
            f"{x[-1].round(2).tolist()}; wrote {args.out}"
        )
    else:
        print(cols)
        np.savetxt(sys.stdout, x, delimiter=",", fmt="%.4f")
    return 0


def cmd_verbs(args) -> int:
    import re

    from hmmotion.datasets import verbs
    from hmmotion.scenes import save_demonstrations

    _check_out(args.out)
    name = args.set.upper()
    m = re.fullmatch(r"(TA|RA|RB|RC)-([0-9]{1,4})", name)
    if not m or int(m.group(2)) < 1:
        raise CliError(
            f"--set: expected TA-n (training, subject A) or RA-n/RB-n/RC-n (tests) with n >= 1, got {args.set!r}"
        )
    n = int(m.group(2))
    if m.group(1) == "TA":
        sets = verbs.training_set(n, random_state=args.seed)
    else:
        sets = verbs.test_set(m.group(1)[1], n, random_state=args.seed)
    demos = [d for v in sets for d in sets[v]]
    save_demonstrations(args.out, demos)
    print(
        f"wrote {len(demos)} demonstrations ({len(sets)} verbs x {len(demos) // len(sets)}, {name}, seed {args.seed}) "
        f"to {args.out}"
    )
    return 0


def _add_reference_commands(sub) -> None:
    vb = sub.add_parser(
        "verbs",
        help="write the seed-000 verb demonstrations (TA-n, RA-n, RB-n, RC-n) to a file",
        formatter_class=_FORMATTER,
    )
    vb.add_argument("--set", default="TA-9", help="TA-n: n training demos per verb (subject A); RA/RB/RC-n: tests")
    vb.add_argument("--seed", type=int, default=0, help="seed of the simulated demonstrators")
    vb.add_argument("--out", required=True, help="the demonstrations file to write (JSON)")
    vb.set_defaults(fn=cmd_verbs)
    le = sub.add_parser(
        "learn",
        help="learn reference-point-dependent motions (seed 000) from a demonstrations file",
        formatter_class=_FORMATTER,
    )
    le.add_argument("demos", help="JSON written by hmmotion.scenes.save_demonstrations")
    le.add_argument("--out", required=True, help="the recogniser file to write (JSON)")
    le.add_argument("--states", type=int, nargs="+", default=[6, 10, 14, 18], help="state counts compared by CV")
    le.add_argument("--types", nargs="+", default=None, help="frame types (default: every one that applies)")
    le.add_argument("--cov", default="diag", choices=["diag", "full"], help="covariance type")
    le.add_argument("--jobs", type=int, default=1, help="threads (without --scheduler)")
    le.add_argument("--progress", action="store_true", help="a progress bar (on a terminal only)")
    le.add_argument(
        "--scheduler",
        default=None,
        help="where the labels' model selections run: serial, processes[:N], dask-local[:N] or a Dask scheduler "
        "address (tcp://host:8786); the models do not depend on it",
    )
    le.add_argument(
        "--checkpoint", default=None, help="folder keeping finished labels, so a rerun resumes (needs --scheduler)"
    )
    le.set_defaults(fn=cmd_learn)
    rc = sub.add_parser(
        "recognize", help="rank (motion, reference object) for each demonstration in a file", formatter_class=_FORMATTER
    )
    rc.add_argument("model", help="a recogniser file (hmmotion learn)")
    rc.add_argument("demos", help="a demonstrations file")
    rc.add_argument("--top", type=int, default=3, help="entries of each ranking")
    rc.set_defaults(fn=cmd_recognize)
    ge = sub.add_parser(
        "generate",
        help="generate a learned motion (MLPG) for a new scene, or from a plain GaussianHMM (CSV to stdout or --out)",
        formatter_class=_FORMATTER,
        description="With a recogniser file: the motion --label for the scene --objects (seed 000). With a plain "
        "GaussianHMM file (hmmotion fit on [x, v, a] features): its MLPG trajectory, optionally from --start to "
        "--end.",
    )
    ge.add_argument("model", help="a recogniser file (hmmotion learn) or a GaussianHMM file (hmmotion fit)")
    ge.add_argument("--label", default=None, help="the motion (recogniser)")
    ge.add_argument("--objects", default=None, help="object positions 'x,y;x,y;...' (recogniser)")
    ge.add_argument("--trajector", type=int, default=None, help="index of the moving object (recogniser)")
    ge.add_argument("--reference", type=int, default=None, help="index of the reference object (recogniser)")
    ge.add_argument("--centre", default=None, help="scene centre 'x,y' (recogniser)")
    ge.add_argument("--start", default=None, help="start position 'x,y[,z]' (plain GaussianHMM)")
    ge.add_argument("--end", default=None, help="end position 'x,y[,z]' (plain GaussianHMM)")
    ge.add_argument("--frames", type=int, default=None, help="frames (default: the expected durations)")
    ge.add_argument("--out", default=None, help="CSV file (default: stdout)")
    ge.set_defaults(fn=cmd_generate)


def _one_line(e: BaseException) -> str:
    text = " ".join(str(e).split())
    return text if len(text) <= 300 else text[:297] + "..."


def main(argv=None) -> int:
    """Run one command; bad input (a typed hmmotion error, a CliError, an unreadable or unwritable file, too little
    memory for the input) prints `hmmotion <command>: error: <one line>` to stderr and returns 2."""
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra and not getattr(args, "pass_extra", False):
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    from hmmotion._core import InvalidArgumentError, ModelFileError, NumericalError

    try:
        return args.fn(args, extra) if getattr(args, "pass_extra", False) else args.fn(args)
    except (CliError, InvalidArgumentError, ModelFileError, NumericalError) as e:
        msg = _one_line(e)
    except OSError as e:  # e.g. export-lasa --out onto a file, generate --out into a missing folder
        where = f"{e.filename}: " if e.filename else ""
        msg = f"{where}{e.strerror or _one_line(e)}"
    except MemoryError:
        msg = "not enough memory for this input"
    print(f"hmmotion {args.command}: error: {msg}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
