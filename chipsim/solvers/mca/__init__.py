"""Movable cellular automata (seed 3.4, 6.6): pair states, pair laws, collisions, calibration.

(``chipsim/__init__.py`` sets ``OMP_WAIT_POLICY=PASSIVE`` for all numba kernels.)
"""

from chipsim.solvers.mca.solver import MCASolver

__all__ = ["MCASolver"]
