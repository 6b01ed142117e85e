"""Executors that run per-object tasks: inline, a local process pool, or a Ray cluster.

Every executor yields ``(item, result)`` pairs as tasks finish, in any order; the stages make
the output independent of that order (results are keyed by object and packed sorted), so the
same config and seed give the same bytes with any executor or worker count. A task that
raises is reported as ``(item, TaskFailure)`` instead of stopping the run.
"""

from __future__ import annotations

import os
import traceback
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass

from dexnet.errors import DexnetError, UnknownNameError

__all__ = ["EXECUTORS", "TaskFailure", "get_executor"]


@dataclass(frozen=True)
class TaskFailure:
    """A task that raised: the error's type and message (and traceback for unexpected ones)."""

    error: str
    detail: str = ""


def _call(func: Callable, item):
    try:
        return func(item)
    except DexnetError as exc:  # expected bad input: a clear message is enough
        return TaskFailure(f"{type(exc).__name__}: {exc}")
    except Exception as exc:
        return TaskFailure(f"{type(exc).__name__}: {exc}", traceback.format_exc())


class InlineExecutor:
    """Runs tasks one by one in this process (workers = 1; easiest to debug)."""

    def __init__(self, workers: int = 1, address: str | None = None):
        self.workers = 1

    def map(self, func: Callable, items: Iterable) -> Iterator:
        """Run ``func`` on each item in order, in this process.

        Parameters
        ----------
        func : callable
            ``func(item) -> result``.
        items : iterable
            Task inputs.

        Yields
        ------
        item, result
            ``result`` is ``func(item)``, or a :class:`TaskFailure` if it raised.
        """
        for item in items:
            yield item, _call(func, item)

    def close(self) -> None:
        """Nothing to release."""


class LocalExecutor:
    """A pool of worker processes on this machine (spawned: no state leaks from the parent).

    Parameters
    ----------
    workers : int
        Processes (default: CPU count).
    """

    def __init__(self, workers: int | None = None, address: str | None = None):
        import multiprocessing

        self.workers = workers or os.cpu_count() or 1
        self._pool = ProcessPoolExecutor(
            self.workers, mp_context=multiprocessing.get_context("spawn")
        )

    def map(self, func: Callable, items: Iterable) -> Iterator:
        """Run ``func`` on each item in the worker processes, at most 2 tasks per worker queued.

        Parameters
        ----------
        func : callable
            ``func(item) -> result``; it and the items must be picklable (spawned workers).
        items : iterable
            Task inputs (read in full before the first task is submitted).

        Yields
        ------
        item, result
            In order of completion; ``result`` is ``func(item)``, or a :class:`TaskFailure`
            if it raised.
        """
        items = list(items)
        pending = {}
        queue = iter(items)
        for item in queue:  # keep at most 2 tasks per worker in flight
            pending[self._pool.submit(_call, func, item)] = item
            if len(pending) >= 2 * self.workers:
                break
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                item = pending.pop(future)
                yield item, future.result()
                nxt = next(queue, None)
                if nxt is not None:
                    pending[self._pool.submit(_call, func, nxt)] = nxt

    def close(self) -> None:
        """Shut the pool down."""
        self._pool.shutdown(cancel_futures=True)


class RayExecutor:
    """Tasks on a Ray cluster (``address``) or a local Ray instance with ``workers`` CPUs.

    Workers must see the same filesystem paths as the driver (a shared disk), since tasks
    read and write the database and dataset folders directly.
    """

    def __init__(self, workers: int | None = None, address: str | None = None):
        try:
            import ray
        except ImportError as exc:
            raise DexnetError("the Ray executor needs ray: pip install 'dexnet[cluster]'") from exc
        self._ray = ray
        if not ray.is_initialized():
            kwargs = {"address": address} if address else {"num_cpus": workers or os.cpu_count()}
            ray.init(include_dashboard=False, log_to_driver=False, **kwargs)
        self.workers = int(ray.cluster_resources().get("CPU", 1))
        self._remote = ray.remote(_call)

    def map(self, func: Callable, items: Iterable) -> Iterator:
        """Submit every item as a Ray task at once and yield results as they finish.

        Parameters
        ----------
        func : callable
            ``func(item) -> result``; it and the items must be serializable by Ray.
        items : iterable
            Task inputs.

        Yields
        ------
        item, result
            In order of completion; ``result`` is ``func(item)``, or a :class:`TaskFailure`
            if it raised.
        """
        ray = self._ray
        refs = {self._remote.remote(func, item): item for item in items}
        while refs:
            done, _ = ray.wait(list(refs), num_returns=1)
            for ref in done:
                yield refs.pop(ref), ray.get(ref)

    def close(self) -> None:
        """Leave the cluster (a local instance is shut down)."""
        self._ray.shutdown()


EXECUTORS = {"inline": InlineExecutor, "local": LocalExecutor, "ray": RayExecutor}


def get_executor(name: str, workers: int | None = None, address: str | None = None):
    """Executor by name; ``local`` with 1 worker runs inline.

    Parameters
    ----------
    name : str
        One of :data:`EXECUTORS`: ``"inline"``, ``"local"`` or ``"ray"``.
    workers : int, optional
        Worker processes (``local``) or CPUs of a local Ray instance (``ray``); None: the
        CPU count. Ignored by ``inline``.
    address : str, optional
        Address of a running Ray cluster to join (``ray`` only).

    Returns
    -------
    InlineExecutor or LocalExecutor or RayExecutor
        With ``map(func, items)``, ``workers`` and ``close()``.

    Raises
    ------
    UnknownNameError
        Lists the known executors.
    """
    if name not in EXECUTORS:
        raise UnknownNameError(f"unknown executor {name!r}; known: {', '.join(EXECUTORS)}")
    if name == "local" and workers == 1:
        name = "inline"
    return EXECUTORS[name](workers, address)
