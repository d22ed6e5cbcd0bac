"""Interchangeable executors for the runner's units: ``local`` processes or a Ray cluster.

A *unit* is ``work(key) -> JSON-ready result``, seeded from its key only
(:mod:`lor_sim.experiments.core.runner`).  An executor takes ``work`` and the keys still to
run and yields ``(key, result)`` pairs as the units finish, in whatever order; the
runner records them (progress bar, checkpoint).  Because a unit's result depends on
its key alone, every executor gives the same results, bit for bit.

* ``local`` (the default): in this process for one worker, else a pool of ``workers``
  spawned processes with at most ``2 * workers`` units in flight.
* ``ray``: one Ray task per unit (``num_cpus=1``), ``work`` shipped once through the
  object store, at most ``4 x`` the cluster's CPUs in flight.  ``ray_address=None``
  starts a local Ray instance with ``workers`` CPUs (``address="local"``, so it never
  joins a cluster by accident); ``"auto"`` joins the cluster started on this machine
  with ``ray start``; ``"HOST:PORT"`` (or ``"ray://HOST:PORT"``) joins that one.  A
  process connects once: later runs reuse the connection (a notebook that called
  ``ray.init`` itself keeps its own).  On a cluster every node needs lor_sim installed
  (``pip install -e ".[ray]"``); ``workers`` then only sizes a local instance.

Ray is the optional extra ``pip install -e ".[ray]"``; without it, or with a cluster
that cannot be reached, :class:`ExecutorError` (a ``ValueError``: the CLI prints one
``error:`` line) is raised before any unit runs.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import multiprocessing
import os
import signal
import socket
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path
from collections import deque
from typing import Any, Callable, Iterator, Sequence

EXECUTORS = ("local", "ray")
RAY_INSTALL_HINT = 'pip install -e ".[ray]"'
LOCAL_OBJECT_STORE_BYTES = 128 * 1024**2
"""Object store of a local Ray instance: units pass keys and small JSON results, so
Ray's default (30 % of the memory) is not needed."""
PROBE_TIMEOUT_S = 5.0

Results = Iterator[tuple[str, Any]]


class ExecutorError(ValueError):
    """An executor that cannot run here: unknown name, Ray not installed, cluster unreachable."""


def check_executor(executor: str, ray_address: str | None = None) -> None:
    """Refuse an unknown executor name, or ``ray_address`` without the ``ray`` executor."""
    if executor not in EXECUTORS:
        raise ExecutorError(f"unknown executor {executor!r}; expected one of {', '.join(EXECUTORS)}")
    if ray_address is not None and executor != "ray":
        raise ExecutorError(f"ray_address {ray_address!r} needs executor 'ray', got {executor!r}")


def start(executor: str, workers: int, ray_address: str | None = None) -> None:
    """Check the executor and, for ``ray``, connect now (before any work or output)."""
    check_executor(executor, ray_address)
    if executor == "ray":
        ray_connect(ray_address, workers)


def run(executor: str, work: Callable[[str], Any], keys: Sequence[str], workers: int,
        ray_address: str | None = None) -> Results:
    """``(key, work(key))`` for every key, as units finish, on the named executor.

    The connection (Ray) is made when this is called, not when the first result is
    asked for; closing the iterator early cancels the units not yet finished.
    """
    start(executor, workers, ray_address)
    if executor == "ray":
        return _ray_results(work, list(keys))
    return _local_results(work, list(keys), workers)


# ------------------------------------------------------------------------- local


def _local_results(work: Callable[[str], Any], keys: list[str], workers: int) -> Results:
    """The units on ``workers`` spawned processes.  Interrupting is the parent's alone: the workers
    start with SIGINT blocked (:func:`_starting_workers`), so a Ctrl-C, which the terminal sends to
    the whole group, reaches the parent only; whatever ends the loop early (the interrupt, a unit's
    error, the caller closing the iterator) terminates the workers at once instead of waiting for
    the units they run (:func:`_stop`)."""
    if workers <= 1 or len(keys) <= 1:
        for key in keys:
            yield key, work(key)
        return
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
    try:
        with _starting_workers(work):  # the workers start here, one per submit up to ``workers``
            pending = {pool.submit(work, key): key for key in keys[: 2 * workers]}
        queue = deque(keys[2 * workers :])
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                key = pending.pop(future)
                yield key, future.result()
                if queue:
                    nxt = queue.popleft()
                    pending[pool.submit(work, nxt)] = nxt
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown(wait=True)


STOP_WAIT_S = 5.0
"""How long a terminated worker is given to exit before it is killed."""


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and terminate the workers (SIGTERM, then SIGKILL after
    :data:`STOP_WAIT_S`): the units they were running are lost, the ones finished are in the
    caller's checkpoint.  The pool's own thread cancels the waiting units (cancelling them from
    here races with it marking them broken once their workers are gone)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    with contextlib.suppress(Exception):
        pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()
    for process in processes:
        with contextlib.suppress(Exception):
            process.join(STOP_WAIT_S)
            if process.is_alive():
                process.kill()
                process.join(STOP_WAIT_S)


