"""Where a model-selection grid runs: serially (the default), on local processes, or on a Dask cluster.

A grid is a list of :class:`Cell` objects, each a pure function of its arguments: the coordinates name the cell
(e.g. ``("label", "place-on")`` or ``("n_states", 10, "fold", 3)``), the arguments carry everything it needs by
value (demonstrations, candidate features, parameters; no shared disk), and the result is plain data (numbers,
numpy arrays, model JSON text). Randomness inside a cell is seeded from its coordinates (:func:`derived_seed`),
never from a shared stream, and results are combined in grid order, so the executor cannot change a result: the
serial, process and Dask runs give the same bytes (tests/python/test_parallel.py pins it).

Choose the executor with ``scheduler=`` on the learners (``ReferencePointHMM``, ``MotionRecognizer``,
``HMMClassifier``) and the experiments, or ``--scheduler`` on ``hmmotion learn`` and the experiment commands:

* ``None``: the learner's own code path, unchanged (threads with ``n_jobs``);
* ``"serial"``: the grid's cells one after another in this process;
* ``"processes"`` or ``"processes:N"``: a local ``concurrent.futures.ProcessPoolExecutor`` (N workers, default
  the CPU count), started with "spawn";
* a Dask scheduler address (``"tcp://host:8786"``, ``"host:8786"``) or a ``distributed.Client``: every cell is a
  Dask task; a worker lost mid-grid has its cells re-run by Dask, with the same result;
* ``"dask-local"`` or ``"dask-local:N"``: a Dask ``LocalCluster`` of N one-thread worker processes on loopback,
  started by :func:`local_cluster` (the worker settings below) and closed with the grid;
* an :class:`Executor` (e.g. ``DaskExecutor(client, retries=3)``).

Every executor limits BLAS to one thread per worker while a cell runs (threadpoolctl), shows progress (tqdm) as
cells finish, raises :class:`GridCellError` naming the coordinates of a failed cell, and, with ``checkpoint=``
(a directory), keeps every finished cell's result there so that an interrupted grid resumes where it stopped.
docs/notes/distributed.md describes running on a multi-node cluster.

Dask workers for CPU-bound grids: distributed's defaults cost this library about a fifth of its speed. The nanny
starts each worker with ``MALLOC_TRIM_THRESHOLD_=65536`` (``distributed.nanny.pre-spawn-environ``), which also
fixes glibc's mmap threshold, so every large temporary is mapped and unmapped again (measured: 4x the page faults
and 1.2x the CPU time per cell), and the worker profiler samples the running task every 10 ms.
:data:`DASK_WORKER_CONFIG` turns both off; :func:`local_cluster` applies it, and docs/notes/distributed.md shows
the same settings for workers started with ``dask worker`` or dask-jobqueue.
"""

from __future__ import annotations

import abc
import contextlib
import copy
import hashlib
import json
import os
import pickle
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, List, Optional, Sequence

import numpy as np

from hmmotion._core import InvalidArgumentError

__all__ = [
    "Cell",
    "DaskExecutor",
    "Executor",
    "GridCellError",
    "ProcessExecutor",
    "SchedulerUnreachableError",
    "SerialExecutor",
    "derived_seed",
    "draw_entropy",
    "dask_worker_config_yaml",
    "get_executor",
    "joblib_backend",
    "local_cluster",
    "run_grid",
]

#: seconds to wait for a Dask scheduler before SchedulerUnreachableError
CONNECT_TIMEOUT = 10.0
#: Dask configuration for workers that run CPU-bound cells: no malloc trimming forced on the workers (glibc's own
#: heuristics instead) and no statistical profiler (see the module docstring)
DASK_WORKER_CONFIG = {
    "distributed.nanny.pre-spawn-environ": {"MALLOC_TRIM_THRESHOLD_": None},
    "distributed.worker.profile.enabled": False,
}
#: checkpoint file format; a change makes old checkpoints be ignored (recomputed), never misread
CHECKPOINT_VERSION = 2


