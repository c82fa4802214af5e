"""The CFD wagons of a train in worker processes (docs/train.md, "Parallel CFD wagons").

``WagonPool(models, labels, workers)`` starts ``workers`` local processes (multiprocessing's
'spawn' context: Numba's threads and fork do not mix) and hands each one its share of the
wagons' slosh models, round robin, once (pickled over the process's pipe). Each wagon is then
driven through a ``RemoteSlosh`` proxy, which stands in for its ``SloshModel`` in
``train_wagon._Wagon``: ``submit(motion)`` sends the step's tank motion and returns at once,
``result(handle)`` waits for the step's loads; ``checkpoint`` / ``restore`` / ``diagnostics``
are forwarded, the static parts (frozen liquid, mass, remainder) stay in the parent. Only the
tank motion goes out and the loads come back.

The workers run with one Numba thread (``NUMBA_NUM_THREADS=1``) and one BLAS thread unless the
user set those variables, ignore SIGINT / SIGTERM (the parent stops the run and closes them),
are daemons, and leave when their pipe closes, so they never outlive the parent. A worker that
dies or fails raises ``NumericalError`` naming its wagon.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import traceback
from multiprocessing.connection import wait
from typing import Any

from .errors import NumericalError
from .slosh.base import Loads, SloshModel, TankMotion

#: thread-pool sizes the workers start with, where the user has not set them
THREAD_VARS = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
ADVICE = "the last checkpoint.npz in the run directory is usable: continue with --restart"


def answer(models: dict[int, SloshModel], op: str, key: int, arg: Any) -> tuple[str, Any]:
    """A worker's reply to request ``op`` for wagon ``key``: ("ok", value) or
    ("error", (kind, what, t, advice)), ``kind`` "numerical" (the solver's own stop) or "failed"."""
    try:
        m = models[key]
        if op == "advance":
            out: Any = m.advance(arg)
        elif op == "checkpoint":
            out = m.checkpoint()
        elif op == "restore":
            out = m.restore(arg)
        elif op == "diagnostics":
            out = m.diagnostics()
        else:
            raise ValueError(f"unknown request {op!r}")
        return "ok", out
    except NumericalError as exc:
        return "error", ("numerical", exc.what, exc.t, exc.advice)
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which stops the run
        traceback.print_exc()
        return "error", ("failed", f"{type(exc).__name__}: {exc}", None, ADVICE)


def _serve(conn, models: dict[int, SloshModel]) -> None:
    """A worker: answer (seq, op, key, arg) requests on ``conn`` until None or the pipe closes.
    Replies (seq, "ok", value) or (seq, "error", (kind, what, t, advice))."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent stops the run and closes the workers
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):  # the parent is gone
            return
        if msg is None:
            return
        seq, op, key, arg = msg
        try:
            conn.send((seq, *answer(models, op, key, arg)))
        except (BrokenPipeError, OSError):
            return


class _Worker:
    """One worker process and its pipe; replies are kept by request number until asked for."""

    def __init__(self, ctx, models: dict[int, SloshModel]) -> None:
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_serve, args=(child, models), daemon=True, name="railslosh-cfd-wagon")
        self.proc.start()
        child.close()
        self.seq, self.replies = 0, {}

    def send(self, op: str, key: int, arg: Any = None) -> int:
        self.seq += 1
        try:
            self.conn.send((self.seq, op, key, arg))
        except (BrokenPipeError, OSError):
            pass  # it died: the reply's wait says so
        return self.seq

    def reply(self, seq: int) -> tuple[str, Any] | None:
        """The reply to request ``seq``; None: the worker died first."""
        while seq not in self.replies:
            ready = wait([self.conn, self.proc.sentinel])
            if self.conn in ready:
                try:
                    n, status, value = self.conn.recv()
                except (EOFError, OSError):
                    return None
                self.replies[n] = (status, value)
            else:  # only the process's sentinel: it has exited and sent nothing more
                return None
        return self.replies.pop(seq)

    def lost(self) -> str:
        """What happened to the worker that did not reply: its exit."""
        code = self.proc.exitcode
        if code is None:
            self.proc.join(1.0)
            code = self.proc.exitcode
        return f"(pid {self.proc.pid}) died (exit {code})"

    def close(self, timeout: float = 5.0) -> None:
        try:
            self.conn.send(None)
        except (BrokenPipeError, OSError):
            pass
        self.proc.join(timeout)
        if self.proc.is_alive():
            self.proc.kill()  # it ignores SIGTERM
            self.proc.join()
        self.conn.close()


class RemoteSlosh:
    """A wagon's slosh model living in a worker (module docstring): the ``SloshModel`` calls
    ``_Wagon`` makes after its set-up, plus ``submit`` / ``result``."""

    def __init__(self, local: SloshModel, worker: _Worker, key: int, label: str) -> None:
        self.name, self.exchanges, self.extra_outputs = local.name, local.exchanges, local.extra_outputs
        self.frozen, self.wagon_frozen = local.frozen, local.wagon_frozen
        self._remainder = type(local).remainder  # static: the frozen liquid's loads
        self.worker, self.key, self.label = worker, key, label
        self.t = 0.0  # the last time the worker was known alive at, s

    @property
    def pid(self) -> int | None:
        """The worker's process id (None on a Dask cluster)."""
        proc = getattr(self.worker, "proc", None)
        return None if proc is None else proc.pid

    @property
    def mass(self) -> float:
        return self.frozen.mass

    def remainder(self, loads: Loads, state) -> Loads:
        return self._remainder(self, loads, state)

    def submit(self, motion: TankMotion) -> tuple[int, float]:
        """Send the step's tank motion; the handle for ``result``."""
        return self.worker.send("advance", self.key, motion), motion.t0

    def result(self, handle: tuple[int, float]) -> Loads:
        """The step's loads (waits for the worker)."""
        seq, t0 = handle
        out = self._call(seq, t0)
        self.t = t0
        return out

    def advance(self, motion: TankMotion) -> Loads:
        return self.result(self.submit(motion))

    def checkpoint(self) -> Any:
        return self._call(self.worker.send("checkpoint", self.key), self.t)

    def restore(self, saved: Any) -> None:
        self._call(self.worker.send("restore", self.key, saved), self.t)

    def diagnostics(self) -> dict[str, float]:
        return self._call(self.worker.send("diagnostics", self.key), self.t)

    def _call(self, seq: int, t: float) -> Any:
        r = self.worker.reply(seq)
        if r is None:
            raise NumericalError(f"{self.label}'s CFD worker {self.worker.lost()}", t, ADVICE)
        status, value = r
        if status == "ok":
            return value
        kind, what, te, advice = value
        if kind == "numerical":
            raise NumericalError(f"{self.label}: {what}", te, advice)
        raise NumericalError(f"{self.label}'s CFD worker failed: {what}", t, advice)


class WagonPool:
    """``workers`` processes holding the given slosh models (round robin); ``proxies[k]``
    drives ``models[k]``. ``close()`` ends them (also at the parent's exit: daemons)."""

    def __init__(self, models: list[SloshModel], labels: list[str], workers: int) -> None:
        n = max(1, min(workers, len(models)))
        ctx = multiprocessing.get_context("spawn")
        shares: list[dict[int, SloshModel]] = [{} for _ in range(n)]
        for k, m in enumerate(models):
            shares[k % n][k] = m
        added = {k: "1" for k in THREAD_VARS if k not in os.environ}
        os.environ.update(added)  # a spawned process takes the environment at its start
        self.workers: list[_Worker] = []
        try:
            for share in shares:
                self.workers.append(_Worker(ctx, share))
        except BaseException:
            self.close()
            raise
        finally:
            for k in added:
                os.environ.pop(k, None)
        self.proxies = [RemoteSlosh(m, self.workers[k % n], k, lab)
                        for k, (m, lab) in enumerate(zip(models, labels, strict=True))]

    def close(self) -> None:
        workers, self.workers = self.workers, []
        for w in workers:
            w.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass
