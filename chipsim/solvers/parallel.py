"""Serial and parallel twins of the solvers' kernels (SPH, MCA, the shared and contact kernels).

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

import math
import types

from numba import njit

#: scenes with fewer particles run the serial kernels
SERIAL_BELOW = 4000


class Twin:
    """A kernel compiled serial (``.serial``) and parallel (``.parallel``)."""

    def __init__(self, fn, **options):
        self.parallel = njit(cache=True, parallel=True, nogil=True, **options)(fn)
        clone = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + "_serial",
                                   fn.__defaults__, fn.__closure__)
        clone.__qualname__ = fn.__qualname__ + "_serial"
        clone.__doc__ = fn.__doc__
        self.serial = njit(cache=True, nogil=True, **options)(clone)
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


def twin(fn=None, **options):
    """``@twin`` or ``@twin(**njit_options)`` (e.g. ``fastmath={"contract"}``: fused
    multiply-adds, the same in both versions)."""
    if fn is None:
        return lambda f: Twin(f, **options)
    return Twin(fn, **options)


#: the number of particles that do work (free particles), set by the solver; -1: use the size
#: of the first argument. Process-wide: with two solvers in one process the last one started
#: decides, which changes only the speed (both versions give the same numbers).
_WORK = [-1]


def set_work(n: int) -> None:
    """Choose serial or parallel kernels by ``n`` working particles (see ``SERIAL_BELOW``)."""
    _WORK[0] = int(n)


#: ``ModeChooser``: probe the other version once every this many calls (times the ratio of
#: its measured cost to the current one's, so that probing a slow version costs at most about
#: 2/PROBE_EVERY of the run), and at most every PROBE_MAX calls
PROBE_EVERY = 100
PROBE_MAX = 2000


class ModeChooser:
    """Run a group of twin kernels serial or parallel, whichever is faster on this machine now.

    A parallel region waits for its slowest thread: when another process keeps one of the
    cores busy, the scheduler parks one thread of every region for up to a time slice, and the
    parallel version of a small scene can be several times slower than the serial one (a 2D
    Taylor bar of 1,400 particles on 2 cores: 0.1 M particle-steps/s parallel under load
    against 0.7 M serial). The caller times each evaluation (``record``); the chooser keeps a
    moving average of each version's wall time and picks the faster (``pick``), trying the
    other one now and then (two calls in a row, the first not counted: waking sleeping threads
    or a cold cache), so it follows the load as it changes. Both versions of a twin compute the
    same numbers, so the choice never changes a result, only the speed.
    """

    def __init__(self, parallel: bool):
        import numba
        self._threads = numba.get_num_threads
        self.mode = 1 if parallel else 0          # 0 serial, 1 parallel
        self.cost = [math.inf, math.inf]          # moving average [s] per call, by mode
        self.calls = 0
        self.next_probe = 4                       # (the first call compiles: not timed)
        self._probe = 0                           # calls left in the current probe
        self._timed = False                       # this call is timed

    def pick(self) -> bool:
        """True: run the parallel versions this call (one thread: always serial)."""
        self._timed = False
        if self._threads() < 2:
            return False
        self.calls += 1
        self._timed = self.calls > 1
        if self._probe == 0 and self.calls >= self.next_probe:
            self._probe = 2
        return (self.mode == 0) if self._probe else (self.mode == 1)

    def record(self, seconds: float) -> None:
        """The wall time [s] of the kernels of the call ``pick`` was asked for."""
        if not self._timed:
            return
        if self._probe:
            self._probe -= 1
            if self._probe == 1:
                return                             # the probe's first call: not counted
            m = 1 - self.mode
            c = self.cost[m]
            self.cost[m] = seconds if not math.isfinite(c) else 0.5 * (c + seconds)
            if self.cost[m] < self.cost[self.mode]:
                self.mode = m
            cur, other = self.cost[self.mode], self.cost[1 - self.mode]
            ratio = other / cur if (math.isfinite(other) and cur > 0.0) else 1.0
            self.next_probe = self.calls + int(min(PROBE_MAX, PROBE_EVERY * max(1.0, ratio)))
            return
        m = self.mode
        c = self.cost[m]
        if seconds > 2.0 * self.cost[1 - m]:
            # this call took twice the other version's estimate (another process took a
            # core): a new regime, so restart the average here and try the other version at
            # once rather than after the moving average has caught up
            self.cost[m] = seconds
            self.next_probe = min(self.next_probe, self.calls + 1)
            return
        self.cost[m] = seconds if not math.isfinite(c) else 0.9 * c + 0.1 * seconds
        if self.cost[1 - m] < self.cost[m]:
            # the current version got slower than the other's last estimate: try it soon
            self.next_probe = min(self.next_probe, self.calls + PROBE_EVERY)
