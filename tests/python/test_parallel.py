"""Model-selection grids on other executors (issue 18): serial, local processes and a Dask LocalCluster give the
same bytes as the default path; a killed worker, an unreachable scheduler, a failed cell and a resumed checkpoint."""

import hashlib
import json
import os
import signal
import socket
import threading
import time

import numpy as np
import pytest

from hmmotion import HMMClassifier, InvalidArgumentError, MotionRecognizer, ReferencePointHMM, parallel
from hmmotion.datasets import verbs
from hmmotion.parallel import Cell, DaskExecutor, GridCellError, SchedulerUnreachableError, run_grid

distributed = pytest.importorskip("distributed")

# small but complete: three verbs (C1, C2, C3), every frame type, two state counts x leave-one-out folds
FAST = dict(n_states=(4, 6), n_iter=8, tol=1e-3)


@pytest.fixture(scope="module")
def demos():
    ta = verbs.training_set(4, random_state=3, verbs=("jump-over", "move-closer", "raise"))
    return [d for v in ta for d in ta[v]]


def recognizer_hash(rec) -> str:
    """sha256 over every label's model file text (parameters, frame type, scores, means, ...) and its CV scores,
    in label order: the same bytes or not."""
    h = hashlib.sha256()
    for label in rec.labels_:
        m = rec.models_[label]
        h.update(label.encode())
        h.update(m.to_json().encode())
        h.update(json.dumps({str(k): v.hex() for k, v in m.cv_scores_.items()}).encode())
        h.update(b"".join(np.asarray(w, dtype=np.float64).tobytes() for w in m.reference_weights_))
    return h.hexdigest()


@pytest.fixture(scope="module")
def default_hash(demos):
    """The default path (scheduler=None): the code as it was before issue 18."""
    return recognizer_hash(MotionRecognizer(**FAST).fit(demos))


@pytest.fixture(scope="module")
def cluster():
    """The library's LocalCluster recipe (parallel.local_cluster): 2 one-thread worker processes on loopback."""
    from distributed import Client

    c = parallel.local_cluster(2)
    client = Client(c, timeout=30, set_as_default=False)
    yield c, client
    client.close()
    c.close()


def test_serial_scheduler_gives_the_default_bytes(demos, default_hash):
    assert recognizer_hash(MotionRecognizer(**FAST, scheduler="serial").fit(demos)) == default_hash
    # one ReferencePointHMM: its own grid (frame types, then state counts x folds) as cells
    one = [d for d in demos if d.label == "jump-over"]
    a = ReferencePointHMM(**FAST).fit(one)
    b = ReferencePointHMM(**FAST, scheduler="serial").fit(one)
    assert a.to_json() == b.to_json() and a.cv_scores_ == b.cv_scores_ and a.type_scores_ == b.type_scores_


def test_process_executor_equals_serial(demos, default_hash):
    assert recognizer_hash(MotionRecognizer(**FAST, scheduler="processes:2").fit(demos)) == default_hash


def test_local_cluster_equals_serial(demos, default_hash, cluster):
    c, client = cluster
    assert recognizer_hash(MotionRecognizer(**FAST, scheduler=client).fit(demos)) == default_hash
    one = [d for d in demos if d.label == "move-closer"]
    a = ReferencePointHMM(**FAST).fit(one)
    b = ReferencePointHMM(**FAST, scheduler=c.scheduler_address).fit(one)  # an address: its own client
    assert a.to_json() == b.to_json() and a.cv_scores_ == b.cv_scores_


def test_classifier_grid_is_the_same_on_every_executor(cluster):
    _, client = cluster
    rng = np.random.default_rng(1)
    X = [np.cumsum(rng.normal(loc=s, size=(30, 2)), axis=0) for s in (-1, -1, 0, 0, 1, 1)]
    y = ["a", "a", "b", "b", "c", "c"]

    def texts(**kw):
        clf = HMMClassifier(n_states=3, n_iter=5, **kw).fit(X, y)
        return [clf.models_[c].to_json() for c in clf.classes_]

    assert texts(scheduler="serial") == texts(n_jobs=2)  # each label on its own, as n_jobs > 1 does today
    assert texts(scheduler="serial") == texts()  # and here also the default's one compiled call for all labels
    assert texts(scheduler=client) == texts(scheduler="serial")
    # a Generator: drawn once, every label seeded from its name, so the placement does not matter
    kw = dict(init="random", random_state=None)
    r1 = texts(scheduler="serial", **{**kw, "random_state": np.random.default_rng(5)})
    r2 = texts(scheduler=client, **{**kw, "random_state": np.random.default_rng(5)})
    assert r1 == r2


