"""Divergence-free SPH (Bender & Koschier 2015, "Divergence-free smoothed particle hydrodynamics",
SCA; 2017, "Divergence-free SPH for incompressible and viscous fluids", IEEE TVCG 23(3),
1193-1206): ``pressureSolver = "dfsph"``.

Two pressure solvers keep the fluid incompressible: a constant-density solver that removes the
density error the step would make, and a divergence-free solver that removes the velocity
divergence, the density's rate of change, at the end of the step. Both solve for a pressure
with the DFSPH factor ``alpha_i`` (the diagonal of the pressure system) in a relaxed Jacobi
iteration. Fluids with walls of boundary or fixed particles only (a free solid is an error).

Notation (SI): ``m`` [kg], ``rho`` [kg/m^3], ``x`` [m], ``v`` [m/s], ``dt`` [s], ``p`` [Pa],
``grad W_ij = grad_i W(x_i - x_j)`` [1/m^(d+1)], ``Psi_b = rho0 V_b`` [kg] the boundary
particle's mass equivalent (Akinci et al. 2012, as in ``fluid.py``, with the wall volumes
``V_b`` [m^d] of ``boundary.py``).

Density (``densityMethod``):

- "continuity" (the default): ``rho_i`` starts at ``rho0`` and advances with the rate below,
  ``rho_i(t + dt) = rho*_i``, the constant-density solver's prediction for the velocity the
  drift uses, so it is within the solver's tolerance by construction; walls with the plain
  Akinci volumes (as WCSPH with continuity density).
- "summation" (Bender & Koschier's): ``rho_i = sum_j m_j W_ij + sum_b Psi_b W_ib``, masses
  scaled at the start so a particle with a full neighbourhood has ``rho0``, wall volumes
  calibrated to a flat wall (as PCISPH). With walls of one particle layer this leaks: next to
  such a wall ``sum_j m_j grad W_ij + sum_b Psi_b grad W_ib`` points into the fluid (for the
  first row 90 - 0.549 x 150 > 0, in units of 1/m), so a particle moving towards the wall
  loses density and pressure; in the still tank of ``tests/physics/test_dfsph.py`` bottom-row
  particles sank through the wall within 0.1 s. With the plain Akinci volumes instead the
  first row starts 19 % above rho0 (30 % at the corners) and the first steps blow the fluid
  off the walls.

Pressure and rate:

- Rate of density change (the time derivative of the summation density) [kg/(m^3 s)]:
  ``Drho_i/Dt = sum_j m_j (v_i - v_j) . grad W_ij + sum_b Psi_b (v_i - v_b) . grad W_ib``.
- Pressure acceleration, applied to the velocities over the step (the symmetric form of
  ``fluid.py``; a wall particle mirrors the pressure and density of ``i``, so its pair term is
  ``Psi_b (p_i/rho_i^2 + p_i/rho_i^2)``, ``WALL_FACTOR`` 2) [m/s]:
  ``dv_i = -dt [sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad W_ij + 2 sum_b Psi_b p_i/rho_i^2
  grad W_ib]``. With the flat-wall calibration ``sum_b Psi_b grad W_ib`` is about ``-sum_j
  m_j grad W_ij`` next to a flat wall, so a uniform pressure exerts no force there only with
  the 2; with 1 (``fluid.py``'s code) the warm-start pressure of a still tank pushed its
  bottom row into the wall at 0.35 m/s in the first step.
- The DFSPH factor [m^(2d+2) / kg, i.e. (kg/m^3) / (kg/m^(d+1))^2]:
  ``alpha_i = rho_i / ((sum_j m_j grad W_ij + sum_b Psi_b grad W_ib) . (sum_j m_j grad W_ij +
  2 sum_b Psi_b grad W_ib) + sum_j m_i m_j |grad W_ij|^2)``, so that a pressure ``p_i`` of
  particle ``i`` alone changes its own ``Drho_i/Dt`` by exactly ``-dt p_i / (rho_i alpha_i)``
  (Bender & Koschier's factor, ``rho_i / (|sum_j m_j grad W_ij|^2 + sum_j |m_j grad W_ij|^2)``,
  with the walls' terms; ``m_i m_j`` for their ``m_j^2``, the same for equal masses; checked
  against the dense system in ``tests/unit/test_dfsph_kernels.py``).
- Constant-density solver: predicted density ``rho*_i = rho_i + dt Drho_i/Dt(v*)``; each
  iteration adds ``dp_i = omega (rho*_i - rho0) rho_i alpha_i / dt^2`` [Pa] (their ``kappa_i =
  (rho*_i - rho0) alpha_i / dt^2 = p_i / rho_i``, relaxed by ``OMEGA``) to the pressure, which
  stays >= 0 (a projected Jacobi step: a free surface takes no tension), and applies ``dv`` of
  the increment; until the mean compression ``mean(max(rho*_i - rho0, 0)) / rho0`` over the
  fluid particles is below ``dfsphDensityError`` and the largest below
  ``dfsphMaxDensityError`` (at least 2 and at most ``dfsphMaxIterations`` iterations; Bender
  & Koschier use the mean alone). The pressure of the last step is the warm start (its ``dv``
  applied first); a fluid body at rest on a wall starts from its hydrostatic pressure
  (``hydrostaticStart``).
- Divergence-free solver: each iteration adds ``dp_i = omega Drho_i/Dt rho_i alpha_i / dt``
  [Pa] (their ``kappa^v_i = Drho_i/Dt alpha_i / dt``, relaxed), the step's total pressure
  kept >= 0, not for particles with fewer than ``DIV_MIN_NEIGHBOURS`` of a full neighbourhood
  (a free surface), applies ``dv``, until the mean ``|Drho_i/Dt| dt / rho0`` (only
  compression where the bound holds the pressure) is below ``dfsphDivergenceError`` (at least
  1, at most ``dfsphMaxIterations`` iterations). Bender & Koschier correct compression only;
  correcting expansion too, within the pressure of the step, did not reduce the still tank's
  pressure noise.

The step, in ``chipsim.solvers.base``'s kick - drift - pre_step - step - kick - post_step (the
kicks leave the fluid particles alone; walls are unchanged):

1. ``drift``: ``v* = v + dt a_nonp`` (gravity, artificial and physical viscosity of the last
   ``step``, as WCSPH's: ``fluid.fluid_forces`` with p = 0), the constant-density solver on
   ``v*``, ``v = v*`` (and the continuity density ``rho = rho*``), ``x += dt v``;
2. ``pre_step``: neighbour update and the boundary-particle collision response of seed 4.2 (as
   for WCSPH; without it particles at a tank's corners passed between the wall particles);
3. ``step``: (summation density,) ``alpha``, the divergence-free solver on ``v`` (the velocity
   at the end of the step), then the non-pressure accelerations of the next step at the new
   ``x, v`` (so the time step, chosen after ``step``, sees the new velocities: CFL
   ``courantNumber dx / |v|max`` and the force and viscous bounds of ``solver.py``, no
   acoustic bound).

The solver's pressure (``sph_pressure``) is the sum of the two solvers' pressures of the step
(both act over ``dt``). It is not a smooth field: in the still tank single fits of it read
0.6-1.3 rho g H and their mean 0.87 rho g H (``tests/physics/test_dfsph.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from chipsim.solvers.sph import fluid as FL
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.fluid import FLUID
from chipsim.solvers.parallel import twin

#: the divergence-free solver skips particles with fewer neighbours than this fraction of a
#: particle inside the fluid's lattice (a free surface: a truncated kernel, SPlisHSPlasH's
#: "particle deficiency" rule)
DIV_MIN_NEIGHBOURS = 0.6
#: the constant-density solver iterates at least this many times
MIN_DENSITY_ITERATIONS = 2
#: Jacobi relaxation of both solvers. ``alpha`` is the exact diagonal of the pressure system
#: (``tests/unit/test_dfsph_kernels.py``), but the system is not diagonally dominant: in a still tank
#: at the fluid default H = 2.6 dx the eigenvalues of diag^-1 A reach 2.88, so the plain
#: DFSPH step (1) diverges (it did, in the first step of a still tank); 0.5 (IISPH's omega,
#: Ihmsen et al. 2014) keeps omega lambda_max < 2.
OMEGA = 0.5
#: a wall particle's pair term is ``WALL_FACTOR Psi_b p_i/rho_i^2 grad W_ib`` (module docstring)
WALL_FACTOR = 2.0


@twin
def factors(x, m, Vb, rho, rho0, material, role, start, index, kg, H, wf, alpha, nnb):
    """The DFSPH factor ``alpha_i`` (module docstring) and the neighbour count of every fluid
    particle (fluid and boundary neighbours within ``H``); 0 for other particles."""
    n, d = x.shape
    H2 = H * H
    sg = K.sigma(kg, H, d)
    for i in prange(n):
        alpha[i] = 0.0
        nnb[i] = 0
        if role[i] != FLUID:
            continue
        psi0 = rho0[material[i]]
        g0 = 0.0           # sum_j m_j grad W_ij + sum_b Psi_b grad W_ib (the rate's)
        g1 = 0.0
        g2 = 0.0
        b0 = 0.0           # sum_b Psi_b grad W_ib (the walls' extra pressure term)
        b1 = 0.0
        b2 = 0.0
        s2 = 0.0
        cnt = 0
        for q in range(start[i], start[i + 1]):
            j = index[q]
            dx0 = x[i, 0] - x[j, 0]
            dx1 = x[i, 1] - x[j, 1]
            r2 = dx0 * dx0 + dx1 * dx1
            dx2 = 0.0
            if d == 3:
                dx2 = x[i, 2] - x[j, 2]
                r2 += dx2 * dx2
            if r2 >= H2 or r2 == 0.0:
                continue
            gw = K.dwr_sig(kg, math.sqrt(r2), H, sg)     # grad W_ij = gw (x_i - x_j)
            if role[j] == FLUID:
                c = m[j]
                s2 += m[i] * m[j] * gw * gw * r2
            else:
                c = psi0 * Vb[j]
                b0 += (wf - 1.0) * c * gw * dx0
                b1 += (wf - 1.0) * c * gw * dx1
                b2 += (wf - 1.0) * c * gw * dx2
            g0 += c * gw * dx0
            g1 += c * gw * dx1
            g2 += c * gw * dx2
            cnt += 1
        S = g0 * (g0 + b0) + g1 * (g1 + b1) + g2 * (g2 + b2) + s2
        alpha[i] = rho[i] / S if S > 0.0 else 0.0
        nnb[i] = cnt


@njit(cache=True, inline="always")
def _rate(i, x, v, m, Vb, psi0, role, start, index, kg, H, sg):
    """``Drho_i/Dt`` [kg/(m^3 s)] (module docstring) of fluid particle ``i``."""
    d = x.shape[1]
    H2 = H * H
    acc = 0.0
    for q in range(start[i], start[i + 1]):
        j = index[q]
        dx0 = x[i, 0] - x[j, 0]
        dx1 = x[i, 1] - x[j, 1]
        r2 = dx0 * dx0 + dx1 * dx1
        vr = (v[i, 0] - v[j, 0]) * dx0 + (v[i, 1] - v[j, 1]) * dx1
        if d == 3:
            dx2 = x[i, 2] - x[j, 2]
            r2 += dx2 * dx2
            vr += (v[i, 2] - v[j, 2]) * dx2
        if r2 >= H2 or r2 == 0.0:
            continue
        f = K.dwr_sig(kg, math.sqrt(r2), H, sg) * vr       # (v_i - v_j) . grad W_ij
        acc += (m[j] if role[j] == FLUID else psi0 * Vb[j]) * f
    return acc


@twin
def density_increment(x, v, m, Vb, rho, rho0, material, role, free, start, index, kg, H,
                      alpha, dt, P, dp, err, rho_star):
    """Constant-density solver, one Jacobi step (module docstring): ``rho*_i``, the pressure
    increment ``dp_i`` [Pa] with ``P_i + dp_i >= 0``, ``P_i += dp_i``, and the compression
    ``err_i = max(rho*_i - rho0, 0) / rho0``."""
    n, d = x.shape
    sg = K.sigma(kg, H, d)
    for i in prange(n):
        dp[i] = 0.0
        err[i] = 0.0
        if role[i] != FLUID or not free[i]:
            continue
        r0 = rho0[material[i]]
        rs = rho[i] + dt * _rate(i, x, v, m, Vb, r0, role, start, index, kg, H, sg)
        rho_star[i] = rs
        e = rs - r0
        q = P[i] + OMEGA * e * rho[i] * alpha[i] / (dt * dt)
        if q < 0.0:
            q = 0.0
        dp[i] = q - P[i]
        P[i] = q
        err[i] = e / r0 if e > 0.0 else 0.0


@twin
def divergence_increment(x, v, m, Vb, rho, rho0, material, role, free, start, index, kg, H,
                         alpha, nnb, nmin, dt, P0, P, dp, err):
    """Divergence-free solver, one Jacobi step (module docstring): ``D = Drho_i/Dt`` (0 for
    particles with fewer than ``nmin`` neighbours), ``dp_i = omega D rho_i alpha_i / dt`` [Pa]
    with the step's total pressure ``P0_i + P_i + dp_i >= 0``, ``P_i += dp_i``, and the error
    ``err_i = |D| dt / rho0`` (``max(D, 0) dt / rho0`` where the bound holds the pressure)."""
    n, d = x.shape
    sg = K.sigma(kg, H, d)
    for i in prange(n):
        dp[i] = 0.0
        err[i] = 0.0
        if role[i] != FLUID or not free[i] or nnb[i] < nmin:
            continue
        r0 = rho0[material[i]]
        D = _rate(i, x, v, m, Vb, r0, role, start, index, kg, H, sg)
        q = P[i] + OMEGA * D * rho[i] * alpha[i] / dt
        e = abs(D)
        if q < -P0[i]:
            q = -P0[i]
            e = D if D > 0.0 else 0.0
        dp[i] = q - P[i]
        P[i] = q
        err[i] = e * dt / r0


@twin
def pressure_kick(x, m, Vb, rho, rho0, material, role, free, start, index, kg, H, wf, dp, dt,
                  v):
    """``v_i += dv_i`` of the pressure ``dp`` (module docstring) for the free fluid particles."""
    n, d = x.shape
    H2 = H * H
    sg = K.sigma(kg, H, d)
    for i in prange(n):
        if role[i] != FLUID or not free[i]:
            continue
        rhoi = rho[i]
        pi_ = dp[i] / (rhoi * rhoi)
        psi0 = rho0[material[i]]
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for q in range(start[i], start[i + 1]):
            j = index[q]
            dx0 = x[i, 0] - x[j, 0]
            dx1 = x[i, 1] - x[j, 1]
            r2 = dx0 * dx0 + dx1 * dx1
            dx2 = 0.0
            if d == 3:
                dx2 = x[i, 2] - x[j, 2]
                r2 += dx2 * dx2
            if r2 >= H2 or r2 == 0.0:
                continue
            gw = K.dwr_sig(kg, math.sqrt(r2), H, sg)
            if role[j] == FLUID:
                coef = m[j] * (pi_ + dp[j] / (rho[j] * rho[j]))
            else:
                coef = wf * psi0 * Vb[j] * pi_
            a0 += coef * gw * dx0
            a1 += coef * gw * dx1
            a2 += coef * gw * dx2
        v[i, 0] -= dt * a0
        v[i, 1] -= dt * a1
        if d == 3:
            v[i, 2] -= dt * a2


@twin
def add_velocity(v, a, role, free, dt):
    """``v* = v + dt a`` for the free fluid particles (the non-pressure accelerations)."""
    n, d = v.shape
    for i in prange(n):
        if role[i] == FLUID and free[i]:
            for k in range(d):
                v[i, k] += dt * a[i, k]


@njit(cache=True)
def mean_error(err, role):
    """``(mean, max)`` of ``err`` over the fluid particles (serial: the same sum in every
    run)."""
    s = 0.0
    top = 0.0
    c = 0
    for i in range(err.shape[0]):
        if role[i] == FLUID:
            s += err[i]
            c += 1
            if err[i] > top:
                top = err[i]
    return (s / c if c else 0.0), top


def full_neighbourhood(H: float, s: float, dim: int) -> int:
    """Neighbours within ``H`` of a particle inside a cubic lattice of spacing ``s``."""
    reach = int(math.ceil(H / s))
    g = np.arange(-reach, reach + 1) * s
    pts = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), -1).reshape(-1, dim)
    r = np.linalg.norm(pts, axis=1)
    return int(np.sum((r > 0) & (r < H)))


class DFSPH:
    """The DFSPH pressure of one SPH solver: work arrays, the two solvers, their statistics.

    ``setup``: the fluid's arrays (``fluid_setup.FluidSetup``); ``verlet``: the solver's
    neighbour list (kept current by the solver); ``s_fluid``: the fluid's sample distance [m];
    ``summation``: ``densityMethod`` "summation" (else continuity). ``notes``: what it chose,
    for the run log.

    ``iterations`` / ``div_iterations``: the last step's iteration counts; ``density_error``
    / ``divergence_error``: their final mean errors (fractions of rho0, per step for the
    divergence); ``total_iterations``: (density, divergence) summed over the run.
    """

    def __init__(self, setup, verlet, state, spec, s_fluid: float, summation: bool,
                 resume: bool = False):
        self.setup = setup
        self.verlet = verlet
        self.notes: list[str] = []
        n = state.n
        self.eta = float(spec["dfsphDensityError"])
        self.eta_max = float(spec["dfsphMaxDensityError"])
        self.eta_v = float(spec["dfsphDivergenceError"])
        self.kmax = int(spec["dfsphMaxIterations"])
        self.wf = WALL_FACTOR
        self.alpha = np.zeros(n)
        self.rho_star = np.zeros(n)
        self.summation = bool(summation)
        self.nnb = np.zeros(n, np.int64)
        self.nmin = int(math.ceil(DIV_MIN_NEIGHBOURS *
                                  full_neighbourhood(setup.H, s_fluid, state.dim)))
        self.fluid = setup.role == FLUID
        # constant-density pressure, the next step's warm start [Pa] (in the state: a resumed
        # run continues with it)
        if not resume or "dfsph_pressure" not in state.extra:
            state.extra["dfsph_pressure"] = np.zeros(n)
            if spec["hydrostaticStart"]:
                self.hydrostatic_start(state, s_fluid)
        self.P = state.extra["dfsph_pressure"]
        self._fresh = resume          # alpha not computed yet (a resumed run)
        self.Pv = np.zeros(n)         # divergence-free pressure of the step [Pa]
        self.dp = np.zeros(n)
        self.err = np.zeros(n)
        self.iterations = 0
        self.div_iterations = 0
        self.density_error = 0.0
        self.density_error_max = 0.0
        self.divergence_error = 0.0
        self.total_iterations = [0, 0]

    def hydrostatic_start(self, state, s_fluid: float) -> None:
        """A fluid body at rest on a wall (``fluid.hydrostatic_start``'s rule) starts with the
        hydrostatic pressure ``rho0 g (y_top - y)`` [Pa] as the first warm start, so the first
        step does not have to build it from zero (a still tank's first step otherwise took
        the 100-iteration limit and compressed the first rows by up to 18 %)."""
        su = self.setup
        tmp = state.rho.copy()
        ones = np.ones_like(su.rho0)
        # the linear equation of state with c0 = 1 m/s: rho - rho0 [kg/m^3] = p [Pa] numerically
        bodies = FL.hydrostatic_start(state.x, state.v, state.body, su.role, state.material,
                                      su.rho0, ones, su.g, FL.LINEAR, s_fluid, su.H, tmp)
        if bodies:
            fl = (su.role == FLUID) & np.isin(state.body, bodies)
            state.extra["dfsph_pressure"][fl] = tmp[fl] - su.rho0[state.material[fl]]
            self.notes.append(f"fluid bodies {bodies} at rest on a wall: DFSPH starts from "
                              "their hydrostatic pressure")

    def _args(self, state):
        su, v = self.setup, self.verlet
        return (state.x, state.v, state.m, su.Vb, state.rho, su.rho0, state.material, su.role,
                su.free, v.start, v.index, su.kernel_codes[1], su.H)

    def _factors(self, state):
        """Summation density (``densityMethod`` "summation") and ``alpha`` at the current
        positions."""
        su, v = self.setup, self.verlet
        if self.summation:
            FL.summation_density(state.x, state.m, su.Vb, su.rho0, state.material, su.role,
                                 v.start, v.index, su.kernel_codes[0], su.H, state.rho)
        factors(state.x, state.m, su.Vb, state.rho, su.rho0, state.material, su.role, v.start,
                v.index, su.kernel_codes[1], su.H, self.wf, self.alpha, self.nnb)

    def _kick(self, state, dt):
        su, v = self.setup, self.verlet
        pressure_kick(state.x, state.m, su.Vb, state.rho, su.rho0, state.material, su.role,
                      su.free, v.start, v.index, su.kernel_codes[1], su.H, self.wf, self.dp, dt,
                      state.v)

    def advect(self, state, dt: float) -> None:
        """``drift`` part: ``v* = v + dt a``, the constant-density solver on ``v*``."""
        su = self.setup
        if self._fresh:
            # a resumed run: no force evaluation built the neighbour list yet (the lists are
            # sorted by (i, j): the pairs within H come in the order of an unbroken run)
            v = self.verlet
            if v.x_ref is None or v.x_ref.shape != state.x.shape:
                v.build(state.x)
            self._factors(state)
            self._fresh = False
        add_velocity(state.v, state.a, su.role, su.free, dt)
        if dt <= 0.0:
            return
        # warm start: the last step's pressure
        self.dp[:] = self.P
        self._kick(state, dt)
        args = self._args(state)
        k = 0
        while True:
            density_increment(*args, self.alpha, dt, self.P, self.dp, self.err, self.rho_star)
            e, top = mean_error(self.err, su.role)
            if (k >= MIN_DENSITY_ITERATIONS and e < self.eta and top < self.eta_max) or \
                    k >= self.kmax:
                break
            self._kick(state, dt)
            k += 1
        # the last increment was computed but not applied: undo it in P
        self.P -= self.dp
        if not self.summation:
            # continuity density: rho(t + dt) = rho + dt Drho/Dt(x(t), v*), the predicted
            # density of the velocity the drift uses (so it is within the solver's tolerance)
            fl = self.fluid
            state.rho[fl] = self.rho_star[fl]
        self.iterations = k
        self.density_error = e
        self.density_error_max = top
        self.total_iterations[0] += k

    def project(self, state, dt: float) -> None:
        """``step`` part: summation density, ``alpha``, the divergence-free solver on ``v``,
        then the non-pressure accelerations of the next step into ``state.a`` (added) and the
        pressure of the step into ``sph_pressure``."""
        su = self.setup
        self._factors(state)
        self._fresh = False
        self.Pv[:] = 0.0
        k = 0
        e = 0.0
        if dt > 0.0:
            args = self._args(state)
            while True:
                divergence_increment(*args, self.alpha, self.nnb, self.nmin, dt, self.P,
                                     self.Pv, self.dp, self.err)
                e, _ = mean_error(self.err, su.role)
                if (k >= 1 and e < self.eta_v) or k >= self.kmax:
                    break
                self._kick(state, dt)
                k += 1
            self.Pv -= self.dp
        self.div_iterations = k
        self.divergence_error = e
        self.total_iterations[1] += k
        p = state.extra["sph_pressure"]
        fl = self.fluid
        p[fl] = self.P[fl] + self.Pv[fl]
        # the non-pressure accelerations (artificial viscosity, viscosity) with p = 0
        zero = self.dp
        zero[:] = 0.0
        su.non_pressure_forces(state, self.verlet, zero, self.err, state.a)
