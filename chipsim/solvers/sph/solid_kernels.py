"""Hand-unrolled 2D and 3D versions of the corotated solid's force computation (``solid.py``).

Same equations as the generic ``_corotated_stress`` and ``_bond_forces`` of ``solid.py`` (the unit
tests compare the two), reorganised for speed:

- pass 1 (``stress2``/``stress3``), per particle ``i``: ``F_i`` (and ``C_i``), ``R_i``,
  ``P_i = R_i sigma_i``, then for each of its bonds ``p = (i, j)`` the force that particle
  ``i``'s energy puts on ``j``'s side, ``z_p = V_i V_j P_i g_ij + kappa_i V_j c_ij e_ij``
  (elastic and hourglass; ``e_ij = x_j - x_i - F_i X_ji - C_i q(X_ji)``);
- pass 2 (``gather``), per free particle ``k``: ``f_k = sum_p (z_p - z_rev(p))`` with ``rev(p)``
  the reverse bond ``(j, k)``, plus the artificial-viscosity and viscous terms,

so each bond's algebra is done once, and pass 2 only adds vectors. Shapes:
``F, R, P: (n, d, d)``, ``C: (n, d, d(d+1)/2)``, ``g, z: (nnz, d)``, ``rev: (nnz,) int64``.
"""

from __future__ import annotations

import math

from numba import prange

from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.linalg import polar_rotation
from chipsim.solvers.sph.parallel import twin


@twin
def stress2(x, x0, V, start, index, g, c, active, material, lam, mu, kappa, F, R, P, hq, Cq,
            with_c, z):
    n = x.shape[0]
    for i in prange(n):
        if not active[i]:
            continue
        f00 = 0.0
        f01 = 0.0
        f10 = 0.0
        f11 = 0.0
        c00 = 0.0
        c01 = 0.0
        c02 = 0.0
        c10 = 0.0
        c11 = 0.0
        c12 = 0.0
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        for p in range(start[i], start[i + 1]):
            j = index[p]
            vj = V[j]
            d0 = vj * (x[j, 0] - xi0)
            d1 = vj * (x[j, 1] - xi1)
            g0 = g[p, 0]
            g1 = g[p, 1]
            f00 += d0 * g0
            f01 += d0 * g1
            f10 += d1 * g0
            f11 += d1 * g1
            if with_c:
                c00 += d0 * hq[p, 0]
                c01 += d0 * hq[p, 1]
                c02 += d0 * hq[p, 2]
                c10 += d1 * hq[p, 0]
                c11 += d1 * hq[p, 1]
                c12 += d1 * hq[p, 2]
        ca = f00 + f11
        sa = f10 - f01
        nr = math.sqrt(ca * ca + sa * sa)
        if nr > 0.0:
            cs = ca / nr
            sn = sa / nr
        else:
            cs = 1.0
            sn = 0.0
        s00 = cs * f00 + sn * f10
        s01 = cs * f01 + sn * f11
        s10 = -sn * f00 + cs * f10
        s11 = -sn * f01 + cs * f11
        e00 = s00 - 1.0
        e11 = s11 - 1.0
        e01 = 0.5 * (s01 + s10)
        mt = material[i]
        lt = lam[mt] * (e00 + e11)
        m2 = 2.0 * mu[mt]
        q00 = m2 * e00 + lt
        q11 = m2 * e11 + lt
        q01 = m2 * e01
        p00 = cs * q00 - sn * q01
        p01 = cs * q01 - sn * q11
        p10 = sn * q00 + cs * q01
        p11 = sn * q01 + cs * q11
        F[i, 0, 0] = f00
        F[i, 0, 1] = f01
        F[i, 1, 0] = f10
        F[i, 1, 1] = f11
        R[i, 0, 0] = cs
        R[i, 0, 1] = -sn
        R[i, 1, 0] = sn
        R[i, 1, 1] = cs
        P[i, 0, 0] = p00
        P[i, 0, 1] = p01
        P[i, 1, 0] = p10
        P[i, 1, 1] = p11
        if with_c:
            Cq[i, 0, 0] = c00
            Cq[i, 0, 1] = c01
            Cq[i, 0, 2] = c02
            Cq[i, 1, 0] = c10
            Cq[i, 1, 1] = c11
            Cq[i, 1, 2] = c12
        Vi = V[i]
        ki = kappa[i]
        Xi0 = x0[i, 0]
        Xi1 = x0[i, 1]
        for p in range(start[i], start[i + 1]):
            j = index[p]
            vv = Vi * V[j]
            g0 = g[p, 0]
            g1 = g[p, 1]
            z0 = vv * (p00 * g0 + p01 * g1)
            z1 = vv * (p10 * g0 + p11 * g1)
            if ki > 0.0:
                X0 = x0[j, 0] - Xi0
                X1 = x0[j, 1] - Xi1
                r0 = x[j, 0] - xi0 - f00 * X0 - f01 * X1
                r1 = x[j, 1] - xi1 - f10 * X0 - f11 * X1
                if with_c:
                    q0 = X0 * X0
                    q1 = X0 * X1
                    q2 = X1 * X1
                    r0 -= c00 * q0 + c01 * q1 + c02 * q2
                    r1 -= c10 * q0 + c11 * q1 + c12 * q2
                w = ki * V[j] * c[p]
                z0 += w * r0
                z1 += w * r1
            z[p, 0] = z0
            z[p, 1] = z1


