"""Solvers by name: ``SOLVERS[spec.method]`` ("SPH", "MCA"), plus "gravity" (no interaction).

A new solver is one module and one line here (``chipsim.solvers``' docstring). A method or a
solver name without an entry is an error.
"""

from __future__ import annotations

from chipsim.errors import ChipSimError
from chipsim.solvers.base import GravitySolver
from chipsim.solvers.mca import MCASolver
from chipsim.solvers.sph.solver import SPHSolver

SOLVERS = {"gravity": GravitySolver, "SPH": SPHSolver, "MCA": MCASolver}


def solver_for(spec, name: str | None = None):
    """(registry name, solver class, note) for a spec: the solver ``name`` if given (a registry
    key or a class's ``name``), else the one of the spec's method (``sceneType`` before the
    ``_``). Raises ChipSimError for a name or method that has no solver."""
    if name is not None:
        for key, cls in SOLVERS.items():
            if name in (key, cls.name):
                return key, cls, ""
        raise ChipSimError(f"unknown solver '{name}'; known: {', '.join(SOLVERS)}")
    cls = SOLVERS.get(spec.method)
    if cls is None:
        where = f"{spec.source}: " if getattr(spec, "source", None) else ""
        raise ChipSimError(f"{where}sceneType: no solver for the method '{spec.method}' of "
                           f"{spec.scene_type}; solvers: {', '.join(SOLVERS)}")
    return spec.method, cls, ""
