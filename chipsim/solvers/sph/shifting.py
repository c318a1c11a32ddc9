"""Particle shifting for weakly compressible fluids (key ``particleShifting``, off by default).

Lagrangian particles follow the flow's streamlines and bunch up along them; the kernel
estimates degrade and, at free surfaces, particles string out. Lind, Xu, Stansby & Rogers
(2012, "Incompressible smoothed particle hydrodynamics for free-surface flows: a generalised
diffusion-based algorithm for stability and validations for impulsive flows and propagating
waves", J. Comput. Phys. 231, 1499-1523, eqs. 13-17) move every fluid particle, after each
step, down the gradient of the particle concentration (Fick's law):

    dr_i = -D_i grad C_i,   D_i = A h |v_i| dt                                  [m]
    grad C_i = sum_j V_j grad_i W_ij                                            [1/m]
    (V_j = m_j / rho_j for fluid neighbours, the boundary volume V_b for walls)

with ``A = 2`` (Lind et al. use 1-6), ``h = H/2`` [m], ``|v_i|`` [m/s] and ``dt`` [s]. At a free
surface the concentration gradient points into the fluid; moving along it would pull the
surface inwards, so (Lind et al. 2012, section 3.3) particles with a cut neighbourhood,
``div r_i = -sum_j V_j (x_i - x_j) . grad_i W_ij < d - 0.5`` (``d`` inside a full one), are
shifted only along the surface, ``dr_i <- (I - n_i n_i) dr_i`` with
``n_i = -grad C_i / |grad C_i|``, and particles with ``div r_i < d / 2`` (spray) are not shifted.
A shift is at most ``0.1 h``. The density is carried with the particle to first order,
``rho_i += dr_i . <grad rho>_i`` (the renormalised gradient of ``density_diffusion``).
"""

from __future__ import annotations

import math

from numba import prange

from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.fluid import FLUID
from chipsim.solvers.sph.parallel import twin

#: Lind et al.'s diffusion coefficient A (1-6 in their tests)
SHIFT_A = 2.0
#: the largest shift per step, in units of h
SHIFT_MAX = 0.1


@twin
def shifting_displacement(x, v, m, rho, Vb, role, free, start, index, kg, H, dt, dr):
    """``dr[i]`` = the shift of every free fluid particle (module docstring) [m];
    ``x, v, dr: (n, d)``, ``m, rho, Vb: (n,)``."""
    n, d = x.shape
    H2 = H * H
    h = 0.5 * H
    sg = K.sigma(kg, H, d)
    for i in prange(n):
        for k in range(d):
            dr[i, k] = 0.0
        if role[i] != FLUID or not free[i]:
            continue
        g0 = g1 = g2 = 0.0
        div = 0.0
        for q in range(start[i], start[i + 1]):
            j = index[q]
            t0 = x[i, 0] - x[j, 0]
            t1 = x[i, 1] - x[j, 1]
            t2 = x[i, 2] - x[j, 2] if d == 3 else 0.0
            r2 = t0 * t0 + t1 * t1 + t2 * t2
            if r2 >= H2 or r2 == 0.0:
                continue
            Vj = m[j] / rho[j] if role[j] == FLUID else Vb[j]
            gw = K.dwr_sig(kg, math.sqrt(r2), H, sg) * Vj      # V_j grad_i W_ij = gw x_ij
            g0 += gw * t0
            g1 += gw * t1
            g2 += gw * t2
            div -= gw * r2
        if div < 0.5 * d:
            continue                                              # spray: not shifted
        speed = 0.0
        for k in range(d):
            speed += v[i, k] * v[i, k]
        D = SHIFT_A * h * math.sqrt(speed) * dt
        s0 = -D * g0
        s1 = -D * g1
        s2 = -D * g2
        if div < d - 0.5:
            gn = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
            if gn > 0.0:
                n0 = g0 / gn
                n1 = g1 / gn
                n2 = g2 / gn
                sn = s0 * n0 + s1 * n1 + s2 * n2
                s0 -= sn * n0
                s1 -= sn * n1
                s2 -= sn * n2
        mag = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        if mag > SHIFT_MAX * h:
            f = SHIFT_MAX * h / mag
            s0 *= f
            s1 *= f
            s2 *= f
        dr[i, 0] = s0
        dr[i, 1] = s1
        if d == 3:
            dr[i, 2] = s2


@twin
def apply_shift(x, rho, grad, dr, role):
    """``x += dr``, ``rho += dr . grad`` for the fluid particles."""
    n, d = x.shape
    for i in prange(n):
        if role[i] != FLUID:
            continue
        c = 0.0
        for k in range(d):
            x[i, k] += dr[i, k]
            c += dr[i, k] * grad[i, k]
        rho[i] += c
