"""Where episodes run: in this process, a local process pool, or Ray.

Every backend runs the same wrapped episode function
(:func:`harvest_bt.evaluation.task.call_episode`) and yields each
:class:`~harvest_bt.evaluation.task.EpisodeOutcome` as soon as it finishes, in
whatever order they finish. An episode depends only on its spec (seeded scene, seeded
noise, simulated-time limits), so the same seeds give the same outcomes on every
backend.

Workers start with ``MUJOCO_GL=egl`` (unless set) and one BLAS/OpenMP/OpenCV/llvmpipe
thread each, set in their environment before they import anything: one episode is one core.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import socket
import threading
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Protocol

from harvest_bt.evaluation.errors import EvaluationError
from harvest_bt.evaluation.plan import EpisodeSpec
from harvest_bt.evaluation.task import EpisodeFn, EpisodeOutcome, call_episode

#: Backend names the CLI offers.
BACKENDS = ("local", "ray")

#: Environment every worker starts with (values already set by the user win).
WORKER_ENV: dict[str, str] = {
    "MUJOCO_GL": "egl",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENCV_FOR_THREADS_NUM": "1",
    # Mesa's llvmpipe (the CPU renderer behind EGL) starts a rasteriser thread per core
    "LP_NUM_THREADS": "1",
}


#: Relative cost of an episode by scene class, for the submission order (measured at
#: 3e78f9f, copick, 2 workers: easy ~1.4 s, moderate ~2.7 s, hard ~2.5 s of CPU;
#: ``mixed`` holds one truss of each class).
EXPECTED_COST: dict[str, float] = {"easy": 1.0, "moderate": 2.0, "hard": 2.0, "mixed": 4.0}


def submission_order(specs: Sequence[EpisodeSpec]) -> list[EpisodeSpec]:
    """The specs with the longest expected episodes first (plan order among equals).

    Longest-first keeps the last minutes of a pool from running one long episode on one
    worker while the others idle: short episodes fill the tail. Outcomes do not depend
    on the order (every episode is seeded), and resuming goes by key.
    """

    def cost(spec: EpisodeSpec) -> float:
        return EXPECTED_COST.get(spec.difficulty, 2.0) * spec.settings.n_plants

    return sorted(specs, key=cost, reverse=True)


def worker_env() -> dict[str, str]:
    """:data:`WORKER_ENV` with the values this process already has kept."""
    return {k: os.environ.get(k, v) for k, v in WORKER_ENV.items()}


def _exit_with_parent(poll_s: float = 0.5) -> None:
    """Make this worker exit when the process that started it dies (e.g. ``kill -9``).

    A pool worker whose parent is gone would otherwise wait on its queue for ever; a
    daemon thread polls the parent's pid every ``poll_s`` [s]. (Not ``PR_SET_PDEATHSIG``:
    it fires when the spawning *thread* ends, which is not the parent's death.)
    """
    parent = os.getppid()

    def watch() -> None:
        while True:
            time.sleep(poll_s)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def _init_worker() -> None:
    """Pool initialiser: environment, exit with the parent, one OpenCV thread, no Ctrl-C.

    A Ctrl-C reaches the whole process group; only the parent handles it (it stops the
    workers), so a worker never dies half-way through sending a result.
    """
    for k, v in worker_env().items():
        os.environ.setdefault(k, v)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _exit_with_parent()
    with contextlib.suppress(ImportError):
        import cv2

        cv2.setNumThreads(1)


@contextlib.contextmanager
def _environment(values: dict[str, str]) -> Iterator[None]:
    """Set environment variables for the block (children spawned in it inherit them)."""
    old = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class Backend(Protocol):
    """Runs episodes and yields their outcomes as they finish."""

    name: str
    workers: int

    def run(self, fn: EpisodeFn, specs: Sequence[EpisodeSpec]) -> Iterator[EpisodeOutcome]:
        """Run ``fn`` on every spec; yield each outcome when it finishes."""
        ...


class InlineBackend:
    """One episode after another in this process (tests, debugging)."""

    name = "inline"
    workers = 1

    def run(self, fn: EpisodeFn, specs: Sequence[EpisodeSpec]) -> Iterator[EpisodeOutcome]:
        """Run the episodes in order."""
        for spec in specs:
            yield call_episode(fn, spec)


class LocalBackend:
    """A local process pool (``concurrent.futures``, spawn or forkserver workers).

    Args:
        workers: Worker processes (>= 1); one episode each at a time.
        start_method: ``spawn`` (default: a fresh interpreter per worker, which never
            inherits a GL context or threads) or ``forkserver``.
        max_tasks_per_child: Fresh worker processes after about this many episodes
            each (None: never). Measured: a worker's peak RSS grows by ~1.3 MB per
            episode (260 MB after 1, 740 MB after 374), so long runs should recycle.
    """

    name = "local"

    def __init__(
        self, workers: int = 1, start_method: str = "spawn", max_tasks_per_child: int | None = None
    ) -> None:
        if not (isinstance(workers, int) and workers >= 1):
            raise EvaluationError(f"--workers must be an integer >= 1, got {workers!r}")
        if start_method not in ("spawn", "forkserver"):
            raise EvaluationError(
                f"start method {start_method!r} is not valid; valid: ['spawn', 'forkserver']"
            )
        if max_tasks_per_child is not None and not (
            isinstance(max_tasks_per_child, int) and max_tasks_per_child >= 1
        ):
            raise EvaluationError(
                f"--max-tasks-per-child must be an integer >= 1, got {max_tasks_per_child!r}"
            )
        self.workers = workers
        self.start_method = start_method
        self.max_tasks_per_child = max_tasks_per_child

    def run(self, fn: EpisodeFn, specs: Sequence[EpisodeSpec]) -> Iterator[EpisodeOutcome]:
        """Submit the episodes to the pool, longest first; yield outcomes as they complete.

        With ``max_tasks_per_child`` the plan runs in chunks of ``workers *
        max_tasks_per_child`` episodes, each on a fresh pool (Python 3.11's own
        ``max_tasks_per_child`` hangs when the work is submitted up front). Closing the
        generator early (an interrupt) cancels what has not started and terminates the
        workers (their running episodes are run again on resume).
        """
        if not specs:
            return
        chunk = len(specs)
        if self.max_tasks_per_child is not None:
            chunk = self.workers * self.max_tasks_per_child
        with _environment(worker_env()):
            for i in range(0, len(specs), chunk):
                # each pool's tail is its own: order within the chunk
                yield from self._run_pool(fn, submission_order(specs[i : i + chunk]))

    def _run_pool(self, fn: EpisodeFn, specs: Sequence[EpisodeSpec]) -> Iterator[EpisodeOutcome]:
        pool = ProcessPoolExecutor(
            max_workers=min(self.workers, len(specs)),
            mp_context=multiprocessing.get_context(self.start_method),
            initializer=_init_worker,
        )
        completed = False
        try:
            pending: dict[Future[EpisodeOutcome], EpisodeSpec] = {
                pool.submit(call_episode, fn, s): s for s in specs
            }
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    spec = pending.pop(fut)
                    yield _result(fut, spec)
            completed = True
        finally:
            if not completed:
                # Interrupted or closed early: the running episodes' results would not
                # be stored anyway, so stop the workers instead of waiting for them.
                for proc in list(getattr(pool, "_processes", {}).values()):
                    with contextlib.suppress(Exception):
                        proc.terminate()
            pool.shutdown(wait=True, cancel_futures=True)


def _result(fut: Future[EpisodeOutcome], spec: EpisodeSpec) -> EpisodeOutcome:
    """The outcome of a finished future; a dead worker becomes an error outcome."""
    try:
        return fut.result()
    except Exception as exc:  # a worker that died (BrokenProcessPool) or unpicklable data
        return EpisodeOutcome(spec.key, None, f"{type(exc).__name__}: {exc}")


class RayBackend:
    """Ray tasks: a local Ray (``num_cpus=workers``) or a running cluster at ``address``.

    The cluster's workers need harvest-bt installed (``pip install harvest-bt[ray]``).

    Args:
        workers: CPUs of a local Ray (and episodes in flight at once on a cluster).
        address: ``ray://host:10001``, ``host:6379`` or ``auto``; None starts Ray here.
    """

    name = "ray"

    def __init__(self, workers: int = 1, address: str | None = None) -> None:
        if not (isinstance(workers, int) and workers >= 1):
            raise EvaluationError(f"--workers must be an integer >= 1, got {workers!r}")
        try:
            import ray  # noqa: F401
        except ImportError as exc:
            raise EvaluationError(
                "backend 'ray' needs Ray: pip install 'harvest-bt[ray]' (or use --backend local)"
            ) from exc
        if address:
            _check_reachable(address)
        self.workers = workers
        self.address = address

    def _init(self) -> bool:
        """Start or join Ray; True when this backend started it (and must shut it down)."""
        import ray

        if ray.is_initialized():
            return False
        kwargs: dict[str, Any] = {
            "runtime_env": {"env_vars": worker_env()},
            "include_dashboard": False,
            "log_to_driver": False,
            "logging_level": "ERROR",
        }
        if self.address:
            kwargs["address"] = self.address
        else:
            kwargs["num_cpus"] = self.workers
        try:
            ray.init(**kwargs)
        except Exception as exc:  # connection refused, bad address, ...
            where = self.address or "a local Ray"
            raise EvaluationError(f"--ray-address {where}: could not start Ray: {exc}") from exc
        return True

    def run(self, fn: EpisodeFn, specs: Sequence[EpisodeSpec]) -> Iterator[EpisodeOutcome]:
        """Submit the episodes as Ray tasks (a window of 2 per worker); yield as they finish."""
        if not specs:
            return
        import ray

        started = self._init()
        try:
            remote = ray.remote(num_cpus=1, max_retries=0)(call_episode)
            queue = submission_order(specs)
            window = 2 * self.workers
            pending: dict[Any, EpisodeSpec] = {}
            try:
                while queue or pending:
                    while queue and len(pending) < window:
                        spec = queue.pop(0)
                        pending[remote.remote(fn, spec)] = spec
                    done, _ = ray.wait(list(pending), num_returns=1)
                    for ref in done:
                        spec = pending.pop(ref)
                        try:
                            yield ray.get(ref)
                        except Exception as exc:  # worker died, task error
                            yield EpisodeOutcome(spec.key, None, f"{type(exc).__name__}: {exc}")
            finally:
                for ref in pending:
                    with contextlib.suppress(Exception):
                        ray.cancel(ref, force=True)
        finally:
            if started:
                ray.shutdown()


def _check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """Fail fast on a ``host:port`` Ray address that nothing listens on.

    (``ray.init`` itself waits about two minutes before it gives up.) ``auto`` and
    addresses without a port are left to Ray.

    Raises:
        EvaluationError: The TCP connection was refused or timed out.
    """
    target = address.removeprefix("ray://")
    host, sep, port = target.rpartition(":")
    if not sep or not port.isdigit() or not host:
        return
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s):
            pass
    except OSError as exc:
        raise EvaluationError(
            f"--ray-address {address}: cannot connect ({exc}); start a cluster there "
            "(ray start --head) or leave --ray-address out to start Ray on this machine"
        ) from exc


def make_backend(
    name: str,
    workers: int,
    ray_address: str | None = None,
    start_method: str = "spawn",
    max_tasks_per_child: int | None = None,
) -> Backend:
    """The backend called ``name`` (``local`` or ``ray``).

    Raises:
        EvaluationError: Unknown name (lists the valid ones), bad workers, Ray missing.
    """
    if name == "local":
        if ray_address:
            raise EvaluationError("--ray-address is only for --backend ray")
        return LocalBackend(workers, start_method, max_tasks_per_child)
    if name == "ray":
        return RayBackend(workers, ray_address)
    raise EvaluationError(f"backend {name!r} is not valid; valid: {list(BACKENDS)}")
