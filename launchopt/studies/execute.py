"""Running the points of a study: serially, in local processes, or on a Dask cluster.

The unit of work is a :class:`ChunkJob`, a few consecutive points that share
the base scenario document; :func:`run_chunk` computes it and returns one
:class:`PointResult` per point. The three executors run the very same
function on the very same inputs, so they give identical rows; they differ
only in where it runs. Built integrators are cached per process
(:mod:`launchopt.simulate` caches them per model and grid), so each worker
builds them once and reuses them, with new parameter values, for every point.
With warm starts (``study.warm_start``), each NLP point starts from its nearest
point solved before it in the same process (:mod:`launchopt.ocp.warm`): the
rows of two executors then agree to the solver's tolerance, not bit for bit,
and the columns ``warm_start_from`` and ``warm_start_retried`` say how each
point started.

No worker outlives its study: a local worker asks Linux for SIGKILL when its
parent dies (``prctl(PR_SET_PDEATHSIG)``) and also watches its parent's pid
each second (other systems), so a study killed with ``kill -9`` leaves no
worker (nor multiprocessing's resource tracker, which ends when the last
worker does); a study that stops early (an error, Ctrl-C, SIGTERM) kills its
workers. On Dask, a study that has had no worker for ``no_worker_timeout``
seconds (default :data:`NO_WORKER_TIMEOUT`) fails with :class:`ExecutionError`.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterator, Mapping, Protocol, Sequence

from ..errors import LaunchoptError, ScenarioError, SolverError, reraise_interrupt
from ..integrate.packed import available_cpus  # noqa: F401 - studies import it from here
from ..scenario import scenario_from_dict
from .keys import apply_inputs
from .results import flatten, make_row
from .tasks import EVENTS, load_task

if TYPE_CHECKING:  # the process pools are imported where one starts: a run with --workers 1 needs none
    import concurrent.futures

_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
_PR_SET_PDEATHSIG = 1  # linux/prctl.h
#: Seconds a Dask study waits with no worker in the cluster before it fails (exit 3). [s]
NO_WORKER_TIMEOUT = 60.0

__all__ = ["available_cpus", "NO_WORKER_TIMEOUT", "WarmStartPlan", "ChunkJob", "PointResult", "ExecutionError", "SchedulerAddressError", "evaluate_point", "run_chunk", "Executor", "SerialExecutor", "ProcessExecutor", "DaskExecutor"]


class ExecutionError(LaunchoptError, RuntimeError):
    """The executor lost work (a worker died, the cluster went away); the finished rows are kept."""


class SchedulerAddressError(LaunchoptError, ValueError):
    """The ``--scheduler`` address is not an address."""


@dataclass(frozen=True)
class WarmStartPlan:
    """How a study's NLP points warm-start (:mod:`launchopt.ocp.warm`).

    Attributes
    ----------
    study : str
        The study's fingerprint: one store of solved points per study and process.
    keys : tuple of str
        The varied dotted keys: a point's coordinates.
    spans : tuple of float or None
        Each key's span over the study (None: not a number).
    """

    study: str
    keys: tuple[str, ...]
    spans: tuple[float | None, ...]


#: The store of the study this process solves now (a new study replaces it): (fingerprint, store).
_WARM_STARTS: dict[str, Any] = {}
_WARM_LOCK = threading.Lock()


def _warm_view(plan: WarmStartPlan | None, index: int, inputs: Mapping[str, Any]):
    """Point ``index``'s view of this process's store of solved points (None without warm starts)."""
    if plan is None:
        return None
    from ..ocp.warm import WarmStarts

    with _WARM_LOCK:
        store = _WARM_STARTS.get(plan.study)
        if store is None:
            _WARM_STARTS.clear()
            store = _WARM_STARTS[plan.study] = WarmStarts(plan.spans)
    return store.point(index, tuple(inputs.get(key) for key in plan.keys))


@dataclass(frozen=True)
class ChunkJob:
    """Consecutive points of one study, computed together by one worker.

    Attributes
    ----------
    task_target : str
        ``"module:function"`` of the task (see :mod:`launchopt.studies.tasks`).
    options : dict
        Task options, SI.
    base : dict
        The raw scenario document shared by the points.
    events : tuple of str
        Events answered for each point (columns ``event_<name>``).
    source : str or None
        Study file, named in the points' error messages.
    items : tuple of (int, dict)
        Point index and its SI inputs (dotted key -> value).
    warm_start : WarmStartPlan or None
        Warm starts of the NLP points; None: every point cold.
    """

    task_target: str
    options: dict
    base: dict
    events: tuple[str, ...]
    source: str | None
    items: tuple[tuple[int, dict], ...]
    warm_start: WarmStartPlan | None = None


@dataclass(frozen=True)
class PointResult:
    """One computed point: its CSV row, the time it took [s], and whether it hit a bug."""

    index: int
    row: dict
    seconds: float
    internal_error: bool = False


def failed_outcome(status: str, exc: BaseException | str) -> dict[str, Any]:
    """A point's result dict for a failure: ``status`` and the message, no summary."""
    return {"success": False, "status": status, "message": str(exc), "summary": {}}