# ---- checkpoint codec: plain data as JSON, lossless (floats by repr), never pickle -------------------------------
def _encode(x):
    """A cell result as JSON-ready data: dicts with string keys, lists, tuples, str, bool, int, float, None,
    NumPy arrays and scalars (tagged with dtype and shape, so decoding gives back the same bytes). Anything else
    raises TypeError (the cell is then not checkpointed)."""
    if x is None or isinstance(x, (bool, str)):
        return x
    if isinstance(x, np.ndarray):
        if x.dtype.kind not in "biuf":
            raise TypeError(f"cannot checkpoint an array of dtype {x.dtype}")
        return {"__ndarray__": x.ravel().tolist(), "dtype": x.dtype.str, "shape": list(x.shape)}
    if isinstance(x, np.generic):
        if x.dtype.kind not in "biuf":
            raise TypeError(f"cannot checkpoint a NumPy scalar of dtype {x.dtype}")
        return {"__npscalar__": x.item(), "dtype": x.dtype.str}
    if isinstance(x, (int, float)):
        return x
    if isinstance(x, tuple):
        return {"__tuple__": [_encode(v) for v in x]}
    if isinstance(x, list):
        return [_encode(v) for v in x]
    if isinstance(x, dict):
        if not all(isinstance(k, str) for k in x):
            raise TypeError("cannot checkpoint a dict with non-string keys")
        if any(k.startswith("__") and k.endswith("__") for k in x):
            raise TypeError("cannot checkpoint a dict with a dunder key")
        return {k: _encode(v) for k, v in x.items()}
    raise TypeError(f"cannot checkpoint a {type(x).__name__}")


def _decode(x):
    if isinstance(x, list):
        return [_decode(v) for v in x]
    if isinstance(x, dict):
        if "__ndarray__" in x:
            return np.array(x["__ndarray__"], dtype=np.dtype(x["dtype"])).reshape(x["shape"])
        if "__npscalar__" in x:
            return np.dtype(x["dtype"]).type(x["__npscalar__"])
        if "__tuple__" in x:
            return tuple(_decode(v) for v in x["__tuple__"])
        return {k: _decode(v) for k, v in x.items()}
    return x


class GridCellError(RuntimeError):
    """A grid cell failed; ``coords`` names it, the cause is chained (``__cause__``) and quoted in the message."""

    def __init__(self, coords: tuple, message: str):
        super().__init__(f"grid cell {_coords_text(coords)} failed: {message}")
        self.coords = tuple(coords)
        self._message = message

    def __reduce__(self):
        return (type(self), (self.coords, self._message))


class SchedulerUnreachableError(ConnectionError):
    """No Dask scheduler answered at the given address within the timeout."""


@dataclass(frozen=True)
class Cell:
    """One cell of a grid: ``fn(*args)`` named by ``coords`` (a tuple of str/int)."""

    coords: tuple
    fn: Callable
    args: tuple = ()


def _coords_text(coords) -> str:
    return "(" + ", ".join(repr(c) for c in coords) + ")"


def draw_entropy(random_state) -> Optional[int]:
    """One draw from a Generator/RandomState (as the learners draw once per fit); None/int unchanged."""
    if isinstance(random_state, np.random.Generator):
        return int(random_state.integers(0, 2**63 - 1))
    if isinstance(random_state, np.random.RandomState):
        return int(random_state.randint(0, 2**31 - 1))
    return random_state


def derived_seed(entropy: int, coords: Sequence) -> int:
    """``SeedSequence([entropy, *sha256(repr(coords))])`` as a 63-bit int: the seed of one cell of a grid whose
    estimator was given a Generator (``entropy`` drawn from it once by :func:`draw_entropy`)."""
    digest = hashlib.sha256(repr(tuple(coords)).encode()).digest()
    words = [int.from_bytes(digest[i : i + 4], "little") for i in range(0, 32, 4)]
    ss = np.random.SeedSequence([int(entropy) & (2**64 - 1), *words])
    return int(ss.generate_state(2, np.uint32).view(np.uint64)[0] >> np.uint64(1))


# ---- running one cell -----------------------------------------------------------------------------------------
def _run_cell(fn: Callable, args: tuple):
    """Run one cell with BLAS on one thread (the worker's cores are the grid's, not numpy's); returns
    (result, wall seconds in the worker)."""
    t0 = time.perf_counter()
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl comes with the cluster and test extras
        return fn(*args), time.perf_counter() - t0
    with threadpool_limits(limits=1):
        value = fn(*args)
    return value, time.perf_counter() - t0


