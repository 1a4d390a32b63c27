"""Key points and common key points on real demonstrations (seed 002 sec. 4.4).

For each LASA shape (7 real handwriting demonstrations): the key points of every demonstration (start, end,
velocity minima, direction changes; the rule and thresholds in docs/notes/movement.md), one HMM trained on the
key-point sequences [x, y, normalised time] (each demonstration time-normalised to --frames frames, the
direction-change threshold --angle) by Baum-Welch for multiple observations (hmmotion.KeyPointHMM), the
Viterbi path of each sequence, the common key points (states visited by every demonstration, min_fraction = 1, the
literal reading, and by almost every one, --min-fraction) and the reproduction through the common key points
(monotone cubic Hermite). The table gives the key points per demonstration, the states, the common states and the
reproduction's distance to the demonstrations (seed 000 eq. 14's D, mean over the 7, mm).

    python -m hmmotion.experiments.key_points --out bench/results [--quick] [--shapes Angle,Sine]

writes OUT/key_points.md and OUT/key_points_figures/lasa_key_points.png.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from hmmotion import time_normalize
from hmmotion.experiments._report import module_argv, provenance, table
from hmmotion.metrics import generation_error
from hmmotion.movement import KeyPointHMM

DEFAULT_SHAPES = ("Angle", "CShape", "GShape", "Sine", "Worm", "WShape")
QUICK_SHAPES = ("Angle", "Sine")
KIND_STYLE = {4: ("v", "velocity minimum"), 8: ("s", "direction change")}


def fit_shape(demos, dt, min_fraction, angle_deg):
    """KeyPointHMM with every demonstration must visit (literal) and with almost every (min_fraction)."""
    every = KeyPointHMM(angle_deg=angle_deg).fit(demos, dt=dt)
    almost = KeyPointHMM(min_fraction=min_fraction, angle_deg=angle_deg).fit(demos, dt=dt)
    return every, almost


def reproduction_error(model, demos):
    if len(model.common_times_) < 2:
        return float("nan")
    r = model.reproduce(demos[0].shape[0])
    return float(np.mean([generation_error(d, r) for d in demos]))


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
        prog="python -m hmmotion.experiments.key_points",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--out", default="bench/results", help="folder for key_points.md and the figure")
    ap.add_argument("--quick", action="store_true", help="2 shapes (CI)")
    ap.add_argument("--shapes", default=None, help="comma-separated LASA shape names")
    ap.add_argument("--min-fraction", type=float, default=0.7, help="'almost every' demonstration")
    ap.add_argument("--frames", type=int, default=100, help="each demonstration time-normalised to this many frames")
    ap.add_argument("--angle", type=float, default=30.0, help="direction-change threshold of the detector (deg)")
    a = ap.parse_args(argv)
    from hmmotion.datasets import load_lasa

    names = list(a.shapes.split(",") if a.shapes else (QUICK_SHAPES if a.quick else DEFAULT_SHAPES))
    data = load_lasa(names)
    t0 = time.perf_counter()
    rows, fitted = [], {}
    for name in names:
        s = data[name]
        full = [np.asarray(p, dtype=float) for p in s.pos]
        demos = time_normalize(full, a.frames)
        dt = s.dt * (full[0].shape[0] - 1) / (a.frames - 1)
        every, almost = fit_shape(demos, dt, a.min_fraction, a.angle)
        fitted[name] = (demos, every, almost)
        counts = [len(k) for k in every.key_points_]
        rows.append(
            [
                name,
                f"{np.mean(counts):.1f} ({min(counts)}-{max(counts)})",
                str(every.means_.shape[0]),
                str(len(every.common_states_)),
                f"{reproduction_error(every, demos):.2f}",
                str(len(almost.common_states_)),
                f"{reproduction_error(almost, demos):.2f}",
            ]
        )
    elapsed = time.perf_counter() - t0
    text = "\n\n".join(
        [
            "# Key points and common key points on LASA (seed 002 sec. 4.4)",
            provenance(module_argv("hmmotion.experiments.key_points")),
            f"{len(names)} shapes x 7 demonstrations, each time-normalised to {a.frames} frames; detector: "
            f"velocity_fraction 0.2, direction change above {a.angle:g} deg (the detector's default is 45; LASA's "
            "smooth curves turn slowly), window 5, min_separation 5 samples; HMM: left-to-right with skips of 2, "
            "K = the longest key-point sequence (capped so that the shortest can traverse); "
            f"'every': min_fraction = 1 (literal), 'almost every': min_fraction = {a.min_fraction}; D: seed 000 "
            f"eq. 14 of the reproduction through the common key points to each demonstration, mean over the 7 (mm); "
            f"{elapsed:.1f} s.",
            table(
                [
                    "shape",
                    "key points per demo",
                    "states K",
                    "common (every)",
                    "D (every)",
                    f"common (>= {a.min_fraction:g})",
                    f"D (>= {a.min_fraction:g})",
                ],
                rows,
            ),
        ]
    )
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "key_points.md").write_text(text + "\n")
    plot(fitted, out / "key_points_figures")
    print(text)
    return 0


def plot(fitted, folder: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    names = list(fitted)
    cols = min(3, len(names))
    rows = (len(names) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.6 * cols, 4.6 * rows), squeeze=False)
    for ax, name in zip(axes.ravel(), names):
        demos, every, almost = fitted[name]
        for j, (d, idx) in enumerate(zip(demos, every.key_points_)):
            ax.plot(d[:, 0], d[:, 1], color="0.7", lw=1, label="demonstrations" if j == 0 else None)
            ax.plot(d[idx, 0], d[idx, 1], ".", color="tab:blue", ms=5, label="key points" if j == 0 else None)
        for m, (c, mk, lab) in (
            (every, ("tab:red", "*", "common (every demo)")),
            (almost, ("tab:green", "o", "common (almost every)")),
        ):
            if len(m.common_times_):
                ax.plot(
                    m.common_points_[:, 0],
                    m.common_points_[:, 1],
                    mk,
                    color=c,
                    ms=11 if mk == "*" else 6,
                    mfc="none" if mk == "o" else c,
                    label=lab,
                )
        if len(every.common_times_) >= 2:
            r = every.reproduce(200)
            ax.plot(r[:, 0], r[:, 1], color="tab:red", lw=1.5, label="through common key points")
        ax.set_title(f"LASA {name}: {len(every.common_states_)} common of {every.means_.shape[0]} states")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_aspect("equal", adjustable="datalim")
    for ax in axes.ravel()[len(names) :]:
        ax.set_visible(False)
    h, lab = axes.ravel()[0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=len(lab), fontsize=8, bbox_to_anchor=(0.5, 0.0))
    fig.suptitle("Key points and common key points (seed 002 sec. 4.4) on LASA")
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    fig.savefig(folder / "lasa_key_points.png", dpi=150)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
