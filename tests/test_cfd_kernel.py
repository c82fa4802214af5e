"""The CFD kernels' serial and parallel forms (railslosh/slosh/cfd/kernel.py): the thread context
picks one, and on one thread both give the same numbers bit for bit, through steps of an
asymmetric two-phase case that uses every kernel of a run (reductions included)."""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Iterator
from contextlib import contextmanager

import numba
import numpy as np
import pytest

import railslosh.slosh.cfd as cfd
from railslosh.slosh.base import TankMotion, TankState
from railslosh.slosh.cfd import CFDModel, SolverSettings, tank_grid
from railslosh.slosh.cfd import kernel as K
from railslosh.tank.cylinder import CylinderTank

G = 9.81


def _kernels() -> list[K.ParallelKernel]:
    out = []
    for info in pkgutil.iter_modules(cfd.__path__):
        mod = importlib.import_module(f"railslosh.slosh.cfd.{info.name}")
        out += [v for v in vars(mod).values() if isinstance(v, K.ParallelKernel) and v.__module__ == mod.__name__]
    return out


def test_every_prange_kernel_has_both_forms() -> None:
    ks = _kernels()
    assert len(ks) >= 35
    for k in ks:
        assert not k.serial.targetoptions.get("parallel") and k.parallel.targetoptions["parallel"]
        assert k.serial.targetoptions["error_model"] == "numpy"  # as in the parfor gufunc
        assert k.serial.py_func.__code__ is k.parallel.py_func.__code__
        assert k.serial.py_func.__qualname__ == k.__qualname__ + ".serial"  # its own cache entry


def test_the_thread_context_picks_the_form() -> None:
    called = []

    class _Rec:
        def __init__(self, name: str) -> None:
            self.name = name

        def __call__(self, *a):
            called.append(self.name)

    k = K.ParallelKernel(lambda x: x)
    k.forms = (_Rec("serial"), _Rec("parallel"))
    before = numba.get_num_threads()
    with K.threads(1):
        k(0)
        assert numba.get_num_threads() == 1
        with K.threads(min(2, numba.config.NUMBA_NUM_THREADS)):
            k(0)
        k(0)
    assert numba.get_num_threads() == before
    k(0)  # outside a context: the parallel form on numba's threads
    two = "parallel" if numba.config.NUMBA_NUM_THREADS > 1 else "serial"
    assert called == ["serial", two, "serial", "parallel"]


def _steps(parallel: bool, monkeypatch: pytest.MonkeyPatch) -> list[np.ndarray]:
    """Twelve exchange steps of a lopsided cylinder (fill 0.85, the two-phase air, braking with
    a lateral and a yaw component) on one thread in the given form."""
    from railslosh.slosh.cfd import solver

    @contextmanager
    def pinned(n: int) -> Iterator[None]:  # the solver's context, on one thread in this form
        before, form = numba.get_num_threads(), K._form[0]
        numba.set_num_threads(1)
        K._form[0] = int(parallel)
        try:
            yield
        finally:
            numba.set_num_threads(before)
            K._form[0] = form

    monkeypatch.setattr(solver, "threads", pinned)
    grid = tank_grid(CylinderTank(0.6, 1.5), cells=900)
    m = CFDModel(grid, 0.85, 1000.0, 1e-3, G, settings=SolverSettings(gas="air"))

    def st(t: float) -> TankState:
        a = 3.0 * min(t / 0.05, 1.0)
        return TankState(np.array([a, 0.4 * a, G]), np.array([0.0, 0.0, 0.02 * a]), np.array([0.0, 0.0, 0.1]))

    m.initialize(TankState.at_rest(G))
    loads = [m.advance(TankMotion(i * 0.01, 0.01, st(i * 0.01), st((i + 1) * 0.01))) for i in range(12)]
    s = m.solver
    return [np.concatenate([lo.force, lo.moment]) for lo in loads] + [s.f, *s.vel, s.p, s.pg]


@pytest.mark.timeout(600)
def test_serial_and_parallel_forms_agree_bitwise(monkeypatch: pytest.MonkeyPatch) -> None:
    serial, parallel = _steps(False, monkeypatch), _steps(True, monkeypatch)
    assert np.abs(serial[-5]).max() > 0.0  # something moved
    for a, b in zip(serial, parallel, strict=True):
        assert np.array_equal(a, b)