def test_killed_worker_is_survived_with_the_same_hash(demos, default_hash, cluster):
    _, client = cluster
    out = {}

    def fit():
        try:
            out["hash"] = recognizer_hash(MotionRecognizer(**FAST, scheduler=client).fit(demos))
        except BaseException as e:  # noqa: BLE001 - reported below
            out["error"] = e

    t = threading.Thread(target=fit)
    t.start()
    victim = None
    deadline = time.monotonic() + 20
    while victim is None and time.monotonic() < deadline and t.is_alive():
        busy = [w for w, tasks in client.processing().items() if tasks]
        if busy:
            victim = busy[0]
        else:
            time.sleep(0.01)
    assert victim is not None, "no worker was ever busy"
    pid = client.run(os.getpid, workers=[victim])[victim]
    os.kill(pid, signal.SIGKILL)
    t.join(60)
    assert not t.is_alive()
    assert "error" not in out, out.get("error")
    assert out["hash"] == default_hash
    client.wait_for_workers(2, timeout=30)  # the nanny restarts it, for the other tests


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_is_a_clear_error_within_the_timeout(demos):
    address = f"tcp://127.0.0.1:{_free_port()}"
    t0 = time.monotonic()
    with pytest.raises(SchedulerUnreachableError, match="no Dask scheduler answered within 2 s") as e:
        MotionRecognizer(**FAST, scheduler=DaskExecutor(address, timeout=2)).fit(demos)
    assert address in str(e.value)
    assert time.monotonic() - t0 < 15
    with pytest.raises(InvalidArgumentError, match="scheduler: expected"):
        MotionRecognizer(**FAST, scheduler="nowhere").fit(demos)
    with pytest.raises(InvalidArgumentError, match="checkpoint: needs a scheduler"):
        MotionRecognizer(**FAST, checkpoint="x").fit(demos)


# ---- cells: failures and checkpoints (module-level functions: they travel to other processes) -----------------
def _square_or_fail(x, flag_dir, log_dir):
    if flag_dir is not None and os.path.exists(os.path.join(flag_dir, f"fail-{x}")):
        raise ValueError(f"cell input {x} is bad")
    if log_dir is not None:
        with open(os.path.join(log_dir, f"ran-{x}-{time.monotonic_ns()}"), "w"):
            pass
    return np.full(3, float(x * x))


def _cells(flag_dir, log_dir, n=6):
    flag_dir, log_dir = (None if d is None else str(d) for d in (flag_dir, log_dir))
    return [Cell(("x", x), _square_or_fail, (x, flag_dir, log_dir)) for x in range(n)]


@pytest.mark.parametrize("where", ["serial", "dask"])
def test_failed_cell_names_its_coordinates(tmp_path, where, cluster):
    (tmp_path / "fail-4").touch()
    scheduler = cluster[1] if where == "dask" else where
    with pytest.raises(GridCellError, match=r"grid cell \('x', 4\) failed: ValueError: cell input 4 is bad") as e:
        run_grid(_cells(tmp_path, None), scheduler)
    assert e.value.coords == ("x", 4)


def test_checkpoint_resumes_without_recomputing(tmp_path, demos, default_hash):
    ck, flags, log = tmp_path / "ck", tmp_path / "flags", tmp_path / "log"
    flags.mkdir()
    log.mkdir()
    (flags / "fail-3").touch()  # an interruption at cell 3
    with pytest.raises(GridCellError):
        run_grid(_cells(flags, log), "serial", checkpoint=ck)
    assert len(list(ck.glob("cell-*.json"))) == 3
    (flags / "fail-3").unlink()
    ex = parallel.SerialExecutor()
    got = ex.map(_cells(flags, log), checkpoint=ck)
    assert [g[0] for g in got] == [x * x for x in range(6)]
    ran = sorted(int(p.name.split("-")[1]) for p in log.iterdir())
    assert ran == [0, 1, 2, 3, 4, 5]  # 0-2 once (first run), 3-5 once (the resume)
    assert ex.cell_times[:3] == [None] * 3 and all(t is not None for t in ex.cell_times[3:])
    # a learner: the rerun loads every label and gives the same bytes
    r1 = MotionRecognizer(**FAST, scheduler="serial", checkpoint=tmp_path / "rec").fit(demos)
    n_files = len(list((tmp_path / "rec").iterdir()))
    r2 = MotionRecognizer(**FAST, scheduler="serial", checkpoint=tmp_path / "rec").fit(demos)
    assert len(list((tmp_path / "rec").iterdir())) == n_files == 3
    assert recognizer_hash(r1) == recognizer_hash(r2) == default_hash


