"""Solvers: the physics of a run, behind one contract (``SolverContract``).

``chipsim.simulation.Simulation`` owns the ``State`` and one solver and uses only the members
of ``SolverContract``, in this order:

    solver.bodies = scene bodies          before init: by state body index (``bodies``)
    solver.init(state, spec, resume)      once: from the scene's arrays and the project
    solver.pre_step(state)                (a new run: a first force evaluation)
    solver.step(state)
    solver.advance(state, n, after_step)  n steps of kick-drift-kick leapfrog (Verlet 1967;
                                          ``base.Solver.advance``), each one
        solver.kick(state, dt / 2)        v += a dt/2 (free particles)
        solver.drift(state, dt)           x += v dt (fixed particles move as prescribed)
        solver.pre_step(state)            neighbours, links
        solver.step(state)                forces -> state.a (and what the body forces read)
        solver.kick(state, dt / 2)
        solver.post_step(state)           fracture, pair state
        time += dt, step += 1, after_step(dt)
                                          Simulation's bookkeeping: the moving bodies' work
                                          (``body_forces``), the blow-up checks (after
                                          ``sync``), the next dt (``stable_dt``)
    solver.sync(state)                    before anything reads ``state``

and, between steps, ``energy(state)`` (series, the blow-up detector), ``body_forces(state)``
(the force on every fixed or rigid body: ``series.csv``, sweeps, the GUI plotter, the
detector's work), ``energy_input(state)`` (energy the model itself puts in), ``fields`` (the
per-particle arrays of ``state.extra`` it offers viewers and files: the snapshot's colour
attributes), ``search_radius`` (the neighbour radius the grid view draws), ``notes`` (what the
solver skips, for the run log) and ``surfaces`` (implicit rigid surfaces, or None). Everything
a solver keeps between steps that a resumed run needs lives in ``state.extra``, ``state.pairs``
or ``state.rigid``, so that save -> load -> continue is bit-identical.

The CPU solvers keep their arrays in ``state``, on the host: ``base.Solver.advance`` is the
loop above and ``sync`` does nothing, so the contract costs them nothing. A solver that keeps
its arrays elsewhere (a GPU) overrides both: ``advance`` runs the ``n`` steps without the host
(``after_step`` still sees the clock and ``body_forces``), ``sync`` copies ``state`` back.

Adding a solver is one module and one registry line:

1. ``chipsim/solvers/<name>.py`` with a class that derives from ``base.Solver`` (leapfrog and
   ``advance``, ``sync``, gravity, fixed particles, the acoustic time step and the kinetic and
   gravitational energy come with it) and overrides what its physics changes: ``step``
   (forces into ``state.a``), ``energy``, ``body_forces``, ``stable_dt``, and ``init`` for its
   own state (calling ``super().init`` first, and ``self.declare_fields(state)`` last when it
   writes arrays into ``state.extra`` for the viewers);
2. one entry in ``chipsim/solvers/registry.py``: ``SOLVERS["NAME"] = NameSolver``.

It then runs with ``Simulation.from_file(path, solver="NAME")`` (or for every project whose
``sceneType`` method is ``NAME``), through every front end and recorder, and a state file it
wrote resumes with it. ``tests/unit/tiny_solver.py`` is such a module, and
``tests/unit/test_solver_contract.py`` registers and runs it. A method or solver name without a
registered solver is an error (``registry.solver_for``), not a silent fallback.

The numba kernels follow ``DESIGN.md``: module-level ``@njit(cache=True)`` functions over plain
arrays, each thread writing only its own particle, no Python objects in the step loop. Kernels
with a serial and a parallel variant (chosen by the amount of work) are ``parallel.twin``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

if TYPE_CHECKING:                                   # annotations only: no import cycle
    from collections.abc import Callable, Sequence

    import numpy as np

    from chipsim.project import ProjectSpec
    from chipsim.state import State


@runtime_checkable
class SolverContract(Protocol):
    """What ``Simulation`` needs of a solver (module docstring). ``base.Solver`` implements it
    all; ``isinstance(solver, SolverContract)`` checks that the methods are there."""

    #: registry-independent display name ("SPH", "MCA", ...)
    name: str
    #: what the solver skips or assumes, for the run log (filled by ``init``)
    notes: list[str]
    #: the scene's implicit rigid surfaces (``contact.RigidSurfaces``), or None
    surfaces: object | None
    #: the scene's bodies by state body index, set by ``Simulation`` before ``init`` (empty
    #: for a state without a scene): anything with ``name``, ``material``, ``role``,
    #: ``fixed``, ``boundary`` and ``shape`` (``chipsim.generator.scenes.BodyInfo``, not
    #: imported: the solvers know nothing of the generator). The rigid surfaces are built from
    #: their shapes.
    bodies: Sequence[object]
    #: names of the per-particle arrays of ``state.extra`` the solver offers to viewers and
    #: files (the snapshot's fields and colour attributes), set by ``init``
    fields: tuple[str, ...]
    #: the neighbour search radius [m] (the viewers' grid view), set by ``init``
    search_radius: float

    def init(self, state: State, spec: ProjectSpec, resume: bool = False) -> None:
        """Set up from the scene's state and the validated project; ``resume``: the state
        comes from a state file (keep its pair state, do not re-derive it)."""

    def advance(self, state: State, n: int,
                after_step: Callable[[float], None] | None = None) -> None:
        """``n`` steps (the module docstring's loop); after each the clock moves and
        ``after_step(dt)`` runs."""

    def sync(self, state: State) -> None:
        """Make ``state`` current for its readers (a no-op where the arrays live in it)."""

    def kick(self, state: State, dt_half: float) -> None:
        """``v += a dt/2`` for the free particles [m/s]."""

    def drift(self, state: State, dt: float) -> None:
        """``x += v dt`` [m]; fixed particles move with their prescribed velocity."""

    def pre_step(self, state: State) -> None:
        """Neighbour lists, links: what the force evaluation needs at the new positions."""

    def step(self, state: State) -> None:
        """The force evaluation: accelerations into ``state.a`` [m/s^2]."""

    def post_step(self, state: State) -> None:
        """Fracture, pair state: what changes after the second kick."""

    def stable_dt(self, state: State) -> float:
        """Largest stable step for the current state [s] (inf when nothing limits it)."""

    def energy(self, state: State) -> dict[str, float]:
        """Energies [J] by component, with ``total``."""

    def body_forces(self, state: State) -> dict[int, np.ndarray]:
        """``{state body index: (3,) force [N]}`` on every fixed or rigid body the solver
        accounts for, from the last force evaluation (2D: per metre of depth)."""

    def energy_input(self, state: State) -> float:
        """Energy [J] the model itself put in since ``init``, outside the forces' work."""
