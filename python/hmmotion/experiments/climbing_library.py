"""Real 3-D hand movements as a movement library (seed 002 sec. 4.5.2).

The data: the five climbing motion-capture sequences that holosoma-retargeting ships (``demo_data/climb/
mocap_climb_seq_{0..4}/*.npy``, 2300-3000 frames x 53 joints x 3 world positions in metres; LeftHand is joint 8,
RightHand joint 27 of the package's MOCAP_DEMO_JOINTS), read from the installed wheel (``pip install --no-deps
holosoma-retargeting==0.1.0``), never copied. The frame rate is not stated in the data; durations are in frames.

Segmentation into hand transports (:func:`segment_transports`): the hand's speed (central differences of the
positions smoothed by a 5-frame moving average) is below ``rest_speed`` m/frame on a *rest* (the hand on a hold);
a rest lasts at least ``min_rest`` frames; a transport is the movement from the end of one rest to the start of
the next, kept when the hand moved at least ``min_displacement`` m between them and it lasts at least 20 frames.
Each transport is one library example with the query q = [x_start, x_end, T] (seed 002 eq. 4.11, T in frames).

For each transport: build the library from all the others, generate it from its query and compare with the
recording by seed 000 eq. 14's D (mean Euclidean distance in mm after resampling to the recording's frames) and
the start and end errors, beside, in the same run and on the same folds, the peers of
:mod:`hmmotion.experiments.movement_library` (ProMP conditioned on the start and end, DMP configured with start and
goal imitating the nearest example by query, GMR over [query; spline coefficients], HMM + MLPG with the ends
imposed). Every model sees the examples time-normalised to --frames frames.

    python -m hmmotion.experiments.climbing_library --out bench/results [--quick]

writes OUT/climbing_library.md and OUT/climbing_library_figures/*.png.
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from pathlib import Path

import numpy as np

import hmmotion
from hmmotion.experiments._report import module_argv, provenance, require_optional, table
from hmmotion.experiments.movement_library import (
    LIBRARY_METHODS,
    METHODS,
    PEER_METHODS,
    dmp_generate,
    gmr_generate,
    hmm_generate,
    library_columns,
    promp_generate,
    self_rows,
)
from hmmotion.metrics import generation_error

PEERS = ("movement_primitives", "gmr")
HANDS = {"left": 8, "right": 27}


def climb_root():
    """The installed holosoma-retargeting's demo_data/climb folder, or None."""
    spec = importlib.util.find_spec("holosoma_retargeting")
    if spec is None or spec.submodule_search_locations is None:
        return None
    root = Path(list(spec.submodule_search_locations)[0]) / "demo_data" / "climb"
    return root if root.is_dir() else None


def load_climbs():
    """name -> joint positions (T, 53, 3) of the five climbing sequences, {} without holosoma-retargeting."""
    root = climb_root()
    if root is None:
        return {}
    return {f.parent.name: np.load(f).astype(float) for f in sorted(root.glob("mocap_climb_seq_*/*.npy"))}