def _outcome(get: Callable, cell: Cell):
    """get() (a cell's result), or GridCellError naming the cell with the exception chained."""
    try:
        return get()
    except Exception as e:
        raise GridCellError(cell.coords, f"{type(e).__name__}: {e}") from e


def _limit_blas_env() -> None:
    """Process initializer: one BLAS/OpenMP thread, for libraries imported after it."""
    for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS"):
        os.environ[k] = "1"


# ---- checkpoints ----------------------------------------------------------------------------------------------
class _Checkpoint:
    """A directory of finished cells: one file per cell, named by a hash of (function, coordinates, arguments),
    written atomically; a file that cannot be read is recomputed. The files are JSON (`_encode`: NumPy arrays and
    scalars tagged with dtype and shape, floats written exactly), never pickle; a result that is not plain data
    is not checkpointed (its cell is recomputed on a rerun)."""

    def __init__(self, folder):
        self.folder = Path(folder)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise InvalidArgumentError(f"checkpoint: cannot create the folder {str(folder)!r} ({e})") from None

    @staticmethod
    def key(cell: Cell) -> str:
        try:
            blob = pickle.dumps((cell.fn.__module__, cell.fn.__qualname__, cell.coords, cell.args), protocol=4)
        except Exception:  # noqa: BLE001 - a user-defined frame type's lambda: cloudpickle (Dask's) can
            import cloudpickle

            blob = cloudpickle.dumps((cell.fn.__module__, cell.fn.__qualname__, cell.coords, cell.args), protocol=4)
        return hashlib.sha256(blob).hexdigest()[:32]

    def path(self, key: str) -> Path:
        return self.folder / f"cell-{key}.json"

    def get(self, key: str):
        p = self.path(key)
        if not p.exists():
            return False, None
        try:
            with open(p, encoding="utf-8") as f:
                doc = json.load(f)
            if doc.get("format") != "hmmotion-grid-cell" or doc.get("version") != CHECKPOINT_VERSION:
                return False, None
            return True, _decode(doc["result"])
        except Exception:  # noqa: BLE001 - a torn or foreign file: recompute the cell
            return False, None

    def put(self, key: str, result) -> None:
        try:
            text = json.dumps(
                {"format": "hmmotion-grid-cell", "version": CHECKPOINT_VERSION, "result": _encode(result)}
            )
        except (TypeError, ValueError):
            return  # not plain data: this cell is recomputed on a rerun
        fd, tmp = tempfile.mkstemp(dir=self.folder, prefix=".cell-", suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(tmp, self.path(key))
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise


def _bar(progress: bool, total: int, desc: str):
    from hmmotion._progress import bar

    return bar(progress, total, desc, "cell")


# ---- executors ------------------------------------------------------------------------------------------------
class Executor(abc.ABC):
    """Runs a grid's cells and returns their results in grid order (subclasses implement ``_submit_all``)."""

    name = "executor"
    #: after map(): each cell's wall time in its worker (s), None for a cell loaded from the checkpoint
    cell_times: List[Optional[float]] = []

    def map(self, cells: Sequence[Cell], desc: str = "grid", progress: bool = False, checkpoint=None) -> List[Any]:
        """The results of ``cells``, in their order.

        Parameters
        ----------
        cells : sequence of Cell
        desc : str
            The progress bar's label.
        progress : bool
            Show a tqdm bar that advances as cells finish.
        checkpoint : path-like, optional
            A directory: finished cells are loaded from it, new results written to it (atomically).

        Raises
        ------
        GridCellError
            Naming the coordinates of the first failed cell (in completion order), its exception chained.
        """
        cells = list(cells)
        results: List[Any] = [None] * len(cells)
        todo = list(range(len(cells)))
        ck = _Checkpoint(checkpoint) if checkpoint is not None else None
        keys: List[str] = []
        if ck is not None:
            keys = [ck.key(c) for c in cells]
            todo = []
            for i, k in enumerate(keys):
                found, value = ck.get(k)
                if found:
                    results[i] = value
                else:
                    todo.append(i)
        bar = _bar(progress, len(cells), desc)
        bar.update(len(cells) - len(todo))
        self.cell_times = [None] * len(cells)
        try:
            for i, (value, seconds) in self._run(cells, todo):
                results[i] = value
                self.cell_times[i] = seconds
                if ck is not None:
                    ck.put(keys[i], value)
                bar.update(1)
        finally:
            bar.close()
        return results

    @abc.abstractmethod
    def _run(self, cells: List[Cell], todo: List[int]):
        """Yield (index, (result, seconds)) for every index in todo, in any order."""

    def close(self) -> None:  # noqa: B027 - a no-op by default (the serial executor starts nothing)
        """Release what the executor started (its pool or its own Dask client)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class SerialExecutor(Executor):
    """Every cell in this process, in grid order."""

    name = "serial"

    def _run(self, cells, todo):
        for i in todo:
            yield i, _outcome(lambda c=cells[i]: _run_cell(c.fn, c.args), cells[i])


class ProcessExecutor(Executor):
    """A local ``concurrent.futures.ProcessPoolExecutor`` ("spawn" start, BLAS one thread per worker)."""

    name = "processes"

    def __init__(self, max_workers: Optional[int] = None):
        if max_workers is not None and (not isinstance(max_workers, (int, np.integer)) or max_workers < 1):
            raise InvalidArgumentError(f"scheduler: expected 'processes:N' with N >= 1, got {max_workers!r}")
        self.max_workers = int(max_workers) if max_workers is not None else (os.cpu_count() or 1)
        self._pool = None

    def _ensure(self):
        if self._pool is None:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(
                self.max_workers, mp_context=mp.get_context("spawn"), initializer=_limit_blas_env
            )
        return self._pool

    def _run(self, cells, todo):
        from concurrent.futures import FIRST_COMPLETED, wait

        pool = self._ensure()
        futures = {pool.submit(_run_cell, cells[i].fn, cells[i].args): i for i in todo}
        pending = set(futures)
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in sorted(done, key=lambda f: futures[f]):
                    yield futures[f], _outcome(f.result, cells[futures[f]])
        finally:
            for f in pending:
                f.cancel()

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


def dask_worker_config_yaml() -> str:
    """:data:`DASK_WORKER_CONFIG` as a Dask configuration file, for workers started by ``dask worker`` or
    dask-jobqueue: save it as ``~/.config/dask/hmmotion-workers.yaml`` on the worker machines, or in a folder that
    ``DASK_CONFIG`` names where the workers start (docs/notes/distributed.md)."""
    return (
        "# hmmotion grids: CPU-bound one-thread workers (hmmotion.parallel.DASK_WORKER_CONFIG)\n"
        "distributed:\n"
        "  nanny:\n"
        "    pre-spawn-environ:\n"
        "      MALLOC_TRIM_THRESHOLD_: null   # glibc's own heuristics, not a forced 64 kB trim\n"
        "  worker:\n"
        "    profile:\n"
        "      enabled: false               # no stack sampling of the running cell every 10 ms\n"
    )


def local_cluster(n_workers: Optional[int] = None, **kwargs):
    """A Dask ``LocalCluster`` for grids: ``n_workers`` worker processes (default the CPU count) of one thread
    each, on loopback (the scheduler's HTTP server on a free port), with :data:`DASK_WORKER_CONFIG`.

    Parameters
    ----------
    n_workers : int, optional
        Worker processes, >= 1.
    **kwargs
        Passed to ``distributed.LocalCluster`` (overriding the defaults above).

    Returns
    -------
    distributed.LocalCluster
        Close it (or use it as a context manager); ``distributed.Client(cluster)`` connects to it.

    Raises
    ------
    InvalidArgumentError
        For a bad ``n_workers``, or when dask's distributed is not installed.
    """
    if n_workers is None:
        n_workers = os.cpu_count() or 1
    if not isinstance(n_workers, (int, np.integer)) or isinstance(n_workers, bool) or n_workers < 1:
        raise InvalidArgumentError(f"n_workers: expected an int >= 1, got {n_workers!r}")
    try:
        import dask
        from distributed import LocalCluster
    except ImportError:
        raise InvalidArgumentError("local_cluster needs dask's distributed; pip install 'hmmotion[cluster]'") from None
    import logging

    options = dict(
        n_workers=int(n_workers),
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=":0",  # its HTTP server on a free port (None still tries 8787)
        silence_logs=logging.ERROR,
    )
    options.update(kwargs)
    # the nanny writes its pre-spawn environment into this process's os.environ ("poisoning the process running
    # the Nanny", distributed's docs): keep it out, so that later process pools here do not inherit it either
    saved = {k: os.environ.get(k) for k in ("MALLOC_TRIM_THRESHOLD_",)}
    try:
        with dask.config.set(DASK_WORKER_CONFIG):
            # a deep copy of the configuration for the nannies: theirs is a shallow merge with the global one, so a
            # worker the nanny restarts (after a crash) would otherwise start with the settings restored here
            options.setdefault("config", copy.deepcopy(dask.config.config))
            return LocalCluster(**options)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class DaskExecutor(Executor):
    """Every cell a task on a Dask cluster (``distributed``).

    Parameters
    ----------
    client : str or distributed.Client
        A scheduler address ("tcp://host:8786", "host:8786"; a client is opened and closed by this executor) or a
        client you own (left open).
    retries : int, default 0
        Times Dask re-runs a cell that raised (its own failures; a cell's function is deterministic, so the default
        reports the error at once). Cells whose worker was lost are re-run by Dask by itself, whatever this is
        (``distributed.scheduler.allowed-failures``, default 3).
    timeout : float, default CONNECT_TIMEOUT
        Seconds to wait for the scheduler.
    """

    name = "dask"

    def __init__(self, client, retries: int = 0, timeout: float = CONNECT_TIMEOUT):
        self.retries = int(retries)
        self.timeout = float(timeout)
        self._cluster = None
        self._local_workers: Optional[int] = None
        self._own = isinstance(client, str)
        self.address = (
            client if isinstance(client, str) else getattr(getattr(client, "scheduler", None), "address", None)
        )
        self._client = None if self._own else client

    @property
    def client(self):
        if self._client is None and self._own and self.address == "local":
            from distributed import Client

            self._cluster = local_cluster(self._local_workers)
            self._client = Client(self._cluster, set_as_default=False)
            self.address = self._cluster.scheduler_address
        if self._client is None:
            try:
                from distributed import Client
            except ImportError:
                raise InvalidArgumentError(
                    f"scheduler: {self.address!r} needs dask's distributed; pip install 'hmmotion[cluster]'"
                ) from None
            try:
                self._client = Client(self.address, timeout=self.timeout, set_as_default=False)
            except (OSError, TimeoutError) as e:
                raise SchedulerUnreachableError(
                    f"scheduler {self.address!r}: no Dask scheduler answered within {self.timeout:g} s ({e}); "
                    "start one with `dask scheduler` or check the address"
                ) from None
        return self._client

    def _run(self, cells, todo):
        from distributed import as_completed

        client = self.client
        futures = {}
        for i in todo:
            c = cells[i]
            f = client.submit(_run_cell, c.fn, c.args, pure=False, retries=self.retries)
            futures[f] = i
        try:
            for f in as_completed(list(futures), loop=client.loop):
                yield futures[f], _outcome(f.result, cells[futures[f]])
        finally:
            client.cancel([f for f in futures if not f.done()])

    @classmethod
    def local(cls, n_workers: Optional[int] = None, **kwargs) -> DaskExecutor:
        """An executor on its own :func:`local_cluster` of ``n_workers`` workers, started on first use and closed
        by :meth:`close`."""
        if n_workers is not None and (
            not isinstance(n_workers, (int, np.integer)) or isinstance(n_workers, bool) or n_workers < 1
        ):
            raise InvalidArgumentError(f"n_workers: expected an int >= 1, got {n_workers!r}")
        ex = cls("local", **kwargs)
        ex._local_workers = n_workers
        return ex

    def close(self):
        if self._own and self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None
            self.address = "local"  # a later use starts a new local cluster


def get_executor(scheduler) -> Executor:
    """The executor a ``scheduler=`` value names (see the module docstring).

    Raises
    ------
    InvalidArgumentError
        For a value that names none ("scheduler: expected ...").
    """
    if isinstance(scheduler, Executor):
        return scheduler
    if scheduler is None or scheduler == "serial":
        return SerialExecutor()
    if isinstance(scheduler, str):
        s = scheduler.strip()
        if s == "processes":
            return ProcessExecutor()
        if s.startswith("processes:"):
            try:
                n = int(s.split(":", 1)[1])
            except ValueError:
                n = -1
            return ProcessExecutor(n)
        if s == "dask-local" or s.startswith("dask-local:"):
            workers: Optional[int] = None
            if ":" in s:
                try:
                    workers = int(s.split(":", 1)[1])
                except ValueError:
                    workers = -1
            if workers is not None and workers < 1:
                raise InvalidArgumentError(f"scheduler: expected 'dask-local:N' with N >= 1, got {scheduler!r}")
            return DaskExecutor.local(workers)
        if "://" in s or (":" in s and s.rsplit(":", 1)[1].isdigit()):
            return DaskExecutor(s if "://" in s else f"tcp://{s}")
    elif type(scheduler).__name__ == "Client" and type(scheduler).__module__.startswith("distributed"):
        return DaskExecutor(scheduler)
    raise InvalidArgumentError(
        "scheduler: expected None, 'serial', 'processes', 'processes:N', 'dask-local', 'dask-local:N', a Dask "
        "scheduler address "
        f"('tcp://host:port') or a distributed.Client, got {scheduler!r}"
    )


@contextlib.contextmanager
def joblib_backend(scheduler):
    """Route joblib, and so scikit-learn's ``GridSearchCV``/``cross_val_score`` over hmmotion's estimators, to the
    executor a ``scheduler=`` value names, inside a ``with`` block.

    ``"serial"``/``None``: joblib's sequential backend; ``"processes[:N]"``: joblib's loky processes (N, default
    the CPU count); a Dask address, ``distributed.Client``, :class:`DaskExecutor` or ``"dask-local[:N]"``: joblib's
    ``dask`` backend on that cluster (a local cluster started here is closed at the end of the block). Leave
    ``n_jobs`` unset (None) on the scikit-learn object so the backend's count applies. Each fit is seeded by its
    estimator's ``random_state`` and scikit-learn combines the scores in grid order, so ``cv_results_`` and
    ``best_params_`` are the same on every backend (tests/python/test_parallel.py pins it).

    Examples
    --------
    >>> from sklearn.model_selection import GridSearchCV
    >>> with joblib_backend("dask-local:2"):                                # doctest: +SKIP
    ...     search = GridSearchCV(GaussianHMM(), {"n_states": [4, 6, 8]}).fit(sequences)
    """
    try:
        import joblib
    except ImportError:
        raise InvalidArgumentError("joblib_backend needs joblib (it comes with scikit-learn)") from None

    ex = get_executor(scheduler)
    try:
        if isinstance(ex, SerialExecutor):
            with joblib.parallel_config(backend="sequential"):
                yield ex
        elif isinstance(ex, ProcessExecutor):
            with joblib.parallel_config(backend="loky", n_jobs=ex.max_workers):
                yield ex
        else:
            with joblib.parallel_config(backend="dask", n_jobs=-1, client=ex.client):
                yield ex
    finally:
        if ex is not scheduler:
            ex.close()


def check_scheduler(scheduler) -> None:
    """Raise InvalidArgumentError now for a ``scheduler=`` value that names no executor (nothing is started:
    pools and clients open on first use)."""
    get_executor(scheduler)


def run_grid(
    cells: Sequence[Cell], scheduler=None, desc: str = "grid", progress: bool = False, checkpoint=None
) -> List[Any]:
    """Run a grid's cells on the executor ``scheduler`` names and return their results in grid order.

    An executor made here from a name or an address is closed afterwards; one you pass (an Executor or a Client)
    stays open.
    """
    ex = get_executor(scheduler)
    try:
        return ex.map(cells, desc=desc, progress=progress, checkpoint=checkpoint)
    finally:
        if ex is not scheduler:
            ex.close()
