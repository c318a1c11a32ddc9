"""Unrolled 2D and 3D versions of the corotated solid's force computation (``solid.py``).

Same equations as the generic ``_corotated_stress`` and ``_bond_forces`` of ``solid.py`` (the unit
tests compare the two), reorganised for speed:

- pass 1 (``stress2``/``stress3``), per particle ``i``: ``F_i`` (and ``C_i``), ``R_i``,
  ``P_i = R_i sigma_i``, then for each of its bonds ``p = (i, j)`` the force that particle
  ``i``'s energy puts on ``j``'s side, ``z_p = V_i V_j P_i g_ij + kappa_i V_j c_ij e_ij``
  (elastic and hourglass; ``e_ij = x_j - x_i - F_i X_ji - C_i q(X_ji)``);
- pass 2 (``gather``), per free particle ``k``: ``f_k = sum_p (z_p - z_rev(p))`` with ``rev(p)``
  the reverse bond ``(j, k)``, plus the artificial-viscosity and viscous terms,

so each bond's algebra is done once, and pass 2 only adds vectors. Pass 1 is written once for
both dimensions (``solid_passes.TEMPLATE``, expanded into plain unrolled code). Shapes:
``F, R, P: (n, d, d)``, ``C: (n, d, d(d+1)/2)``, ``g, z: (nnz, d)``, ``rev: (nnz,) int64``.
"""

from __future__ import annotations

import math

from numba import prange

from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph import solid_passes as SP
from chipsim.solvers.sph.parallel import twin


#: pass 1 in 2D and 3D, generated from one template (``solid_passes``)
stress2 = SP.load(2).stress
stress3 = SP.load(3).stress


@twin
def gather(x, v, x0, m, V, start, index, rev, z, c, free, active, material, av_alpha, av_beta,
           cs, rho0, visc, kl, lap_mode, H, damp, a):
    """Pass 2: ``a_k += sum_p (z_p - z_rev(p)) / m_k`` for the free active particles ``k``, plus
    the artificial viscosity and seed-3.22 viscosity of the bonded pairs in total-Lagrangian
    form: kernel weights of the reference distance (``c_kj``), current positions and velocities
    (``solid._bond_forces`` has the same terms as reference loops)."""
    n, d = x.shape
    use_av = av_alpha > 0.0 or av_beta > 0.0
    h = 0.5 * H
    eps2 = 0.01 * h * h
    for k in prange(n):
        if not (free[k] and active[k]):
            continue
        mk = material[k]
        vk = visc[mk]
        dmp = use_av or vk > 0.0
        csk = cs[mk]
        irho = 1.0 / rho0[mk]
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        o0 = 0.0
        o1 = 0.0
        o2 = 0.0
        xk0 = x[k, 0]
        xk1 = x[k, 1]
        xk2 = x[k, 2] if d == 3 else 0.0
        vk0 = v[k, 0]
        vk1 = v[k, 1]
        vk2 = v[k, 2] if d == 3 else 0.0
        for p in range(start[k], start[k + 1]):
            q = rev[p]
            s0 += z[p, 0] - z[q, 0]
            s1 += z[p, 1] - z[q, 1]
            if d == 3:
                s2 += z[p, 2] - z[q, 2]
            if dmp:
                j = index[p]
                cp = c[p]
                dx0 = xk0 - x[j, 0]
                dx1 = xk1 - x[j, 1]
                dv0 = vk0 - v[j, 0]
                dv1 = vk1 - v[j, 1]
                r2 = dx0 * dx0 + dx1 * dx1
                vr = dv0 * dx0 + dv1 * dx1
                dx2 = 0.0
                dv2 = 0.0
                if d == 3:
                    dx2 = xk2 - x[j, 2]
                    dv2 = vk2 - v[j, 2]
                    r2 += dx2 * dx2
                    vr += dv2 * dx2
                if use_av and vr < 0.0:
                    mu_kj = h * vr / (r2 + eps2)
                    pi = (-av_alpha * csk * mu_kj + av_beta * mu_kj * mu_kj) * irho
                    f = m[j] * pi * cp        # a_k -= m_j Pi grad_k W, grad_k W = -c (x_k - x_j)
                    o0 += f * dx0
                    o1 += f * dx1
                    o2 += f * dx2
                if vk > 0.0:
                    R2 = 0.0
                    for ax in range(d):
                        dX = x0[k, ax] - x0[j, ax]
                        R2 += dX * dX
                    if lap_mode == 0:
                        lap = 2.0 * cp * R2 / (R2 + eps2)
                    else:
                        lap = K.laplacian(kl, math.sqrt(R2), H, d)
                    f = -vk * V[j] * lap * irho      # (v_j - v_k) = -dv
                    o0 += f * dv0
                    o1 += f * dv1
                    o2 += f * dv2
        im = 1.0 / m[k]
        a[k, 0] += s0 * im + o0
        a[k, 1] += s1 * im + o1
        if d == 3:
            a[k, 2] += s2 * im + o2