@contextlib.contextmanager
def _starting_workers(work: Callable[[str], Any]) -> Iterator[None]:
    """While worker processes start: SIGINT blocked in this thread, so that the workers, which
    inherit the mask, never see it (a Ctrl-C that comes meanwhile is delivered to the parent when
    the mask is lifted), and ``__main__`` not run again in them (:func:`_main_not_rerun`)."""
    blocked = hasattr(signal, "pthread_sigmask")
    if blocked:
        previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        with _main_not_rerun(work):
            yield
    finally:
        if blocked:
            signal.pthread_sigmask(signal.SIG_SETMASK, previous)


@contextlib.contextmanager
def _main_not_rerun(work: Callable[[str], Any]) -> Iterator[None]:
    """While worker processes start, ``__main__`` shows them no file or module to run again.

    A spawned worker first runs the parent's ``__main__`` again (multiprocessing's rule, so that
    functions defined there can be unpickled), which re-runs a script that calls the API at its top
    level without an ``if __name__ == "__main__":`` guard -- the whole command, in every worker.
    The units are lor_sim's own functions, which need nothing of ``__main__``; a unit defined in
    ``__main__`` keeps multiprocessing's rule (it needs the guard)."""
    main = sys.modules.get("__main__")
    target = work.func if isinstance(work, functools.partial) else work
    if main is None or getattr(target, "__module__", None) == "__main__":
        yield
        return
    saved = {name: getattr(main, name) for name in ("__file__", "__spec__") if hasattr(main, name)}
    try:
        main.__spec__ = None
        if "__file__" in saved:
            del main.__file__
        yield
    finally:
        for name, value in saved.items():
            setattr(main, name, value)


# --------------------------------------------------------------------------- ray


def import_ray():
    """The ``ray`` module, or :class:`ExecutorError` saying what to install."""
    try:
        import ray
    except ImportError:
        raise ExecutorError(f"executor 'ray' needs Ray, which is not installed: {RAY_INSTALL_HINT}") from None
    return ray


def _probe(address: str) -> None:
    """Fail fast, with the address, when nothing listens at ``HOST:PORT``."""
    target = address.split("://", 1)[-1]
    host, sep, port = target.rpartition(":")
    if not sep or not port.isdigit():
        raise ExecutorError(f"Ray address {address!r} is not 'auto', HOST:PORT or ray://HOST:PORT")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=PROBE_TIMEOUT_S).close()
    except OSError as err:
        raise ExecutorError(f"no Ray cluster reachable at {address} ({err.strerror or err}); start one with "
                            "`ray start --head`, or leave the address out to start a local instance") from None


def _package_root() -> str:
    return str(Path(__file__).resolve().parents[3])  # lor_sim/experiments/core/executors.py


def ray_connect(address: str | None, workers: int):
    """Connect this process to Ray once (see the module docstring); returns ``ray``."""
    ray = import_ray()
    if ray.is_initialized():
        return ray
    quiet = {"logging_level": logging.WARNING, "log_to_driver": True}
    if address is None:
        # The instance's workers inherit this environment: make them import the same
        # lor_sim as this process, wherever it comes from (a runtime_env would do it too,
        # but its workers cannot be started ahead of the first task).
        saved = os.environ.get("PYTHONPATH")
        os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (_package_root(), saved) if p)
        try:
            ray.init(address="local", num_cpus=max(1, int(workers)), include_dashboard=False,
                     object_store_memory=LOCAL_OBJECT_STORE_BYTES, **quiet)
        finally:
            if saved is None:
                os.environ.pop("PYTHONPATH")
            else:
                os.environ["PYTHONPATH"] = saved
        return ray
    if address != "auto":
        _probe(address)
    try:
        ray.init(address=address, **quiet)
    except (ConnectionError, RuntimeError, ValueError, TimeoutError) as err:
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise ExecutorError(f"cannot join the Ray cluster at {address!r}: {first}") from None
    return ray


def _call(work: Callable[[str], Any], key: str) -> Any:
    """The body of a unit's Ray task (module level: Ray ships it by reference)."""
    return work(key)


def _ray_results(work: Callable[[str], Any], keys: list[str]) -> Results:
    import ray

    task = ray.remote(num_cpus=1)(_call)
    work_ref = ray.put(work)
    in_flight = 4 * max(1, int(ray.cluster_resources().get("CPU", 1)))
    pending = {task.remote(work_ref, key): key for key in keys[:in_flight]}
    queue = deque(keys[in_flight:])
    try:
        while pending:
            finished, _ = ray.wait(list(pending), num_returns=1)
            for ref in finished:
                key = pending.pop(ref)
                yield key, ray.get(ref)
                if queue:
                    nxt = queue.popleft()
                    pending[task.remote(work_ref, nxt)] = nxt
    finally:
        for ref in pending:
            ray.cancel(ref)
