"""The CFD wagons of a train on a Dask cluster (``railslosh run TRAIN.toml --scheduler ADDRESS``,
docs/train.md, "Parallel CFD wagons").

The same protocol as the local processes of ``train_workers``: each wagon's liquid lives in a
worker and is driven through a ``train_workers.RemoteSlosh`` proxy; only the tank motion goes
out and the loads come back. Here a worker is a Dask actor (``_Holder``) on one of the
cluster's workers, holding its share of the wagons (round robin over the workers the scheduler
knows when the run starts); ``_ActorWorker`` gives it ``train_workers._Worker``'s
``send`` / ``reply`` interface. Requests to one actor run one after the other on its worker;
different workers run at the same time. A worker lost mid-run stops the run with one line
naming the wagon (``RemoteSlosh``). Start the workers with one thread and one Numba thread
(``NUMBA_NUM_THREADS=1 dask worker ADDRESS --nthreads 1``) so that they do not compete.
"""

from __future__ import annotations

from typing import Any

from .errors import ScenarioError
from .slosh.base import SloshModel
from .train_workers import RemoteSlosh, answer


def connect(scheduler: str, setting: str = "--scheduler", timeout: float = 10.0) -> Any:
    """A ``distributed.Client`` of the Dask scheduler at ``scheduler``; ScenarioError naming
    ``setting`` when Dask is missing or the scheduler does not answer within ``timeout`` s."""
    try:
        from distributed import Client
    except ImportError:
        raise ScenarioError(setting, scheduler,
                            "needs the optional Dask extra: pip install 'railslosh[dask]'") from None
    try:
        return Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ScenarioError(setting, scheduler, f"cannot connect: {exc}") from None


class _Holder:
    """The Dask actor: a worker's share of the wagons' slosh models, answering requests as
    ``train_workers.answer`` does."""

    def __init__(self, models: dict[int, SloshModel]) -> None:
        self.models = models

    def call(self, op: str, key: int, arg: Any) -> tuple[str, Any]:
        return answer(self.models, op, key, arg)


class _ActorWorker:
    """``train_workers._Worker``'s interface on a ``_Holder`` actor placed on worker ``address``."""

    def __init__(self, client, models: dict[int, SloshModel], address: str) -> None:
        fut = client.submit(_Holder, models, actor=True, workers=[address], allow_other_workers=False, pure=False)
        self.actor, self.seq, self.pending = fut.result(), 0, {}
        self.address = address

    def send(self, op: str, key: int, arg: Any = None) -> int:
        self.seq += 1
        try:
            self.pending[self.seq] = self.actor.call(op, key, arg)
        except Exception:  # noqa: BLE001 - the worker is gone: the reply says so
            self.pending[self.seq] = None
        return self.seq

    def reply(self, seq: int) -> tuple[str, Any] | None:
        """The reply to request ``seq``; None: the worker (or the scheduler) was lost first."""
        fut = self.pending.pop(seq, None)
        if fut is None:
            return None
        try:
            return fut.result()
        except Exception:  # noqa: BLE001 - lost worker, closed comm, cancelled actor
            return None

    def lost(self) -> str:
        """What happened to the worker that did not reply."""
        return f"on the Dask worker {self.address} was lost"

    def close(self) -> None:
        self.actor, self.pending = None, {}


class DaskWagonPool:
    """The wagons' slosh models as actors on the cluster at ``scheduler`` (round robin over its
    workers); ``proxies[k]`` drives ``models[k]``. ``close()`` releases the actors and the client."""

    def __init__(self, models: list[SloshModel], labels: list[str], scheduler: str) -> None:
        self.client = connect(scheduler)
        try:
            workers = sorted(self.client.scheduler_info()["workers"])
            if not workers:
                raise ScenarioError("--scheduler", scheduler, "the cluster has no workers")
            n = min(len(workers), len(models))
            shares: list[dict[int, SloshModel]] = [{} for _ in range(n)]
            for k, m in enumerate(models):
                shares[k % n][k] = m
            self.workers = [_ActorWorker(self.client, share, addr)
                            for share, addr in zip(shares, workers, strict=False)]
        except BaseException:
            self.client.close()
            raise
        self.proxies = [RemoteSlosh(m, self.workers[k % n], k, lab)
                        for k, (m, lab) in enumerate(zip(models, labels, strict=True))]

    def close(self) -> None:
        for w in getattr(self, "workers", []):
            w.close()
        self.workers = []
        if getattr(self, "client", None) is not None:
            self.client.close()
            self.client = None
