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
block of uniform density.

``M_i`` is symmetric positive semi-definite, the identity in a full neighbourhood of a lattice
and about 1/2 in the normal direction at a flat free surface or wall. In spray and in sheets one
or two particles thick it is nearly singular, its inverse amplifies the noise of the few
neighbours without bound (``|<grad rho>| h / rho`` up to 1e5 in the shipped vessel's splash,
whose neighbours' ``psi`` then drove their densities up until the run blew up at 0.23 s). So the
gradient is used only where the smallest eigenvalue of ``M_i`` exceeds ``LAMBDA_MIN = 0.2``, the
threshold below which Marrone, Colagrossi, Le Touze & Graziani (2010, "Fast free-surface
detection and level-set function definition in SPH solvers", J. Comput. Phys. 229, 3652-3663,
section 2.2) classify a particle as isolated or a thin free-surface sheet (``lambda <= 0.2``;
``0.2 < lambda <= 0.75`` near a surface; the surface row of a flat free surface has about 0.5).
There ``|M_i^-1| < 5``; elsewhere ``<grad rho>_i = 0`` (the plain Molteni-Colagrossi term for
that particle's share of ``psi_ij``).

Only fluid-fluid pairs diffuse (boundary particles carry no density). The term applies to the
weakly compressible solver with continuity density; summation density and PCISPH have no
density drift to correct.
"""

from __future__ import annotations

import math

from numba import njit, prange

from chipsim.solvers import shared_kernels as SK
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.fluid import FLUID
from chipsim.solvers.sph.parallel import twin

#: smallest eigenvalue of the moment matrix ``M_i`` (dimensionless) below which a particle is
#: isolated or in a thin sheet (Marrone et al. 2010, section 2.2) and gets no renormalised gradient
LAMBDA_MIN = 0.2


@njit(cache=True, inline="always")
def min_eigenvalue_sym3(a00, a01, a02, a11, a12, a22):
    """Smallest eigenvalue of the symmetric 3 x 3 matrix ``[[a00, a01, a02], [a01, a11, a12],
    [a02, a12, a22]]`` by the trigonometric closed form of Smith (1961, "Eigenvalues of a
    symmetric 3 x 3 matrix", Commun. ACM 4, 168): with ``q = tr/3``, ``B = (A - q I) / p``,
    ``p = sqrt(tr((A - q I)^2) / 6)``, ``phi = acos(det(B) / 2) / 3``, the eigenvalues are
    ``q + 2 p cos(phi + 2 pi k / 3)``, the smallest at ``k = 1``."""
    q = (a00 + a11 + a22) / 3.0
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    b00 = a00 - q
    b11 = a11 - q
    b22 = a22 - q
    p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * p1
    if p2 <= 1e-30 * (q * q + 1e-300):
        return q                                      # a multiple of the identity
    p = math.sqrt(p2 / 6.0)
    det = (b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02)
           + a02 * (a01 * a12 - b11 * a02)) / (p * p * p)
    r = min(1.0, max(-1.0, 0.5 * det))
    phi = math.acos(r) / 3.0
    return q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)


@njit(cache=True, inline="always")
def min_eigenvalue_sym2(a00, a01, a11):
    """Smallest eigenvalue of the symmetric 2 x 2 matrix ``[[a00, a01], [a01, a11]]``:
    ``(a00 + a11) / 2 - sqrt(((a00 - a11) / 2)^2 + a01^2)``."""
    return 0.5 * (a00 + a11) - math.sqrt(0.25 * (a00 - a11) ** 2 + a01 * a01)


@twin
def density_gradient(x, m, rho, role, start, index, kg, H, grad):
    """``grad[i]`` = the renormalised density gradient ``<grad rho>_i`` [kg/m^4] (module
    docstring) of every fluid particle over its fluid neighbours, 0 where the smallest
    eigenvalue of ``M_i`` is at most ``LAMBDA_MIN``; ``x: (n, d) [m]``, ``grad: (n, d)``."""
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
            e0, e1, e2, r2 = SK.sep3(x, j, i)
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
            if min_eigenvalue_sym2(m00, m01, m11) <= LAMBDA_MIN:
                continue
            det = m00 * m11 - m01 * m01
            grad[i, 0] = (m11 * b0 - m01 * b1) / det
            grad[i, 1] = (m00 * b1 - m01 * b0) / det
        else:
            c00 = m11 * m22 - m12 * m12
            c01 = m02 * m12 - m01 * m22
            c02 = m01 * m12 - m02 * m11
            if min_eigenvalue_sym3(m00, m01, m02, m11, m12, m22) <= LAMBDA_MIN:
                continue
            det = m00 * c00 + m01 * c01 + m02 * c02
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
