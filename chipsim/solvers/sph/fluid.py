"""Weakly compressible SPH fluids: densities, equations of state and forces (seed 3.3.2).

Particle roles (``role: (n,) int8``): ``FLUID`` particles carry density and pressure; every other
particle in a fluid's neighbourhood (boundary particles, fixed walls, solids) acts as boundary
with the volume ``V_b`` of ``boundary.py`` (Akinci et al. 2012, "Versatile rigid-fluid coupling
for incompressible SPH", SIGGRAPH: ``Psi_b = rho0_i V_b``, scaled by the flat-wall calibration of
``boundary.wall_calibration``).

Density (``densityMethod``):

- summation (seed eq. 3.16): ``rho_i = sum_j m_j W_ij + sum_b Psi_b W_ib`` (self term included);
- continuity, in the form of the delta-SPH scheme (Antuono, Colagrossi, Marrone & Molteni
  2010, Comput. Phys. Commun. 181, 532-549, eq. 1; Colagrossi & Landrini 2003, J. Comput.
  Phys. 191, 448-475, eq. 14), ``V_j = m_j / rho_j`` [m^3]:
  ``drho_i/dt = rho_i [sum_j V_j (v_i - v_j) . grad_i W_ij + sum_b V_b (v_i - v_b) . grad_i W_ib]``
  [kg/(m^3 s)]: the density changes at the rate of the discrete velocity divergence, so it
  stays positive (the seed's eq. 3.17, ``sum_j m_j (v_i - v_j) . grad_i W_ij``, is the same for
  ``rho_i = rho_j = rho0`` but falls linearly: in the shipped vessel's splash a particle
  separating from a wall corner went from 250 to -40 kg/m^3 and the run blew up at 0.23 s);

Equation of state (``equationOfState``), ``c0`` the reference speed of sound (``sphSoundSpeed``):

- Tait (seed eq. 3.20 with k = c0^2, gamma = 7): ``p = c0^2 rho0 / 7 ((rho/rho0)^7 - 1)``;
- linear (seed eq. 3.19 with k = c0^2): ``p = c0^2 (rho - rho0)``;

negative pressures clamped to zero with ``clampNegativePressure``.

Accelerations of a fluid particle ``i`` [m/s^2]:

- pressure (seed eq. 3.25, the symmetric momentum-conserving form):
  ``-sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij - sum_b Psi_b 2 p_i/rho_i^2 grad_i W_ib``
  (the wall particle mirrors the pressure and density of ``i``);
- Monaghan (1992) artificial viscosity: ``-sum_j m_j Pi_ij grad_i W_ij`` with
  ``Pi_ij = (-alpha c0 mu_ij + beta mu_ij^2) / rho_ij`` for ``v_ij . x_ij < 0``,
  ``mu_ij = h v_ij . x_ij / (r^2 + 0.01 h^2)``, ``h = H/2``, ``rho_ij`` the mean density (walls:
  ``Psi_b`` for ``m_j`` and ``rho_i`` for ``rho_j``);
- physical viscosity (seed eq. 3.22):
  ``1/rho_i sum_j (mu_i + mu_j)/2 m_j/rho_j (v_j - v_i) L_ij`` with ``L_ij`` the Brookshaw (1985)
  Laplacian ``-2 (dW/dr) r / (r^2 + 0.01 h^2)`` or the kernel Laplacian (``viscosityLaplacian``),
  ``mu`` the dynamic viscosity [Pa s]; walls are no-slip: a wall particle ``b`` adds
  ``mu_i / rho_i V_b (v_b - v_i) L_ib`` (its own velocity and volume, Morris, Fox & Zhu 1997,
  "Modeling low Reynolds number incompressible flows using SPH", J. Comput. Phys. 136, 214-226,
  section 3: the viscous term with the wall's velocity).

A free solid particle next to fluid receives the reaction of the pressure and viscosity terms, so
momentum is conserved across the interface.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.parallel import twin

SOLID, FLUID, WALL = 0, 1, 2
TAIT_GAMMA = 7.0
TAIT, LINEAR = 0, 1


@twin
def summation_density(x, m, Vb, rho0, material, role, start, index, kw, H, rho):
    """Seed eq. 3.16 (+ Akinci boundary term) into ``rho`` for the fluid particles [kg/m^3]."""
    n, d = x.shape
    for i in prange(n):
        if role[i] != FLUID:
            continue
        r0 = rho0[material[i]]
        acc = m[i] * K.w(kw, 0.0, H, d)
        for p in range(start[i], start[i + 1]):
            j = index[p]
            r2 = 0.0
            for k in range(d):
                t = x[i, k] - x[j, k]
                r2 += t * t
            if r2 >= H * H:
                continue
            wv = K.w(kw, math.sqrt(r2), H, d)
            if role[j] == FLUID:
                acc += m[j] * wv
            else:
                acc += r0 * Vb[j] * wv
        rho[i] = acc


@twin
def continuity_rate(x, v, m, Vb, rho0, material, role, start, index, kg, H, drho):
    """Seed eq. 3.17 (+ Akinci boundary term), ``drho_i/dt = sum_j m_j (v_i - v_j) . grad_i
    W_ij + sum_b rho0 V_b (v_i - v_b) . grad_i W_ib`` [kg/(m^3 s)]: the time derivative of the
    summation density. Equal to the delta-SPH rate of ``fluid_forces`` (module docstring) where
    every density is ``rho0``; the solver uses ``fluid_forces``."""
    n, d = x.shape
    H2 = H * H
    sg = K.sigma(kg, H, d)
    for i in prange(n):
        if role[i] != FLUID:
            continue
        r0 = rho0[material[i]]
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        xi2 = x[i, 2] if d == 3 else 0.0
        vi0 = v[i, 0]
        vi1 = v[i, 1]
        vi2 = v[i, 2] if d == 3 else 0.0
        acc = 0.0
        for p in range(start[i], start[i + 1]):
            j = index[p]
            t0 = xi0 - x[j, 0]
            t1 = xi1 - x[j, 1]
            r2 = t0 * t0 + t1 * t1
            vr = (vi0 - v[j, 0]) * t0 + (vi1 - v[j, 1]) * t1
            if d == 3:
                t2 = xi2 - x[j, 2]
                r2 += t2 * t2
                vr += (vi2 - v[j, 2]) * t2
            if r2 >= H2 or r2 == 0.0:
                continue
            r = math.sqrt(r2)
            f = K.dw_sig(kg, r, H, sg) / r * vr      # (v_i - v_j) . grad_i W_ij
            acc += (m[j] if role[j] == FLUID else r0 * Vb[j]) * f
        drho[i] = acc


@twin
def add_rate(rho, drho, role, dt):
    """``rho += drho dt`` for the fluid particles."""
    for i in prange(rho.shape[0]):
        if role[i] == FLUID:
            rho[i] += drho[i] * dt


@twin
def predict_density(rho, rho_old, drho, role, dt):
    """Continuity predictor: ``rho_old = rho``, ``rho += drho dt`` (fluid particles)."""
    for i in prange(rho.shape[0]):
        if role[i] == FLUID:
            rho_old[i] = rho[i]
            rho[i] += drho[i] * dt


@twin
def correct_density(rho, rho_old, drho, drho_new, role, dt):
    """Continuity corrector: ``rho = rho_old + dt drho_new``, ``drho = drho_new`` (``drho_new``
    from the half-step velocities, so the density advances with the time-centred rate, like the
    positions)."""
    for i in prange(rho.shape[0]):
        if role[i] == FLUID:
            rho[i] = rho_old[i] + dt * drho_new[i]
            drho[i] = drho_new[i]


@njit(cache=True, inline="always")
def pressure_of(rho, r0, c0, eos, clamp):
    if eos == TAIT:
        ratio = rho / r0
        r2 = ratio * ratio
        r4 = r2 * r2
        p = c0 * c0 * r0 / TAIT_GAMMA * (r4 * r2 * ratio - 1.0)
    else:
        p = c0 * c0 * (rho - r0)
    if clamp and p < 0.0:
        p = 0.0
    return p


@twin
def equation_of_state(rho, material, role, rho0, c0, eos, clamp, p):
    """Pressure of the fluid particles [Pa] (seed eqs. 3.19, 3.20)."""
    for i in prange(rho.shape[0]):
        if role[i] == FLUID:
            mt = material[i]
            p[i] = pressure_of(rho[i], rho0[mt], c0[mt], eos, clamp)


@twin
def fluid_forces(x, v, m, rho, p, Vb, material, role, free, rho0, c0, visc, start, index,
                 kg, kl, lap_mode, alpha, beta, H, want_drho, drho, a):
    """Add the pressure, artificial-viscosity and viscous accelerations (module docstring) of
    the free fluid particles, and their reactions on free solid particles, to ``a``; with
    ``want_drho`` also the continuity rate (delta-SPH form, module docstring) of the fluid
    particles into ``drho``, from the same pair loop."""
    n, d = x.shape
    h = 0.5 * H
    eps2 = 0.01 * h * h
    H2 = H * H
    sg = K.sigma(kg, H, d)
    sl = K.sigma(kl, H, d)
    use_av = alpha > 0.0 or beta > 0.0
    any_visc = False
    for k in range(visc.shape[0]):
        if visc[k] > 0.0:
            any_visc = True
    for i in prange(n):
        if not free[i]:
            continue
        ri = role[i]
        if ri != FLUID and ri != SOLID:
            continue
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        xi2 = x[i, 2] if d == 3 else 0.0
        vi0 = v[i, 0]
        vi1 = v[i, 1]
        vi2 = v[i, 2] if d == 3 else 0.0
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        if ri == FLUID:
            mi = material[i]
            rhoi = rho[i]
            pi_ = p[i] / (rhoi * rhoi)
            c0i = c0[mi]
            r0i = rho0[mi]
            vsi = visc[mi]
            dr = 0.0
            for q in range(start[i], start[i + 1]):
                j = index[q]
                dx0 = xi0 - x[j, 0]
                dx1 = xi1 - x[j, 1]
                r2 = dx0 * dx0 + dx1 * dx1
                dx2 = 0.0
                if d == 3:
                    dx2 = xi2 - x[j, 2]
                    r2 += dx2 * dx2
                if r2 >= H2 or r2 == 0.0:
                    continue
                dv0 = vi0 - v[j, 0]
                dv1 = vi1 - v[j, 1]
                dv2 = vi2 - v[j, 2] if d == 3 else 0.0
                vr = dv0 * dx0 + dv1 * dx1 + dv2 * dx2
                r = math.sqrt(r2)
                gw = K.dwr_sig(kg, r, H, sg)         # grad_i W_ij = gw (x_i - x_j)
                if role[j] == FLUID:
                    mj = m[j]
                    rhoj = rho[j]
                    dr += mj / rhoj * gw * vr
                    coef = mj * (pi_ + p[j] / (rhoj * rhoj))
                    if use_av and vr < 0.0:
                        mu_ij = h * vr / (r2 + eps2)
                        cbar = 0.5 * (c0i + c0[material[j]])
                        coef += 2.0 * mj * (-alpha * cbar * mu_ij + beta * mu_ij * mu_ij) / \
                            (rhoi + rhoj)
                    if any_visc:
                        vsj = visc[material[j]]
                        if vsi > 0.0 or vsj > 0.0:
                            if lap_mode == 0:
                                lap = -2.0 * K.dw_sig(kl, r, H, sl) * r / (r2 + eps2)
                            else:
                                lap = K.laplacian(kl, r, H, d)
                            f = 0.5 * (vsi + vsj) * mj / rhoj * lap / rhoi
                            a0 -= f * dv0
                            a1 -= f * dv1
                            a2 -= f * dv2
                else:
                    psi = r0i * Vb[j]
                    dr += Vb[j] * gw * vr
                    coef = psi * pi_
                    if use_av and vr < 0.0:
                        mu_ij = h * vr / (r2 + eps2)
                        coef += psi * (-alpha * c0i * mu_ij + beta * mu_ij * mu_ij) / rhoi
                    if vsi > 0.0:
                        # no-slip wall: the viscous term with the wall's velocity and volume
                        if lap_mode == 0:
                            lap = -2.0 * K.dw_sig(kl, r, H, sl) * r / (r2 + eps2)
                        else:
                            lap = K.laplacian(kl, r, H, d)
                        fv = vsi * Vb[j] * lap / rhoi
                        a0 -= fv * dv0
                        a1 -= fv * dv1
                        a2 -= fv * dv2
                f = coef * gw
                a0 -= f * dx0
                a1 -= f * dx1
                a2 -= f * dx2
            if want_drho:
                drho[i] = rhoi * dr                 # delta-SPH continuity (module docstring)
        else:
            # reaction of the fluid's boundary terms on a free solid particle b = i
            for q in range(start[i], start[i + 1]):
                j = index[q]
                if role[j] != FLUID:
                    continue
                dx0 = x[j, 0] - xi0
                dx1 = x[j, 1] - xi1
                r2 = dx0 * dx0 + dx1 * dx1
                dx2 = 0.0
                if d == 3:
                    dx2 = x[j, 2] - xi2
                    r2 += dx2 * dx2
                if r2 >= H2 or r2 == 0.0:
                    continue
                vr = (v[j, 0] - vi0) * dx0 + (v[j, 1] - vi1) * dx1
                if d == 3:
                    vr += (v[j, 2] - vi2) * dx2
                r = math.sqrt(r2)
                mj = material[j]
                psi = rho0[mj] * Vb[i]
                coef = psi * p[j] / (rho[j] * rho[j])
                if use_av and vr < 0.0:
                    mu_ij = h * vr / (r2 + eps2)
                    coef += psi * (-alpha * c0[mj] * mu_ij + beta * mu_ij * mu_ij) / rho[j]
                gw = K.dwr_sig(kg, r, H, sg)         # grad_j W_ji = gw (x_j - x_i)
                f = m[j] / m[i] * coef * gw
                a0 += f * dx0
                a1 += f * dx1
                a2 += f * dx2
                vsj = visc[mj]
                if vsj > 0.0:
                    # reaction of the fluid's no-slip viscous term (momentum conserved)
                    if lap_mode == 0:
                        lap = -2.0 * K.dw_sig(kl, r, H, sl) * r / (r2 + eps2)
                    else:
                        lap = K.laplacian(kl, r, H, d)
                    fv = m[j] / m[i] * vsj * Vb[i] * lap / rho[j]
                    a0 += fv * (v[j, 0] - vi0)
                    a1 += fv * (v[j, 1] - vi1)
                    if d == 3:
                        a2 += fv * (v[j, 2] - vi2)
        a[i, 0] += a0
        a[i, 1] += a1
        if d == 3:
            a[i, 2] += a2


@twin
def fluid_energy(rho, m, material, role, rho0, c0, eos, clamp, out):
    """Stored compression energy ``m_i e(rho_i)``, ``e = int_rho0^rho p/rho'^2 drho'`` [J], the
    potential of the pressure force (with ``clamp``: zero below the rest density, where the
    clamped pressure is zero)."""
    for i in prange(rho.shape[0]):
        out[i] = 0.0
        if role[i] != FLUID:
            continue
        mt = material[i]
        r0 = rho0[mt]
        c2 = c0[mt] * c0[mt]
        x = rho[i] / r0
        if clamp and x < 1.0:
            continue
        if eos == TAIT:
            B = c2 * r0 / TAIT_GAMMA
            g1 = TAIT_GAMMA - 1.0
            e = B / r0 * ((x ** g1 - 1.0) / g1 + 1.0 / x - 1.0)
        else:
            e = c2 * (math.log(x) + 1.0 / x - 1.0)
        out[i] = m[i] * e


#: the reference sound speed chosen from the scene is this many times its largest expected speed
MACH_FACTOR = 10.0


def expected_speed(x, v, role, material, k, g) -> tuple[float, float, float]:
    """The largest flow speed a fluid of material ``k`` can be expected to reach [m/s], with
    its two parts ``(U, sqrt(2 g H), v0)``.

    ``U = max(sqrt(2 g H), v0)``: the free-fall speed from the fluid's highest particle down to
    the lowest particle of the scene (``H`` [m] along ``y``, ``g`` [m/s^2] the fluid's gravity;
    Torricelli: a dam-break surge front or a falling block reaches about this speed), and the
    largest initial speed ``v0`` of any particle (fluid, or a moving wall that drives it).
    ``x: (n, d) [m]``, ``v: (n, d) [m/s]``."""
    mine = (role == FLUID) & (material == k)
    if not mine.any():
        return 0.0, 0.0, 0.0
    H = float(x[mine, 1].max() - x[:, 1].min())
    fall = math.sqrt(2.0 * max(g, 0.0) * max(H, 0.0))
    v0 = float(np.sqrt((v * v).sum(axis=1)).max()) if len(v) else 0.0
    return max(fall, v0), fall, v0


def scene_sound_speed(U: float) -> float:
    """Weakly compressible reference sound speed from the scene's largest expected speed
    ``U`` [m/s]: ``c0 = 10 U`` [m/s] (Monaghan 1994, "Simulating free surface flows with SPH",
    J. Comput. Phys. 110, 399-406: a Mach number ``M = U / c0 = 0.1`` keeps the density
    variation ``|rho - rho0| / rho0 ~ M^2`` at about 1 %)."""
    return MACH_FACTOR * U


def hydrostatic_start(x, v, body, role, material, rho0, c0, g, eos, s, H, rho) -> list[int]:
    """Start the fluid bodies that rest on something in hydrostatic equilibrium; returns the
    bodies set.

    A fluid body (``body`` index) is at rest when all its particles have ``v = 0`` and rests on
    something when a non-fluid particle lies less than ``H`` [m] below its lowest particle
    within its horizontal extent (``H`` the kernel support). Its particles then get the
    density of the hydrostatic pressure ``p = rho0 g (y_top - y)`` [Pa] (``y_top`` the body's
    highest particle + ``s/2``, ``s`` its sample distance [m]) through the equation of state:
    Tait ``rho = rho0 (1 + 7 p / (rho0 c0^2))^(1/7)``, linear ``rho = rho0 + p / c0^2``
    [kg/m^3] (inverses of ``pressure_of``). Without it a column released at rest first sinks
    and rings with its lowest acoustic mode (period about 4 y_top / c0), which the small
    artificial viscosity damps only over seconds. A falling block (not resting) keeps
    ``rho0``: in free fall its pressure is zero. ``x, v: (n, d)``, ``rho: (n,)`` written."""
    done = []
    fluid = role == FLUID
    other = ~fluid
    d = x.shape[1]
    for b in np.unique(body[fluid]):
        mine = fluid & (body == b)
        if np.any(v[mine] != 0.0):
            continue
        k = int(material[mine][0])
        if g[k] <= 0.0:
            continue
        xm = x[mine]
        y_low = xm[:, 1].min()
        below = other & (x[:, 1] < y_low) & (x[:, 1] > y_low - H)
        for c in [0] + ([2] if d == 3 else []):
            below &= (x[:, c] >= xm[:, c].min() - H) & (x[:, c] <= xm[:, c].max() + H)
        if not below.any():
            continue
        r0, c2 = rho0[k], c0[k] * c0[k]
        p = r0 * g[k] * (xm[:, 1].max() + 0.5 * s - xm[:, 1])
        if eos == TAIT:
            rho[mine] = r0 * (1.0 + TAIT_GAMMA * p / (r0 * c2)) ** (1.0 / TAIT_GAMMA)
        else:
            rho[mine] = r0 + p / c2
        done.append(int(b))
    return done
