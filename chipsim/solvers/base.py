"""The Solver contract and the pieces every solver shares: leapfrog, gravity, fixed particles.

A step of ``Simulation`` (kick-drift-kick leapfrog, Verlet 1967; velocity Verlet form):

    solver.kick(dt/2)    v += a dt/2 (free particles)
    solver.drift(dt)     x += v dt (fixed particles move with their prescribed velocity)
    solver.pre_step      (neighbours, links)
    solver.step          (forces -> a)
    solver.kick(dt/2)    v += a dt/2
    solver.post_step     (fracture, pair state)

then ``dt`` for the next step from ``solver.stable_dt``. ``Solver.advance(state, n,
after_step)`` runs ``n`` such steps (``Simulation.step`` passes its bookkeeping as
``after_step``: the moving bodies' work, the blow-up checks, the next ``dt``); ``sync`` is a
no-op, the arrays live in ``state`` (``chipsim.solvers``' docstring).

The solver knows nothing of Qt or files. Kernels are numba functions over plain arrays, each
thread writing only its own particle; kick, drift and gravity are ``shared_kernels``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from chipsim.solvers import timestep
from chipsim.solvers.shared_kernels import drift, gravity, kick


@njit(cache=True, parallel=True, nogil=True)
def max_speed(v, fixed):
    """max |v_i| over all particles [m/s] (fixed ones included: a moving tool counts)."""
    n, d = v.shape
    best = np.zeros(n)
    for i in prange(n):
        s = 0.0
        for k in range(d):
            s += v[i, k] * v[i, k]
        best[i] = s
    return math.sqrt(best.max()) if n else 0.0


class Solver:
    """Base solver: gravity per material, leapfrog, fixed particles, automatic time step.

    Subclasses add forces in ``step`` (calling ``super().step`` first for gravity) and pair
    state in ``pre_step``/``post_step``. ``notes`` lists what the solver skips, for the run log.
    """

    name = "base"
    #: the scene's implicit rigid surfaces (``chipsim.solvers.contact.RigidSurfaces``) when the
    #: solver models fixed rigid bodies that way, else None; ``rigid_forces.csv`` reads their
    #: per-step force history. The force on a body is read with ``body_forces``, not here.
    surfaces = None
    #: the scene's bodies by state body index (``SolverContract.bodies``), set by
    #: ``Simulation`` before ``init``
    bodies = ()
    #: the per-particle arrays of ``state.extra`` the solver offers to viewers and files
    #: (``SolverContract.fields``; set by ``init``): the base solver writes none, it offers
    #: those the scene brought
    fields: tuple[str, ...] = ()
    #: the neighbour search radius [m] the viewers' grid view draws (``SolverContract``; set by
    #: ``init``: the project's ``smoothingLength``, 0 where it has none)
    search_radius = 0.0

    def body_forces(self, state) -> dict[int, np.ndarray]:
        """The force on every fixed or rigid body, the one way to read it (recorders, sweep
        metrics, the GUI plotter go through ``Simulation.body_forces``).

        Returns ``{state body index: (3,) float64}`` [N; N per metre of depth in 2D]: the
        force the free particles exerted on the body in the last force evaluation (the
        reaction of the pair or contact forces on its particles, or the rigid-surface contact
        force), z = 0 in 2D. A fixed body the solver cannot account for is absent (reported as
        NaN, never as a made-up zero). The base solver reports none."""
        return {}

    def energy_input(self, state) -> float:
        """Energy [J] the model itself put into the particles since ``init``, outside the
        forces' work (MCA: the potential of links as they form); the blow-up detector counts
        it as work done (``chipsim.simulation``). The base solver puts none in."""
        return 0.0

    def init(self, state, spec, resume: bool = False) -> None:
        self.spec = spec
        self.g = np.array([spec.materials[n].gravity for n in state.material_names], np.float64)
        self.free = int((~state.fixed).sum())
        self.moving_fixed = bool(np.any(state.v[state.fixed] != 0.0)) if state.n else False
        self.spacing = float(min(m.sampleDistance for m in spec.materials.values()))
        # waves travel in the free material; fixed particles (floors, tools) carry none
        free_materials = np.unique(state.material[~state.fixed])
        mats = [spec.materials[state.material_names[k]] for k in free_materials]
        self.speed = max((timestep.signal_speed(m) for m in mats), default=0.0)
        self.notes = []
        if not np.any(self.g):
            self.notes.append("gravity is zero for every material: no gravity kernel")
        if self.free < state.n:
            self.notes.append(f"{state.n - self.free} fixed particles are not integrated")
        self.fixed_warned = False
        try:
            self.search_radius = float(spec["smoothingLength"] or 0.0)
        except KeyError:
            self.search_radius = 0.0
        # what the scene brought in state.extra; a solver that adds arrays declares again
        self.declare_fields(state)

    def declare_fields(self, state) -> None:
        """``fields``: the per-particle arrays the solver keeps in ``state.extra`` at the end
        of its ``init`` (what it writes there is what it offers viewers and files)."""
        n = state.n
        self.fields = tuple(k for k, a in state.extra.items()
                            if np.ndim(a) >= 1 and np.shape(a)[0] == n)

    def advance(self, state, n: int, after_step=None) -> None:
        """``n`` leapfrog steps (module docstring) on ``state``; after each, the clock moves
        (``state.time += dt``, ``state.step += 1``) and ``after_step(dt)`` runs (the caller's
        bookkeeping: ``Simulation`` counts the moving bodies' work, runs the blow-up checks and
        puts the next step into ``state.dt``; without it ``state.dt`` stays). A solver that
        keeps its arrays off the host overrides this (and ``sync``)."""
        for _ in range(n):
            dt = state.dt
            self.kick(state, 0.5 * dt)
            self.drift(state, dt)
            self.pre_step(state)
            self.step(state)
            self.kick(state, 0.5 * dt)
            self.post_step(state)
            state.time += dt
            state.step += 1
            if after_step is not None:
                after_step(dt)

    def sync(self, state) -> None:
        """Make ``state`` current before anything reads it: nothing to do, the arrays live in
        ``state`` on the host."""

    def kick(self, state, dt_half: float) -> None:
        """Half-step velocity update of the free particles (solvers with rotations extend it)."""
        kick(state.v, state.a, state.fixed, dt_half)

    def drift(self, state, dt: float) -> None:
        """Full-step position update (fixed particles move with their prescribed velocity)."""
        drift(state.x, state.v, dt)

    def pre_step(self, state) -> None:
        pass

    def step(self, state) -> None:
        """Accelerations of all particles into ``state.a``."""
        if np.any(self.g):
            gravity(state.a, state.material, state.fixed, self.g)
        else:
            state.a[:] = 0.0

    def post_step(self, state) -> None:
        pass

    def stable_dt(self, state) -> float:
        """Largest stable step for the current state [s] (acoustic CFL with the P-wave speed)."""
        vmax = max_speed(state.v, state.fixed)
        return timestep.acoustic_dt(self.spacing, self.speed, vmax, self.spec["courantNumber"])

    def energy(self, state) -> dict:
        """Energies in joules: kinetic of the free particles, gravitational potential."""
        free = ~state.fixed
        m = state.m[free]
        kinetic = 0.5 * float(np.sum(m * np.sum(state.v[free] ** 2, axis=1)))
        g = self.g[state.material[free]]
        potential = float(np.sum(m * g * state.x[free, 1]))
        return {"kinetic": kinetic, "gravitational": potential, "elastic": 0.0,
                "total": kinetic + potential}


class GravitySolver(Solver):
    """Gravity, leapfrog and fixed particles only: no particle interaction.

    The stand-in until the SPH and MCA solvers exist; it exercises the step loop, time step,
    outputs and state files.
    """

    name = "gravity"

    def body_forces(self, state) -> dict[int, np.ndarray]:
        """No particle interaction: nothing acts on a fixed body, every force is zero."""
        if state.n == 0:
            return {}
        held = state.fixed | state.boundary
        return {int(b): np.zeros(3) for b in np.unique(state.body)
                if held[state.body == b].all()}