@twin
def stress3(x, x0, V, start, index, g, c, active, material, lam, mu, kappa, F, R, P, work, hq,
            Cq, with_c, z):
    n = x.shape[0]
    for i in prange(n):
        if not active[i]:
            continue
        f00 = 0.0
        f01 = 0.0
        f02 = 0.0
        f10 = 0.0
        f11 = 0.0
        f12 = 0.0
        f20 = 0.0
        f21 = 0.0
        f22 = 0.0
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        xi2 = x[i, 2]
        Ci = Cq[i]
        if with_c:
            for b in range(6):
                Ci[0, b] = 0.0
                Ci[1, b] = 0.0
                Ci[2, b] = 0.0
        for p in range(start[i], start[i + 1]):
            j = index[p]
            vj = V[j]
            d0 = vj * (x[j, 0] - xi0)
            d1 = vj * (x[j, 1] - xi1)
            d2 = vj * (x[j, 2] - xi2)
            g0 = g[p, 0]
            g1 = g[p, 1]
            g2 = g[p, 2]
            f00 += d0 * g0
            f01 += d0 * g1
            f02 += d0 * g2
            f10 += d1 * g0
            f11 += d1 * g1
            f12 += d1 * g2
            f20 += d2 * g0
            f21 += d2 * g1
            f22 += d2 * g2
            if with_c:
                for b in range(6):
                    hb = hq[p, b]
                    Ci[0, b] += d0 * hb
                    Ci[1, b] += d1 * hb
                    Ci[2, b] += d2 * hb
        Fi = F[i]
        Fi[0, 0] = f00
        Fi[0, 1] = f01
        Fi[0, 2] = f02
        Fi[1, 0] = f10
        Fi[1, 1] = f11
        Fi[1, 2] = f12
        Fi[2, 0] = f20
        Fi[2, 1] = f21
        Fi[2, 2] = f22
        Ri = R[i]
        polar_rotation(Fi, Ri, work[i])
        # S = R^T F, eps = sym(S) - I
        S = work[i]
        for a in range(3):
            for b in range(3):
                S[a, b] = Ri[0, a] * Fi[0, b] + Ri[1, a] * Fi[1, b] + Ri[2, a] * Fi[2, b]
        e00 = S[0, 0] - 1.0
        e11 = S[1, 1] - 1.0
        e22 = S[2, 2] - 1.0
        e01 = 0.5 * (S[0, 1] + S[1, 0])
        e02 = 0.5 * (S[0, 2] + S[2, 0])
        e12 = 0.5 * (S[1, 2] + S[2, 1])
        mt = material[i]
        lt = lam[mt] * (e00 + e11 + e22)
        m2 = 2.0 * mu[mt]
        q00 = m2 * e00 + lt
        q11 = m2 * e11 + lt
        q22 = m2 * e22 + lt
        q01 = m2 * e01
        q02 = m2 * e02
        q12 = m2 * e12
        for a in range(3):
            r0 = Ri[a, 0]
            r1 = Ri[a, 1]
            r2 = Ri[a, 2]
            P[i, a, 0] = r0 * q00 + r1 * q01 + r2 * q02
            P[i, a, 1] = r0 * q01 + r1 * q11 + r2 * q12
            P[i, a, 2] = r0 * q02 + r1 * q12 + r2 * q22
        p00 = P[i, 0, 0]
        p01 = P[i, 0, 1]
        p02 = P[i, 0, 2]
        p10 = P[i, 1, 0]
        p11 = P[i, 1, 1]
        p12 = P[i, 1, 2]
        p20 = P[i, 2, 0]
        p21 = P[i, 2, 1]
        p22 = P[i, 2, 2]
        Vi = V[i]
        ki = kappa[i]
        Xi0 = x0[i, 0]
        Xi1 = x0[i, 1]
        Xi2 = x0[i, 2]
        for p in range(start[i], start[i + 1]):
            j = index[p]
            vv = Vi * V[j]
            g0 = g[p, 0]
            g1 = g[p, 1]
            g2 = g[p, 2]
            z0 = vv * (p00 * g0 + p01 * g1 + p02 * g2)
            z1 = vv * (p10 * g0 + p11 * g1 + p12 * g2)
            z2 = vv * (p20 * g0 + p21 * g1 + p22 * g2)
            if ki > 0.0:
                X0 = x0[j, 0] - Xi0
                X1 = x0[j, 1] - Xi1
                X2 = x0[j, 2] - Xi2
                r0 = x[j, 0] - xi0 - f00 * X0 - f01 * X1 - f02 * X2
                r1 = x[j, 1] - xi1 - f10 * X0 - f11 * X1 - f12 * X2
                r2 = x[j, 2] - xi2 - f20 * X0 - f21 * X1 - f22 * X2
                if with_c:
                    q0 = X0 * X0
                    q1 = X0 * X1
                    q2 = X0 * X2
                    q3 = X1 * X1
                    q4 = X1 * X2
                    q5 = X2 * X2
                    r0 -= (Ci[0, 0] * q0 + Ci[0, 1] * q1 + Ci[0, 2] * q2
                           + Ci[0, 3] * q3 + Ci[0, 4] * q4 + Ci[0, 5] * q5)
                    r1 -= (Ci[1, 0] * q0 + Ci[1, 1] * q1 + Ci[1, 2] * q2
                           + Ci[1, 3] * q3 + Ci[1, 4] * q4 + Ci[1, 5] * q5)
                    r2 -= (Ci[2, 0] * q0 + Ci[2, 1] * q1 + Ci[2, 2] * q2
                           + Ci[2, 3] * q3 + Ci[2, 4] * q4 + Ci[2, 5] * q5)
                w = ki * V[j] * c[p]
                z0 += w * r0
                z1 += w * r1
                z2 += w * r2
            z[p, 0] = z0
            z[p, 1] = z1
            z[p, 2] = z2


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
