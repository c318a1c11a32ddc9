"""Updated-Lagrangian SPH solid (``sphSolidModel: "updated-lagrangian"``): the model for metals.

The classic hypo-elastic(-plastic) SPH of Libersky & Petschek (1991, "Smooth particle
hydrodynamics with strength of materials", LNP 395) and Gray, Monaghan & Swift (2001, "SPH
elastic dynamics", CMAME 190), the formulation of the open metal-cutting SPH codes (e.g. ETH
Zurich's mfree_iwf, Roethlin, Klippel & Wegener). Neighbours are the current ones (a Verlet
list over the solid particles), the state is carried per particle:

- density by continuity ``drho/dt = -rho tr(L)`` [kg/m^3/s];
- velocity gradient ``L = dv/dx`` [1/s] from the SPH sums, with the kernel-gradient correction
  ``L = A M^-1`` (Randles & Libersky 1996; Bonet & Lok 1999; key ``kernelCorrection``, default
  on: without it the gradient of a rigid rotation is not antisymmetric near free surfaces and a
  spinning body gathers spurious stress);
- deviatoric stress, hypo-elastic with the Jaumann rate
  ``ds/dt = 2 G (D - tr(D)/3 I) + W s + s W^T`` [Pa/s], ``D``/``W`` the symmetric/antisymmetric
  parts of ``L`` (``W_ab = (dv_a/dx_b - dv_b/dx_a)/2``), integrated with the exactly orthogonal
  rotation of Hughes & Winget (1980); 2D is plane strain: ``s`` is the full 3x3 tensor with
  ``s_zz`` and ``D_zz = 0``; J2 plasticity by radial return (``plasticity.py``: perfectly
  plastic, linear hardening, Johnson-Cook), plastic heating (Taylor-Quinney), Johnson-Cook
  damage with particle failure (a failed particle keeps ``s = 0``, ``p >= 0``);
- pressure from the equation of state (``plasticity.pressure``: linear or Mie-Grueneisen),
  ``sigma = s - p I``;
- specific internal energy ``de/dt = sigma:D / rho`` plus the artificial- and
  hourglass-viscosity heating [J/(kg s)];
- momentum ``dv_i/dt = sum_j m_j (sigma_i M_i^-1/rho_i^2 + sigma_j M_j^-1/rho_j^2 - Pi_ij I
  + (R_i + R_j) f_ij^n) . grad_i W_ij`` with the plain antisymmetric kernel gradient (linear
  momentum conserved to round-off); ``M^-1`` the correction of the velocity gradient (``I``
  without it: Gray et al.'s form), which makes the forces the exact partner of the stress power
  (Bonet & Lok 1999): kinetic + internal energy is conserved; Monaghan artificial viscosity
  ``Pi_ij``
  (``artificialViscosityAlpha``/``Beta``; Gray et al. used 1 and 1) and the Gray-Monaghan-Swift
  artificial stress ``R`` against the tensile instability (``artificialStress`` eps, default
  0.3, ``artificialStressExponent`` n = 4, ``f_ij = W(r_ij)/W(dp)``, dp the sample distance);
- kernel gradient (``kernelGradient``): by default the Thomas & Couchman (1992) form of the
  cubic spline's, ``|dW/dr|`` held at its maximum inside ``r < H/3``. The plain cubic spline's
  repulsion weakens as two particles approach closer than ``2h/3``; with ``h = 1.5 dx`` that is
  the lattice spacing, and compressed regions pair up (in the rings, pairs closer than
  ``0.2 dx`` at the contact zone without it);
- hourglass viscosity (``hourglassViscosity`` alpha_hg, default 0: off; 1 in CUTTING scenes):
  Monaghan's linear pair viscosity applied to the part of each pair's relative velocity that the two particles'
  velocity gradients do not explain, ``w_ij = v_ij - (L_i + L_j)/2 x_ij`` (mid-step
  positions, half-step velocities), in approach and separation:
  ``dv_i/dt -= sum_j m_j Pi_ij grad_i W_ij``, ``Pi_ij = -alpha_hg c_ij h w_ij . x_ij /
  ((r^2 + 0.01 h^2) rho_ij)``, heating ``de_i/dt += 1/2 sum_j m_j Pi_ij v_ij . grad_i W_ij``
  (so kinetic plus internal energy is kept), central pair forces (linear and angular momentum
  to round-off). With the corrected gradient ``w_ij = 0`` for every linear velocity field, so
  it does not act on uniform plastic flow (unlike Monaghan's viscosity, which resists any
  approach, shear flow included) nor on rigid rotation; it damps the particle motions of no
  strain rate, the zero-energy (hourglass) modes of the nodal-integrated updated-Lagrangian
  scheme. The idea is the hourglass control of total-Lagrangian SPH (Ganzenmueller 2015,
  "An hourglass control algorithm for Lagrangian SPH", CMAME 286), which penalises the
  deviation of the neighbours from the particle's own linear map; here it acts on the
  velocities, as a viscosity. Its pair term counts in the time step like Monaghan's alpha (with
  1, 17 % more steps at ``H = 3 dx``). Measured on the Taylor bar (VALIDATION.md 6, quarter
  models, ``benchmarks/sph_taylor_bar.py``): on the cubic lattice, whose particle columns at
  the impact face otherwise slide into each other's gaps, alpha_hg = 1 narrows the foot from
  +12.3 to +6.9 % at 18 across but leaves the peak strain (+17 to +19 %); on the cylindrical
  lattice, where the defaults meet the reference, it narrows the foot (the outer face ring's
  stretch: from +4.1-4.4 % to +0.4-1.7 %) but the peak strain grows with resolution to +14 %
  at 24 across (+5-9 % without it). Hence off by default;
- XSPH (Monaghan 1989, ``xsphEpsilon``, default 0: off): particles move with
  ``v + eps sum_j m_j/rho_ij (v_j - v_i) W_ij`` (a position shift ``dt * xsph`` after the
  step, ``post_step``);
- heat conduction (``heatConduction``, default off: adiabatic; on in CUTTING scenes), Cleary &
  Monaghan (1999), evaluated about every hundredth step of a cut (``conduction_interval``).

Kernels and passes: ``ul_kernels.py`` (pass 1: velocity gradient, artificial viscosity and the
per-particle update; pass 2: forces).

Time centring (leapfrog, ``chipsim.solvers.base``: kick - drift - pre_step - step - kick): when
``step`` asks for the forces, the positions are ``x(t + dt)`` and the velocities the half-step
``v(t + dt/2)``. ``forces`` first advances the particle state from ``t`` to ``t + dt`` with the
rates of these half-step velocities, evaluated over the mid-step positions
``x(t + dt/2) = x(t + dt) - dt/2 v(t + dt/2)``: ``s(t + dt) = Q s(t) Q^T + 2 G dt D'``,
``rho(t + dt) = rho(t) (1 - dt tr L/2) / (1 + dt tr L/2)``, the internal energy with the mid-step
stresses ``(sigma(t) + sigma(t + dt))/2 : D`` (solved exactly for the pressure's dependence on
``e``); then it evaluates the accelerations ``a(t + dt)`` from ``sigma(t + dt)`` at
``x(t + dt)``. Stress lives on whole steps, velocity on half steps and the rates on the
mid-step configuration: the staggered central-difference scheme of explicit finite elements,
second order in time (a rigid rotation has ``D = 0`` exactly; kinetic plus internal energy is
conserved to second order, except the work of the artificial stress, which no energy
accounts for). The first evaluation of a run (``Simulation`` calls ``pre_step`` + ``step``
once at construction for the initial accelerations) uses ``dt = 0`` and leaves the state
unchanged; a resumed run continues with the saved state.

Time step: the solver's acoustic bound ``C s / (c_P + |v|max)`` with the P-wave speed
``c_P = sqrt((K + 4G/3)/rho0)`` covers this model: plastic flow and failure only soften it
(``c`` down to the bulk speed), the Mie-Grueneisen sound speed grows with compression by
``1 + s mu`` to first order (a few per cent at the Taylor bar's 3 % compression) and
``|v|max`` is in the bound.

Bodies: particles interact through the SPH sums only within a contact group (a body, joined
with the fixed solid particles of the same material it touches at the start, as the bonds of
the total-Lagrangian models do). Separate free bodies touch only through the solver's penalty
contact (``contact.py``), which pushes but never pulls. Gray et al. let their two rings interact
through the SPH sums; then the contact zone goes into tension as the rings rebound, and only
the artificial stress keeps them from welding together. With the penalty contact the rings
cannot glue, whatever the tension, so "two bodies at the end" tests the tensile instability
inside each ring, not an accident of the contact zone; and in cutting, chip and tool never
stick.

Neighbours: the solver's Verlet list when it has one (contact), else an own one
(``SKIN``); refiltered to the active pairs of one contact group at each rebuild.

Per-particle state in ``state.extra`` (saved with the state, so save -> load -> continue is
bit-identical): ``stress_deviator (n, 3, 3)`` [Pa], ``pressure`` [Pa], ``plastic_strain`` [-],
``plastic_strain_rate`` [1/s], ``temperature`` [K], ``damage`` [-], ``failed`` (0/1),
``internal_energy`` [J/kg], ``von_mises`` [Pa]; density is ``state.rho``.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

from chipsim.errors import ProjectError
from chipsim.neighbors import VerletList, neighbor_lists
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph import plasticity as PL
from chipsim.solvers.sph import symmetry as SY
from chipsim.solvers.sph import ul_kernels as UK
from chipsim.solvers.parallel import ModeChooser
from chipsim.solvers.sph.solid import SolidModel
from chipsim.state import PairTable

#: own Verlet list (when the solver has none): skin as a fraction of the support radius
SKIN = 0.25
#: scenes with fewer active particles run the serial kernels (chipsim.solvers.parallel's twins; with two
#: passes of ~40 pairs per particle the parallel versions pay off from a few hundred)
SERIAL_BELOW = 256
#: heat conduction is applied in lumps of this fraction of the shortest diffusion time of a
#: particle, ``rho cp h^2 / k`` (``conduction_interval``)
CONDUCTION_FRACTION = 0.002
#: 2D with the hourglass viscosity (CUTTING scenes) and without mirror planes: pass 2 visits
#: each pair once (``ul_kernels.pass2_2d_pairs``, then a per-particle gather in the row order)
#: instead of twice (``pass2_2d``). Only there: the hourglass term (a division and some 25
#: operations per pair) is what the pair-once pass halves; without it the pair term is cheap and
#: the pair-term array (24 bytes per list entry, written twice, read once) costs more than it
#: saves (benchmarks/ul_speed.py, one run: the shipped cut 1.19x faster; rings 0.88x and the
#: 2,000-particle Taylor bar 0.96x with it, so they keep ``pass2_2d``)
HALF_PAIRS = True
#: temperature of the particles of other models [K]
ROOM_TEMPERATURE = 293.15

#: state.extra arrays of the model: name -> trailing shape
EXTRA = {
    "stress_deviator": (3, 3),
    "pressure": (),
    "plastic_strain": (),
    "plastic_strain_rate": (),
    "temperature": (),
    "damage": (),
    "failed": (),
    "internal_energy": (),
    "von_mises": (),
}


def conduction_interval(t: float, dt: float, every: float) -> float:
    """The conduction time applied in the step from ``t`` to ``t + dt`` [s].

    Heat diffuses over a particle spacing in ``t_d = rho cp h^2 / k`` (steel at h = 22 um:
    37 us), some 10^5 acoustic steps. Its rate changes on that scale, not on the step's, so the
    conduction sum (a third of pass 1's pair work in a cut) is evaluated only in the steps that
    cross a multiple of ``every`` (``CONDUCTION_FRACTION t_d``: 1,000-2,000 times shorter than
    the diffusion time, about a hundred steps in a cut) and applied for ``every``. The sum of the
    applied times is the elapsed time to within one interval; heat is exchanged pairwise, so it
    is conserved exactly; the operator-splitting lag is ``every / t_d = 0.2 %`` of a diffusion
    time. A step at least ``every`` long conducts every step, over ``dt``. Depends only on
    ``t`` and ``dt``: a run resumed from a state file conducts in the same steps."""
    if every <= 0.0 or dt <= 0.0:
        return 0.0
    if dt >= every:
        return dt
    crossed = math.floor((t + dt) / every) - math.floor(t / every)
    return crossed * every


def thin_clamp_warnings(spec, H: float) -> list[str]:
    """Warnings for the fixed layers of a CUTTING workpiece thinner than the kernel support
    ``H``: the free particles next to such a clamp have neighbours on one side only within
    ``H`` and the clamp gives way under the tool (AISI 1045 case: with one row of 15 um the
    thrust fell from 128 to 54 N/mm at 0.02 mm of cut; two rows and more agree to 0.1 %)."""
    if spec.family != "CUTTING":
        return []
    out = []
    for key in ("fixedLayerHeight", "fixedColumnWidth"):
        value = float(spec[key])
        if 0.0 < value < H - 1e-12:
            out.append(f"warning: {key} {value:.3g} m is thinner than the kernel support "
                       f"H = {H:.3g} m: the clamp may give way (use at least H)")
    return out


def join_table(state, solid: np.ndarray, H: float) -> PairTable:
    """Pairs of solid particles of different bodies that join their contact groups: closer
    than ``H`` in the reference configuration ``x0``, same material, one of them fixed (a clamp
    holds the body it touches; the rule of the total-Lagrangian bonds, ``bonds.py``)."""
    n = state.n
    idx = np.flatnonzero(solid)
    if idx.size < 2:
        return PairTable.empty(n)
    xs = np.ascontiguousarray(state.x0[idx])
    start_s, index_s = neighbor_lists(xs, H)
    rows = idx[np.repeat(np.arange(idx.size), np.diff(start_s))]
    cols = idx[index_s]
    keep = ((state.body[rows] != state.body[cols])
            & (state.material[rows] == state.material[cols])
            & (state.fixed[rows] | state.fixed[cols]))
    rows, cols = rows[keep], cols[keep]
    start = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(rows, minlength=n), out=start[1:])
    return PairTable(start, np.ascontiguousarray(cols, np.int64), {})



@njit(cache=True, nogil=True)
def _shear_strength(index, active, material, flow, prm, eps_p, eps_dot, T, failed):
    """``sigma_y / sqrt(3)`` of the particles ``index`` [Pa] (``UpdatedLagrangianSolid
    .shear_strength``)."""
    out = np.empty(index.shape[0])
    for c in range(index.shape[0]):
        i = index[c]
        if not active[i]:
            out[c] = np.inf
        elif failed[i] != 0.0:
            out[c] = 0.0
        else:
            k = material[i]
            out[c] = PL.flow_stress(flow[k], prm[k], eps_p[i], eps_dot[i], T[i]) / math.sqrt(3.0)
    return out

class UpdatedLagrangianSolid(SolidModel):
    """Updated-Lagrangian SPH solid (module docstring)."""

    name = "updated-lagrangian"
    #: no physical viscosity: the materials' viscosity (the library Steel carries the seed's
    #: 11,000 Pa s) sets no time-step bound for these particles
    uses_viscosity = False

    def __init__(self, solver, state, spec, solid, resume):
        super().__init__(solver, state, spec, solid, resume)
        n, d = state.n, state.dim
        self.dim = d
        self.H = float(solver.H)
        self.kg = int(solver.kernel_codes[1])
        self.kw = int(solver.kernel_codes[0])
        self.sg = float(K.sigma(self.kg, self.H, d))
        self.sw = float(K.sigma(self.kw, self.H, d))
        mats = [spec.materials[name] for name in state.material_names]
        used = np.unique(state.material[solid]) if np.any(solid) else []
        # material model rows (plasticity.py) of the materials of this model's particles
        names = [state.material_names[k] for k in used]
        ma = PL.material_model_arrays(spec, names)
        nmat = len(mats)
        tab = np.zeros((nmat, UK.M_NCOL))
        self.flow = np.zeros(nmat, np.int64)
        self.eos = np.zeros(nmat, np.int64)
        self.prm = np.zeros((nmat, PL.NPRM))
        for r, k in enumerate(used):
            self.flow[k], self.eos[k], self.prm[k] = ma.flow[r], ma.eos[r], ma.prm[r]
            tab[k, UK.M_G] = ma.G[r]
            tab[k, UK.M_K] = ma.K[r]
            tab[k, UK.M_RHO0] = ma.rho0[r]
            # the artificial viscosity's sound speed: the EOS's bulk sound speed
            tab[k, UK.M_C] = ma.prm[r, PL.E_C0]
            w_dp = K.w_array(solver.kernel_names[0], [mats[k].sampleDistance], self.H, d)[0]
            tab[k, UK.M_WDPI] = 1.0 / w_dp if w_dp > 0 else 0.0
            tab[k, UK.M_COND] = ma.prm[r, PL.T_COND]
            tab[k, UK.M_CP] = ma.prm[r, PL.T_CP]
        self.mat = np.ascontiguousarray(tab)
        self.c_max = float(tab[:, UK.M_C].max()) if nmat else 0.0
        self.courant = float(spec["courantNumber"])
        self.prm = np.ascontiguousarray(self.prm)
        self.active = np.ascontiguousarray(solid, np.bool_)
        self.parallel = int(self.active.sum()) >= SERIAL_BELOW
        # serial or parallel passes, whichever is faster under the machine's load now
        self.chooser = ModeChooser(True) if self.parallel else None
        self.free = np.ascontiguousarray(~state.fixed)
        self.table = join_table(state, self.active, self.H)

        self.correct = bool(spec["kernelCorrection"])
        self.tc = spec["kernelGradient"] == "thomas-couchman"
        self.av = (float(spec["artificialViscosityAlpha"]), float(spec["artificialViscosityBeta"]))
        self.hg = float(spec["hourglassViscosity"])
        self.as_eps = float(spec["artificialStress"])
        self.as_n = float(spec["artificialStressExponent"])
        self.xeps = float(spec["xsphEpsilon"])
        self.conduct = bool(spec["heatConduction"])
        # the conduction interval [s] (conduction_interval): a fraction of the shortest
        # diffusion time rho0 cp h^2 / k of the model's materials
        t_d = [tab[k, UK.M_RHO0] * tab[k, UK.M_CP] * (0.5 * self.H) ** 2 / tab[k, UK.M_COND]
               for k in used if tab[k, UK.M_COND] > 0.0 and tab[k, UK.M_CP] > 0.0]
        self.conduction_every = (CONDUCTION_FRACTION * min(t_d)
                                 if self.conduct and t_d else 0.0)
        self.mirror = SY.MirrorPlanes(spec["symmetryPlanes"], d)
        if self.mirror.slab_thickness() < self.H:
            raise ProjectError(
                f"two opposite symmetryPlanes are {self.mirror.slab_thickness():.4g} m apart, "
                f"less than the kernel support H = {self.H:.4g} m: a slab between mirror "
                "planes must be at least H thick (its particles would need images of images)",
                key="symmetryPlanes", source=spec.source)
        if self.mirror and not resume:
            for k in range(self.mirror.k):
                side = state.x[solid] @ self.mirror.normal[k] - self.mirror.offset[k]
                if np.any(side < 0.0):
                    raise ProjectError(
                        f"{int((side < 0.0).sum())} particles lie behind symmetryPlanes[{k}] "
                        "(the normal points towards the material): move the bodies or flip "
                        "the normal", key="symmetryPlanes", source=spec.source)
        self.reflected = 0                          # particles put back across a plane

        ex = state.extra
        fresh = [k for k in EXTRA if not (resume and k in ex and ex[k].shape[0] == n)]
        for k in fresh:
            ex[k] = np.zeros((n,) + EXTRA[k])
        if "temperature" in fresh:
            # the thermal table's initial temperature (room temperature elsewhere)
            ex["temperature"][:] = ROOM_TEMPERATURE
            ex["temperature"][self.active] = self.prm[state.material[self.active], PL.T_INIT]
        if not resume:
            act = self.active
            state.rho[act] = self.mat[state.material[act], UK.M_RHO0]

        self.rho_new = np.zeros(n)
        self.T_new = np.zeros(n)
        self.A = np.zeros((n, UK.NA[d]))            # pass-1 rows (ul_kernels.pack1)
        self.B = np.zeros((n, UK.NB[d]))            # pass-2 rows, written by pass 1
        self.L = np.zeros((n, d, d))
        self.xsph = np.zeros((n, d))
        self.mumax = np.zeros(n)                    # largest approach rate mu_ij [m/s]
        self.work = np.zeros((n, 2, 3, 3)) if d == 3 else np.zeros((1, 2, 3, 3))
        self._own = None
        # the solver's neighbour list and contact groups (bind)
        self.verlet = None
        self.group = None
        self._seen = (None, -1)
        self._start = np.zeros(n + 1, np.int64)
        self._index = np.zeros(0, np.int32)
        self._ext = (self.active, self.free, state.material)   # with the ghost rows (mirror)
        self._ghosts = (np.zeros(0, np.int64), np.zeros(0, np.int64))
        # pair-once passes (HALF_PAIRS): the rows' first upper entries, the pairs' slots, the
        # pair terms
        self.half = HALF_PAIRS and d == 2 and not self.mirror and self.hg > 0.0
        self._upper = np.zeros(n, np.int64)
        self._mirror_slot = np.zeros(0, np.int64)
        self.W2 = np.zeros((0, 3))
        self._primed = bool(resume)
        self.notes += thin_clamp_warnings(spec, self.H)
        self.notes.append(
            f"updated-Lagrangian solid: {int(self.active.sum())} particles, "
            f"{'corrected' if self.correct else 'plain'} velocity gradient, Jaumann rate, "
            f"artificial stress eps = {self.as_eps:g} (n = {self.as_n:g}), "
            f"artificial viscosity alpha = {self.av[0]:g}, beta = {self.av[1]:g}, "
            f"hourglass viscosity {self.hg:g}"
            + (f", XSPH eps = {self.xeps:g}" if self.xeps > 0 else "")
            + (f", heat conduction (every {self.conduction_every:.3g} s)" if self.conduct
               else ", adiabatic")
            + (f", {self.mirror.k} symmetry plane(s)" if self.mirror else ""))

    # --- neighbours ---------------------------------------------------------------------------

    def bind(self, verlet, group) -> None:
        """The solver's neighbour list and contact groups, handed over once they exist (after
        this model: the groups come from its pair table): ``verlet`` the solver's
        ``VerletList`` (None when the solver searches no neighbours: the model keeps its
        own), ``group`` (n,) int32 the contact group of every particle."""
        self.verlet = verlet
        self.group = np.ascontiguousarray(group)

    def pairs(self, state):
        """The CSR neighbour list of the SPH sums (active particles of the same contact group
        within the Verlet radius), refreshed when the underlying Verlet list was rebuilt."""
        v = self.verlet
        if v is None or v.radius < self.H:
            if self._own is None:
                self._own = VerletList(self.H, SKIN * self.H)
            v = self._own
            x = state.x
            if v.x_ref is None or v.x_ref.shape != x.shape:
                v.build(x)
            else:
                # rebuild when some particle moved more than half the skin (VerletList's rule,
                # with the serial/parallel twin kernel)
                m2 = UK.max_displacement2(x, v.x_ref)
                limit = 0.5 * v.skin - 8.0 * np.finfo(np.float64).eps * v.cutoff
                if not (m2 <= limit * limit):
                    v.build(x)        # raises SimulationError naming a non-finite particle
        elif v.x_ref is None or v.x_ref.shape != state.x.shape:
            v.build(state.x)
        key = (id(v), v.n_builds)
        if key != self._seen:
            group = self.group if self.group is not None else np.zeros(state.n, np.int32)
            self._start, self._index = UK.filter_pairs(v.start, v.index, self.active, group)
            if self.mirror:
                self._add_ghosts(state, v.cutoff)
            elif self.half:
                self._half_lists()
            self._seen = key
        return self._start, self._index

    def _half_lists(self) -> None:
        """The pair slots of the pair-once passes for the lists just filtered (``half_map``);
        the pair-term arrays grow with some slack."""
        upper, mirror, ok = UK.half_map(self._start, self._index)
        if not ok:                              # (a filtered Verlet list is symmetric)
            raise RuntimeError("updated-Lagrangian solid: neighbour list not symmetric")
        self._upper, self._mirror_slot = upper, mirror
        nnz = self._index.shape[0]
        if self.W2.shape[0] < nnz:
            self.W2 = np.zeros((nnz + nnz // 8 + 16, 3))

    def _add_ghosts(self, state, cutoff: float) -> None:
        """Ghost rows of the mirror planes (``symmetry.py``) for the neighbour lists just
        built: the pack arrays grow by one row per ghost, the lists get the ghost neighbours."""
        mp = self.mirror
        x = np.ascontiguousarray(state.x)
        first, src, gmask = SY.ghost_candidates(x, self.active, mp.normal, mp.offset, cutoff,
                                                mp.masks)
        self._start, self._index = SY.extend_lists(x, self._start, self._index, self.active,
                                                   first, src, gmask, mp.normal, mp.offset,
                                                   cutoff)
        n, g = state.n, src.shape[0]
        if self.A.shape[0] != n + g:
            self.A = np.zeros((n + g, self.A.shape[1]))
            self.B = np.zeros((n + g, self.B.shape[1]))
        off = np.zeros(g, np.bool_)
        self._ext = (np.concatenate([self.active, off]), np.concatenate([self.free, off]),
                     np.concatenate([state.material, state.material[src]]))
        self._ghosts = (src, gmask)

    # --- the step -----------------------------------------------------------------------------

    def forces(self, state) -> None:
        """Advance the particle state with the half-step velocities (``dt = 0`` at the first
        call of a run) and add the SPH accelerations to ``state.a`` (module docstring)."""
        dt = float(state.dt) if self._primed else 0.0
        self._primed = True
        start, index = self.pairs(state)
        ex = state.extra
        T = ex["temperature"]
        UK.pack1(state.x, state.v, state.m, state.rho, T, self.active, state.material, self.mat,
                 0.5 * dt, self.A)
        mp = self.mirror
        src, gmask = self._ghosts
        if mp:
            SY.fill_ghosts_A(self.A, state.n, src, gmask, mp.Q, mp.normal, mp.offset)
        active, free, material = self._ext
        dt_cond = conduction_interval(float(state.time), dt, self.conduction_every)
        args1 = (self.A, active, free, material, start, index, self.kg, self.kw,
                 self.H, self.sg, self.sw, self.tc, self.correct, dt, self.av[0], self.av[1],
                 self.xeps, dt_cond, self.as_eps, self.mat, state.x, state.m, state.rho,
                 T, ex["stress_deviator"], ex["pressure"], ex["internal_energy"],
                 ex["von_mises"], ex["plastic_strain"], ex["plastic_strain_rate"],
                 ex["damage"], ex["failed"], self.flow, self.eos, self.prm, self.rho_new,
                 self.T_new, self.B, self.L, self.xsph, self.mumax, state.a)
        args2 = (self.B, active, free, start, index, self.kg, self.kw, self.H,
                 self.sg, self.sw, self.tc, self.as_eps, self.as_n, state.rho, self.rho_new, T,
                 self.T_new, state.a, self.A, self.hg, ex["internal_energy"], dt)
        par = self.chooser.pick() if self.chooser is not None else False
        t0 = time.perf_counter()
        if self.dim == 2:
            (UK.pass1_2d.parallel if par else UK.pass1_2d.serial)(*args1)
        else:
            (UK.pass1_3d.parallel if par else UK.pass1_3d.serial)(*args1, self.work)
        if mp:
            SY.fill_ghosts_B(self.B, state.n, src, gmask, mp.Q, mp.normal, mp.offset)
        if self.half:
            (UK.pass2_2d_pairs.parallel if par else UK.pass2_2d_pairs.serial)(
                self.B, free, start, index, self._upper, self._mirror_slot, self.kg, self.kw,
                self.H, self.sg, self.sw, self.tc, self.as_eps, self.as_n, self.A, self.hg,
                self.W2)
            (UK.pass2_2d_gather.parallel if par else UK.pass2_2d_gather.serial)(
                active, free, start, self.W2, state.rho, self.rho_new, T, self.T_new, state.a,
                self.hg, ex["internal_energy"], dt)
        elif self.dim == 2:
            (UK.pass2_2d.parallel if par else UK.pass2_2d.serial)(*args2)
        else:
            (UK.pass2_3d.parallel if par else UK.pass2_3d.serial)(*args2)
        if self.chooser is not None:
            self.chooser.record(time.perf_counter() - t0)

    @property
    def P(self):
        """``sigma M^-1 / rho^2`` of every particle (row-major, ``(n, d * d)``), a view of the
        pass-2 rows."""
        n = self.active.shape[0]
        return self.B[:n, 3:7] if self.dim == 2 else self.B[:n, 4:13]

    @property
    def R(self):
        """The corrected artificial stress ``R M^-1`` (row-major, ``(n, d * d)``), a view of
        the pass-2 rows."""
        n = self.active.shape[0]
        return self.B[:n, 7:11] if self.dim == 2 else self.B[:n, 13:22]

    def stable_dt(self, state) -> float:
        """Monaghan's (1992, eq. 4.12) bound with the artificial viscosity,
        ``C h / (c + 1.2 ((alpha + alpha_hg) c + beta max mu_ij))`` [s], ``h = H/2``, ``c`` the
        largest sound speed of the viscosity, ``mu_ij`` of the last force evaluation (``C`` the
        ``courantNumber``, ``alpha_hg`` the hourglass viscosity's linear coefficient, counted
        like Monaghan's alpha: its pair term has the same form). Binding only for strong
        viscosity (alpha + alpha_hg = 1.1: about 0.85 of the solver's acoustic step with
        ``H = 3 dx``); inf without viscosity."""
        alpha, beta = self.av
        alpha = alpha + self.hg
        if alpha <= 0.0 and beta <= 0.0:
            return math.inf
        c = self.c_max
        mu = float(self.mumax.max()) if state.n else 0.0
        den = c + 1.2 * (alpha * c + beta * mu)
        return self.courant * 0.5 * self.H / den if den > 0.0 else math.inf

    def shear_strength(self, state, index) -> np.ndarray:
        """The shear flow stress ``k = sigma_y / sqrt(3)`` [Pa] of the particles ``index``
        at their plastic strain, strain rate and temperature (0 for a failed particle, inf for
        an elastic material or a particle of another model): the limit of the friction stress
        on rigid surfaces (``chipsim.solvers.contact``)."""
        ex = state.extra
        return _shear_strength(index, self.active, state.material, self.flow, self.prm,
                               ex["plastic_strain"], ex["plastic_strain_rate"],
                               ex["temperature"], ex["failed"])

    def thermal_columns(self) -> tuple[np.ndarray, np.ndarray]:
        """Heat conductivity [W/(m K)] and specific heat [J/(kg K)] per material, as this
        model conducts and heats with them (zeros for materials of other models)."""
        return self.mat[:, UK.M_COND].copy(), self.mat[:, UK.M_CP].copy()

    def add_heat(self, state, index, heat) -> None:
        """Frictional heat ``heat`` (k,) [J] into the particles ``index``: internal energy
        ``e += q / m`` [J/kg] and temperature ``T += q / (m c_p)`` [K] (other models'
        particles are skipped)."""
        if index.size == 0:
            return
        mine = self.active[index]
        i, q = index[mine], heat[mine]
        ex = state.extra
        qm = q / state.m[i]
        ex["internal_energy"][i] += qm
        cp = self.mat[state.material[i], UK.M_CP]
        ex["temperature"][i] += np.divide(qm, cp, out=np.zeros_like(qm), where=cp > 0.0)

    def post_step(self, state) -> None:
        if self.xeps > 0.0:
            UK.xsph_shift(state.x, self.xsph, self.active, self.free, float(state.dt))
        if self.mirror:
            self.reflected += SY.reflect_crossed(state.x, state.v, self.active & self.free,
                                                 self.mirror.normal, self.mirror.offset)

    def energy(self, state) -> dict:
        """``elastic``: the stored elastic energy ``sum V (s:s/(4G) + p^2/(2K))`` [J];
        ``dissipated``: the rest of the internal energy ``sum m e`` (plastic work, artificial
        viscosity heating), so that kinetic + elastic + dissipated is the conserved total."""
        ex = state.extra
        out = np.zeros(state.n)
        UK.strain_energy(state.m, state.rho, ex["stress_deviator"], ex["pressure"],
                         self.active, state.material, self.mat, out)
        elastic = float(out.sum())
        internal = float(np.sum(state.m[self.active] * ex["internal_energy"][self.active]))
        return {"elastic": elastic, "dissipated": internal - elastic}
