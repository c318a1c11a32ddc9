"""Solvers by name: ``SOLVERS[spec.method]``."""

from __future__ import annotations

from chipsim.solvers.base import GravitySolver

SOLVERS = {"gravity": GravitySolver}


def solver_for(spec):
    """The solver class for a spec's method, and a note if it falls back to gravity only."""
    cls = SOLVERS.get(spec.method)
    if cls is None:
        return GravitySolver, (f"the {spec.method} solver is not implemented yet: the run "
                               "integrates gravity only (no particle interaction)")
    return cls, ""