def test_derived_seeds_depend_on_coordinates_only():
    a = parallel.derived_seed(7, ("label", "'a'"))
    assert a == parallel.derived_seed(7, ("label", "'a'"))
    assert a != parallel.derived_seed(7, ("label", "'b'")) and a != parallel.derived_seed(8, ("label", "'a'"))
    assert parallel.draw_entropy(3) == 3 and parallel.draw_entropy(None) is None


def test_cli_learn_scheduler_writes_the_default_file(tmp_path, demos, capsys):
    from hmmotion import cli
    from hmmotion.scenes import save_demonstrations

    save_demonstrations(tmp_path / "train.json", demos)
    base = ["learn", str(tmp_path / "train.json"), "--states", "4", "6"]
    assert cli.main(base + ["--out", str(tmp_path / "a.json")]) == 0
    more = ["--scheduler", "serial", "--checkpoint", str(tmp_path / "ck")]
    assert cli.main(base + ["--out", str(tmp_path / "b.json")] + more) == 0
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    assert len(list((tmp_path / "ck").glob("cell-*.json"))) == 3
    capsys.readouterr()
    assert cli.main(base + ["--out", str(tmp_path / "c.json"), "--scheduler", "nowhere"]) == 2
    assert "learn: error: scheduler: expected" in capsys.readouterr().err


def test_checkpoint_files_are_json_and_round_trip_exactly(tmp_path):
    """Checkpoints hold plain data as JSON (never pickle) and give back the same types and bytes."""
    result = {
        "json": '{"a": 1}',
        "weights": [np.array([0.1, 1 / 3, 1e-300]), np.arange(6, dtype=np.int32).reshape(2, 3)],
        "pair": (1, np.float64(2.5), None),
        "converged": True,
        "ll": -1234.5678901234567,
    }
    ck = parallel._Checkpoint(tmp_path)
    ck.put("k", result)
    (f,) = list(tmp_path.iterdir())
    doc = json.loads(f.read_text())
    assert doc["format"] == "hmmotion-grid-cell"
    ok, back = ck.get("k")
    assert ok
    assert back["json"] == result["json"] and back["ll"] == result["ll"] and back["converged"] is True
    for a, b in zip(back["weights"], result["weights"]):
        assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    assert isinstance(back["pair"], tuple) and type(back["pair"][1]) is np.float64 and back["pair"][1] == 2.5
    # not plain data: not written (recomputed on a rerun), never pickled
    ck.put("obj", {"x": object()})
    assert ck.get("obj") == (False, None)


def _worker_settings():
    import dask

    return os.environ.get("MALLOC_TRIM_THRESHOLD_"), dask.config.get("distributed.worker.profile.enabled")


def test_local_cluster_workers_run_without_forced_trim_or_profiler(cluster):
    """distributed's defaults (MALLOC_TRIM_THRESHOLD_=65536, the 10 ms profiler) cost a fifth of a CPU-bound
    cell's time; local_cluster's workers have neither, and this process's environment is left as it was."""
    _, client = cluster
    assert set(client.run(_worker_settings).values()) == {(None, False)}
    assert "MALLOC_TRIM_THRESHOLD_" not in os.environ
    with pytest.raises(InvalidArgumentError, match="n_workers: expected an int >= 1"):
        parallel.local_cluster(0)
    with pytest.raises(InvalidArgumentError, match="dask-local:N"):
        parallel.get_executor("dask-local:0")


def test_dask_local_scheduler_equals_serial_and_closes_its_cluster(demos, default_hash):
    ex = parallel.get_executor("dask-local:2")
    parallel.check_scheduler("dask-local")  # starts nothing
    try:
        assert recognizer_hash(MotionRecognizer(**FAST, scheduler=ex).fit(demos)) == default_hash
        assert ex._cluster is not None
    finally:
        ex.close()
    assert ex._cluster is None and ex._client is None
    # by name: run_grid starts the cluster and closes it
    a, b = run_grid(_cells(None, None, n=4), "dask-local:2"), run_grid(_cells(None, None, n=4), "serial")
    assert len(a) == len(b) == 4 and all(np.array_equal(x, y) for x, y in zip(a, b))


