"""Density diffusion for weakly compressible SPH (delta-SPH), key ``densityDiffusion``.

The continuity equation (seed eq. 3.17) lets the density of neighbouring particles drift apart:
a checkerboard of high and low densities the pressure gradient does not see, which makes
pressures noisy and, at a free surface, throws particles off as spray. Molteni & Colagrossi
(2009, "A simple procedure to improve the pressure evaluation in hydrodynamic context using the
SPH", Comput. Phys. Commun. 180, 861-872, eq. 9) add a diffusive term to the continuity rate of
every fluid particle ``i`` [kg/(m^3 s)]:

    D_i = 2 delta h c0 sum_j psi_ij (x_j - x_i) . grad_i W_ij / |x_ij|^2  m_j / rho_j

with ``psi_ij = rho_j - rho_i`` [kg/m^3], ``delta`` dimensionless (0.1 in the paper),
``h = H/2`` the smoothing length [m] (``H`` the kernel support) and ``c0`` the reference speed
of sound [m/s]. The sum is a Brookshaw (1985) Laplacian, so
``D_i ~ delta h c0 laplacian(rho)``: it smooths the density at the scale of a particle and
vanishes as ``h -> 0``. It conserves mass (``sum_i m_i/rho_i D_i = 0`` for equal ``m/rho``: the
pair terms are antisymmetric) and does not touch momentum.

Under gravity the density of a resting fluid grows with depth. Where a particle's
neighbourhood is cut (free surface, walls) the plain term does not vanish for that linear
profile and diffuses the hydrostatic gradient away. Antuono, Colagrossi, Marrone & Molteni
(2010, "Free-surface flows solved by means of SPH schemes with numerical diffusive terms",
Comput. Phys. Commun. 181, 532-549, eqs. 10-11; the delta-SPH of Marrone et al. 2011) take the
linear part out of the difference with the renormalised density gradient:

    psi_ij = (rho_j - rho_i) - 1/2 (<grad rho>_i + <grad rho>_j) . (x_j - x_i)
    <grad rho>_i = M_i^-1 sum_j (rho_j - rho_i) grad_i W_ij m_j/rho_j          [kg/m^4]
    M_i = sum_j grad_i W_ij (x) (x_j - x_i) m_j/rho_j                          [-], (d, d)

so ``D_i = 0`` for every linear density field, at the surface as inside, and for a falling
block of uniform density. A particle with fewer than ``d`` independent fluid neighbours
(``|det M_i| < correction.SINGULAR_DET``: spray) gets ``<grad rho>_i = 0``.

Only fluid-fluid pairs diffuse (boundary particles carry no density). The term applies to the
weakly compressible solver with continuity density; summation density and PCISPH have no
density drift to correct.
"""

from __future__ import annotations

import math

from numba import prange

from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.correction import SINGULAR_DET
from chipsim.solvers.sph.fluid import FLUID
from chipsim.solvers.sph.parallel import twin


@twin
def density_gradient(x, m, rho, role, start, index, kg, H, grad):
    """``grad[i]`` = the renormalised density gradient ``<grad rho>_i`` [kg/m^4] (module
    docstring) of every fluid particle over its fluid neighbours; ``x: (n, d) [m]``,
    ``grad: (n, d)``."""
    n, d = x.shape
    H2 = H * H
    sg = K.sigma(kg, H, d)
    for i in prange(n):
        for k in range(d):
            grad[i, k] = 0.0
        if role[i] != FLUID:
            continue
        m00 = m01 = m02 = m11 = m12 = m22 = 0.0
        b0 = b1 = b2 = 0.0
        rhoi = rho[i]
        for q in range(start[i], start[i + 1]):
            j = index[q]
            if role[j] != FLUID:
                continue
            e0 = x[j, 0] - x[i, 0]
            e1 = x[j, 1] - x[i, 1]
            e2 = x[j, 2] - x[i, 2] if d == 3 else 0.0
            r2 = e0 * e0 + e1 * e1 + e2 * e2
            if r2 >= H2 or r2 == 0.0:
                continue
            # grad_i W_ij = gw (x_i - x_j) = -gw e: c = -gw V_j >= 0
            c = -K.dwr_sig(kg, math.sqrt(r2), H, sg) * m[j] / rho[j]
            m00 += c * e0 * e0
            m01 += c * e0 * e1
            m11 += c * e1 * e1
            f = c * (rho[j] - rhoi)
            b0 += f * e0
            b1 += f * e1
            if d == 3:
                m02 += c * e0 * e2
                m12 += c * e1 * e2
                m22 += c * e2 * e2
                b2 += f * e2
        if d == 2:
            det = m00 * m11 - m01 * m01
            if abs(det) < SINGULAR_DET:
                continue
            grad[i, 0] = (m11 * b0 - m01 * b1) / det
            grad[i, 1] = (m00 * b1 - m01 * b0) / det
        else:
            c00 = m11 * m22 - m12 * m12
            c01 = m02 * m12 - m01 * m22
            c02 = m01 * m12 - m02 * m11
            det = m00 * c00 + m01 * c01 + m02 * c02
            if abs(det) < SINGULAR_DET:
                continue
            c11 = m00 * m22 - m02 * m02
            c12 = m01 * m02 - m00 * m12
            c22 = m00 * m11 - m01 * m01
            grad[i, 0] = (c00 * b0 + c01 * b1 + c02 * b2) / det
            grad[i, 1] = (c01 * b0 + c11 * b1 + c12 * b2) / det
            grad[i, 2] = (c02 * b0 + c12 * b1 + c22 * b2) / det


@twin
def add_density_diffusion(x, m, rho, grad, material, role, free, c0, start, index, kg, H,
                          delta, drho):
    """Add ``D_i`` of the module docstring to ``drho[i]`` of every free fluid particle.

    ``x: (n, d) [m]``, ``m: (n,) [kg]``, ``rho: (n,) [kg/m^3]``, ``grad: (n, d) [kg/m^4]``
    from ``density_gradient`` (zeros: the plain Molteni-Colagrossi term), ``c0`` per material
    [m/s], ``start, index``: CSR neighbour lists, ``kg`` the gradient kernel's code, ``H`` its
    support [m], ``delta`` the dimensionless coefficient, ``drho: (n,) [kg/(m^3 s)]``."""
    n, d = x.shape
    H2 = H * H
    h = 0.5 * H
    sg = K.sigma(kg, H, d)
    for i in prange(n):
        if role[i] != FLUID or not free[i]:
            continue
        coef = 2.0 * delta * h * c0[material[i]]
        rhoi = rho[i]
        acc = 0.0
        for q in range(start[i], start[i + 1]):
            j = index[q]
            if role[j] != FLUID:
                continue
            r2 = 0.0
            lin = 0.0
            for k in range(d):
                e = x[j, k] - x[i, k]
                r2 += e * e
                lin += 0.5 * (grad[i, k] + grad[j, k]) * e
            if r2 >= H2 or r2 == 0.0:
                continue
            gw = K.dwr_sig(kg, math.sqrt(r2), H, sg)   # grad_i W_ij = gw (x_i - x_j), gw < 0
            psi = rho[j] - rhoi - lin
            # (x_j - x_i) . grad_i W_ij / r^2 = -gw
            acc -= psi * gw * m[j] / rho[j]
        drho[i] += coef * acc
