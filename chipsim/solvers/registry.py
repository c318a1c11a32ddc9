"""Solvers by name: ``SOLVERS[spec.method]`` ("SPH", "MCA"), plus "gravity" (no interaction)."""

from __future__ import annotations

from chipsim.errors import ChipSimError
from chipsim.solvers.base import GravitySolver
from chipsim.solvers.mca import MCASolver
from chipsim.solvers.sph.solver import SPHSolver

SOLVERS = {"gravity": GravitySolver, "SPH": SPHSolver, "MCA": MCASolver}


def solver_for(spec, name: str | None = None):
    """(registry name, solver class, note) for a spec: the solver ``name`` if given, else the
    one of the spec's method; a method without a solver falls back to gravity only."""
    if name is not None:
        for key, cls in SOLVERS.items():
            if name in (key, cls.name):
                return key, cls, ""
        raise ChipSimError(f"unknown solver '{name}'; known: {', '.join(SOLVERS)}")
    cls = SOLVERS.get(spec.method)
    if cls is None:
        return "gravity", GravitySolver, (f"the {spec.method} solver is not implemented yet: "
                                          "the run integrates gravity only")
    return spec.method, cls, ""
