"""CFD kernels compiled two ways from one source: serial, and parallel over numba's threads.

Numba's parallel transform (the parfor passes, one gufunc per ``prange`` loop) about doubles a
kernel's compile time, and it pays only on grids that run on several threads
(``SolverSettings.parallel_cells``; the main job's grid runs on one). A :func:`parallel_kernel`
holds both dispatchers of one function, each compiled and cached only when first called, and
calls the one the solver's thread context (:func:`threads`) asks for, so a run on one thread
never compiles the parallel form. Outside such a context kernels run in the parallel form on
numba's threads, as before.

Both forms give the same numbers: the serial one is the same code with ``prange`` run as
``range`` and numpy's error model (the parfor gufunc's), and with one thread the parallel one
runs the whole range in order (no fast-math, so no reassociation). A ``prange`` reduction must
start from its identity (``s = 0.0``, not ``s = a``): the parallel form adds the initial value
to the loop's partial sum at the end (``tests/test_cfd_kernel.py`` checks the forms agree).

The serial twin runs without numba's reference counting (NRT) unless the kernel allocates
(``allocates=True``): with it, an ``inline="always"`` helper's array arguments take and drop a
reference in every cell, and the multigrid smoother, the projection's assemblies, the interface
reconstruction and the momentum predictor ran 5-12x slower than in the parallel form
(docs/cfd-journal.md#kernel-forms).
"""

from __future__ import annotations

import types
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numba
from numba import njit

#: the form kernels call: 0 serial, 1 parallel (outside a thread context: parallel, numba's threads).
#: One for the process, not per thread: both forms give the same numbers, a wrong one costs time.
_form = [1]


class ParallelKernel:
    """A kernel's serial and parallel dispatchers (``.serial``, ``.parallel``); calling it calls
    the one the current thread context asks for."""

    def __init__(self, func: Callable, allocates: bool = False, **options) -> None:
        self.parallel = njit(parallel=True, **options)(func)
        twin = types.FunctionType(func.__code__, func.__globals__, func.__name__, func.__defaults__,
                                  func.__closure__)
        twin.__kwdefaults__, twin.__doc__ = func.__kwdefaults__, func.__doc__
        twin.__qualname__ = f"{func.__qualname__}.serial"  # its own entry in numba's cache
        twin.__module__ = func.__module__
        # numpy's error model, the parfor gufunc's; no reference counting (NRT) unless the kernel
        # allocates: an inlined helper's array arguments take and drop a reference in every cell
        self.serial = njit(**{"error_model": "numpy", "_nrt": allocates, **options})(twin)
        self.forms = (self.serial, self.parallel)
        self.__name__, self.__qualname__, self.__module__ = func.__name__, func.__qualname__, func.__module__
        self.__doc__, self.__wrapped__ = func.__doc__, func

    def __call__(self, *args):
        return self.forms[_form[0]](*args)

    def __repr__(self) -> str:
        return f"<parallel kernel {self.__module__}.{self.__qualname__}>"


def parallel_kernel(allocates: bool = False, **options) -> Callable[[Callable], ParallelKernel]:
    """``@njit(parallel=True, **options)`` compiled as a serial and a parallel twin
    (:class:`ParallelKernel`); ``allocates``: the kernel makes arrays (the serial twin then
    keeps numba's reference counting)."""
    return lambda func: ParallelKernel(func, allocates, **options)


@contextmanager
def threads(n: int) -> Iterator[None]:
    """Run the enclosed kernels on ``n`` numba threads (the serial forms when ``n`` is 1); the
    thread count and the form before are restored on exit."""
    before, form = numba.get_num_threads(), _form[0]
    numba.set_num_threads(n)
    _form[0] = int(n > 1)
    try:
        yield
    finally:
        numba.set_num_threads(before)
        _form[0] = form