def test_a_failing_cell_runs_once_on_dask(tmp_path, cluster):
    """Cell functions are deterministic: a raised error is reported at once, not retried (lost workers are
    re-run by the scheduler whatever retries is)."""
    counter = tmp_path / "attempts"
    with pytest.raises(GridCellError):
        run_grid([Cell(("y", 0), _count_and_fail, (str(counter),))], cluster[1])
    assert counter.read_text() == "x"


def _count_and_fail(path):
    with open(path, "a") as f:
        f.write("x")
    raise RuntimeError("always fails")


def test_workers_started_by_dask_commands_with_the_config_file(tmp_path, demos, default_hash):
    """A scheduler and workers started by `dask scheduler` / `dask worker` (as on a multi-node cluster), the
    workers with parallel.dask_worker_config_yaml() in DASK_CONFIG: the settings reach them and the grid gives
    the default path's bytes."""
    import subprocess
    import sys

    (tmp_path / "hmmotion-workers.yaml").write_text(parallel.dask_worker_config_yaml())
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    # the workers import this module's helpers by name, as a cluster's workers import installed code
    here = os.path.dirname(os.path.abspath(__file__))
    path = os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH")) if p)
    env = {**os.environ, "DASK_CONFIG": str(tmp_path), "PYTHONPATH": path}
    common = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            **common,
        )
    ]
    try:
        procs.append(
            subprocess.Popen(
                [
                    sys.executable,
                    "-m",
                    "dask",
                    "worker",
                    address,
                    "--nworkers",
                    "2",
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--host",
                    "127.0.0.1",
                ],
                **common,
            )
        )
        from distributed import Client

        deadline = time.monotonic() + 60
        client = None
        while client is None:
            try:
                client = Client(address, timeout=5, set_as_default=False)
            except (OSError, TimeoutError):
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        try:
            client.wait_for_workers(2, timeout=60)
            assert set(client.run(_worker_settings).values()) == {(None, False)}
            assert recognizer_hash(MotionRecognizer(**FAST, scheduler=address).fit(demos)) == default_hash
        finally:
            client.close()
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                p.kill()


def test_grid_search_cv_on_every_backend_gives_the_same_results():
    """scikit-learn's GridSearchCV over GaussianHMM, routed by parallel.joblib_backend to serial, loky processes
    and a Dask local cluster: the same cv_results_ scores and best_params_."""
    sklearn = pytest.importorskip("sklearn")
    from sklearn.model_selection import GridSearchCV

    from hmmotion import GaussianHMM

    assert sklearn
    rng = np.random.default_rng(0)
    # a list of sequences: the CV splitters index sequences (test_estimators.py)
    X = [np.cumsum(rng.normal(loc=m, size=(40, 2)), axis=0) for m in (-1, -1, -1, 1, 1, 1, -1, 1, -1)]
    y = ["down" if x[-1, 0] < x[0, 0] else "up" for x in X]
    out = {}
    for s in ("serial", "processes:2", "dask-local:2"):
        with parallel.joblib_backend(s):
            g = GridSearchCV(GaussianHMM(n_iter=5), {"n_states": [2, 3, 4]}, cv=3).fit(X)
            c = GridSearchCV(HMMClassifier(n_iter=5), {"n_states": [1, 2]}, cv=3).fit(X, y)
        out[s] = (
            g.best_params_,
            g.cv_results_["mean_test_score"].tobytes(),
            c.cv_results_["mean_test_score"].tobytes(),
        )
    assert out["serial"] == out["processes:2"] == out["dask-local:2"]


def test_movement_library_experiment_folds_are_the_same_on_processes():
    """experiments.movement_library's shape x fold cells: serial and 2 processes give the same errors, bit for
    bit (the experiment's --scheduler)."""
    import argparse

    pytest.importorskip("movement_primitives")
    pytest.importorskip("gmr")
    from hmmotion.experiments import movement_library as ml

    cfg = {**ml._config(True), "shapes": ml.QUICK_SHAPES[:1], "folds": (0, 3)}
    args = argparse.Namespace(n_basis=20, widening=2.0, K=10, seed=0)
    a = ml.run(cfg, args, "serial")
    b = ml.run(cfg, args, "processes:2")
    assert a[1] == b[1] and a[2] == b[2] and a[3] == b[3]
    assert len(a[1]["library-w"][cfg["shapes"][0]]) == 2
