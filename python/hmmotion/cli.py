"""The hmmotion command line: `hmmotion <command> ...` (run `hmmotion --help`)."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import List

import numpy as np


def _read_sequences(paths: List[str]) -> List[np.ndarray]:
    """CSV (one frame per row, optional header) or .npy files, one sequence each; or a JSON file
    {"sequences": [...]}."""
    seqs = []
    for p in paths:
        path = Path(p)
        if not path.exists():
            raise SystemExit(f"error: {p}: no such file")
        if path.suffix == ".npy":
            seqs.append(np.load(path, allow_pickle=False))
        elif path.suffix == ".json":
            doc = json.loads(path.read_text())
            seqs += [np.asarray(s, dtype=float) for s in doc["sequences"]]
        else:
            first = path.read_text().splitlines()[0] if path.stat().st_size else ""
            skip = 0 if first and first.replace(",", "").replace(".", "").replace("-", "").replace("e", "").replace(" ", "").isdigit() else 1
            seqs.append(np.loadtxt(path, delimiter=",", skiprows=skip, ndmin=2))
    return seqs


def cmd_quickstart(args) -> int:
    """Train an HMM on a LASA shape, print its fit, and recognise a held-out demo among all 30 shapes."""
    from hmmotion import GaussianHMM, HMMClassifier
    from hmmotion.datasets import lasa_features, lasa_shape_names, load_lasa

    t0 = time.perf_counter()
    data = load_lasa()
    names = lasa_shape_names()
    if args.shape not in names:
        raise SystemExit(f"error: --shape: unknown LASA shape {args.shape!r}; one of {', '.join(names)}")
    feats = {n: lasa_features(data[n], n_frames=args.frames) for n in names}
    train = feats[args.shape][: 7 - 1]
    held_out = feats[args.shape][args.test_demo]
    m = GaussianHMM(args.states, covariance_type=args.cov, n_iter=args.iter, tol=1e-4).fit(
        [x for i, x in enumerate(feats[args.shape]) if i != args.test_demo])
    mon = m.monitor_
    print(f"LASA '{args.shape}': {len(train)} demos x {args.frames} frames of [x, y, vx, vy, ax, ay] (held out: demo {args.test_demo})")
    print(f"{args.states}-state left-to-right GaussianHMM ({args.cov}): HTK init {mon.init_passes} passes, "
          f"Baum-Welch {mon.iter} iterations, converged: {mon.converged}")
    print(f"  log-likelihood per frame: {mon.history[0] / (6 * args.frames):.3f} -> {mon.history[-1] / (6 * args.frames):.3f}")
    print(f"  mean state durations (frames): {np.array2string(m.durations_, precision=1, max_line_width=100)}")
    print(f"  held-out demo: log-likelihood {m.score(held_out):.1f}, Viterbi path starts "
          f"{m.predict(held_out)[:12].tolist()} ...")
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
    print(f"all shapes, demo {args.test_demo} held out: {correct}/{len(names)} recognised; "
          f"total time {time.perf_counter() - t0:.2f} s")
    return 0


def cmd_fit(args) -> int:
    from hmmotion import GaussianHMM
    seqs = _read_sequences(args.data)
    m = GaussianHMM(args.states, topology=args.topology, covariance_type=args.cov, n_iter=args.iter, tol=args.tol,
                    var_floor=args.var_floor, verbose=True).fit(seqs)
    m.save(args.out)
    print(f"trained on {len(seqs)} sequences ({m.n_features} dims): {m.monitor_.iter} iterations, "
          f"log-likelihood {m.monitor_.history[-1]:.3f}, converged {m.monitor_.converged}; wrote {args.out}")
    return 0


def cmd_score(args) -> int:
    from hmmotion import GaussianHMM
    m = GaussianHMM.load(args.model)
    for path, x in zip(args.data, _read_sequences(args.data)):
        lp, states = m.decode(x)
        print(f"{path}: log-likelihood {m.score(x):.3f}, Viterbi {lp:.3f}, states {states.tolist() if args.path else ''}")
    return 0


def cmd_info(args) -> int:
    from hmmotion import GaussianHMM
    m = GaussianHMM.load(args.model)
    print(m)
    print(f"  min length {m.min_length} frames; expected durations {np.array2string(m.expected_durations(), precision=1)}")
    if m.monitor_ is not None:
        print(f"  trained: {m.monitor_.iter} iterations, final log-likelihood {m.monitor_.history[-1]:.3f}")
    return 0


def cmd_export_lasa(args) -> int:
    from hmmotion.datasets import lasa_features, load_lasa
    shape = load_lasa(args.shape)[args.shape]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for i, x in enumerate(lasa_features(shape, n_frames=args.frames, features=args.features)):
        cols = [f"{c}{a}" for c in args.features for a in "xy"]
        np.savetxt(out / f"{args.shape}_{i}.csv", x, delimiter=",", header=",".join(cols), comments="")
    print(f"wrote {shape.n_demos} CSV files to {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="hmmotion", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    q = sub.add_parser("quickstart", help="train on a LASA shape, print the fit and a recognition result")
    q.add_argument("--shape", default="GShape")
    q.add_argument("--states", type=int, default=18)
    q.add_argument("--frames", type=int, default=100)
    q.add_argument("--cov", default="diag", choices=["diag", "full"])
    q.add_argument("--iter", type=int, default=20)
    q.add_argument("--test-demo", type=int, default=6, choices=range(7))
    q.add_argument("--jobs", type=int, default=2)
    q.set_defaults(fn=cmd_quickstart)
    f = sub.add_parser("fit", help="train a GaussianHMM on CSV/NPY/JSON sequences and save it")
    f.add_argument("data", nargs="+")
    f.add_argument("--out", required=True)
    f.add_argument("--states", type=int, default=10)
    f.add_argument("--topology", default="left-to-right", choices=["left-to-right", "ergodic"])
    f.add_argument("--cov", default="diag", choices=["diag", "full"])
    f.add_argument("--iter", type=int, default=100)
    f.add_argument("--tol", type=float, default=1e-2)
    f.add_argument("--var-floor", type=float, default=1e-3)
    f.set_defaults(fn=cmd_fit)
    s = sub.add_parser("score", help="log-likelihood and Viterbi path of sequences under a saved model")
    s.add_argument("model")
    s.add_argument("data", nargs="+")
    s.add_argument("--path", action="store_true", help="print the state path")
    s.set_defaults(fn=cmd_score)
    i = sub.add_parser("info", help="describe a saved model")
    i.add_argument("model")
    i.set_defaults(fn=cmd_info)
    e = sub.add_parser("export-lasa", help="write a LASA shape's demos as CSV files")
    e.add_argument("shape")
    e.add_argument("--out", required=True)
    e.add_argument("--frames", type=int, default=None)
    e.add_argument("--features", default="pva")
    e.set_defaults(fn=cmd_export_lasa)
    _add_reference_commands(sub)
    return p


# ---- reference-point-dependent motions (seed 000): learn / recognize / generate ---------------------------------
def _label_of(d):
    return d.label if d.label is not None else "motion"


def cmd_learn(args) -> int:
    from hmmotion import MotionRecognizer
    from hmmotion.scenes import load_demonstrations
    demos = load_demonstrations(args.demos)
    t0 = time.perf_counter()
    rec = MotionRecognizer(n_states=tuple(args.states), frame_types=args.types, covariance_type=args.cov,
                           n_jobs=args.jobs, verbose=args.progress).fit(demos, [_label_of(d) for d in demos])
    dt = time.perf_counter() - t0
    print(f"learned {len(rec.models_)} motion(s) from {len(demos)} demonstrations in {dt:.2f} s")
    for label, m in rec.models_.items():
        own = [d for d in demos if _label_of(d) == label]
        truth = [d.landmark for d in own]
        agree = "" if all(t is None for t in truth) or not m.uses_landmark else \
            f", landmark = annotated in {sum(a == b for a, b in zip(m.landmarks_, truth))}/{len(own)}"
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
        return np.array([[float(v) for v in p.split(",")] for p in text.split(";") if p.strip()])
    except ValueError:
        raise SystemExit(f"error: --objects: expected 'x,y;x,y;...', got {text!r}") from None


def cmd_generate(args) -> int:
    from hmmotion import MotionRecognizer, Scene
    rec = MotionRecognizer.load(args.model)
    if args.label not in rec.models_:
        raise SystemExit(f"error: --label: {args.label!r} is not in the model ({', '.join(rec.labels_)})")
    m = rec.models_[args.label]
    scene = Scene(_objects(args.objects), centre=None if args.centre is None else [float(v) for v in args.centre.split(",")])
    x = m.generate(scene, args.trajector, args.reference, n_frames=args.frames)
    cols = ",".join("xyz"[: x.shape[1]])
    if args.out:
        np.savetxt(args.out, x, delimiter=",", header=cols, comments="")
        print(f"{args.label} ({m.frame_type_}): {len(x)} frames from {x[0].round(2).tolist()} to "
              f"{x[-1].round(2).tolist()}; wrote {args.out}")
    else:
        print(cols)
        np.savetxt(sys.stdout, x, delimiter=",", fmt="%.4f")
    return 0


def _add_reference_commands(sub) -> None:
    le = sub.add_parser("learn", help="learn reference-point-dependent motions (seed 000) from a demonstrations file")
    le.add_argument("demos", help="JSON written by hmmotion.scenes.save_demonstrations")
    le.add_argument("--out", required=True)
    le.add_argument("--states", type=int, nargs="+", default=[6, 10, 14, 18])
    le.add_argument("--types", nargs="+", default=None, help="frame types (default: every one that applies)")
    le.add_argument("--cov", default="diag", choices=["diag", "full"])
    le.add_argument("--jobs", type=int, default=1)
    le.add_argument("--progress", action="store_true")
    le.set_defaults(fn=cmd_learn)
    rc = sub.add_parser("recognize", help="rank (motion, reference object) for each demonstration in a file")
    rc.add_argument("model")
    rc.add_argument("demos")
    rc.add_argument("--top", type=int, default=3)
    rc.set_defaults(fn=cmd_recognize)
    ge = sub.add_parser("generate", help="generate a learned motion for a new scene (CSV to stdout or --out)")
    ge.add_argument("model")
    ge.add_argument("--label", required=True)
    ge.add_argument("--objects", required=True, help="object positions 'x,y;x,y;...'")
    ge.add_argument("--trajector", type=int, required=True)
    ge.add_argument("--reference", type=int, default=None)
    ge.add_argument("--centre", default=None, help="scene centre 'x,y'")
    ge.add_argument("--frames", type=int, default=None)
    ge.add_argument("--out", default=None)
    ge.set_defaults(fn=cmd_generate)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from hmmotion._core import InvalidArgumentError, ModelFileError, NumericalError
    try:
        return args.fn(args)
    except (InvalidArgumentError, ModelFileError, NumericalError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
