"""Model selection over a large motion database on one machine and on a Dask cluster (issue 18).

The database: the seven verbs of seed 000 (TA-9, demonstrator A) and, up to ``--labels``, variants of LASA's
30 shapes in scenes (hmmotion.datasets.lasa_scene_demos: 7 real human demonstrations each), every variant under
its own seeded random rotation about the scene centre, scaling and time warp (the same for the label's 7 demos,
so each variant is a motion of its own). The grid: MotionRecognizer's full reference-point model selection, the
defaults (C1-C4 by seed 000 eq. 9, {6, 10, 14, 18} states by leave-one-out), one grid cell per label.

It runs the grid serially, on 2 local processes and on a 2-worker Dask LocalCluster made by the library's
``hmmotion.parallel.local_cluster`` (one thread each, BLAS one thread, DASK_WORKER_CONFIG: no malloc trimming
forced on the workers, no worker profiler); ``dask-defaults`` adds, as a second, labelled row, a LocalCluster with
distributed's default worker settings (the naive recipe). It reports the wall times, the speed-up, each cell's
time and, from those, the projected time on N machines (longest-processing-time-first list scheduling of the
measured cell times onto N x cores workers), plus the sha256 of every label's model file and CV scores on every
executor: they must be the same bytes.

    python bench/bench_grid.py --labels 510                       # the full database (>= 500 labels)
    python bench/bench_grid.py --labels 12 --out /tmp/grid.md      # a small check that it runs end to end

Timing is only meaningful on an otherwise idle machine; the hashes are meaningful anywhere.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import logging
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import hmmotion  # noqa: E402
from hmmotion import Demonstration, LandmarkScene, MotionRecognizer  # noqa: E402
from hmmotion.datasets import lasa_scenes, verbs  # noqa: E402
from hmmotion.parallel import DaskExecutor, ProcessExecutor, SerialExecutor, local_cluster  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from _common import cpu_name, write_markdown  # noqa: E402

N_VERBS = len(verbs.VERBS)


def _variant(demos, rng, label: str):
    """The demos under one rotation about the scene centre, one scaling and one time warp u -> u**gamma."""
    th = rng.uniform(0.0, 2.0 * np.pi)
    scale = rng.uniform(0.7, 1.3)
    gamma = rng.uniform(0.75, 1.35)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    out = []
    for d in demos:
        c = d.scene.centre
        T = d.n_frames
        u = np.linspace(0.0, 1.0, T) ** gamma
        t = np.linspace(0.0, 1.0, T)
        warped = np.stack([np.interp(u, t, d.positions[:, j]) for j in range(2)], axis=1)
        path = (warped - c) @ R.T * scale + c
        objects = (d.scene.objects - c) @ R.T * scale + c
        objects[d.trajector] = path[0]
        out.append(
            Demonstration(
                path,
                LandmarkScene(objects, centre=c),
                d.trajector,
                dt=d.dt,
                label=label,
                landmark=d.landmark,
                meta={**d.meta, "rotation": th, "scale": scale, "time_warp": gamma},
            )
        )
    return out


def database(n_labels: int, seed: int):
    """(demos, labels): the seven verbs, then LASA variants up to n_labels labels (seeded, reproducible)."""
    if n_labels < N_VERBS:
        raise SystemExit(f"--labels: expected at least {N_VERBS} (the verbs), got {n_labels}")
    ta = verbs.training_set(9, random_state=seed)
    demos = [d for v in ta for d in ta[v]]
    shapes = sorted(lasa_scenes.SHAPE_KINDS)
    for k in range(n_labels - N_VERBS):
        shape = shapes[k % len(shapes)]
        rng = np.random.default_rng(np.random.SeedSequence([seed, k]))
        # at the verbs' frame period: MotionRecognizer learns every label at one dt
        base = lasa_scenes.lasa_scene_demos(shape, random_state=int(rng.integers(2**31)), dt=demos[0].dt)
        demos += _variant(base, rng, f"{shape}#{k // len(shapes)}")
    return demos, [d.label for d in demos]


def hashes(rec) -> dict:
    """Per label: sha256 of its model file text and of its scores (float.hex, exact); and of the whole file."""
    per = {}
    for label in rec.labels_:
        m = rec.models_[label]
        scores = {"type": {k: v.hex() for k, v in m.type_scores_.items()}}
        scores["cv"] = {str(k): v.hex() for k, v in m.cv_scores_.items()}
        per[label] = [
            hashlib.sha256(m.to_json().encode()).hexdigest(),
            hashlib.sha256(json.dumps(scores, sort_keys=True).encode()).hexdigest(),
        ]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "recognizer.json"
        rec.save(path)
        whole = hashlib.sha256(path.read_bytes()).hexdigest()
    return {"file": whole, "labels": per}


def lpt(times, workers: int) -> float:
    """Makespan of longest-processing-time-first list scheduling of `times` onto `workers` workers."""
    loads = [0.0] * max(1, workers)
    for t in sorted(times, reverse=True):
        i = int(np.argmin(loads))
        loads[i] += t
    return max(loads)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--labels", type=int, default=510, help="labels in the database (7 verbs + LASA variants)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2, help="local processes and Dask workers")
    ap.add_argument(
        "--executors",
        default="serial,processes,dask",
        help="comma-separated subset of serial, processes, dask, dask-defaults; serial first",
    )
    ap.add_argument("--cores", type=int, default=2, help="cores per machine of the projection")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "grid.md"))
    args = ap.parse_args(argv)
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:
        pass
    names = [e.strip() for e in args.executors.split(",") if e.strip()]
    if not names or names[0] != "serial":
        raise SystemExit("--executors: expected a list starting with serial (the reference)")

    load_before = os.getloadavg()[0]
    t0 = time.perf_counter()
    demos, labels = database(args.labels, args.seed)
    t_data = time.perf_counter() - t0
    print(f"database: {len(set(labels))} labels, {len(demos)} demonstrations ({t_data:.1f} s)", flush=True)

    runs = {}
    for name in names:
        cluster = None
        if name == "serial":
            ex = SerialExecutor()
        elif name == "processes":
            ex = ProcessExecutor(args.workers)
            ex._ensure().submit(int, 0).result()  # not timed: the pool starts on first use
        elif name in ("dask", "dask-defaults"):
            from distributed import Client, LocalCluster

            if name == "dask":
                cluster = local_cluster(args.workers)
            else:  # distributed's own worker defaults: MALLOC_TRIM_THRESHOLD_=65536, the profiler on
                saved = os.environ.get("MALLOC_TRIM_THRESHOLD_")
                cluster = LocalCluster(
                    n_workers=args.workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
                if saved is None:  # the nanny wrote it into this process's environment: keep later pools clean
                    os.environ.pop("MALLOC_TRIM_THRESHOLD_", None)
            client = Client(cluster)
            client.run(lambda: __import__("hmmotion") and None)  # not timed: import on every worker
            ex = DaskExecutor(client)
        else:
            raise SystemExit(f"--executors: unknown {name!r}")
        try:
            t0 = time.perf_counter()
            rec = MotionRecognizer(scheduler=ex, verbose=True).fit(demos, labels)
            wall = time.perf_counter() - t0
        finally:
            ex.close()
            if cluster is not None:
                client.close()
                cluster.close()
        runs[name] = {"wall": wall, "cell_times": list(ex.cell_times), "hashes": hashes(rec)}
        print(f"{name}: {wall:.1f} s, model file sha256 {runs[name]['hashes']['file']}", flush=True)

    ref = runs["serial"]
    cell = np.array(ref["cell_times"], dtype=float)
    n_lab = len(cell)
    same = {n: runs[n]["hashes"] == ref["hashes"] for n in runs}
    # the full database from these cell times: the verbs' cells as measured, LASA variants at their mean
    order = sorted(set(labels))
    is_verb = np.array([lab in verbs.VERBS for lab in order])
    verb_t, lasa_t = cell[is_verb], cell[~is_verb]
    full_n = max(args.labels, 510)
    full = np.concatenate([verb_t, np.full(full_n - len(verb_t), lasa_t.mean() if len(lasa_t) else cell.mean())])

    rows = []
    for n in names:
        r = runs[n]
        label = {
            "serial": "serial",
            "processes": f"processes ({args.workers} workers)",
            "dask": f"dask, local_cluster ({args.workers} workers)",
            "dask-defaults": f"dask, distributed's default worker settings ({args.workers} workers, naive)",
        }[n]
        rows.append(
            [
                label,
                f"{r['wall']:.1f}",
                f"{ref['wall'] / r['wall']:.2f}x",
                f"{sum(t for t in r['cell_times'] if t is not None):.1f}",
                r["hashes"]["file"][:16],
                "yes" if same[n] else "NO",
            ]
        )
    proj = []
    for machines in (1, 2, 4, 8, 16, 32, 64):
        w = machines * args.cores
        proj.append([machines, w, f"{lpt(cell, w):.1f}", f"{lpt(full, w) / 60:.1f}", f"{cell.sum() / w:.1f}"])
    from _common import write_table

    lasa_mean = lasa_t.mean() if len(lasa_t) else float("nan")
    footer = "\n".join(
        [
            f"Per-cell time (one label's full model selection, serial, s): mean {cell.mean():.2f}, median "
            f"{np.median(cell):.2f}, max {cell.max():.2f}, sum {cell.sum():.1f} over {n_lab} cells "
            f"(verbs {verb_t.mean():.2f} s each, LASA variants {lasa_mean:.2f} s).",
            "",
            f"Projected time on N machines of {args.cores} cores (one worker per core): longest-first list "
            f"scheduling of the measured cell times (this database), and of the {full_n}-label database "
            f"extrapolated from them (verbs as measured, every LASA variant at the mean); the lower bound "
            f"sum/workers beside it. Cells are whole labels, so the makespan cannot fall below the longest cell "
            f"({cell.max():.1f} s).",
            "",
            write_table(["machines", "workers", "this grid (s)", f"{full_n} labels (min)", "sum / workers (s)"], proj),
            "",
            f"Estimated full run ({full_n} labels): serial {full.sum() / 60:.1f} min, 2 workers "
            f"{lpt(full, 2) / 60:.1f} min (ideal), so `bench_grid.py --labels {full_n}` (serial + processes + Dask) "
            f"takes about {(full.sum() + 2 * lpt(full, 2)) / 60:.0f} min at these per-cell times (measured at the "
            f"load below: less on an idle machine).",
            "",
            f"Identical results: sha256 of each label's model file text and of its scores (float.hex) on every "
            f"executor: {'all the same bytes' if all(same.values()) else 'DIFFERENT: ' + str(same)}.",
            "",
            f"Load average (1 min) at the start {load_before:.1f}, at the end {os.getloadavg()[0]:.1f}: the "
            f"times and the speed-up are valid only when it is below about 0.5 at the start.",
            "",
            f"Machine: {cpu_name()}, {os.cpu_count()} logical CPUs, Python {platform.python_version()}, "
            f"hmmotion {hmmotion.__version__}. Command: `python bench/bench_grid.py "
            f"{' '.join(argv if argv is not None else sys.argv[1:])}`.",
        ]
    )
    text = write_markdown(
        Path(args.out),
        f"Model-selection grid: {n_lab} labels, serial vs {args.workers} local workers",
        f"{n_lab} labels ({int(is_verb.sum())} seed-000 verbs x 9 demos, {n_lab - int(is_verb.sum())} LASA shape "
        f"variants x 7 demos: random rotation, scale 0.7-1.3, time warp u^0.75-1.35), MotionRecognizer defaults "
        f"(C1-C4, {{6, 10, 14, 18}} states by leave-one-out), one cell per label. Database built in {t_data:.1f} s.",
        [
            "executor",
            "wall (s)",
            "speed-up",
            "sum of cell times in the workers (s)",
            "model file sha256",
            "same bytes as serial",
        ],
        rows,
        footer,
    )
    Path(args.out).with_suffix(".json").write_text(
        json.dumps({"labels": args.labels, "seed": args.seed, "runs": runs, "same": same}, indent=1)
    )
    print(text)
    return 0 if all(same.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
