"""Movable cellular automata (seed 3.4, 6.6): pair states, pair laws, collisions, calibration."""

from chipsim.solvers.mca.solver import MCASolver

__all__ = ["MCASolver"]
