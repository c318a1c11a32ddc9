"""Compiled kernels of the updated-Lagrangian SPH solid (``ul_solid.py``), 2D and 3D.

Two passes over the neighbour pairs per force evaluation, each ``prange`` over particles with
every thread writing only its own particle (serial/parallel twins, ``parallel.py``); the data
of a neighbour is read from one packed row (``pack1`` -> ``A``, pass 1 -> ``B``), and the kernel
value and gradient of a pair come from one evaluation (``_pair_kernel``).

pass 1 (``pass1_2d``/``pass1_3d``), the rates at mid-step: over the configuration
``x(t + dt/2) = x(t + dt) - dt/2 v(t + dt/2)`` (for a rigid rotation the half-step velocities
are then exactly ``W x(t + dt/2)``, so ``D = 0``), per active particle ``i``:

- velocity gradient ``L_i = A_i M_i^-1`` with
  ``A_i = 1/rho_i sum_j m_j (v_j - v_i) (x) grad_i W_ij`` and the moment matrix
  ``M_i = 1/rho_i sum_j m_j (x_j - x_i) (x) grad_i W_ij`` (Randles & Libersky 1996; Bonet &
  Lok 1999; ``M = I`` without the correction: then ``-rho_i tr(L_i)`` is the SPH continuity
  sum ``sum_j m_j v_ij . grad_i W_ij``);
- Monaghan (1992) artificial viscosity, ``a_i -= sum_j m_j Pi_ij grad_i W_ij`` with
  ``Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij`` for ``v_ij . x_ij < 0``,
  ``mu_ij = h v_ij . x_ij / (r^2 + 0.01 h^2)``, ``c_ij``, ``rho_ij`` pair means, ``h = H/2``,
  and its heating ``de_i/dt += 1/2 sum_j m_j Pi_ij v_ij . grad_i W_ij`` [J/(kg s)];
- optional XSPH velocity (Monaghan 1989) ``eps sum_j m_j / rho_ij (v_j - v_i) W_ij`` and heat
  conduction (Cleary & Monaghan 1999)
  ``dT_i/dt = sum_j 4 m_j k_i k_j / (rho_i rho_j c_i (k_i + k_j)) (T_i - T_j)
  x_ij . grad_i W_ij / (r^2 + 0.01 h^2)``, applied over ``dt_cond`` (the conduction interval
  of ``ul_solid.conduction_interval``; 0: none in this step, and no pair work for it);

then, still in the same thread, the particle's material update from ``t`` to ``t + dt`` with
these rates (``_material_update``): density, Jaumann-rotated trial deviatoric stress, plastic
return, internal energy, pressure, temperature, damage; and the particle's pass-2 row: position
``x(t + dt)``, mass, ``P_i = sigma_i M_i^-1 / rho_i^2`` and the artificial stress ``R_i`` (Gray,
Monaghan & Swift 2001, eqs. 3.6-3.8: ``R = -eps sigma'/rho^2`` of each tensile principal stress
``sigma' > 0``, rotated back). New densities and temperatures go to ``rho_new``/``T_new`` so that
no thread reads a neighbour's updated value.

pass 2 (``pass2_2d``/``pass2_3d``), per free active particle at ``x(t + dt)``, the momentum
equation in the symmetric form (Gray et al. 2001, eq. 2.9 with 3.5)

    dv_i/dt = sum_j m_j (P_i + P_j + f_ij^n (R_i + R_j)) . grad_i W_ij,   f_ij = W_ij / W(dp)

with the plain kernel gradient: ``grad_i W_ij = -grad_j W_ji``, so the pair forces are equal
and opposite and linear momentum is conserved to round-off. ``P = sigma M^-1 / rho^2`` is the
exact partner of the corrected velocity gradient (Bonet & Lok 1999, the variationally
consistent form): the power of these forces is minus the stress power
``sum_i m_i sigma_i : L_i / rho_i``, so kinetic plus internal energy is conserved (with the
plain ``sigma / rho^2`` and the corrected ``L`` it is not: a thin vibrating strip then gains
energy). Without the correction ``P = sigma / rho^2``, Gray et al.'s form. With the hourglass
viscosity (``hg`` its alpha, ``ul_solid.py``) the pair gets ``- m_j Pi_ij grad_i W_ij`` with
``Pi_ij = -hg c_ij h w_ij . x_ij / ((r^2 + 0.01 h^2) rho_ij)``, ``w_ij = v_ij - (L_i + L_j)/2
x_ij`` over the pass-1 rows (mid-step positions, half-step velocities) and the pass-1 velocity
gradients of both particles (in ``B``), and its heating ``1/2 sum_j m_j Pi_ij v_ij . grad_i W_ij``
goes to the internal energy. The artificial stress's work has no partner in the energy
equation, and it does not vanish in a cut (2.4 % of the tool's work over 0.3 mm of the AISI
1045 case at h/5; a pair term with the half-step velocities closed that gap but opened one of
2.5 % in a block thrown onto a floor, so it is not in). The pass also copies ``rho_new``,
``T_new`` back.

Pass 2 in 2D, each pair once (``pass2_2d_pairs`` + ``pass2_2d_gather``; with the hourglass
viscosity and without mirror planes, ``ul_solid.HALF_PAIRS``): the thread of ``i`` evaluates the pairs ``i < j`` of its
row (the upper part of the full list, ``half_map``) and writes the pair's terms into both of its
list entries, ``m_j U`` into ``(i, j)`` and ``-m_i U`` into ``(j, i)`` (every entry has one
writer: no races, no atomics); then the gather sums each row in its order. The sums run over the
same terms in the same order as ``pass2_2d``, grouped so that the neighbour's mass comes last
(``m_j (fr (b . x_ij))`` instead of ``b . (m_j fr x_ij)``): the same forces to round-off
(relative 1e-14 per evaluation), serial and parallel identical to the bit. Half the kernel
evaluations, square roots and divisions of the pass.

Kernel gradient: the kernel's own, or (``tc``, cubic spline) the Thomas & Couchman (1992)
gradient that keeps ``|dW/dr|`` at its maximum inside ``r < H/3`` (``grad_factor``).

Shapes: ``x, v: (n, d)``, per particle ``(n,)``, ``s: (n, 3, 3)`` (2D plane strain keeps the
full tensor with ``s_zz``), packs ``A: (n, NA[d])``, ``B: (n, NB[d])``, ``L: (n, d, d)``; CSR
``start: (n + 1,) int64``, ``index: (nnz,) int32``; per-material table ``mat: (nmat, M_NCOL)``
(columns ``M_*``) and the ``plasticity.py`` codes and parameter rows ``flow``, ``eos``, ``prm``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from chipsim.solvers import shared_kernels as SK
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph import plasticity as PL
from chipsim.solvers.sph import ul_passes as UP

# columns of the per-material table ``mat``
M_G = 0          # shear modulus [Pa]
M_K = 1          # bulk modulus [Pa]
M_RHO0 = 2       # reference density [kg/m^3]
M_C = 3          # sound speed of the artificial viscosity sqrt(K / rho0) [m/s]
M_WDPI = 4       # 1 / W(sample distance) [m^d]
M_COND = 5       # heat conductivity [W/(m K)]
M_CP = 6         # specific heat [J/(kg K)]
M_NCOL = 7

#: the passes are compiled with fused multiply-add contraction (LLVM ``contract``, nothing else
#: of fastmath: IEEE division, square root, NaN and infinity as ever): a multiply and an add
#: become one correctly rounded operation, so sums differ from the separately rounded ones by
#: round-off only; 20 % less time in pass 1 of the 2D Taylor bar
FMA = {"contract"}

#: a moment matrix with |det M| below this (dimensionless, ~1 inside a body) keeps the
#: uncorrected gradient (fewer than d independent neighbours)
SINGULAR_DET = 1e-8


# ----------------------------------------------------------------------------------------------
# kernel gradient
# ----------------------------------------------------------------------------------------------

@njit(cache=True, inline="always")
def grad_factor(kg, r, H, sg, tc):
    """``(dW/dr)/r`` [1/m^(d+2)] of kernel ``kg`` (``grad_i W_ij = grad_factor (x_i - x_j)``);
    with ``tc`` and the cubic spline the Thomas & Couchman (1992, MNRAS 257) gradient: ``dW/dr``
    held at its extremum ``-2 s_d / H`` inside ``q = r/h < 2/3``, so that the repulsion between
    two particles never weakens as they approach (no pairing under compression). With
    ``H = 3 dx`` (h = 1.5 dx) the extremum is at the lattice spacing: the gradient of the
    undeformed lattice is the kernel's own, and it differs only at second order in the
    compression."""
    if tc and kg == K.CUBIC and 3.0 * r < H:
        return -2.0 * sg / (H * r)
    return K.dwr_sig(kg, r, H, sg)


# ----------------------------------------------------------------------------------------------
# per-particle material update (shared by 2D and 3D)
# ----------------------------------------------------------------------------------------------

@njit(cache=True, inline="always")
def _material_update(lt, dt, heat, dTc, ri, Ti, ot, p0, e0, ep0, ed0, dmg0, fo, G, Kb, rho0,
                     fl, eo, prm, mt):
    """Advance one particle by ``dt`` with the velocity gradient ``lt`` (3x3 row-major, [1/s]),
    from its state at ``t`` (density ``ri``, temperature ``Ti``, deviatoric stress ``ot``
    (xx, xy, xz, yy, yz, zz),
    pressure ``p0``, specific internal energy ``e0``, plastic strain ``ep0`` and rate ``ed0``,
    damage ``dmg0``, failure flag ``fo``: 1 for a failed particle) with its material's shear and bulk moduli
    ``G``, ``Kb``, reference density ``rho0``, flow and EOS codes ``fl``, ``eo`` and parameter
    row ``prm[mt]``. Returns ``(rho', s' (6), p', e', sigma_eq', eps_p', eps_dot', D', failed',
    T')``. Scalars in, scalars out: the caller loads and stores the particle's arrays (an inline
    function taking arrays costs two atomic reference-count updates per array and particle, which
    numba cannot prune across this function's branches).

    - density (continuity, trapezoidal in time, stays positive):
      ``rho' = rho (1 - dt tr(L)/2) / (1 + dt tr(L)/2)``;
    - deviatoric stress, Jaumann rate ``ds/dt = 2 G (D - tr(D)/3 I) + W s + s W^T`` with
      ``D, W`` the symmetric and antisymmetric parts of ``L``, integrated incrementally
      objectively (Hughes & Winget 1980): ``s' = Q s Q^T + 2 G dt D'``,
      ``Q = (I - dt W/2)^-1 (I + dt W/2)`` (exactly orthogonal, so a rigid rotation keeps
      ``|s|``);
    - J2 plasticity: the radial return of the trial stress (``plasticity.plastic_increment``,
      started from the last step's increment ``eps_dot dt``) (flow stress at the temperature
      of the start of the step), ``eps_p += d``, ``eps_dot = d / dt``;
    - internal energy ``e' = e + dt ((s + s')/2 : D - (p + p')/2 tr(D)) / rho_mid + dt heat``
      [J/kg] (``s'`` the returned stress: elastic and plastic work, artificial-viscosity
      heating; ``p' = p(rho', e')`` is linear in ``e'``, so this is solved exactly);
    - pressure from the equation of state (``plasticity.pressure``: linear or Mie-Grueneisen
      with ``e'``);
    - temperature ``T' = T + dTc + chi sigma_y d / (rho cp)`` (conduction increment of pass 1,
      ``plasticity.plastic_heating``);
    - Johnson-Cook damage ``D += d / eps_f(eta, eps_dot, T)`` with the triaxiality
      ``eta = -p / sigma_eq`` where eta is above the material's cut-off (-1/3 by default,
      ``plasticity.damage_accumulates``); at ``D >= 1`` the particle fails: from then on ``s = 0`` and
      ``p = max(p, 0)`` (no tension, no shear); where its equation of state gives ``p' < 0``,
      its energy takes only the work of ``p`` (``e' = e - dt p tr(D) / (2 rho_mid)``), as its
      forces do.

    ``dt = 0`` (the force evaluation at the start of a run) changes nothing but recomputes the
    pressure and the von Mises stress.
    """
    l00, l01, l02, l10, l11, l12, l20, l21, l22 = lt
    o00, o01, o02, o11, o12, o22 = ot
    row = prm[mt]
    tr = l00 + l11 + l22
    rn = ri
    if dt > 0.0:
        hh = 0.5 * dt * tr
        rn = ri * (1.0 - hh) / (1.0 + hh)
    d00 = l00
    d11 = l11
    d22 = l22
    d01 = 0.5 * (l01 + l10)
    d02 = 0.5 * (l02 + l20)
    d12 = 0.5 * (l12 + l21)
    n00 = o00
    n01 = o01
    n02 = o02
    n11 = o11
    n12 = o12
    n22 = o22
    dep = 0.0
    ep = ep0
    ed = ed0
    dmg = dmg0
    e1 = e0
    broken = fo != 0.0
    if dt > 0.0 and not broken:
        # Cayley rotation Q = I + k (A + A^2), A = dt W / 2, k = 2 / (1 + |a|^2)
        a = 0.25 * dt * (l01 - l10)
        b = 0.25 * dt * (l02 - l20)
        c = 0.25 * dt * (l12 - l21)
        k = 2.0 / (1.0 + a * a + b * b + c * c)
        q00 = 1.0 - k * (a * a + b * b)
        q01 = k * (a - b * c)
        q02 = k * (b + a * c)
        q10 = k * (-a - b * c)
        q11 = 1.0 - k * (a * a + c * c)
        q12 = k * (c - a * b)
        q20 = k * (-b + a * c)
        q21 = k * (-c - a * b)
        q22 = 1.0 - k * (b * b + c * c)
        # t = Q s
        t00 = q00 * o00 + q01 * o01 + q02 * o02
        t01 = q00 * o01 + q01 * o11 + q02 * o12
        t02 = q00 * o02 + q01 * o12 + q02 * o22
        t10 = q10 * o00 + q11 * o01 + q12 * o02
        t11 = q10 * o01 + q11 * o11 + q12 * o12
        t12 = q10 * o02 + q11 * o12 + q12 * o22
        t20 = q20 * o00 + q21 * o01 + q22 * o02
        t21 = q20 * o01 + q21 * o11 + q22 * o12
        t22 = q20 * o02 + q21 * o12 + q22 * o22
        # s_rot = t Q^T, plus the elastic deviatoric increment
        g2 = 2.0 * G * dt
        tr3 = tr / 3.0
        n00 = t00 * q00 + t01 * q01 + t02 * q02 + g2 * (d00 - tr3)
        n01 = t00 * q10 + t01 * q11 + t02 * q12 + g2 * d01
        n02 = t00 * q20 + t01 * q21 + t02 * q22 + g2 * d02
        n11 = t10 * q10 + t11 * q11 + t12 * q12 + g2 * (d11 - tr3)
        n12 = t10 * q20 + t11 * q21 + t12 * q22 + g2 * d12
        n22 = t20 * q20 + t21 * q21 + t22 * q22 + g2 * (d22 - tr3)
        # keep it exactly deviatoric (the rotation and round-off keep tr ~ 0)
        ts = (n00 + n11 + n22) / 3.0
        n00 -= ts
        n11 -= ts
        n22 -= ts
        if fl != PL.FLOW_ELASTIC:
            # von Mises stress of the trial deviator (the sum of plasticity.von_mises, in its
            # order), the plastic increment and the radial return
            acc = (n00 * n00 + n01 * n01 + n02 * n02 + n01 * n01 + n11 * n11 + n12 * n12
                   + n02 * n02 + n12 * n12 + n22 * n22)
            q_tr = math.sqrt(1.5 * acc)
            dep = PL.plastic_increment(q_tr, G, fl, row, ep0, dt, Ti, ed0 * dt)
            if dep > 0.0:
                scale = 1.0 - 3.0 * G * dep / q_tr
                if scale < 0.0:
                    scale = 0.0
                n00 *= scale
                n01 *= scale
                n02 *= scale
                n11 *= scale
                n12 *= scale
                n22 *= scale
                ep = ep0 + dep
            ed = dep / dt
    # the equation of state is linear in e: p(rho', e') = pc + pe e'
    pc = PL.pressure(eo, row, Kb, rn, rho0, 0.0)
    pe = PL.pressure(eo, row, Kb, rn, rho0, 1.0) - pc
    f = 0.0
    if dt > 0.0:
        # internal energy with the mid-step stresses (s + s')/2, (p + p')/2: solved for e'
        sd = (0.5 * ((o00 + n00) * d00 + (o11 + n11) * d11 + (o22 + n22) * d22)
              + (o01 + n01) * d01 + (o02 + n02) * d02 + (o12 + n12) * d12)
        f = dt / (0.5 * (ri + rn))
        e1 = ((e0 + f * (sd - 0.5 * (p0 + pc) * tr) + dt * heat)
              / (1.0 + 0.5 * f * pe * tr))
    pr = pc + pe * e1
    if broken and pr < 0.0 and dt > 0.0:
        # a failed particle carries no tension (p >= 0 below): nor does it work against the
        # negative pressure of the equation of state (the forces never feel it; charging it
        # to e created energy where failed particles expand: 21 % of the tool's work in a
        # frictionless cut)
        e1 = e0 - 0.5 * f * p0 * tr + dt * heat
        pr = 0.0
    q = math.sqrt(1.5 * (n00 * n00 + n11 * n11 + n22 * n22
                         + 2.0 * (n01 * n01 + n02 * n02 + n12 * n12)))
    dT = dTc
    fails = broken
    if dep > 0.0:
        dT += PL.plastic_heating(row, q, dep, rn)
        eta = -pr / q if q > 0.0 else 0.0
        if (row[PL.D_1] != 0.0 or row[PL.D_2] != 0.0) and PL.damage_accumulates(row, eta):
            ef = PL.failure_strain(row, eta, ed, Ti)
            dmg += dep / ef
            if dmg >= 1.0:
                fails = True
    if fails:
        n00 = 0.0
        n01 = 0.0
        n02 = 0.0
        n11 = 0.0
        n12 = 0.0
        n22 = 0.0
        q = 0.0
        if pr < 0.0:
            pr = 0.0
    return rn, n00, n01, n02, n11, n12, n22, pr, e1, q, ep, ed, dmg, 1.0 if fails else fo, Ti + dT


@njit(cache=True, inline="always")
def _store_update(i, res, rho_new, s, p, e, vm, eps_p, eps_dot, dmg, failed, T_new):
    """Store the result ``res`` of ``_material_update`` for particle ``i`` (straight-line code,
    so numba prunes the reference counts of these arrays)."""
    rn, n00, n01, n02, n11, n12, n22, pr, e1, q, ep, ed, dm, fv, Tn = res
    rho_new[i] = rn
    s[i, 0, 0] = n00
    s[i, 0, 1] = n01
    s[i, 0, 2] = n02
    s[i, 1, 0] = n01
    s[i, 1, 1] = n11
    s[i, 1, 2] = n12
    s[i, 2, 0] = n02
    s[i, 2, 1] = n12
    s[i, 2, 2] = n22
    p[i] = pr
    e[i] = e1
    vm[i] = q
    eps_p[i] = ep
    eps_dot[i] = ed
    dmg[i] = dm
    failed[i] = fv
    T_new[i] = Tn


# ----------------------------------------------------------------------------------------------
# artificial stress (Gray, Monaghan & Swift 2001, section 3)
# ----------------------------------------------------------------------------------------------

@njit(cache=True, inline="always")
def _artificial_stress_2d(sxx, sxy, syy, c):
    """``R`` (xx, xy, yy) of the in-plane total stress: ``R = sum_k r_k P_k`` over the principal
    stresses ``l_k`` with projectors ``P_k``, ``r_k = -c l_k`` for ``l_k > 0`` else 0
    (``c = eps / rho^2``)."""
    m = 0.5 * (sxx + syy)
    hd = 0.5 * (sxx - syy)
    rad = math.sqrt(hd * hd + sxy * sxy)
    l1 = m + rad
    if l1 <= 0.0:
        return 0.0, 0.0, 0.0
    l2 = m - rad
    r1 = -c * l1
    r2 = -c * l2 if l2 > 0.0 else 0.0
    if rad <= 0.0:
        return r1, 0.0, r1
    # P1 = (sigma - l2 I) / (l1 - l2), P2 = I - P1
    f = (r1 - r2) / (2.0 * rad)
    return r2 + f * (sxx - l2), f * sxy, r2 + f * (syy - l2)


@njit(cache=True, inline="always")
def _sym3_eigen(A, V):
    """Eigen-decomposition of the symmetric 3x3 ``A`` (overwritten: its diagonal ends as the
    eigenvalues) by cyclic Jacobi rotations; ``V`` receives the eigenvectors as columns."""
    for a in range(3):
        for b in range(3):
            V[a, b] = 1.0 if a == b else 0.0
    for _sweep in range(12):
        off = A[0, 1] * A[0, 1] + A[0, 2] * A[0, 2] + A[1, 2] * A[1, 2]
        scale = A[0, 0] * A[0, 0] + A[1, 1] * A[1, 1] + A[2, 2] * A[2, 2]
        if off <= 1e-30 * scale or off == 0.0:
            break
        for pq in range(3):
            if pq == 0:
                p_, q_ = 0, 1
            elif pq == 1:
                p_, q_ = 0, 2
            else:
                p_, q_ = 1, 2
            apq = A[p_, q_]
            if apq == 0.0:
                continue
            theta = (A[q_, q_] - A[p_, p_]) / (2.0 * apq)
            t = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
            cs = 1.0 / math.sqrt(t * t + 1.0)
            sn = t * cs
            for k in range(3):
                akp = A[k, p_]
                akq = A[k, q_]
                A[k, p_] = cs * akp - sn * akq
                A[k, q_] = sn * akp + cs * akq
            for k in range(3):
                apk = A[p_, k]
                aqk = A[q_, k]
                A[p_, k] = cs * apk - sn * aqk
                A[q_, k] = sn * apk + cs * aqk
            for k in range(3):
                vkp = V[k, p_]
                vkq = V[k, q_]
                V[k, p_] = cs * vkp - sn * vkq
                V[k, q_] = sn * vkp + cs * vkq


@njit(cache=True, inline="always")
def _artificial_stress_3d(i, s, pr, c, work, R, col=10):
    """``R_i`` (xx, xy, xz, yy, yz, zz) of the total stress ``s_i - p_i I`` (3D), written to
    ``R[i, col:col + 6]``."""
    A = work[i, 0]
    V = work[i, 1]
    si = s[i]
    for a in range(3):
        for b in range(3):
            A[a, b] = si[a, b]
        A[a, a] -= pr
    # cheap exits: no tension at all (trace bound) is common under compression
    if A[0, 0] + A[1, 1] + A[2, 2] <= 0.0:
        g = (abs(A[0, 1]) + abs(A[0, 2]) + abs(A[1, 2]))
        if max(A[0, 0], A[1, 1], A[2, 2]) + 2.0 * g <= 0.0:   # Gershgorin: all l_k <= 0
            for k in range(6):
                R[i, col + k] = 0.0
            return
    _sym3_eigen(A, V)
    r0 = -c * A[0, 0] if A[0, 0] > 0.0 else 0.0
    r1 = -c * A[1, 1] if A[1, 1] > 0.0 else 0.0
    r2 = -c * A[2, 2] if A[2, 2] > 0.0 else 0.0
    k = 0
    for a in range(3):
        for b in range(a, 3):
            R[i, col + k] = (r0 * V[a, 0] * V[b, 0] + r1 * V[a, 1] * V[b, 1]
                             + r2 * V[a, 2] * V[b, 2])
            k += 1


# ----------------------------------------------------------------------------------------------
# packed per-particle rows (one or two cache lines per neighbour in the pair loops)
# ----------------------------------------------------------------------------------------------

#: columns of the pass-1 pack ``A``: mid-step position, velocity, mass, density, sound speed,
#: temperature; 2D (n, 8), 3D (n, 10)
NA = (0, 0, 8, 10)
#: columns of the pass-2 pack ``B``: position, mass, P = sigma M^-1 / rho^2 (row-major), the
#: artificial stress R, 1/W(dp), the velocity gradient L (row-major, for the hourglass
#: viscosity);
#: 2D (n, 16) [x, y, m, P (4, row-major), R M^-1 (4, row-major), wdpi, L (4)],
#: 3D (n, 32) [x, y, z, m, P (9), R M^-1 (9), wdpi, L (9)]
NB = (0, 0, 16, 32)


@njit(cache=True, nogil=True)
def pack1(x, v, m, rho, T, active, material, mat, hdt, A):
    """``A_i = [x_i - hdt v_i, v_i, m_i, rho_i, c_i, T_i]`` for the active particles (a serial
    loop, like the other O(n) helpers here: a memory-bound copy costs less than waking the
    threads of a parallel region, which on a busy machine can take a scheduler time slice)."""
    n, d = x.shape
    for i in range(n):
        if not active[i]:
            continue
        for k in range(d):
            A[i, k] = x[i, k] - hdt * v[i, k]
            A[i, d + k] = v[i, k]
        A[i, 2 * d] = m[i]
        A[i, 2 * d + 1] = rho[i]
        A[i, 2 * d + 2] = mat[material[i], M_C]
        A[i, 2 * d + 3] = T[i]


#: ``_pair_kernel`` paths: cubic spline or Wendland C2 for both values and gradients (one
#: evaluation), anything else
FUSED_CUBIC, FUSED_WENDLAND, FUSED_NONE = 0, 1, 2


@njit(cache=True, inline="always")
def fused_path(kg, kw):
    """The ``_pair_kernel`` path of a gradient kernel ``kg`` and value kernel ``kw``."""
    if kg == K.CUBIC and kw == K.CUBIC:
        return FUSED_CUBIC
    if kg == K.WENDLAND and kw == K.WENDLAND:
        return FUSED_WENDLAND
    return FUSED_NONE


@njit(cache=True, inline="always")
def _pair_kernel(kg, kw, fused, r, H, sg, sw, tc, want_w):
    """``((dW/dr)/r, W)`` of one pair: the cubic spline or the Wendland C2 kernel (gradient and
    value kernel the same) in one evaluation, else ``grad_factor`` and ``kernels.w_sig`` (W only
    with ``want_w``)."""
    if fused == FUSED_WENDLAND:
        q = r * (1.0 / H)
        if q >= 1.0:
            return 0.0, 0.0
        u = 1.0 - q
        u2 = u * u
        return (-20.0 * sg / (H * H)) * u2 * u, sw * u2 * u2 * (1.0 + 4.0 * q)
    if fused == FUSED_CUBIC:
        # (the constant factors are loop invariants: one division per pair at most)
        q = r * (2.0 / H)
        if q <= 1.0:
            w = sw * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
            if tc and 1.5 * q < 1.0:
                fr = (-2.0 * sg / H) / r
            else:
                fr = (4.0 * sg / (H * H)) * (-3.0 + 2.25 * q)
        elif q < 2.0:
            t = 2.0 - q
            w = 0.25 * sw * t * t * t
            fr = (-1.5 * sg / H) * t * t / r
        else:
            return 0.0, 0.0
        return fr, w
    fr = grad_factor(kg, r, H, sg, tc)
    w = K.w_sig(kw, r, H, sw) if want_w else 0.0
    return fr, w


# ----------------------------------------------------------------------------------------------
# the passes (written once for 2D and 3D in ``ul_passes.TEMPLATE``, generated at the end)
# ----------------------------------------------------------------------------------------------

@njit(cache=True, nogil=True)
def half_map(start, index):
    """For a symmetric full CSR list with ascending rows (``filter_pairs``): ``upper: (n,)
    int64``, the first entry of row ``i`` with ``j > i``, and ``mirror: (nnz,) int64``, for
    every entry ``q = (i, j)`` the entry ``(j, i)`` of row ``j`` (the same pair seen from
    ``j``). Returns ``ok = False`` when the list is not symmetric. One serial
    pass with a cursor per row (the rows' lower parts are met in ascending order of ``i``)."""
    n = start.shape[0] - 1
    upper = np.empty(n, np.int64)
    cursor = np.empty(n, np.int64)
    for i in range(n):
        q = start[i]
        e = start[i + 1]
        cursor[i] = q
        while q < e and index[q] < i:
            q += 1
        upper[i] = q
    mirror = np.empty(index.shape[0], np.int64)
    ok = True
    for i in range(n):
        for q in range(upper[i], start[i + 1]):
            j = index[q]
            c = cursor[j]
            if c >= upper[j] or index[c] != i:
                ok = False
                mirror[q] = q
                continue
            mirror[q] = c
            mirror[c] = q
            cursor[j] = c + 1
    for i in range(n):
        if cursor[i] != upper[i]:
            ok = False
    return upper, mirror, ok


# ----------------------------------------------------------------------------------------------
# neighbour list filter, XSPH, energy
# ----------------------------------------------------------------------------------------------

@njit(cache=True, parallel=True, nogil=True)
def filter_pairs(start, index, active, group):
    """The pairs of a full CSR list (ascending rows) between active particles of the same
    contact group: ``(start: (n + 1,) int64, index: (nnz,) int32)``, rows still ascending."""
    n = start.shape[0] - 1
    counts = np.zeros(n, np.int64)
    for i in prange(n):
        if not active[i]:
            continue
        gi = group[i]
        c = 0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if active[j] and group[j] == gi:
                c += 1
        counts[i] = c
    out_start = np.zeros(n + 1, np.int64)
    for i in range(n):
        out_start[i + 1] = out_start[i] + counts[i]
    out = np.empty(out_start[n], np.int32)
    for i in prange(n):
        if not active[i]:
            continue
        gi = group[i]
        c = out_start[i]
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if active[j] and group[j] == gi:
                out[c] = j
                c += 1
    return out_start, out


#: ``max_i |x_i - x_ref_i|^2`` [m^2] for the Verlet check (``ul_solid``): the shared kernel
#: (``shared_kernels.max_displacement2``), its serial version, like the other O(n) helpers here
max_displacement2 = SK.max_displacement2.serial


@njit(cache=True, nogil=True)
def xsph_shift(x, xsph, active, free, dt):
    """``x_i += dt * xsph_i`` for the free active particles (XSPH positions; serial)."""
    n, d = x.shape
    for i in range(n):
        if active[i] and free[i]:
            for k in range(d):
                x[i, k] += dt * xsph[i, k]


@njit(cache=True, parallel=True)
def strain_energy(m, rho, s, p, active, material, mat, out):
    """Per-particle elastic energy ``V_i (s:s / (4 G) + p^2 / (2 K))`` [J] (2D: per unit
    depth), ``V_i = m_i / rho_i``."""
    n = m.shape[0]
    for i in prange(n):
        out[i] = 0.0
        if not active[i]:
            continue
        mt = material[i]
        ss = 0.0
        for a_ in range(3):
            for b in range(3):
                ss += s[i, a_, b] * s[i, a_, b]
        u = 0.0
        G = mat[mt, M_G]
        Kb = mat[mt, M_K]
        if G > 0.0:
            u += ss / (4.0 * G)
        if Kb > 0.0:
            u += p[i] * p[i] / (2.0 * Kb)
        out[i] = m[i] / rho[i] * u


# ----------------------------------------------------------------------------------------------
# the passes, generated from one template for 2D and 3D (``ul_passes``; they import the helpers
# above, so this comes last)
# ----------------------------------------------------------------------------------------------

_P2 = UP.load(2)
_P3 = UP.load(3)
pass1_2d, pass2_2d, pass2_2d_pairs, pass2_2d_gather = (
    _P2.pass1, _P2.pass2, _P2.pass2_pairs, _P2.pass2_gather)
pass1_3d, pass2_3d = _P3.pass1, _P3.pass2
