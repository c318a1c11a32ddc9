"""Weakly compressible SPH fluids: densities, equations of state and forces (seed 3.3.2).

Particle roles (``role: (n,) int8``): ``FLUID`` particles carry density and pressure; every other
particle in a fluid's neighbourhood (boundary particles, fixed walls, solids) acts as boundary
with the volume ``V_b`` of ``boundary.py`` (Akinci et al. 2012, "Versatile rigid-fluid coupling
for incompressible SPH", SIGGRAPH: ``Psi_b = rho0_i V_b``, scaled by the flat-wall calibration of
``boundary.wall_calibration``).

Density (``densityMethod``):

- summation (seed eq. 3.16): ``rho_i = sum_j m_j W_ij + sum_b Psi_b W_ib`` (self term included);
- continuity (seed eq. 3.17, with the kernel gradient):
  ``drho_i/dt = sum_j m_j (v_i - v_j) . grad_i W_ij + sum_b Psi_b (v_i - v_b) . grad_i W_ib``.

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
  Laplacian ``-2 (dW/dr) r / (r^2 + 0.01 h^2)`` or the kernel Laplacian (``viscosityLaplacian``).

A free solid particle next to fluid receives the reaction of the pressure and viscosity terms, so
momentum is conserved across the interface.
"""

from __future__ import annotations

import math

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
    """Seed eq. 3.17 (+ Akinci boundary term): ``drho/dt`` of the fluid particles [kg/(m^3 s)]."""
    n, d = x.shape
    for i in prange(n):
        if role[i] != FLUID:
            continue
        r0 = rho0[material[i]]
        acc = 0.0
        for p in range(start[i], start[i + 1]):
            j = index[p]
            r2 = 0.0
            vr = 0.0
            for k in range(d):
                t = x[i, k] - x[j, k]
                r2 += t * t
                vr += (v[i, k] - v[j, k]) * t
            if r2 >= H * H or r2 == 0.0:
                continue
            r = math.sqrt(r2)
            f = K.dw(kg, r, H, d) / r * vr      # (v_i - v_j) . grad_i W_ij
            acc += (m[j] if role[j] == FLUID else r0 * Vb[j]) * f
        drho[i] = acc


@twin
def add_rate(rho, drho, role, dt):
    """``rho += drho dt`` for the fluid particles."""
    for i in prange(rho.shape[0]):
        if role[i] == FLUID:
            rho[i] += drho[i] * dt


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
                 kg, kl, lap_mode, alpha, beta, H, a):
    """Add the pressure, artificial-viscosity and viscous accelerations (module docstring) of
    the free fluid particles, and their reactions on free solid particles, to ``a``."""
    n, d = x.shape
    h = 0.5 * H
    eps2 = 0.01 * h * h
    use_av = alpha > 0.0 or beta > 0.0
    for i in prange(n):
        if not free[i]:
            continue
        ri = role[i]
        if ri == FLUID:
            mi = material[i]
            pi_ = p[i] / (rho[i] * rho[i])
            for q in range(start[i], start[i + 1]):
                j = index[q]
                r2 = 0.0
                vr = 0.0
                for k in range(d):
                    t = x[i, k] - x[j, k]
                    r2 += t * t
                    vr += (v[i, k] - v[j, k]) * t
                if r2 >= H * H or r2 == 0.0:
                    continue
                r = math.sqrt(r2)
                gw = K.dw(kg, r, H, d) / r          # grad_i W_ij = gw (x_i - x_j)
                if role[j] == FLUID:
                    mj = m[j]
                    coef = mj * (pi_ + p[j] / (rho[j] * rho[j]))
                    if use_av and vr < 0.0:
                        mu_ij = h * vr / (r2 + eps2)
                        cbar = 0.5 * (c0[mi] + c0[material[j]])
                        coef += mj * (-alpha * cbar * mu_ij + beta * mu_ij * mu_ij) / \
                            (0.5 * (rho[i] + rho[j]))
                    if visc[mi] > 0.0 or visc[material[j]] > 0.0:
                        if lap_mode == 0:
                            lap = -2.0 * K.dw(kl, r, H, d) * r / (r2 + eps2)
                        else:
                            lap = K.laplacian(kl, r, H, d)
                        f = 0.5 * (visc[mi] + visc[material[j]]) * mj / rho[j] * lap / rho[i]
                        for k in range(d):
                            a[i, k] += f * (v[j, k] - v[i, k])
                else:
                    # mirrored pressure: the wall particle acts as fluid of mass Psi_b with the
                    # pressure and density of i
                    psi = rho0[mi] * Vb[j]
                    coef = psi * pi_
                    if use_av and vr < 0.0:
                        mu_ij = h * vr / (r2 + eps2)
                        coef += psi * (-alpha * c0[mi] * mu_ij + beta * mu_ij * mu_ij) / rho[i]
                for k in range(d):
                    a[i, k] -= coef * gw * (x[i, k] - x[j, k])
        elif ri == SOLID:
            # reaction of the fluid's boundary terms on a free solid particle b = i
            for q in range(start[i], start[i + 1]):
                j = index[q]
                if role[j] != FLUID:
                    continue
                r2 = 0.0
                vr = 0.0
                for k in range(d):
                    t = x[j, k] - x[i, k]
                    r2 += t * t
                    vr += (v[j, k] - v[i, k]) * t
                if r2 >= H * H or r2 == 0.0:
                    continue
                r = math.sqrt(r2)
                mj = material[j]
                psi = rho0[mj] * Vb[i]
                coef = psi * p[j] / (rho[j] * rho[j])
                if use_av and vr < 0.0:
                    mu_ij = h * vr / (r2 + eps2)
                    coef += psi * (-alpha * c0[mj] * mu_ij + beta * mu_ij * mu_ij) / rho[j]
                gw = K.dw(kg, r, H, d) / r          # grad_j W_ji = gw (x_j - x_i)
                f = m[j] / m[i] * coef * gw
                for k in range(d):
                    a[i, k] += f * (x[j, k] - x[i, k])


@twin
def fluid_energy(rho, m, material, role, rho0, c0, eos, out):
    """Stored compression energy ``m_i e(rho_i)``, ``e = int_rho0^rho p/rho'^2 drho'`` [J]
    (unclamped equation of state)."""
    for i in prange(rho.shape[0]):
        out[i] = 0.0
        if role[i] != FLUID:
            continue
        mt = material[i]
        r0 = rho0[mt]
        c2 = c0[mt] * c0[mt]
        x = rho[i] / r0
        if eos == TAIT:
            B = c2 * r0 / TAIT_GAMMA
            g1 = TAIT_GAMMA - 1.0
            e = B / r0 * ((x ** g1 - 1.0) / g1 + 1.0 / x - 1.0)
        else:
            e = c2 * (math.log(x) + 1.0 / x - 1.0)
        out[i] = m[i] * e
