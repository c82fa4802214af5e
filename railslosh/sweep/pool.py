"""The local worker pool of a sweep: :class:`SlotPool`, ``workers`` single-process pools behind
one ``concurrent.futures.Executor``, so that a killed worker process loses only its own case.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections import deque
from collections.abc import Callable
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from functools import partial
from typing import Any

#: BLAS / OpenMP thread-pool sizes, read once when the libraries load (numba's is set per case)
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _mp_context() -> multiprocessing.context.BaseContext:
    """forkserver where available (no fork of a threaded parent), else spawn.

    The forkserver is started with one BLAS / OpenMP thread (THREAD_VARS the user has not set):
    the wagon's matrices are small, and N workers each starting a thread per core would
    oversubscribe the cores. Numba's threads are set per case (cores // workers).
    """
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    if ctx.get_start_method() == "forkserver":
        from multiprocessing import forkserver

        ctx.set_forkserver_preload(["railslosh.sweep", "railslosh.simulation", "railslosh.slosh",
                                    "railslosh.tank", "railslosh.io.timeseries"])
        added = {k: "1" for k in THREAD_VARS if k not in os.environ}
        os.environ.update(added)
        try:
            forkserver.ensure_running()  # inherits the environment now; a running one is kept
        finally:
            for k in added:
                os.environ.pop(k, None)
    return ctx


#: how often a worker looks whether the sweep that started it is still there, s
WATCH_INTERVAL = 1.0


def _die_with_parent(parent: int) -> None:
    """Worker initializer: a worker never outlives the sweep's process ``parent``. A sweep killed
    hard (SIGKILL) cannot stop its workers, and one in the middle of a case would compute on for
    minutes. On Linux the kernel sends SIGKILL when the worker's parent (the forkserver, which
    leaves with the sweep) exits (``prctl(PR_SET_PDEATHSIG)``); everywhere a daemon thread checks
    every WATCH_INTERVAL that ``parent`` is alive and ends the process when it is not."""
    import signal
    import sys
    import time

    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass

    def watch() -> None:
        while True:
            time.sleep(WATCH_INTERVAL)
            try:
                os.kill(parent, 0)
            except (ProcessLookupError, PermissionError):  # gone (or its number another user's process)
                os._exit(1)

    threading.Thread(target=watch, name="railslosh-parent-watch", daemon=True).start()


class SlotPool(Executor):
    """``workers`` single-process ``ProcessPoolExecutor``s behind one Executor.

    A plain ``ProcessPoolExecutor`` whose worker dies breaks as a whole and fails every case in
    flight; here only the slot running that case breaks. Its future raises
    ``BrokenProcessPool``, the slot is replaced, and the other cases go on.
    """

    def __init__(self, workers: int) -> None:
        n = max(1, workers)
        self._ctx = _mp_context()
        self._pools: list[ProcessPoolExecutor | None] = [None] * n
        self._busy = [False] * len(self._pools)
        self._pending: deque[tuple[Future, Callable, tuple, dict]] = deque()
        self._cv = threading.Condition(threading.RLock())
        self._closed = False

    def submit(self, fn: Callable, /, *args: Any, **kwargs: Any) -> Future:
        fut: Future = Future()
        with self._cv:
            if self._closed:
                raise RuntimeError("cannot submit after shutdown")
            self._pending.append((fut, fn, args, kwargs))
            self._dispatch()
        return fut

    def _pool(self, i: int) -> ProcessPoolExecutor:
        if self._pools[i] is None:
            self._pools[i] = ProcessPoolExecutor(1, mp_context=self._ctx, initializer=_die_with_parent,
                                                 initargs=(os.getpid(),))
        return self._pools[i]  # type: ignore[return-value]

    def _drop(self, i: int) -> None:
        pool, self._pools[i] = self._pools[i], None
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)

    def _dispatch(self) -> None:
        with self._cv:
            while self._pending and not all(self._busy):
                i = self._busy.index(False)
                fut, fn, args, kwargs = self._pending.popleft()
                if not fut.set_running_or_notify_cancel():
                    continue
                self._busy[i] = True
                try:
                    try:
                        inner = self._pool(i).submit(fn, *args, **kwargs)
                    except BrokenProcessPool:  # the idle worker had died: a fresh one
                        self._drop(i)
                        inner = self._pool(i).submit(fn, *args, **kwargs)
                except BaseException as exc:
                    self._busy[i] = False
                    fut.set_exception(exc)
                    continue
                inner.add_done_callback(partial(self._done, i, fut))
            self._cv.notify_all()

    def _done(self, i: int, outer: Future, inner: Future) -> None:
        with self._cv:
            exc = None if inner.cancelled() else inner.exception()
            if isinstance(exc, BrokenProcessPool):
                self._drop(i)
            self._busy[i] = False
            if inner.cancelled():
                outer.set_exception(RuntimeError("cancelled"))
            elif exc is not None:
                outer.set_exception(exc)
            else:
                outer.set_result(inner.result())
            self._dispatch()

    def terminate(self) -> None:
        """Stop now: pending cases cancelled, every worker process terminated and joined (so
        that no process, queue or semaphore outlives the sweep)."""
        with self._cv:
            self._closed = True
            while self._pending:
                self._pending.popleft()[0].cancel()
            pools = [p for p in self._pools if p is not None]
        for p in pools:
            for proc in list((getattr(p, "_processes", None) or {}).values()):
                if proc.is_alive():
                    proc.terminate()
        for p in pools:
            p.shutdown(wait=True, cancel_futures=True)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        with self._cv:
            self._closed = True
            if cancel_futures:
                while self._pending:
                    self._pending.popleft()[0].cancel()
            if wait:
                self._cv.wait_for(lambda: not self._pending and not any(self._busy))
            pools = list(self._pools)
        for p in pools:
            if p is not None:
                p.shutdown(wait=wait, cancel_futures=cancel_futures)
