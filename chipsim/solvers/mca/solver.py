"""The MCA solver: movable cellular automata (Psakhie et al. 1995; seed 3.4 and 6.6) in 2D and 3D.

One step of :class:`chipsim.simulation.Simulation` with this solver (kick-drift-kick leapfrog
for positions *and* rotations, seed 6.6 "Leapfrog"):

    kick(dt/2)   v += a dt/2, omega += K / J dt/2          free automata          (1 kernel)
    drift(dt)    x += v dt (also moving fixed ones), theta += omega dt; largest
                 displacement since the last pair-list build                       (1 kernel)
    pre_step     pair list rebuilt only when some automaton moved > skin / 2        (rarely)
    step         [collisions, eqs. 3.68-3.70]                                      (1 serial)
                 links + deformation angles + pair forces and torques (3.48-3.67)   (1 kernel)
                 reaction on the fixed bodies' automata (:mod:`.reactions`)          (1 kernel)
                 sums per automaton, gravity (3.65, 3.66)                           (1 kernel)
                 [dry friction, eq. 3.64, when any mu > 0; its reaction]            (2 kernels)
                 the reactions summed per fixed body                                (1 serial)
    kick(dt/2)

so a step is seven to nine compiled calls and no allocation. Fixed automata (floors, obstacles,
clamps, the tool) are never integrated and pairs of two fixed automata are never listed.

State kept in ``State`` (and therefore in state files, so save -> load -> continue is
bit-identical): ``pairs["mca"]`` (link state, deformation angles: :mod:`.links`),
``extra["omega"]`` (n, 3) angular velocity [rad/s], ``extra["theta"]`` (n, 3) accumulated
rotation angle [rad] (the integral of omega; only z in 2D), ``extra["torque"]`` (n, 3) [N m],
``extra["inertia"]`` (n,) moment of inertia [kg m^2] (sphere ``2/5 m r^2``; disc ``1/2 m r^2``
in 2D), ``extra["mca_xref"]`` positions at the last pair-list build; ``rigid["mca_bodies"]``
(nb,) the fully fixed bodies and ``rigid["mca_body_force"]`` (nb, 3) [N] the force on each in the
last force evaluation (``body_forces``, :mod:`.reactions`), so a resumed run reports it at once.

Time step (``stable_dt``): ``dt = C * 2 / (omega_max + c_max)`` with ``C`` the courantNumber,
``omega_max`` an upper bound on the highest angular frequency of the linked pairs' springs
(translations and rotations, Gershgorin, see :func:`.forces.frequency_bound`; for one spring
between two masses it is exact, ``omega = sqrt(2 k / m)``, so ``dt = C sqrt(2 m / k)``) and
``c_max`` the bound on the viscous damping rate. Leapfrog is stable for ``dt < 2 / omega``, so
``C < 1`` is the margin (C means what it means in the acoustic CFL condition: for a chain of
springs ``C * 2 / omega_max = C h / c``). It depends only on the links, masses and pair
parameters, is recomputed when links are made or broken, and stays the same after a resume.
The bound is conservative: for the seed's steel cube (7.1.1) ``2 / omega_max = 1.35e-7 s`` while
runs with random initial velocities stay stable up to about 2e-7 s and grow from 2.5e-7 s on;
the default C = 0.25 gives 3.4e-8 s there, the seed's fixed 1e-7 s is C = 0.74 (and warned about).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from chipsim.errors import ProjectError
from chipsim.solvers.base import Solver
from chipsim.solvers.mca import calibration, fracture, links, reactions
from chipsim.solvers.mca.collisions import collide
from chipsim.solvers.mca.forces import (ALPHA, EPSC, ETA, KN, KS, MU, NPAR, R0, RMAX, RMIN,
                                        SIGMA, YIELD, accumulate, complete, dry_friction,
                                        frequency_bound, pair_energy, pair_forces)
from chipsim.solvers.parallel import twin

#: Verlet skin of the pair list, as a fraction of the smallest sample distance
SKIN_FACTOR = 0.2


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _kick_one(i, v, a, omega, torque, inv_inertia, dth):
    for k in range(v.shape[1]):
        v[i, k] += a[i, k] * dth
    s = inv_inertia[i] * dth
    for k in range(3):
        omega[i, k] += torque[i, k] * s


@twin(error_model="numpy")
def _kick(v, a, omega, torque, inv_inertia, free, dth):
    """``v += a dt/2``, ``omega += K / J dt/2`` for the free automata ``free: (nf,)``."""
    for f in prange(free.shape[0]):
        _kick_one(free[f], v, a, omega, torque, inv_inertia, dth)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _drift_one(i, x, v, xref, dt):
    s = 0.0
    for k in range(x.shape[1]):
        x[i, k] += v[i, k] * dt
        dk = x[i, k] - xref[i, k]
        s += dk * dk
    return s


@twin(error_model="numpy")
def _drift(x, v, theta, omega, movers, free, xref, dt):
    """``x += v dt`` for ``movers`` (free and moving fixed automata), ``theta += omega dt`` for
    the free ones; returns ``max |x - xref|^2`` over the movers [m^2]."""
    m2 = 0.0
    for f in prange(movers.shape[0]):
        m2 = max(m2, _drift_one(movers[f], x, v, xref, dt))
    for f in prange(free.shape[0]):
        i = free[f]
        for k in range(3):
            theta[i, k] += omega[i, k] * dt
    return m2


#: parallel kernels only from this many candidate pairs on: below, one thread is faster than
#: starting a parallel region each call, and much faster on a loaded (shared) machine
PARALLEL_MIN_PAIRS = 20_000

#: the twin kernels (``chipsim.solvers.parallel.twin``: one source, compiled serial and parallel)
_TWINS = {"kick": _kick, "drift": _drift, "pairs": pair_forces, "sum": accumulate,
          "friction": dry_friction, "react": reactions.reactions}
_SERIAL = {k: t.serial for k, t in _TWINS.items()}
_PARALLEL = {k: t.parallel for k, t in _TWINS.items()}

#: names in ``state.rigid``: the fixed bodies and the force on each (``body_forces``)
BODIES_KEY = "mca_bodies"
FORCE_KEY = "mca_body_force"


class MCASolver(Solver):
    """Movable cellular automata with the seed's pair laws (``mcaPairModel: "seed"``) or pair
    springs calibrated from E and G (``"calibrated"``, :mod:`.calibration`)."""

    name = "MCA"
    #: None: parallel kernels from PARALLEL_MIN_PAIRS pairs on; 1: always serial; 2+: parallel
    threads = None

    # --- set-up -------------------------------------------------------------------------------

    def init(self, state, spec, resume: bool = False) -> None:
        super().init(state, spec, resume)
        if spec["samplingLattice"] == "cylindrical":
            # the automata's pair laws and calibration assume one particle size on a lattice
            raise ProjectError("the cylindrical lattice is for SPH scenes; MCA needs \"cubic\" "
                               "or \"hcp\"", key="samplingLattice", source=spec.source)
        self.dim = state.dim
        self.calibrated = spec["mcaPairModel"] == "calibrated"
        self.strain = spec["mcaLinkBreaking"] == "strain"
        if self.strain and not self.calibrated:
            # the critical strain sigma_f / E assumes pair springs derived from E (.fracture)
            raise ProjectError("mcaLinkBreaking \"strain\" needs mcaPairModel \"calibrated\"",
                               key="mcaLinkBreaking", source=spec.source)
        mode = spec["mcaCollisions"]
        self.collisions = mode in ("on", "always") or (mode == "auto" and not self.calibrated)
        self.collide_always = mode == "always"
        names = list(state.material_names)
        self.shear_modulus = np.array([float(spec.materials[nm].shearModulus or 0.0)
                                       for nm in names])
        with np.errstate(divide="ignore"):
            self.inv_shear = 1.0 / self.shear_modulus          # inf for G = 0: no shear force
        self.P = self._parameters(spec, names)
        self.friction = bool(np.any(self.P[MU] != 0.0))
        s_min = min(spec.materials[nm].sampleDistance for nm in names)
        self.skin = SKIN_FACTOR * s_min
        self.cutoff = float(self.P[RMAX].max()) + self.skin
        n = state.n
        ex = state.extra
        for key, shape in (("omega", (n, 3)), ("theta", (n, 3)), ("torque", (n, 3))):
            if key not in ex or ex[key].shape != shape:
                ex[key] = np.zeros(shape)
        if "inertia" not in ex or ex["inertia"].shape != (n,):
            factor = 0.4 if self.dim == 3 else 0.5
            ex["inertia"] = factor * state.m * state.radius ** 2
        self._table = None
        self._fixed_ref = None
        self._init_body_forces(state, resume)
        self._refresh(state)
        have = links.TABLE in state.pairs and links.XREF in ex and \
            ex[links.XREF].shape == state.x.shape
        if not (resume and have):
            self._rebuild(state)
        # strain criterion: links form only in the first force evaluation (see .fracture)
        self._formed = bool(resume and have)
        if self.strain and self._formed:
            self.P[RMIN] = 0.0
        self._dt_dirty = True
        self._dt = math.inf
        self._disp2 = 0.0
        self.n_rebuilds = 0
        self.n_collisions = 0
        self.notes.append(self._describe(state))
        self.declare_fields(state)

    def _parameters(self, spec, names) -> np.ndarray:
        """The parameter block ``P[k, a, b]`` of :mod:`.forces` for the ordered material pairs."""
        nm = len(names)
        P = np.zeros((NPAR, nm, nm))
        self.calibrations = {}
        self.critical_strain = {name: fracture.critical_strain(spec.materials[name], self.dim)
                                for name in names} if self.strain else {}
        if self.calibrated:
            for name in names:
                m = spec.materials[name]
                self.calibrations[name] = calibration.calibrate(
                    m.youngsModulus, float(m.shearModulus or 0.0), m.poissonRatio,
                    spec["samplingLattice"], self.dim, m.sampleDistance)
        for a, na in enumerate(names):
            for b, nb in enumerate(names):
                pv = spec.pairs[(na, nb)]
                rv = spec.pairs[(nb, na)]
                P[ALPHA, a, b] = pv["ljpAlpha"]
                P[SIGMA, a, b] = pv["contactedRadius"]
                P[ETA, a, b] = pv["frictionEta"]
                P[MU, a, b] = pv["dryFriction"]
                # properties of the pair itself: mean of both directions
                P[RMIN, a, b] = 0.5 * (pv["minLinkedRadius"] + rv["minLinkedRadius"])
                P[RMAX, a, b] = 0.5 * (pv["maxLinkedRadius"] + rv["maxLinkedRadius"])
                P[R0, a, b] = 0.5 * (pv["contactedRadius"] + rv["contactedRadius"])
                P[YIELD, a, b] = 0.5 * (pv["yieldAngle"] + rv["yieldAngle"])
                if self.calibrated:
                    ca, cb = self.calibrations[na], self.calibrations[nb]
                    P[KN, a, b] = calibration.series(ca.kn, cb.kn)
                    P[KS, a, b] = calibration.series(ca.ks, cb.ks)
                if self.strain:
                    P[EPSC, a, b] = min(self.critical_strain[na], self.critical_strain[nb])
        return complete(P)

    def _describe(self, state) -> str:
        t = state.pairs[links.TABLE]
        parts = [f"MCA ({'calibrated' if self.calibrated else 'seed'} pair model, "
                 f"{self.dim}D): {self.free} free automata, {t.nnz} candidate pairs "
                 f"(Verlet cutoff {self.cutoff:.4g} m, skin {self.skin:.3g} m; pairs of two "
                 "fixed automata skipped)",
                 "collisions (eqs. 3.68-3.70) " + (("in every step of an overlap"
                                                     if self.collide_always else
                                                     "between bodies, on contact")
                                                    if self.collisions else "off"),
                 "dry friction " + ("on" if self.friction else "off: no friction kernel")]
        if self.strain:
            parts.append("links break irreversibly at the critical strain sigma_f / E ("
                         + ", ".join(f"{k}: {v:.4g}" for k, v in self.critical_strain.items())
                         + "), and form only in the first evaluation")
        for name, c in self.calibrations.items():
            parts.append(f"{name}: k_n = {c.kn:.4g}, k_s = {c.ks:.4g} "
                         f"(lattice E_x = {c.E_x:.4g} Pa, G_xy = {c.G_xy:.4g} Pa, "
                         f"nu_xy = {c.nu_xy:.3g})" + (f"; {c.note}" if c.note else ""))
        return "; ".join(parts)

    # --- the force on fixed bodies -------------------------------------------------------------

    def _init_body_forces(self, state, resume: bool) -> None:
        """``rigid["mca_bodies"]``, ``rigid["mca_body_force"]`` (module docstring): the saved
        forces of a resumed run, NaN for a state file without them (not a made-up zero)."""
        bodies = reactions.fixed_bodies(state.body, state.fixed)
        force = np.full((bodies.size, 3), math.nan)
        saved = state.rigid.get(FORCE_KEY)
        if resume and saved is not None and np.shape(saved) == force.shape and \
                np.array_equal(state.rigid.get(BODIES_KEY), bodies):
            force[:] = saved
        self.body_ids = bodies
        self.body_force = force
        if bodies.size:
            state.rigid[BODIES_KEY] = bodies
            state.rigid[FORCE_KEY] = force
        self.impulse = np.zeros((state.n, 3))
        self.formed = np.zeros(state.n)

    def energy_input(self, state) -> float:
        """The energy the links made since ``init`` brought [J] (``Solver.energy_input``): a
        link forms at ``r_min`` (eq. 3.48), where its pair potential is above the minimum, so
        the total energy jumps by that potential (``formed``, summed per row by the pair
        kernel, :func:`.forces.pair_forces`)."""
        return float(self.formed.sum())

    def body_forces(self, state) -> dict[int, np.ndarray]:
        """Force [N] (3,) on every fully fixed body (tool, floor, obstacles) by state body index,
        from the last force evaluation: the reaction of the collisions, pair forces and dry
        friction on its automata (:mod:`.reactions`); zero for a body no free automaton is near.
        2D: per metre of depth (z = 0)."""
        return {int(b): self.body_force[k].copy() for k, b in enumerate(self.body_ids)}

    def _react(self, state, add: bool) -> None:
        """The pair forces in ``fpair`` on the fixed bodies' automata (``add``: the dry
        friction pass; else the pair pass with the collision impulses over ``dt``)."""
        t = self._table
        inv_dt = 1.0 / state.dt if state.dt > 0.0 else 0.0
        self._k["react"](self.fpair, t.start, self.tstart, self.tpair, self.react_idx,
                         self.impulse, inv_dt, self.react_out, add)

    # --- pair list ----------------------------------------------------------------------------

    def _refresh(self, state) -> None:
        """Refresh the index arrays when the state's arrays were replaced (load, permute)."""
        table = state.pairs.get(links.TABLE)
        if table is not None and table is self._table and state.fixed is self._fixed_ref:
            return
        self._fixed_ref = state.fixed
        self.free_idx = np.flatnonzero(~state.fixed).astype(np.int64)
        moving = state.fixed & np.any(state.v != 0.0, axis=1)
        self.movers = np.flatnonzero(~state.fixed | moving).astype(np.int64)
        self.inv_inertia = np.zeros(state.n)
        inertia = state.extra["inertia"]
        ok = inertia > 0.0
        self.inv_inertia[ok] = 1.0 / inertia[ok]
        if self.free_idx.size and np.any(~ok[self.free_idx]):
            raise ValueError("every free automaton needs a moment of inertia > 0")
        self.ftot = np.zeros((state.n, 3))
        self.count = np.zeros(state.n, np.int64)
        if table is not None:
            normal = links.normalise(table)
            if normal is not table:               # reordered: rebuild from the carried state
                state.pairs[links.TABLE] = normal
                self._table = normal
                self._rebuild(state)
                return
            self._adopt(state, table)

    def _adopt(self, state, table) -> None:
        self._table = table
        self._choose_kernels()
        self.tstart, self.tpair, self.prow = links.transpose(table, state.n)
        self.react_idx, self.react_slot = reactions.reacting(table.start, self.tstart,
                                                             state.body, self.body_ids)
        self.react_out = np.zeros((self.react_idx.size, 3))
        self.fpair = np.zeros((table.nnz, 12))
        self.pgeo = np.zeros((table.nnz if self.friction else 0, 8))

    def _choose_kernels(self) -> None:
        nnz = self._table.nnz if self._table is not None else 0
        parallel = self.threads > 1 if self.threads is not None else nnz >= PARALLEL_MIN_PAIRS
        self._k = _PARALLEL if parallel else _SERIAL

    def set_threads(self, threads: int | None) -> None:
        """Force serial (1) or parallel (2 and more) kernels, or the automatic choice (None)."""
        self.threads = threads
        self._choose_kernels()

    def _rebuild(self, state) -> None:
        start, j = links.build_pairs(state.x, state.fixed, self.cutoff)
        table = links.transfer(state.pairs.get(links.TABLE), start, j)
        state.pairs[links.TABLE] = table
        state.extra[links.XREF] = state.x.copy()
        self._adopt(state, table)
        self._dt_dirty = True

    # --- the step -----------------------------------------------------------------------------

    def kick(self, state, dt_half: float) -> None:
        self._refresh(state)
        ex = state.extra
        self._k["kick"](state.v, state.a, ex["omega"], ex["torque"], self.inv_inertia,
                        self.free_idx, dt_half)

    def drift(self, state, dt: float) -> None:
        self._refresh(state)
        ex = state.extra
        self._disp2 = self._k["drift"](state.x, state.v, ex["theta"], ex["omega"], self.movers,
                                       self.free_idx, ex[links.XREF], dt)

    def pre_step(self, state) -> None:
        self._refresh(state)
        half = 0.5 * self.skin
        if self._disp2 > half * half:
            self._rebuild(state)
            self.n_rebuilds += 1
            self._disp2 = 0.0

    def step(self, state) -> None:
        self._refresh(state)
        if self.collisions:
            self._collide(state)
        changes = self._pairs(state, state.dt)
        if self.strain and not self._formed:
            changes += self._first_links(state)
        self._react(state, False)
        t = self._table
        self._k["sum"](self.fpair, t.start, self.tstart, self.tpair, self.free_idx, state.m,
                       state.material, self.g, state.a, state.extra["torque"], self.ftot,
                       self.friction)
        if self.friction:
            self._friction(state)
            self._react(state, True)
        reactions.body_sums(self.react_out, self.react_slot, self.body_force)
        if changes:
            self._dt_dirty = True

    def _collide(self, state) -> None:
        """Collision correction (eqs. 3.68-3.70) of the velocities."""
        t = self._table
        f = t.fields
        self.n_collisions += collide(state.x, state.v, state.m, state.fixed, state.material,
                                     state.body, self.prow, t.j, f["contact"], f["linked"],
                                     self.P, self.calibrated, self.collide_always, self.impulse)

    def _pairs(self, state, dt: float) -> int:
        """Link states, deformation angles (advanced over ``dt``) and pair forces into
        ``fpair``; returns the links made or broken."""
        t = self._table
        f = t.fields
        return self._k["pairs"](state.x, state.v, state.extra["omega"], state.radius,
                                state.material, self.inv_shear, t.start, t.j, f["linked"],
                                f["contact"], f["gamma"], self.P, self.calibrated, dt,
                                self.fpair, self.pgeo, self.friction, self.formed)

    def _friction(self, state) -> None:
        """Dry friction (eq. 3.64) added to ``a`` and the torques (``fpair`` is reused)."""
        t = self._table
        self._k["friction"](state.material, state.fixed, t.start, t.j, self.tstart, self.tpair,
                            self.prow, t.fields["contact"], self.pgeo, self.free_idx, state.m,
                            self.inv_inertia, self.P, self.ftot, state.dt, self.count,
                            self.fpair, state.a, state.extra["torque"])

    def _first_links(self, state) -> int:
        """``mcaLinkBreaking: "strain"`` after the first force evaluation: links stay only
        inside a body, no link forms from now on (``r_min = 0``), and the forces are evaluated
        again without the links between bodies (``dt = 0``: no angle grows twice). Returns the
        links removed."""
        t = self._table
        f = t.fields
        cross = (state.body[self.prow] != state.body[t.j]) & (f["linked"] == 1)
        f["linked"][cross] = 0
        f["gamma"][cross] = 0.0
        self.P[RMIN] = 0.0
        self._formed = True
        self._pairs(state, 0.0)
        return int(cross.sum())

    # --- time step and energy -----------------------------------------------------------------

    def frequency_bound(self, state) -> tuple[float, float]:
        """``(omega_max, c_max)`` [1/s]: bounds on the highest angular frequency and damping
        rate of the linked pairs (see :func:`.forces.frequency_bound`)."""
        self._refresh(state)
        t = self._table
        linked = t.fields["linked"]
        if self.strain:        # unlinked pairs in contact have the normal spring too
            linked = np.maximum(linked, t.fields["contact"])
        lam, c = frequency_bound(t.start, t.j, linked, state.radius, state.material,
                                 state.fixed, state.m, self.inv_inertia, self.shear_modulus,
                                 self.P, self.calibrated, self.dim)
        return math.sqrt(lam), c

    def stable_dt(self, state) -> float:
        """``C * 2 / (omega_max + c_max)`` [s] (infinite without links); see the module
        docstring."""
        if self._dt_dirty:
            w, c = self.frequency_bound(state)
            self._dt = math.inf if w + c <= 0.0 else \
                self.spec["courantNumber"] * 2.0 / (w + c)
            self._dt_dirty = False
        return self._dt

    def energy(self, state) -> dict:
        """Energies [J]: translational and rotational kinetic energy of the free automata,
        gravitational, elastic (the pair potentials of the links), total."""
        self._refresh(state)
        out = super().energy(state)
        free = ~state.fixed
        ex = state.extra
        rot = 0.5 * float(np.sum(ex["inertia"][free] * np.sum(ex["omega"][free] ** 2, axis=1)))
        t = self._table
        elastic = pair_energy(state.x, state.radius, state.material, self.shear_modulus,
                              t.start, t.j, t.fields["linked"], t.fields["gamma"], self.P,
                              self.calibrated)
        out["rotational"] = rot
        out["kinetic"] += rot
        out["elastic"] = float(elastic)
        out["total"] = out["kinetic"] + out["gravitational"] + out["elastic"]
        return out