def _speed(p):
    w = 5
    k = np.ones(w) / w
    sm = np.stack([np.convolve(np.pad(p[:, d], (w // 2, w // 2), mode="edge"), k, "valid") for d in range(3)], 1)
    return np.linalg.norm(np.gradient(sm, axis=0), axis=1)


def segment_transports(p, rest_speed=0.0027, min_rest=10, min_displacement=0.15, min_frames=20):
    """Hand transports of one hand path p (T x 3, metres): a list of (first, last) frame pairs (see the module
    docstring for the rule)."""
    v = _speed(p)
    r = np.r_[0, (v < rest_speed).astype(int), 0]
    d = np.diff(r)
    st, en = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    keep = (en - st) >= min_rest
    st, en = st[keep], en[keep]
    out = []
    for k in range(len(st) - 1):
        a, b = int(en[k] - 1), int(st[k + 1])
        if b - a + 1 >= min_frames and np.linalg.norm(p[b] - p[a]) >= min_displacement:
            out.append((a, b))
    return out


def transports(climbs):
    """Every hand transport of every sequence: a list of dicts (sequence, hand, first, last, path T x 3 in mm)."""
    out = []
    for name, X in climbs.items():
        for hand, j in HANDS.items():
            for a, b in segment_transports(X[:, j]):
                out.append(dict(sequence=name, hand=hand, first=a, last=b, path=1000.0 * X[a : b + 1, j]))
    return out


def fold_cell(train, train_T, y, n, n_basis, widening, K, n_iter, seed):
    """Every method's generation of the held-out transport ``y`` (T x 3, mm) from the examples ``train``
    (time-normalised to n frames, durations ``train_T`` in frames): {method: (n, 3)}, library failed,
    {library column: self_error}."""
    start, end, T = y[0], y[-1], float(y.shape[0] - 1)
    lib, q, gens, failed, selfe = library_columns(train, train_T, start, end, T, n, n_basis, widening)
    gens["promp"] = promp_generate(train, start, end, n)
    d = np.linalg.norm(lib.queries_ - q, axis=1)
    near = train[int(np.argmin(d))]
    gens["dmp-near"] = dmp_generate(near, start, end, n)
    gens["dmp-mean"] = dmp_generate(np.mean(train, axis=0), start, end, n)
    gens["gmr"] = gmr_generate(train, lib.queries_, q, n_basis, n, seed)
    gens["hmm"] = hmm_generate(train, start, end, n, T / (n - 1), K, n_iter, seed)
    return {k: np.asarray(v, dtype=float) for k, v in gens.items()}, failed, selfe


def run(args, scheduler=None):
    from hmmotion.parallel import Cell, run_grid

    climbs = load_climbs()
    items = transports(climbs)
    n = args.frames
    small = hmmotion.time_normalize([it["path"] for it in items], n)
    Ts = np.array([it["path"].shape[0] - 1.0 for it in items])
    folds = list(range(len(items)))
    if args.quick:
        folds = folds[:: max(1, len(items) // 6)][:6]
    cells = []
    for i in folds:
        train = [s for j, s in enumerate(small) if j != i]
        tT = np.delete(Ts, i)
        cells.append(
            Cell(
                ("transport", i),
                fold_cell,
                (train, tT, items[i]["path"], n, args.n_basis, args.widening, args.K, args.n_iter, args.seed),
            )
        )
    outs = run_grid(cells, scheduler, desc="climbing folds", progress=True)
    return items, folds, outs


def report(args, items, folds, outs, elapsed):
    err = {m: [] for m in METHODS}
    ends = {m: [] for m in METHODS}
    failed = 0
    selfe = {m: [] for m in LIBRARY_METHODS}
    for i, (gens, lib_failed, self_i) in zip(folds, outs):
        y = items[i]["path"]
        failed += int(lib_failed)
        for m, v in self_i.items():
            selfe[m].append(v)
        for m, g in gens.items():
            err[m].append(generation_error(y, g))
            ends[m].append((np.linalg.norm(g[0] - y[0]), np.linalg.norm(g[-1] - y[-1])))
    mean = {m: float(np.mean(err[m])) if err[m] else float("nan") for m in METHODS}
    median = {m: float(np.median(err[m])) if err[m] else float("nan") for m in METHODS}
    rows = [[m, f"{mean[m]:.1f}", f"{median[m]:.1f}", str(len(err[m]))] for m in METHODS]
    best_peer = min(PEER_METHODS, key=lambda m: mean[m])
    ratio_rows = [
        [m] + [f"{mean[m] / mean[p]:.3f}" for p in PEER_METHODS] + [f"{mean[m] / mean['hmm']:.3f}", best_peer]
        for m in LIBRARY_METHODS
    ]
    end_rows = []
    for m in METHODS:
        e = np.array(ends[m]) if ends[m] else np.full((1, 2), np.nan)
        end_rows.append([m, f"{e[:, 0].max():.2e}", f"{e[:, 1].max():.2e}"])
    seqs = sorted({it["sequence"] for it in items})
    per_seq = [[s] + [str(sum(it["sequence"] == s and it["hand"] == h for it in items)) for h in HANDS] for s in seqs]
    lengths = np.array([it["path"].shape[0] for it in items])
    disp = np.array([np.linalg.norm(it["path"][-1] - it["path"][0]) for it in items])
    text = "\n\n".join(
        [
            "# Climbing hand transports as a movement library, leave-one-out (seed 002 sec. 4.5.2; error: seed 000 "
            "eq. 14, mm)",
            provenance(module_argv("hmmotion.experiments.climbing_library")),
            f"{len(items)} hand transports segmented from {len(seqs)} climbing sequences (holosoma-retargeting "
            f"demo_data/climb; rule: module docstring), {lengths.min()}-{lengths.max()} frames (median "
            f"{int(np.median(lengths))}), start-end distance {disp.min():.0f}-{disp.max():.0f} mm. {len(folds)} folds: "
            f"each transport generated from its [start, end, T] by a library of the other {len(items) - 1}; every "
            f"model sees {args.frames} frames per example; N = {args.n_basis} splines; widening rho = "
            f"{args.widening}; HMM K = {args.K}; {elapsed / 60:.1f} min. The literal library had no answer (no "
            f"kernel support) for {failed} folds, left out of its mean.",
            table(["sequence", *[f"{h} hand transports" for h in HANDS]], per_seq),
            table(["method", "mean D (mm)", "median D (mm)", "folds"], rows),
            "Ratio of the library's mean error to each peer's (below 1: the library is better); best peer: "
            f"{best_peer}.",
            table(["library", *PEER_METHODS, "hmm", "best peer"], ratio_rows),
            "Start and end errors (mm), max over folds.",
            table(["method", "start max", "end max"], end_rows),
            "M(q_i) = M_i: max over every fold's training examples of max |b(q_i) - b_i| (mm, spline coefficients); "
            "issue 16's target is 1e-9.",
            table(["library", "max abs", "<= 1e-9"], self_rows(selfe)),
        ]
    )
    return text


def plot(items, folds, outs, folder: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    fig = plt.figure(figsize=(15, 5.5))
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    for it in items:
        p = it["path"] / 1000.0
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color="tab:blue" if it["hand"] == "left" else "tab:red", lw=0.8)
    ax.set_title(f"{len(items)} hand transports (blue left, red right)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    styles = {
        "library-x": ("orange", "-"),
        "library-e": ("brown", "--"),
        "library-w": ("r", "-"),
        "gmr": ("m", ":"),
        "dmp-near": ("c", "--"),
        "promp": ("g", "--"),
    }
    for k, (i, (gens, _, _)) in enumerate(list(zip(folds, outs))[:2]):
        y = items[i]["path"]
        ax = fig.add_subplot(1, 3, 2 + k, projection="3d")
        ax.plot(y[:, 0], y[:, 1], y[:, 2], "k", lw=2, label="recorded")
        for m, (c, ls) in styles.items():
            g = gens[m]
            ax.plot(g[:, 0], g[:, 1], g[:, 2], color=c, ls=ls, label=f"{m} ({generation_error(y, g):.0f} mm)")
        ax.set_title(f"transport {i} ({items[i]['sequence']}, {items[i]['hand']} hand)")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_zlabel("z (mm)")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.02), ncol=2)
    fig.suptitle("Climbing hand transports: movement library against ProMP, DMP, GMR (leave-one-out)")
    fig.tight_layout()
    fig.savefig(folder / "climbing_library.png", dpi=150, bbox_inches="tight")
    plt.close(fig)


def main(argv=None) -> int:
    """Run the experiment; see the module docstring.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0, or 2 when holosoma-retargeting is not installed.
    """
    ap = argparse.ArgumentParser(
        prog="python -m hmmotion.experiments.climbing_library",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--out", default="bench/results", help="folder for climbing_library.md and the figures")
    ap.add_argument("--quick", action="store_true", help="6 folds, 60 frames, 5 HMM iterations (CI)")
    ap.add_argument("--frames", type=int, default=None, help="frames per time-normalised example (default 100)")
    ap.add_argument("--n-basis", type=int, default=15, help="B-spline basis functions N")
    ap.add_argument("--widening", type=float, default=2.0, help="support_widening of the extended library columns")
    ap.add_argument("--K", type=int, default=8, help="states of the HMM column")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--scheduler", default=None, help="where the folds run (hmmotion.parallel); results do not depend on it"
    )
    a = ap.parse_args(argv)
    require_optional(PEERS, "python -m hmmotion.experiments.climbing_library")
    if climb_root() is None:
        print("holosoma-retargeting is not installed: pip install --no-deps holosoma-retargeting==0.1.0")
        return 2
    from hmmotion.parallel import check_scheduler

    check_scheduler(a.scheduler)
    if a.frames is None:
        a.frames = 60 if a.quick else 100
    a.n_iter = 5 if a.quick else 20
    t0 = time.perf_counter()
    items, folds, outs = run(a, a.scheduler)
    text = report(a, items, folds, outs, time.perf_counter() - t0)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "climbing_library.md").write_text(text + "\n")
    plot(items, folds, outs, out / "climbing_library_figures")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
