"""Movable cellular automata (seed 3.4, 6.6): pair states, pair laws, collisions, calibration.

Threads that wait for work sleep instead of spinning (``OMP_WAIT_POLICY=PASSIVE``, unless the
environment says otherwise; it must be set before numba starts its OpenMP threads): on a shared
or loaded machine, spinning threads take the cores from the ones that work, and a parallel step
of the seed's cutting scene took 5 times as long as a serial one (23 ms against 4.8 ms per step;
passive: 3.9 ms).
"""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from chipsim.solvers.mca.solver import MCASolver  # noqa: E402

__all__ = ["MCASolver"]