def exception_outcome(exc: Exception) -> tuple[dict[str, Any], bool]:
    """The failed result of a point's task that raised ``exc``, and whether it is a bug (``internal_error``).

    A solver failure keeps the solver's status; a launchopt error, a ValueError or an
    ArithmeticError is ``error``; anything else ``internal_error``, with the exception's type.
    A Ctrl-C or SIGTERM that CasADi reported as an error is raised again (:func:`~launchopt.errors.reraise_interrupt`).
    """
    if isinstance(exc, SolverError) and isinstance(exc.__cause__, RuntimeError):
        reraise_interrupt(exc.__cause__)
    if isinstance(exc, RuntimeError):
        reraise_interrupt(exc)
    if isinstance(exc, SolverError):
        return failed_outcome(exc.status or "solver_error", exc), False
    if isinstance(exc, (LaunchoptError, ValueError, ArithmeticError)):
        return failed_outcome("error", f"{type(exc).__name__}: {exc}"), False
    return failed_outcome("internal_error", f"{type(exc).__name__}: {exc}"), True


def evaluate_point(job: ChunkJob, index: int, inputs: Mapping[str, Any]) -> PointResult:
    """Compute one point; every failure becomes a row with success False, never an exception.

    An invalid scenario is status ``invalid_scenario``; a solver failure keeps
    the solver's status; an unexpected exception (a bug) is ``internal_error``
    with the exception's type, and is flagged so the run can report it.
    """
    start = time.perf_counter()
    internal = False
    try:
        scenario = scenario_from_dict(apply_inputs(job.base, inputs), source=job.source, default_name=f"point {index}")
    except ScenarioError as exc:
        result = failed_outcome("invalid_scenario", exc)
    else:
        view = _warm_view(job.warm_start, index, inputs)
        try:
            result = _run_task(job, scenario, view)
        except Exception as exc:  # noqa: BLE001 - one point's bug must not lose the study; it is flagged and reported
            result, internal = exception_outcome(exc)
    flat = flatten(result.get("summary") or {})
    events = {name: (EVENTS[name].test(flat) if result.get("success") else None) for name in job.events}
    row = make_row(index, inputs, result, events)
    return PointResult(index, row, time.perf_counter() - start, internal)


def _run_task(job: ChunkJob, scenario, view) -> dict:
    """The task's result; with a warm-start view, its summary says where the solve started."""
    if view is None:
        return load_task(job.task_target)(scenario, job.options)
    from ..ocp.warm import starting_from

    with starting_from(view):
        result = load_task(job.task_target)(scenario, job.options)
    if result.get("summary"):
        result = {**result, "summary": {**result["summary"], "warm_start_from": view.started_from, "warm_start_retried": view.retried_cold}}
    return result


def run_chunk(job: ChunkJob) -> list[PointResult]:
    """Compute every point of a chunk, in order (the function a worker runs)."""
    return [evaluate_point(job, index, inputs) for index, inputs in job.items]


class Executor(Protocol):
    """Where chunks run: ``results(jobs)`` yields each chunk's results as it completes."""

    name: str
    workers: int

    def results(self, jobs: Sequence[ChunkJob]) -> Iterator[list[PointResult]]: ...


class SerialExecutor:
    """Run the chunks one after the other in this process."""

    name = "serial"
    workers = 1

    def results(self, jobs: Sequence[ChunkJob]) -> Iterator[list[PointResult]]:
        for job in jobs:
            yield run_chunk(job)


@contextlib.contextmanager
def _one_thread_per_worker():
    """Start worker processes with single-threaded BLAS/OpenMP (unless the user chose otherwise).

    Each point is a small serial computation; a multi-threaded BLAS in every
    worker oversubscribes the CPUs (measured: 2 workers 2.4x slower per point).
    Dask workers do the same through their nanny.
    """
    saved = {name: os.environ.get(name) for name in _THREAD_VARIABLES}
    for name in _THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _die_with_parent(parent_pid: int) -> None:
    """Initializer of a local worker: end it when the study's process ends, even by ``kill -9``."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the watch below still works
            pass
    if os.getppid() != parent_pid:  # the parent died before the signal was asked for
        os._exit(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole process group: the study stops its workers itself
    threading.Thread(target=_watch_parent, args=(parent_pid,), name="launchopt-parent-watch", daemon=True).start()


def _watch_parent(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(1.0)
    os._exit(1)


def _kill_workers(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """Kill a pool's worker processes now (their chunks are lost; the finished rows are saved)."""
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(OSError, ValueError, AttributeError):
            process.kill()


