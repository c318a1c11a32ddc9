"""Serial and parallel twins of the SPH kernels.

A numba parallel region costs a few microseconds to start and, on a machine whose cores are
busy with other work (a GUI thread, other jobs), every region waits for its slowest thread:
on small scenes the serial loop is faster and more predictable. ``@twin`` compiles a kernel
twice, with ``parallel=True`` (``prange`` over particles, each thread writing only its own
particle) and as a plain loop, both ``nogil`` (a GUI thread keeps running), and calling the
twin picks the parallel version when the scene has at least ``SERIAL_BELOW`` working (free)
particles (``set_work``; otherwise the size of the first argument). Both versions compute
exactly the same numbers (per-particle sums in the same order), so the choice never changes a
result.
"""

from __future__ import annotations

import types

from numba import njit

#: scenes with fewer particles run the serial kernels
SERIAL_BELOW = 4000


class Twin:
    """A kernel compiled serial (``.serial``) and parallel (``.parallel``)."""

    def __init__(self, fn):
        self.parallel = njit(cache=True, parallel=True, nogil=True)(fn)
        clone = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + "_serial",
                                   fn.__defaults__, fn.__closure__)
        clone.__qualname__ = fn.__qualname__ + "_serial"
        clone.__doc__ = fn.__doc__
        self.serial = njit(cache=True, nogil=True)(clone)
        self.__doc__ = fn.__doc__
        self.__name__ = fn.__name__
        self.__wrapped__ = fn

    def __call__(self, *args):
        n = _WORK[0] if _WORK[0] >= 0 else args[0].shape[0]
        if n >= SERIAL_BELOW:
            return self.parallel(*args)
        return self.serial(*args)

    def pick(self, n: int):
        """The version a scene of ``n`` particles uses."""
        return self.parallel if n >= SERIAL_BELOW else self.serial


def twin(fn) -> Twin:
    return Twin(fn)


#: the number of particles that do work (free particles), set by the solver; -1: use the size
#: of the first argument. Process-wide: with two solvers in one process the last one started
#: decides, which changes only the speed (both versions give the same numbers).
_WORK = [-1]


def set_work(n: int) -> None:
    """Choose serial or parallel kernels by ``n`` working particles (see ``SERIAL_BELOW``)."""
    _WORK[0] = int(n)
