"""The SPH solver: elastic solids, weakly compressible fluids, boundary particles, contact.

One step (``chipsim.solvers.base``: kick - drift - pre_step - step - kick - post_step):

- ``drift``: continuity density predictor ``rho += dt drho/dt`` (seed eq. 3.17, the rate of the
  last force evaluation), then ``x += v dt``;
- ``pre_step``: Verlet neighbour list update (only when some particle moved more than half the
  skin; only when fluids or contacts need it), then the boundary-particle collision response of
  seed 4.2 for fluids;
- ``step``: gravity per material, solid forces (``solid.py``: bonded pairs, no neighbour
  search), penalty contact between bodies (``contact.py``), contact with rigid surfaces
  (``chipsim.solvers.contact``, key ``rigidSurfaces``), fluid density, pressure and forces
  (``fluid.py``, PCISPH in ``pcisph.py``, DFSPH in ``dfsph.py``);
- ``post_step``: continuity corrector ``rho(t + dt) = rho(t) + dt drho/dt`` with the rate of
  the force pass (positions x(t + dt), half-step velocities v(t + dt/2): time-centred like the
  drift of the positions; the pressure of the force pass came from the predictor);
  plasticity and fracture of the seed solid model.

Particle roles: ``SOLID`` (material kind "solid" or "rigid" with E > 0 and not a wall),
``FLUID`` (kind "fluid", free), ``WALL`` (boundary particles, and fixed particles of materials
that are not solids: floors, tools). With ``rigidSurfaces`` "surfaces" the fixed rigid bodies
act on the solids as implicit surfaces (signed distance, penalty contact with Coulomb
friction; ``chipsim.solvers.contact``): their particles stay WALL particles for the fluids but
take no part in the solid contact.

Time step (``stable_dt``, ``timeStepMode`` "auto"), the smallest of

- acoustic CFL: ``C s / (c + |v|max)`` with ``c`` the largest P-wave speed of the solids
  ``sqrt((lambda + 2 mu)/rho)`` and reference sound speed of the WCSPH fluids (``C`` the
  ``courantNumber``, ``s`` the smallest sample distance of the free materials);
- force criterion (Monaghan 1992): ``0.25 sqrt(h / |a|max)``, ``h = H/2``;
- viscous criterion (Morris et al. 1997): ``0.125 h^2 / nu``, ``nu = viscosity / density``,
  over the materials whose model applies the viscosity (fluids, the corotated and seed solids;
  not the updated-Lagrangian solid, which has none);
- contact: ``C sqrt(m_min / k_max)`` of the stiffest possible penalty contact (particle pairs
  and rigid surfaces);
- updated-Lagrangian solids: Monaghan's bound with the artificial viscosity,
  ``C h / (c + 1.2 (alpha c + beta max mu_ij))`` (``ul_solid.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from chipsim.errors import ProjectError
from chipsim.neighbors import VerletList, neighbor_lists
from chipsim.solvers.base import Solver
from chipsim.solvers.contact import RigidSurfaces
from chipsim.solvers.shared_kernels import drift as _drift
from chipsim.solvers.shared_kernels import gravity as _gravity
from chipsim.solvers.shared_kernels import kick as _kick
from chipsim.solvers.shared_kernels import max_displacement2 as _max_displacement2
from chipsim.solvers.sph import boundary as B
from chipsim.solvers.sph import contact as C
from chipsim.solvers.sph import density_diffusion as DD
from chipsim.solvers.sph.dfsph import DFSPH
from chipsim.solvers.sph.fluid_setup import FluidSetup
from chipsim.solvers.sph import fluid as FL
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph import shifting as SH
from chipsim.solvers.sph.fluid import FLUID, SOLID, WALL
from chipsim.solvers.sph.solid import make_solid_model
from chipsim.solvers.parallel import SERIAL_BELOW, set_work, twin
from chipsim.solvers.sph.pcisph import PCISPH, prototype_delta
from chipsim.solvers.timestep import p_wave_speed
from chipsim.solvers.tool_heat import ToolHeat

#: Verlet skin as a fraction of the list radius
SKIN = 0.25
_NCHUNK = 64


@twin
def max_speed_accel(v, a, fixed):
    """``(max |v_i|, max |a_i| over free particles)`` [m/s, m/s^2]."""
    n, d = v.shape
    nchunk = min(_NCHUNK, n)
    pv = np.zeros(max(nchunk, 1))
    pa = np.zeros(max(nchunk, 1))
    for c in prange(nchunk):
        lo = c * n // nchunk
        hi = (c + 1) * n // nchunk
        bv = 0.0
        ba = 0.0
        for i in range(lo, hi):
            s = 0.0
            t = 0.0
            for k in range(d):
                s += v[i, k] * v[i, k]
                t += a[i, k] * a[i, k]
            if s > bv:
                bv = s
            if t > ba and not fixed[i]:
                ba = t
        pv[c] = bv
        pa[c] = ba
    return math.sqrt(pv.max()), math.sqrt(pa.max())


def _groups(state, table) -> np.ndarray:
    """Contact group of every particle: bodies joined by bonds (body + its clamps) merge."""
    nb = int(state.body.max()) + 1 if state.n else 0
    parent = list(range(nb))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    if table is not None and table.nnz:
        bi = state.body[table.rows()]
        bj = state.body[table.j]
        cross = bi != bj
        for a, b in set(zip(bi[cross].tolist(), bj[cross].tolist())):
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    root = np.array([find(a) for a in range(nb)], np.int32)
    return root[state.body]


class SPHSolver(Solver):
    """SPH for elastic solids (``sphSolidModel``) and fluids (module docstring)."""

    name = "SPH"

    def init(self, state, spec, resume: bool = False) -> None:
        super().init(state, spec, resume)
        n, d = state.n, state.dim
        self.H = float(spec["smoothingLength"])
        kset = K.KERNEL_SETS[spec["sphKernel"]]
        self.kernel_names = kset
        self.kernel_codes = tuple(K.code(k) for k in kset)
        mats = [spec.materials[name] for name in state.material_names]
        kinds = np.array([m.kind for m in mats])
        E = np.array([m.youngsModulus for m in mats], np.float64)
        self.E = E
        self.rho0 = np.array([m.density for m in mats], np.float64)
        self.visc = np.array([m.viscosity for m in mats], np.float64)
        mat = state.material

        role = np.full(n, SOLID, np.int8)
        role[kinds[mat] == "fluid"] = FLUID
        wall = state.boundary | (state.fixed & (kinds[mat] != "solid"))
        role[wall] = WALL
        self.role = role
        self.free = np.ascontiguousarray(~state.fixed)
        self.V = np.ascontiguousarray(state.m / self.rho0[mat])
        self.has_fluid = bool(np.any((role == FLUID) & self.free))
        if self.has_fluid and spec["pressureSolver"] == "dfsph" and \
                np.any((role == SOLID) & self.free):
            raise ProjectError("pressureSolver \"dfsph\" takes fluids with walls (boundary or "
                               "fixed particles) only: the fluid's pressure on free solids is "
                               "not modelled; use \"wcsph\" or \"pcisph\"",
                               key="pressureSolver", source=spec.source)
        # fixed rigid bodies as implicit surfaces (key rigidSurfaces), before the solid model
        self.surfaces = RigidSurfaces.build(spec, state, self.bodies)

        # fluid sound speed and solid P-wave speed per material
        c0 = np.zeros(len(mats))
        self.c_av = np.zeros(len(mats))
        U = self._expected_speeds(state, mats, resume)
        for k, m in enumerate(mats):
            if m.kind == "fluid":
                if spec["sphSoundSpeed"] is not None:
                    c0[k] = spec["sphSoundSpeed"]
                elif U[k] > 0.0:
                    c0[k] = FL.scene_sound_speed(U[k])
                elif m.viscosityStiffness > 0:
                    c0[k] = math.sqrt(m.viscosityStiffness / m.density)
                elif np.any(mat[role == FLUID] == k):
                    raise ProjectError(f"fluid '{m.name}' has no speed of sound: set "
                                       "sphSoundSpeed or its viscosityStiffnessTable value "
                                       "(bulk modulus)", key="sphSoundSpeed",
                                       source=spec.source)
            elif m.youngsModulus > 0:
                c0[k] = p_wave_speed(m.youngsModulus, m.poissonRatio, m.density)
            # the artificial viscosity's speed (artificialViscositySpeed; default c0)
            self.c_av[k] = c0[k] if spec["artificialViscositySpeed"] is None or \
                m.kind != "fluid" else spec["artificialViscositySpeed"]
        self.signal_speed_by_material = c0
        self.c0 = np.ascontiguousarray(c0)

        # solids
        solid = (role == SOLID) & (E[mat] > 0)
        inert = int(((role == SOLID) & (E[mat] <= 0) & self.free).sum())
        if inert:
            self.notes.append(f"{inert} free solid particles have Young's modulus 0: gravity only")
        self.solid_model = None
        if spec["symmetryPlanes"] and spec["sphSolidModel"] != "updated-lagrangian":
            raise ProjectError("symmetry planes act on the updated-Lagrangian solid only; set "
                               "sphSolidModel to \"updated-lagrangian\" or remove them",
                               key="symmetryPlanes", source=spec.source)
        if np.any(solid & self.free):
            self.solid_model = make_solid_model(spec["sphSolidModel"], self, state, spec,
                                                solid, resume)
            self.notes += self.solid_model.notes
        if self.surfaces is not None and self.solid_model is not None and \
                spec["frictionShearLimit"] and self.solid_model.shear_strength is not None:
            # friction on the rigid surfaces at most the solid's shear flow stress
            self.surfaces.shear_limit = self.solid_model.shear_strength
        # heat conduction into the rigid tool (key toolHeatConduction)
        self.tool_heat = None
        if self.surfaces is not None and self.solid_model is not None and \
                self.solid_model.thermal_columns is not None:
            self.tool_heat = ToolHeat.build(spec, state, self.surfaces,
                                            *self.solid_model.thermal_columns())
            if self.tool_heat is not None:
                self.notes += self.tool_heat.notes
        table = self.solid_model.table if self.solid_model is not None else None
        self.group = np.ascontiguousarray(_groups(state, table))

        # contact: free solid particles next to particles of another group (solid or wall)
        can = np.zeros(n, np.int8)
        can[role == SOLID] = 1
        can[role == WALL] = 2
        if self.surfaces is not None:
            can[self.surfaces.particle_mask(state)] = 0     # the surfaces touch instead
            self.notes += self.surfaces.notes
        self.can_touch = can
        touching = can > 0
        groups_present = np.unique(self.group[touching]) if touching.any() else []
        self.contact = bool(np.any((role == SOLID) & self.free)) and len(groups_present) > 1
        self._init_reactions(state, resume)
        self.kfac = float(spec["contactStiffness"])
        self.zeta = float(spec["contactDamping"])

        # neighbour search only where needed
        self.verlet = None
        if self.contact or self.has_fluid:
            reach = max(self.H, 2.0 * float(state.radius.max()))
            self.verlet = VerletList(reach, SKIN * reach)
        else:
            self.notes.append("no fluid and no contact between bodies: no neighbour search")
        if self.solid_model is not None and self.solid_model.name == "updated-lagrangian":
            # the one solid model that sums over neighbours: it reuses the solver's list
            self.solid_model.bind(self.verlet, self.group)

        # fluids
        self.eos = FL.TAIT if spec["equationOfState"] == "tait" else FL.LINEAR
        self.clamp = bool(spec["clampNegativePressure"])
        self.continuity = spec["densityMethod"] == "continuity"
        self.pcisph = spec["pressureSolver"] == "pcisph"
        self.dfsph = spec["pressureSolver"] == "dfsph"
        #: pressure from a solver (PCISPH, DFSPH), not from an equation of state
        self.incompressible = self.pcisph or self.dfsph
        self.av = (float(spec["artificialViscosityAlpha"]), float(spec["artificialViscosityBeta"]))
        self.lap_mode = 0 if spec["viscosityLaplacian"] == "brookshaw" else 1
        # delta-SPH density diffusion: weakly compressible with continuity density only
        self.delta = float(spec["densityDiffusion"]) if self.continuity and \
            not self.incompressible else 0.0
        # particle shifting (Lind et al. 2012): weakly compressible with continuity density
        self.shifting = bool(spec["particleShifting"]) and self.continuity and \
            not self.incompressible
        self.collisions = False
        if self.has_fluid:
            self._init_fluid(state, resume)
        self.moved = np.zeros(n)

        # time step data
        free_mats = np.unique(mat[self.free]) if self.free.any() else np.array([], np.int64)
        self.spacing = min((spec.materials[state.material_names[k]].sampleDistance
                            for k in free_mats), default=self.spacing)
        acoustic = [c0[k] for k in free_mats
                    if not (self.incompressible and mats[k].kind == "fluid")]
        self.speed = max(acoustic, default=0.0)
        # the viscous bound only for particles whose model applies the viscosity: fluids and
        # the total-Lagrangian solids (not the updated-Lagrangian solid)
        viscous = self.free & (role == FLUID)
        if self.solid_model is not None and self.solid_model.uses_viscosity:
            viscous |= self.free & solid
        visc_mats = np.unique(mat[viscous]) if viscous.any() else []
        nu = [self.visc[k] / self.rho0[k] for k in visc_mats if self.visc[k] > 0]
        self.nu_max = max(nu, default=0.0)
        if not nu and any(self.visc[k] > 0 for k in free_mats):
            self.notes.append("time step: no viscous bound (the materials' viscosity is not "
                              "used by the updated-Lagrangian solid)")
        self.contact_dt = math.inf
        if self.contact:
            free_solid = (role == SOLID) & self.free
            m_min = float(state.m[free_solid].min())
            e_max = float(E[mat[free_solid]].max())     # contacts use min(E_i, E_j)
            d0_max = 2.0 * float(state.radius[touching].max())
            k_max = self.kfac * e_max * d0_max ** (d - 2)
            self.contact_dt = spec["courantNumber"] * math.sqrt(m_min / k_max)
        self.has_gravity = bool(np.any(self.g))
        nfree = int(self.free.sum())
        set_work(nfree)
        if nfree < SERIAL_BELOW:
            self.notes.append(f"{nfree} free particles (< {SERIAL_BELOW}): serial kernels")
        self.notes.append(f"SPH: kernel {spec['sphKernel']}, H = {self.H:g} m, "
                          f"{int((role == SOLID).sum())} solid, {int((role == FLUID).sum())} "
                          f"fluid, {int((role == WALL).sum())} wall particles"
                          + (", contact between bodies" if self.contact else ""))
        self.declare_fields(state)

    # --- forces on the fixed bodies -------------------------------------------------------------

    def _init_reactions(self, state, resume: bool) -> None:
        """Which fixed bodies ``body_forces`` reports, and how.

        A fixed body (every particle fixed or a boundary particle) that is no rigid surface
        receives the reaction of the contact forces on its particles: the contact pass sums
        them per body (``contact.py``, ``slot``/``react``). Not reported (absent from
        ``body_forces``): a fixed body bonded to free particles (a clamp of the solid model:
        the bond forces on it are not summed) and, in scenes with fluid, every fixed particle
        body (the fluid's pressure on walls is not summed)."""
        n = state.n
        self.slot = np.full(n, -1, np.int64)
        self.react_bodies: list[int] = []
        self.quiet_bodies: list[int] = []
        surface_bodies = set() if self.surfaces is None else {int(b) for b in self.surfaces.bodies}
        held = state.fixed | state.boundary
        free_groups = set(np.unique(self.group[self.free]).tolist()) if n else set()
        skipped = []
        for b in (np.unique(state.body).tolist() if n else []):
            mine = state.body == b
            if b in surface_bodies or not held[mine].all():
                continue
            if self.has_fluid or bool(set(np.unique(self.group[mine]).tolist()) & free_groups):
                skipped.append(b)
            elif self.contact and np.any(self.can_touch[mine] > 0):
                self.slot[mine] = len(self.react_bodies)
                self.react_bodies.append(b)
            else:
                self.quiet_bodies.append(b)          # nothing acts on it: zero
        self.react = np.zeros((n, len(self.react_bodies), state.dim))
        self.react_force = np.zeros((len(self.react_bodies), 3))
        saved = state.rigid.get("contact_body_force")
        if resume and saved is not None and np.shape(saved) == self.react_force.shape and \
                np.array_equal(state.rigid.get("contact_bodies"), self.react_bodies):
            self.react_force[:] = saved
        if self.react_bodies:
            state.rigid["contact_bodies"] = np.array(self.react_bodies, np.int64)
            state.rigid["contact_body_force"] = self.react_force
        if skipped:
            why = "the fluid's pressure on walls" if self.has_fluid else "the bond forces"
            self.notes.append(f"force on fixed bodies {skipped}: not reported ({why} on their "
                              "particles are not summed)")

    def body_forces(self, state) -> dict[int, np.ndarray]:
        """Force [N] (3,) on every fixed body this solver accounts for, by state body index,
        from the last force evaluation (``Solver.body_forces``): the rigid surfaces' contact
        reaction, the summed contact reaction on fixed particle bodies (particle tools,
        floors), zero for fixed bodies nothing can touch. 2D: per metre of depth."""
        out = {b: np.zeros(3) for b in self.quiet_bodies}
        for s, b in enumerate(self.react_bodies):
            out[b] = self.react_force[s].copy()
        if self.surfaces is not None:
            for s, b in enumerate(self.surfaces.bodies):
                out[int(b)] = self.surfaces.force[s].copy()
        return out

    # --- fluids --------------------------------------------------------------------------------

    def _init_fluid(self, state, resume: bool) -> None:
        n = state.n
        self.gamma = None           # the wall calibration (a new run's; none when resumed)
        kw = self.kernel_codes[0]
        if resume and "sph_boundary_volume" in state.extra:
            self.Vb = state.extra["sph_boundary_volume"]
        else:
            start, index = neighbor_lists(state.x, self.H)
            self.Vb = np.zeros(n)
            B.boundary_volumes(state.x, self.role, start, index, kw, self.H, self.Vb)
            # one calibration for the walls: the finest fluid against the finest wall material
            fl_mats = np.unique(state.material[self.role == FLUID])
            wl = self.role != FLUID
            s_f = min(self.spec.materials[state.material_names[k]].sampleDistance for k in fl_mats)
            s_w = 2.0 * float(state.radius[wl].min()) if wl.any() else s_f
            # summation density needs the wall contribution to be density-consistent; the
            # continuity form keeps the Akinci volumes (a stiffer, energy-consistent wall)
            self.gamma = 1.0
            if not self.continuity or self.pcisph:
                self.gamma = B.wall_calibration(self.kernel_names[0], self.H, s_f, s_w,
                                                state.dim)
            self.Vb *= self.gamma
            state.extra["sph_boundary_volume"] = self.Vb
        if "sph_pressure" not in state.extra:
            state.extra["sph_pressure"] = np.zeros(n)
        self.drho = np.zeros(n)
        self.rho_old = np.zeros(n)
        self.rho_grad = np.zeros((n, state.dim))
        self.shift = np.zeros((n, state.dim))
        if "sph_drho" not in state.extra or not resume:
            state.extra["sph_drho"] = np.zeros(n)
        self._first_fluid_step = not resume
        self.collisions = bool(np.any(state.boundary))
        fluid = self.role == FLUID
        if not resume:
            state.rho[fluid] = self.rho0[state.material[fluid]]
            if not self.continuity or self.pcisph:
                self._scale_fluid_masses(state)
            elif self.spec["hydrostaticStart"] and not self.dfsph:
                # (DFSPH keeps rho0 and starts from the hydrostatic pressure: dfsph.py)
                s_f = min(self.spec.materials[state.material_names[k]].sampleDistance
                          for k in np.unique(state.material[fluid]))
                set_ = FL.hydrostatic_start(state.x, state.v, state.body, self.role,
                                            state.material, self.rho0, self.c0, self.g,
                                            self.eos, s_f, self.H, state.rho)
                if set_:
                    self.notes.append(f"fluid bodies {set_} at rest on a wall: start in "
                                      "hydrostatic equilibrium")
        # the pressure stages own their arrays and get the fluid's setup explicitly
        setup = FluidSetup(Vb=self.Vb, role=self.role, free=self.free, rho0=self.rho0,
                           c0=self.c0, c_av=self.c_av, visc=self.visc, g=self.g,
                           kernel_codes=self.kernel_codes, lap_mode=self.lap_mode, av=self.av,
                           H=self.H)
        if self.dfsph:
            s_f = min(self.spec.materials[state.material_names[k]].sampleDistance
                      for k in np.unique(state.material[fluid]))
            self.dfsph_solver = DFSPH(setup, self.verlet, state, self.spec, s_f,
                                      summation=not self.continuity, resume=resume)
            self.notes += self.dfsph_solver.notes
            self.kick_skip = np.ascontiguousarray(state.fixed | fluid)
        if self.pcisph:
            k = int(np.unique(state.material[fluid])[0])
            s_f = self.spec.materials[state.material_names[k]].sampleDistance
            mass = float(state.m[fluid & (state.material == k)].max())
            delta0 = prototype_delta(self.kernel_names[1], self.H, s_f, state.dim, mass,
                                     self.rho0[k], 1.0)
            self.pcisph_solver = PCISPH(setup, self.verlet, n, state.dim, delta0,
                                        self.spec["pcisphDensityError"],
                                        self.spec["pcisphMaxIterations"])
        self.notes.append(
            f"fluid: {'continuity' if self.continuity else 'summation'} density, "
            f"{'Tait' if self.eos == FL.TAIT else 'linear'} equation of state, "
            f"{'PCISPH' if self.pcisph else 'DFSPH' if self.dfsph else 'WCSPH'}, c0 = "
            + ", ".join(f"{self.c0[k]:.4g}" for k in np.unique(state.material[fluid])) + " m/s"
            + (f"; density diffusion delta = {self.delta:g} (Antuono et al. 2010)"
               if self.delta > 0.0 else "")
            + ("; particle shifting (Lind et al. 2012)" if self.shifting else "")
            + ("; boundary-particle collisions (seed 4.2)" if self.collisions else "")
            + (f"; wall volumes x {self.gamma:.3f} (flat-wall calibration)"
               if self.gamma is not None else ""))

    def _expected_speeds(self, state, mats, resume: bool) -> np.ndarray:
        """Largest expected speed U [m/s] of every fluid material (``fluid.expected_speed``)
        from the scene at the start; kept in the state (``sph_expected_speed``), so a resumed
        run keeps the sound speed and viscosity it started with."""
        saved = state.rigid.get("sph_expected_speed")
        if resume and saved is not None and np.shape(saved) == (len(mats),):
            return np.asarray(saved, np.float64)
        U = np.zeros(len(mats))
        for k, m in enumerate(mats):
            if m.kind != "fluid":
                continue
            U[k], fall, v0 = FL.expected_speed(state.x, state.v, self.role, state.material, k,
                                               float(self.g[k]))
            if U[k] <= 0.0:
                continue
            why = (f"free fall sqrt(2 g H) = {fall:.3g} m/s" if fall >= v0
                   else f"initial speed {v0:.3g} m/s")
            c_scene = FL.scene_sound_speed(U[k])
            if self.spec["sphSoundSpeed"] is None:
                self.notes.append(f"fluid '{m.name}': sound speed c0 = {c_scene:.4g} m/s "
                                  f"chosen from the scene: {FL.MACH_FACTOR:g} x the largest "
                                  f"expected speed ({why}; density varies by about 1 %)")
            elif self.spec["sphSoundSpeed"] > 2.0 * c_scene and \
                    self.spec["artificialViscositySpeed"] is None:
                # (a note only when c0 is well above the scene's: twice or more)
                self.notes.append(f"fluid '{m.name}': sphSoundSpeed = "
                                  f"{self.spec['sphSoundSpeed']:g} m/s is above the "
                                  f"{c_scene:.4g} m/s the scene needs ({FL.MACH_FACTOR:g} x "
                                  f"{why}): the artificial viscosity grows with it "
                                  f"(artificialViscositySpeed = {c_scene:.3g} keeps it at "
                                  "the scene's)")
        if np.any(U > 0.0):
            state.rigid["sph_expected_speed"] = U
        return U

    def _scale_fluid_masses(self, state) -> None:
        """Summation density: scale the fluid masses so that the densest interior particle of
        each fluid material starts exactly at its rest density (the lattice sum of the kernel
        is not exactly one)."""
        self.verlet.build(state.x)
        fluid = self.role == FLUID
        rho = state.rho
        FL.summation_density(state.x, state.m, self.Vb, self.rho0, state.material, self.role,
                             self.verlet.start, self.verlet.index, self.kernel_codes[0], self.H,
                             rho)
        near_wall = np.zeros(state.n, np.bool_)
        rows = np.repeat(np.arange(state.n), np.diff(self.verlet.start))
        np.logical_or.at(near_wall, rows, self.role[self.verlet.index] != FLUID)
        for k in np.unique(state.material[fluid]):
            sel = fluid & (state.material == k)
            inner = sel & ~near_wall
            ref = rho[inner].max() if inner.any() else rho[sel].max()
            state.m[sel] *= self.rho0[k] / ref
        self.verlet.invalidate()

    def _fluid_density(self, state) -> None:
        v = self.verlet
        if not self.continuity:
            FL.summation_density(state.x, state.m, self.Vb, self.rho0, state.material, self.role,
                                 v.start, v.index, self.kernel_codes[0], self.H, state.rho)
        FL.equation_of_state(state.rho, state.material, self.role, self.rho0, self.c0,
                             self.eos, self.clamp, state.extra["sph_pressure"])

    # --- the step ------------------------------------------------------------------------------

    def _neighbours(self, state) -> None:
        """Rebuild the Verlet list when some particle moved more than half the skin (the check
        of ``VerletList.needs_rebuild``, with the serial/parallel twin kernel)."""
        v = self.verlet
        if v is None:
            return
        x = state.x
        if v.x_ref is None or v.x_ref.shape != x.shape:
            v.build(x)
            return
        m2 = _max_displacement2(x, v.x_ref)
        limit = 0.5 * v.skin - 8.0 * np.finfo(np.float64).eps * v.cutoff
        if not (m2 <= limit * limit) or limit <= 0.0:
            v.build(x)             # raises SimulationError naming a non-finite particle

    def kick(self, state, dt_half: float) -> None:
        # DFSPH moves its fluid particles' velocities itself (drift and step)
        skip = self.kick_skip if (self.dfsph and self.has_fluid) else state.fixed
        _kick(state.v, state.a, skip, dt_half)

    def drift(self, state, dt: float) -> None:
        if self.dfsph and self.has_fluid:
            # DFSPH: v* = v + dt a_nonpressure, the constant-density solver on v*
            self.dfsph_solver.advect(state, dt)
        if self.has_fluid and self.continuity and not self.incompressible:
            # continuity density, predictor: rho(t + dt) ~ rho(t) + dt drho/dt(t)
            FL.predict_density(state.rho, self.rho_old, state.extra["sph_drho"], self.role, dt)
        _drift(state.x, state.v, dt)
        if self.surfaces is not None:
            self.surfaces.drift(state, dt)

    def pre_step(self, state) -> None:
        if self.verlet is None:
            return
        self._neighbours(state)
        if self.collisions:
            v = self.verlet
            B.collide(state.x, state.v, state.normal, state.radius, self.role, state.boundary,
                      self.free, v.start, v.index, self.H, self.moved)
            self._neighbours(state)

    def step(self, state) -> None:
        if self.has_gravity:
            _gravity(state.a, state.material, state.fixed, self.g)
        else:
            state.a[:] = 0.0
        if self.solid_model is not None:
            self.solid_model.forces(state)
        if self.contact:
            v = self.verlet
            C.contact_forces(state.x, state.v, state.m, state.radius, self.group, self.can_touch,
                             self.free, self.E, state.material, v.start, v.index, self.kfac,
                             self.zeta, self.slot, self.react, state.a)
            if self.react_bodies:
                self.react_force[:, :state.dim] = -self.react.sum(axis=0)
        if self.surfaces is not None:
            self.surfaces.forces(state, state.a)
            self.surfaces.record(state)
            if self.solid_model is not None:
                self.solid_model.add_heat(state, *self.surfaces.frictional_heat())
                if self.tool_heat is not None:
                    self.solid_model.add_heat(state, *self.tool_heat.exchange(state,
                                                                              float(state.dt)))
        if self.has_fluid:
            if self.pcisph:
                dt = state.dt if state.dt > 0 else self.stable_dt(state)
                self.pcisph_solver.pressure(state, dt)
            elif self.dfsph:
                self.dfsph_solver.project(state, float(state.dt))
            else:
                self._fluid_density(state)
                self._fluid_forces(state)

    def _fluid_forces(self, state) -> None:
        v = self.verlet
        want = self.continuity and not self.incompressible
        FL.fluid_forces(state.x, state.v, state.m, state.rho, state.extra["sph_pressure"],
                        self.Vb, state.material, self.role, self.free, self.rho0, self.c_av,
                        self.visc, v.start, v.index, self.kernel_codes[1], self.kernel_codes[2],
                        self.lap_mode, self.av[0], self.av[1], self.H, want, self.drho, state.a)
        if want and self.delta > 0.0:
            DD.density_gradient(state.x, state.m, state.rho, self.role, v.start, v.index,
                                self.kernel_codes[1], self.H, self.rho_grad)
            DD.add_density_diffusion(state.x, state.m, state.rho, self.rho_grad, state.material,
                                     self.role, self.free, self.c0, v.start, v.index,
                                     self.kernel_codes[1], self.H, self.delta, self.drho)
        if want and self._first_fluid_step:
            # the start of a run: the rate at t = 0 is the predictor's first rate
            state.extra["sph_drho"][:] = self.drho
        self._first_fluid_step = False

    def post_step(self, state) -> None:
        if self.has_fluid and self.continuity and not self.incompressible:
            # corrector: rho(t + dt) = rho(t) + dt drho/dt(x(t + dt), v(t + dt/2))
            FL.correct_density(state.rho, self.rho_old, state.extra["sph_drho"], self.drho,
                               self.role, state.dt)
            if self.shifting:
                v = self.verlet
                SH.shifting_displacement(state.x, state.v, state.m, state.rho, self.Vb,
                                         self.role, self.free, v.start, v.index,
                                         self.kernel_codes[1], self.H, state.dt, self.shift)
                SH.apply_shift(state.x, state.rho, self.rho_grad, self.shift, self.role)
        if self.solid_model is not None:
            self.solid_model.post_step(state)

    # --- time step and energy -----------------------------------------------------------------

    def stable_dt(self, state) -> float:
        """Smallest of the acoustic, force, viscous and contact bounds [s] (module docstring)."""
        if state.n == 0:
            return math.inf
        vmax, amax = max_speed_accel(state.v, state.a, state.fixed)
        C_ = self.spec["courantNumber"]
        h = 0.5 * self.H
        dt = math.inf
        if self.speed + vmax > 0.0:
            dt = C_ * self.spacing / (self.speed + vmax)
        if amax > 0.0:
            dt = min(dt, 0.25 * math.sqrt(h / amax))
        if self.nu_max > 0.0:
            dt = min(dt, 0.125 * h * h / self.nu_max)
        if self.surfaces is not None:
            dt = min(dt, self.surfaces.stable_dt())
        if self.solid_model is not None:
            dt = min(dt, self.solid_model.stable_dt(state))     # updated-Lagrangian: viscosity
        return min(dt, self.contact_dt)

    def energy(self, state) -> dict:
        """Energies [J]: kinetic, gravitational, elastic (+ hourglass), contact (particle
        pairs, rigid surfaces: ``rigid_contact``), fluid compression, and ``rigid_work``: the
        work the particles did on the rigid surfaces (minus the work a driven tool did on
        them); ``total`` their sum, conserved up to dissipation (friction, contact damping)
        even while a tool cuts."""
        e = super().energy(state)
        parts = {}
        if self.solid_model is not None:
            parts.update(self.solid_model.energy(state))
        if self.contact:
            self._neighbours(state)
            out = np.zeros(state.n)
            v = self.verlet
            C.contact_energy(state.x, state.radius, self.group, self.can_touch, self.free,
                             self.E, state.material, v.start, v.index, self.kfac, out)
            parts["contact"] = float(out.sum())
        if self.surfaces is not None:
            parts["rigid_contact"] = self.surfaces.energy(state)
            parts["rigid_work"] = -float(self.surfaces.work.sum())
        if self.tool_heat is not None:
            parts["tool_heat"] = self.tool_heat.energy()
        if self.has_fluid:
            out = np.zeros(state.n)
            FL.fluid_energy(state.rho, state.m, state.material, self.role, self.rho0, self.c0,
                            self.eos, self.clamp, out)
            parts["fluid"] = float(out.sum())
        e.update(parts)
        e["elastic"] = parts.get("elastic", 0.0)
        e["total"] = e["kinetic"] + e["gravitational"] + sum(parts.values())
        return e