class ProcessExecutor:
    """Run the chunks in ``workers`` local processes (``spawn``: safe with CasADi and threads)."""

    name = "processes"

    def __init__(self, workers: int):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"workers: expected a whole number >= 1, got {workers!r}")
        self.workers = workers

    def results(self, jobs: Sequence[ChunkJob]) -> Iterator[list[PointResult]]:
        import concurrent.futures
        import concurrent.futures.process
        import multiprocessing

        context = multiprocessing.get_context("spawn")
        with _one_thread_per_worker():
            pool = concurrent.futures.ProcessPoolExecutor(
                max_workers=min(self.workers, max(1, len(jobs))), mp_context=context, initializer=_die_with_parent, initargs=(os.getpid(),)
            )
            futures = [pool.submit(run_chunk, job) for job in jobs]
        finished = False
        try:
            for future in concurrent.futures.as_completed(futures):
                try:
                    yield future.result()
                except concurrent.futures.process.BrokenProcessPool as exc:
                    raise ExecutionError("a worker process died; the finished points are saved: run again with --resume") from exc
            finished = True
        finally:
            if not finished:  # an error, Ctrl-C or SIGTERM: do not wait for the running chunks
                _kill_workers(pool)
            pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """Run the chunks on a dask.distributed cluster (``launchopt[dask]``).

    Parameters
    ----------
    address : str, optional
        Scheduler address, e.g. ``"tcp://10.0.0.5:8786"``.
    client : distributed.Client, optional
        An existing client instead of an address (not closed here).
    no_worker_timeout : float
        Fail with :class:`ExecutionError` once the cluster has had no worker
        for this long while chunks are left (a lost worker that is not
        replaced). [s]
    """

    name = "dask"

    def __init__(self, address: str | None = None, client: Any = None, no_worker_timeout: float = NO_WORKER_TIMEOUT):
        if not no_worker_timeout > 0.0:
            raise ValueError(f"no_worker_timeout: expected a positive number of seconds, got {no_worker_timeout!r}")
        self.no_worker_timeout = float(no_worker_timeout)
        try:
            import distributed
        except ImportError as exc:
            raise LaunchoptError("--scheduler needs dask.distributed: pip install 'launchopt[dask]'") from exc
        self._distributed = distributed
        self._owns_client = client is None
        if client is None:
            try:
                client = distributed.Client(address, timeout="10s")
            except ValueError as exc:
                raise SchedulerAddressError(f"--scheduler: expected an address such as tcp://10.0.0.5:8786, got {address!r} ({exc})") from None
            except (OSError, TimeoutError) as exc:
                raise ExecutionError(f"cannot connect to the Dask scheduler at {address}: {exc}") from exc
        self.client = client
        self.address = address or getattr(client.scheduler, "address", None)
        self.workers = max(1, sum(w.get("nthreads", 1) for w in client.scheduler_info().get("workers", {}).values()))

    def results(self, jobs: Sequence[ChunkJob]) -> Iterator[list[PointResult]]:
        futures = [self.client.submit(run_chunk, job, pure=False) for job in jobs]
        pending, alone_since = set(futures), None
        poll = min(1.0, self.no_worker_timeout / 4.0)
        try:
            while pending:
                try:
                    done, pending = self._distributed.wait(pending, timeout=poll, return_when="FIRST_COMPLETED")
                except TimeoutError:
                    done = set()
                except Exception as exc:  # noqa: BLE001 - CommClosedError, OSError, ... from the cluster
                    raise ExecutionError(f"the Dask cluster went away ({type(exc).__name__}: {exc}); the finished points are saved: run again with --resume") from exc
                if done or self._workers_present():
                    alone_since = None
                elif alone_since is None:
                    alone_since = time.monotonic()
                for future in done:
                    yield self._result(future)
                if alone_since is not None and time.monotonic() - alone_since > self.no_worker_timeout:
                    raise ExecutionError(
                        f"the Dask cluster has had no worker for {self.no_worker_timeout:g} s; the finished points are saved: "
                        "run again with --resume once workers are back"
                    )
        finally:
            self.client.cancel(futures)

    def _workers_present(self) -> bool:
        try:
            return bool(self.client.nthreads())
        except Exception as exc:  # noqa: BLE001 - the scheduler is gone
            raise ExecutionError(f"the Dask scheduler does not answer ({type(exc).__name__}: {exc}); the finished points are saved: run again with --resume") from exc

    def _result(self, future) -> list[PointResult]:
        try:
            return future.result()
        except Exception as exc:  # noqa: BLE001 - KilledWorker, CommClosedError, ... from the cluster
            raise ExecutionError(f"the Dask cluster lost a chunk ({type(exc).__name__}: {exc}); the finished points are saved: run again with --resume") from exc

    def close(self) -> None:
        """Close the client if this executor opened it."""
        if self._owns_client:
            self.client.close()
