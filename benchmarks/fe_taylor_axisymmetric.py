"""Independent axisymmetric (r, z) explicit finite-element reference for the Taylor bar.

Purpose: check whether the finite-element reference of VALIDATION.md section 6 (DynELA's
``Samples/Taylor/Taylor-Axi`` example: 5 x 50 axisymmetric 4-node quadrilaterals ElQua4NAx,
final length 26.55 mm, foot diameter 11.16-11.22 mm, element-1 plastic strain 1.81-1.84,
temperature 591-597 C) is mesh-converged, by re-computing it with an independent small code
and refining the mesh (5 x 50, 10 x 100, 20 x 200, 40 x 400).

Formulation (all SI units: m, s, kg, Pa, K or C)

* Element: 4-node bilinear axisymmetric quadrilateral, 2 x 2 Gauss quadrature with the
  mean-dilatation (selective-reduced, "B-bar") treatment of the volumetric part
  (Hughes 1980, "Generalization of selective integration procedures to anisotropic and
  nonlinear media", IJNME 15; Nagtegaal, Parks & Rice 1974; Belytschko, Liu & Moran,
  "Nonlinear Finite Elements for Continua and Structures" (BLM), 2000, sect. 8.5.3).
  Chosen over one-point quadrature + hourglass control because (a) DynELA's ElQua4NAx uses
  the same four Gauss points (its element-1 history is Gauss point 0, the point nearest to
  the axis/impact-face corner node), and (b) a refinement study of the peak face strain
  should not depend on an hourglass coefficient (Flanagan & Belytschko 1981, IJNME 17,
  "A uniform strain hexahedron and quadrilateral with orthogonal hourglass control"), which
  acts precisely where the face elements are most distorted; the fully integrated
  deviatoric part has no zero-energy modes, so no hourglass control is needed. Mean dilatation removes volumetric locking of the (plastically
  incompressible) full-integration element; the deviatoric part uses the four points.
* Axisymmetric kinematics (BLM sect. 4.5 / Hughes "The Finite Element Method" sect. 3.5):
  D_rr = dv_r/dr, D_zz = dv_z/dz, D_tt = v_r / r, D_rz = (dv_r/dz + dv_z/dr) / 2,
  W_rz = (dv_r/dz - dv_z/dr) / 2; internal force f_I = sum_gp B_I^T sigma 2 pi r_gp det J w,
  with the hoop row B_tt,I = N_I / r_gp. Lumped (row-sum) nodal masses
  m_I = sum_e sum_gp rho0 N_I 2 pi r_gp det J (non-zero on the axis).
* Updated Lagrangian, central-difference time integration (BLM Box 6.1):
  v^{n+1/2} = v^{n-1/2} + (dt^{n-1/2} + dt^{n+1/2})/2 a^n, x^{n+1} = x^n + dt v^{n+1/2};
  the rate of deformation is evaluated on the mid-step geometry x^{n+1/2}, the internal
  forces on x^{n+1}. Energy balance (BLM eq. 6.2.14): W_int^{n+1} = W_int^n
  + dt/2 v^{n+1/2} . (f_int^n + f_int^{n+1}); kinetic energy with v^n = v^{n-1/2} + dt/2 a^n.
* Objective stress rate: Jaumann, integrated with the Hughes & Winget (1980, IJNME 15,
  "Finite rotation effects in numerical integration of rate constitutive equations")
  rotation R = (I - W dt/2)^-1 (I + W dt/2), s <- R s R^T (in the r-z plane; the hoop
  component is not rotated).
* Hypo-elastic + J2 plasticity: deviatoric trial s* = s + 2 G dev(D) dt; pressure
  p <- p - K tr(D_bar) dt (linear); radial return (Wilkins 1964; Simo & Hughes 1998, Box 3.2)
  with the Johnson-Cook flow stress (Johnson & Cook 1983, 7th Int. Symp. Ballistics):
  sigma_y = (A + B eps_p^n)(1 + C ln(epsdot_p / epsdot0))(1 - T*^m),
  T* = (T - T0)/(Tm - T0); the plastic increment solves
  sigma_eq* - 3 G d_eps - sigma_y(eps_p + d_eps, d_eps/dt, T) = 0 by safeguarded Newton
  (bisection fallback). Adiabatic heating T += beta sigma_y d_eps / (rho cp), beta = 0.9.
* Bulk viscosity in compression only (von Neumann & Richtmyer 1950; LS-DYNA Theory Manual,
  "Artificial bulk viscosity", defaults Q1 = 0.06, Q2 = 1.5):
  q = rho L (Q2 L tr(D)^2 - Q1 c tr(D)) for tr(D) < 0, L = sqrt(element area), added to p.
* Stable time step (LS-DYNA 2D solids): dt = cfl * min_e L_e / (Q + sqrt(Q^2 + c^2)),
  L_e = area / longest diagonal, c = sqrt((K + 4 G / 3) / rho), Q = Q1 c + Q2 L |tr D|.
* Boundary conditions (DynELA script): bottom nodes v_z = 0 (slide freely in r on the
  frictionless anvil, never leave it), axis nodes v_r = 0; initial velocity -287 m/s on all
  nodes (the bottom row's z-velocity is restrained from the start).

Measures (as DynELA reports them): final radius = r of the outer bottom node (foot diameter
= 2 r), final height = z of the axis node on the top face, element 1 = the axis element on
the impact face (its Gauss point 0 and its 4-point mean); plus the maximum over all elements
(4-point means) and over all Gauss points.

    NUMBA_NUM_THREADS=1 python benchmarks/fe_taylor_axisymmetric.py \
        [--meshes 5x50 10x100 20x200 40x400] [--out out/benchmarks]

Prints the table, writes ``fe_taylor_axisymmetric.csv`` and ``fe_taylor_axisymmetric.png``
(deformed outlines, and the 5 x 50 and finest meshes) into ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import time

import numpy as np
from numba import njit

# ---------------------------------------------------------------- reference problem (SI)
R0 = 3.2e-3             # m
L0 = 32.4e-3            # m
V0 = 287.0              # m/s, towards the anvil (-z)
T_END = 80e-6           # s
REFERENCE = dict(length_mm=26.55, diameter_mm=(11.16, 11.22), strain=(1.81, 1.84),
                 temperature_C=(591.0, 597.0))

# material vector layout
#   0 E, 1 nu, 2 rho0, 3 cp, 4 beta, 5 A, 6 B, 7 n, 8 C, 9 m, 10 epsdot0, 11 T0, 12 Tm,
#   13 Q1, 14 Q2
STEEL_42CRMO4 = np.array([206e9, 0.3, 7830.0, 460.0, 0.9, 806e6, 614e6, 0.168, 0.0089, 1.1,
                          1.0, 20.0, 1540.0, 0.06, 1.5])

_G = 1.0 / math.sqrt(3.0)
GP_XI = np.array([-_G, _G, _G, -_G])
GP_ETA = np.array([-_G, -_G, _G, _G])
NODE_XI = np.array([-1.0, 1.0, 1.0, -1.0])
NODE_ETA = np.array([-1.0, -1.0, 1.0, 1.0])
TWO_PI = 2.0 * math.pi


# ---------------------------------------------------------------- constitutive law
@njit(cache=True)
def _thermal_factor(T, T0, Tm, m):
    """Johnson-Cook thermal softening 1 - T*^m, T* = (T - T0)/(Tm - T0): 1 at or below T0,
    0 at or above the melting temperature."""
    ts = (T - T0) / (Tm - T0)
    if ts >= 1.0:
        return 0.0
    if ts > 0.0:
        return 1.0 - ts ** m
    return 1.0


@njit(cache=True)
def jc_flow_stress(ep, rate, T, mat):
    """Johnson-Cook flow stress [Pa] (Johnson & Cook 1983).

    sigma_y = (A + B ep^n) (1 + C ln(rate/epsdot0)) (1 - T*^m), T* = (T - T0)/(Tm - T0);
    the rate factor is 1 for rate <= epsdot0, the thermal factor 1 for T <= T0 and 0 at or
    above the melting temperature.
    """
    A = mat[5]; B = mat[6]; n = mat[7]; C = mat[8]; m = mat[9]
    eps0 = mat[10]; T0 = mat[11]; Tm = mat[12]
    hard = A + B * ep ** n if ep > 0.0 else A
    ratef = 1.0 + C * math.log(rate / eps0) if rate > eps0 else 1.0
    therm = _thermal_factor(T, T0, Tm, m)
    return hard * ratef * therm


@njit(cache=True)
def _flow_and_slope(ep, dl, dt, T, mat):
    """sigma_y(ep + dl, dl/dt, T) and its derivative with respect to dl."""
    A = mat[5]; B = mat[6]; n = mat[7]; C = mat[8]; m = mat[9]
    eps0 = mat[10]; T0 = mat[11]; Tm = mat[12]
    e = ep + dl
    hard = A + B * e ** n if e > 0.0 else A
    dhard = B * n * e ** (n - 1.0) if e > 0.0 else 0.0
    rate = dl / dt
    if rate > eps0:
        ratef = 1.0 + C * math.log(rate / eps0)
        dratef = C / dl
    else:
        ratef = 1.0
        dratef = 0.0
    therm = _thermal_factor(T, T0, Tm, m)
    return hard * ratef * therm, (dhard * ratef + hard * dratef) * therm


@njit(cache=True)
def radial_return_increment(seq_trial, ep, T, dt, G, mat):
    """Plastic increment d_eps of the J2 radial return with Johnson-Cook hardening.

    Solves g(d) = seq_trial - 3 G d - sigma_y(ep + d, d/dt, T) = 0 (Simo & Hughes 1998,
    Box 3.2, with a rate- and temperature-dependent flow stress) by Newton's method kept
    inside the bracket [0, seq_trial / 3G] (bisection when a step leaves it).
    Returns (d_eps, sigma_y); d_eps = 0 when the trial state is elastic.
    """
    sy0 = jc_flow_stress(ep, 0.0, T, mat)
    if seq_trial <= sy0:
        return 0.0, sy0
    lo = 0.0
    hi = seq_trial / (3.0 * G)
    d = (seq_trial - sy0) / (3.0 * G)
    sy = sy0
    for _ in range(60):
        sy, dsy = _flow_and_slope(ep, d, dt, T, mat)
        g = seq_trial - 3.0 * G * d - sy
        if abs(g) < 1e-10 * seq_trial:
            break
        if g > 0.0:
            lo = d
        else:
            hi = d
        dn = d + g / (3.0 * G + dsy)
        if not (lo < dn < hi):
            dn = 0.5 * (lo + hi)
        d = dn
    return d, sy


# ---------------------------------------------------------------- element kernels
@njit(cache=True)
def _shape(r, z, xi, eta, N, dNdr, dNdz):
    """Bilinear shape functions and their (r, z) gradients at (xi, eta); returns (det J, r).
    dNdr and dNdz first hold the parent-space derivatives (no allocation in the loop)."""
    j00 = 0.0; j01 = 0.0; j10 = 0.0; j11 = 0.0
    dxi = dNdr
    deta = dNdz
    rg = 0.0
    for I in range(4):
        xI = NODE_XI[I]; eI = NODE_ETA[I]
        N[I] = 0.25 * (1.0 + xI * xi) * (1.0 + eI * eta)
        dxi[I] = 0.25 * xI * (1.0 + eI * eta)
        deta[I] = 0.25 * eI * (1.0 + xI * xi)
        j00 += dxi[I] * r[I]; j01 += dxi[I] * z[I]
        j10 += deta[I] * r[I]; j11 += deta[I] * z[I]
        rg += N[I] * r[I]
    det = j00 * j11 - j01 * j10
    for I in range(4):
        a = dxi[I]
        b = deta[I]
        dNdr[I] = (j11 * a - j01 * b) / det
        dNdz[I] = (-j10 * a + j00 * b) / det
    return det, rg


@njit(cache=True)
def nodal_masses(x, conn, rho0):
    """Row-sum lumped masses m_I = sum_e sum_gp rho0 N_I 2 pi r_gp det J [kg] and element
    masses [kg]."""
    nn = x.shape[0]
    ne = conn.shape[0]
    mass = np.zeros(nn)
    emass = np.zeros(ne)
    N = np.empty(4); dNdr = np.empty(4); dNdz = np.empty(4)
    r = np.empty(4); z = np.empty(4)
    for e in range(ne):
        for I in range(4):
            r[I] = x[conn[e, I], 0]; z[I] = x[conn[e, I], 1]
        for g in range(4):
            det, rg = _shape(r, z, GP_XI[g], GP_ETA[g], N, dNdr, dNdz)
            dV = TWO_PI * rg * det
            emass[e] += rho0 * dV
            for I in range(4):
                mass[conn[e, I]] += rho0 * N[I] * dV
    return mass, emass


@njit(cache=True)
def element_pass(xm, xn, v, conn, dt, s, p, q, ep, T, emass, mat, visc, plastic, fint):
    """One element sweep: stress update on the mid-step geometry xm (skipped for dt = 0),
    internal forces fint [N] on the end-of-step geometry xn, critical time step [s].

    s[e, g, :] = deviatoric stress (rr, zz, tt, rz) [Pa] at Gauss point g; p[e] pressure
    (compression positive) [Pa]; q[e] bulk viscosity [Pa]; ep, T [-, C] per Gauss point.
    Returns the smallest L/(Q + sqrt(Q^2 + c^2)); -1 when an element has inverted.
    """
    E = mat[0]; nu = mat[1]; cp = mat[3]; beta = mat[4]; Q1 = mat[13]; Q2 = mat[14]
    G = E / (2.0 * (1.0 + nu))
    K = E / (3.0 * (1.0 - 2.0 * nu))
    ne = conn.shape[0]
    fint[:, :] = 0.0
    dtmin = 1e30
    N = np.empty(4); dNdr = np.empty(4); dNdz = np.empty(4)
    r = np.empty(4); z = np.empty(4); vr = np.empty(4); vz = np.empty(4)
    Dg = np.empty((4, 5))
    for e in range(ne):
        for I in range(4):
            nI = conn[e, I]
            vr[I] = v[nI, 0]; vz[I] = v[nI, 1]
        trbar = 0.0
        if dt > 0.0:
            for I in range(4):
                nI = conn[e, I]
                r[I] = xm[nI, 0]; z[I] = xm[nI, 1]
            Vm = 0.0
            Am = 0.0
            for g in range(4):
                det, rg = _shape(r, z, GP_XI[g], GP_ETA[g], N, dNdr, dNdz)
                if det <= 0.0:
                    return -1.0
                dV = TWO_PI * rg * det
                lrr = 0.0; lrz = 0.0; lzr = 0.0; lzz = 0.0; vrg = 0.0
                for I in range(4):
                    lrr += dNdr[I] * vr[I]; lrz += dNdz[I] * vr[I]
                    lzr += dNdr[I] * vz[I]; lzz += dNdz[I] * vz[I]
                    vrg += N[I] * vr[I]
                Dg[g, 0] = lrr
                Dg[g, 1] = lzz
                Dg[g, 2] = vrg / rg
                Dg[g, 3] = 0.5 * (lrz + lzr)
                Dg[g, 4] = 0.5 * (lrz - lzr)
                trbar += (lrr + lzz + vrg / rg) * dV
                Vm += dV
                Am += det
            trbar /= Vm
            rho = emass[e] / Vm
            p[e] -= K * trbar * dt
            if visc and trbar < 0.0:
                Le = math.sqrt(Am)
                c = math.sqrt((K + 4.0 * G / 3.0) / rho)
                q[e] = rho * Le * (Q2 * Le * trbar * trbar - Q1 * c * trbar)
            else:
                q[e] = 0.0
            for g in range(4):
                # Hughes-Winget rotation of the in-plane block
                a = Dg[g, 4] * dt
                den = 1.0 + 0.25 * a * a
                cc = (1.0 - 0.25 * a * a) / den
                ss = a / den
                srr = s[e, g, 0]; szz = s[e, g, 1]; stt = s[e, g, 2]; srz = s[e, g, 3]
                # R = [[cc, ss], [-ss, cc]], s' = R s R^T
                t00 = cc * srr + ss * srz; t01 = cc * srz + ss * szz
                t10 = -ss * srr + cc * srz; t11 = -ss * srz + cc * szz
                nrr = t00 * cc + t01 * ss
                nrz = -t00 * ss + t01 * cc
                nzz = -t10 * ss + t11 * cc
                tr = (Dg[g, 0] + Dg[g, 1] + Dg[g, 2]) / 3.0
                nrr += 2.0 * G * dt * (Dg[g, 0] - tr)
                nzz += 2.0 * G * dt * (Dg[g, 1] - tr)
                ntt = stt + 2.0 * G * dt * (Dg[g, 2] - tr)
                nrz += 2.0 * G * dt * Dg[g, 3]
                if plastic:
                    seq = math.sqrt(1.5 * (nrr * nrr + nzz * nzz + ntt * ntt
                                           + 2.0 * nrz * nrz))
                    dl, sy = radial_return_increment(seq, ep[e, g], T[e, g], dt, G, mat)
                    if dl > 0.0:
                        fac = 1.0 - 3.0 * G * dl / seq
                        nrr *= fac; nzz *= fac; ntt *= fac; nrz *= fac
                        ep[e, g] += dl
                        T[e, g] += beta * sy * dl / (rho * cp)
                s[e, g, 0] = nrr; s[e, g, 1] = nzz; s[e, g, 2] = ntt; s[e, g, 3] = nrz
        # internal forces on the end-of-step geometry
        for I in range(4):
            nI = conn[e, I]
            r[I] = xn[nI, 0]; z[I] = xn[nI, 1]
        Vn = 0.0
        An = 0.0
        ptot = p[e] + q[e]
        for g in range(4):
            det, rg = _shape(r, z, GP_XI[g], GP_ETA[g], N, dNdr, dNdz)
            if det <= 0.0:
                return -1.0
            dV = TWO_PI * rg * det
            Vn += dV
            An += det
            srr = s[e, g, 0] - ptot; szz = s[e, g, 1] - ptot
            stt = s[e, g, 2] - ptot; srz = s[e, g, 3]
            for I in range(4):
                nI = conn[e, I]
                fint[nI, 0] += (dNdr[I] * srr + dNdz[I] * srz + N[I] / rg * stt) * dV
                fint[nI, 1] += (dNdr[I] * srz + dNdz[I] * szz) * dV
        rho = emass[e] / Vn
        c = math.sqrt((K + 4.0 * G / 3.0) / rho)
        d13 = math.hypot(r[2] - r[0], z[2] - z[0])
        d24 = math.hypot(r[3] - r[1], z[3] - z[1])
        L = An / max(d13, d24)
        Q = 0.0
        if visc and trbar < 0.0:
            Q = Q1 * c + Q2 * L * abs(trbar)
        dte = L / (Q + math.sqrt(Q * Q + c * c))
        if dte < dtmin:
            dtmin = dte
    return dtmin


NREC = 16   # columns of the history record


@njit(cache=True)
def run_loop(x, v, mass, conn, fixr, fixz, zrate, s, p, q, ep, T, emass, mat, visc,
             plastic, t_end, cfl, rec_dt, rec, n_top, n_rad, e_rec, max_steps):
    """Central-difference loop (BLM Box 6.1) until t_end. Nodes with fixr have v_r = 0,
    nodes with fixz have v_z = -zrate * z (zrate = 0: fixed; > 0: constant true strain rate
    of a block whose bottom is z = 0). Writes history rows into rec every rec_dt:
    t, KE, W_int, z(n_top), r(n_rad), ep[e_rec,0], mean ep[e_rec], T[e_rec,0],
    mean T[e_rec], max element-mean ep, max Gauss-point ep, max element-mean T,
    max Gauss-point T, element-mean sigma_zz of e_rec, dt, min z of all nodes.
    Returns (steps, rows recorded, status) with status 0 = ok, 1 = inverted element,
    2 = step limit.
    """
    nn = x.shape[0]
    ne = conn.shape[0]
    fint = np.zeros((nn, 2))
    fold = np.zeros((nn, 2))
    acc = np.zeros((nn, 2))
    xm = x.copy()
    xn = x.copy()
    for i in range(nn):
        if fixr[i]:
            v[i, 0] = 0.0
        if fixz[i]:
            v[i, 1] = -zrate * x[i, 1]
    dtc = element_pass(x, x, v, conn, 0.0, s, p, q, ep, T, emass, mat, visc, plastic, fold)
    if dtc < 0.0:
        return 0, 0, 1
    dt = min(cfl * dtc, t_end)
    for i in range(nn):
        acc[i, 0] = -fold[i, 0] / mass[i]
        acc[i, 1] = -fold[i, 1] / mass[i]
    ke = 0.0
    for i in range(nn):
        ke += 0.5 * mass[i] * (v[i, 0] ** 2 + v[i, 1] ** 2)
    for i in range(nn):                       # v^{1/2}
        v[i, 0] += 0.5 * dt * acc[i, 0]
        v[i, 1] += 0.5 * dt * acc[i, 1]
        if fixr[i]:
            v[i, 0] = 0.0
        if fixz[i]:
            v[i, 1] = -zrate * x[i, 1] / (1.0 + 0.5 * zrate * dt)
    t = 0.0
    wint = 0.0
    nrec = 0
    next_rec = 0.0
    steps = 0
    status = 0
    nrec_max = rec.shape[0]
    while True:
        if nrec < nrec_max and t >= next_rec - 1e-15:
            rec[nrec, 0] = t; rec[nrec, 1] = ke; rec[nrec, 2] = wint
            rec[nrec, 3] = x[n_top, 1]; rec[nrec, 4] = x[n_rad, 0]
            rec[nrec, 5] = ep[e_rec, 0]; rec[nrec, 6] = ep[e_rec].mean()
            rec[nrec, 7] = T[e_rec, 0]; rec[nrec, 8] = T[e_rec].mean()
            me = 0.0; mg = 0.0; mt = -1e30; mtg = -1e30
            for e in range(ne):
                a = ep[e].mean()
                if a > me:
                    me = a
                b = T[e].mean()
                if b > mt:
                    mt = b
                for g in range(4):
                    if ep[e, g] > mg:
                        mg = ep[e, g]
                    if T[e, g] > mtg:
                        mtg = T[e, g]
            rec[nrec, 9] = me; rec[nrec, 10] = mg; rec[nrec, 11] = mt; rec[nrec, 12] = mtg
            rec[nrec, 13] = s[e_rec, :, 1].mean() - p[e_rec] - q[e_rec]
            rec[nrec, 14] = dt
            rec[nrec, 15] = x[:, 1].min()
            nrec += 1
            next_rec += rec_dt
        if t >= t_end * (1.0 - 1e-12):
            break
        if steps >= max_steps:
            status = 2
            break
        for i in range(nn):
            xm[i, 0] = x[i, 0] + 0.5 * dt * v[i, 0]
            xm[i, 1] = x[i, 1] + 0.5 * dt * v[i, 1]
            xn[i, 0] = x[i, 0] + dt * v[i, 0]
            xn[i, 1] = x[i, 1] + dt * v[i, 1]
        dtc = element_pass(xm, xn, v, conn, dt, s, p, q, ep, T, emass, mat, visc, plastic,
                           fint)
        if dtc < 0.0:
            status = 1
            break
        w = 0.0
        for i in range(nn):
            w += v[i, 0] * (fold[i, 0] + fint[i, 0]) + v[i, 1] * (fold[i, 1] + fint[i, 1])
        wint += 0.5 * dt * w
        t += dt
        steps += 1
        dt_new = min(cfl * dtc, t_end - t)
        if dt_new <= 0.0:
            dt_new = 1e-30
        ke = 0.0
        for i in range(nn):
            x[i, 0] = xn[i, 0]
            x[i, 1] = xn[i, 1]
            fold[i, 0] = fint[i, 0]
            fold[i, 1] = fint[i, 1]
            a0 = -fint[i, 0] / mass[i]
            a1 = -fint[i, 1] / mass[i]
            # integer-step velocity for the kinetic energy
            u0 = v[i, 0] + 0.5 * dt * a0
            u1 = v[i, 1] + 0.5 * dt * a1
            if fixr[i]:
                u0 = 0.0
            if fixz[i]:
                u1 = -zrate * x[i, 1]
            ke += 0.5 * mass[i] * (u0 * u0 + u1 * u1)
            v[i, 0] += 0.5 * (dt + dt_new) * a0
            v[i, 1] += 0.5 * (dt + dt_new) * a1
            if fixr[i]:
                v[i, 0] = 0.0
            if fixz[i]:
                v[i, 1] = -zrate * x[i, 1] / (1.0 + 0.5 * zrate * dt_new)
        dt = dt_new
    return steps, nrec, status


# ---------------------------------------------------------------- model set-up
def block_mesh(nr: int, nz: int, R: float, H: float):
    """Structured nr x nz mesh of [0, R] x [0, H]; node (i, j) = j (nr+1) + i; element
    (i, j) = j nr + i with counter-clockwise nodes (DynELA's numbering, 0-based)."""
    r = np.linspace(0.0, R, nr + 1)
    z = np.linspace(0.0, H, nz + 1)
    rr, zz = np.meshgrid(r, z)
    x = np.column_stack([rr.ravel(), zz.ravel()]).astype(np.float64)
    conn = np.empty((nr * nz, 4), dtype=np.int64)
    for j in range(nz):
        for i in range(nr):
            n1 = j * (nr + 1) + i
            conn[j * nr + i] = (n1, n1 + 1, n1 + nr + 2, n1 + nr + 1)
    return x, conn


def simulate(nr: int, nz: int, R: float = R0, H: float = L0, v0: float = V0,
             t_end: float = T_END, mat: np.ndarray = STEEL_42CRMO4, visc: bool = True,
             plastic: bool = True, cfl: float = 0.9, zrate: float = 0.0,
             v_init=None, fix_top: bool = False, n_rec: int = 251,
             max_steps: int = 50_000_000) -> dict:
    """Run one axisymmetric bar. Default: the Taylor impact (all nodes -v0 in z, bottom
    nodes v_z = 0, axis nodes v_r = 0). With zrate > 0 and fix_top the top nodes are driven
    at v_z = -zrate z (constant true axial strain rate); v_init(x) -> (nn, 2) overrides the
    initial velocity field."""
    x, conn = block_mesh(nr, nz, R, H)
    nn, ne = x.shape[0], conn.shape[0]
    mass, emass = nodal_masses(x, conn, mat[2])
    v = np.zeros((nn, 2))
    if v_init is None:
        v[:, 1] = -v0
    else:
        v[:] = v_init(x)
    fixr = np.abs(x[:, 0]) < 1e-12 * R
    fixz = np.abs(x[:, 1]) < 1e-12 * H
    if fix_top:
        fixz |= np.abs(x[:, 1] - H) < 1e-12 * H
    s = np.zeros((ne, 4, 4)); p = np.zeros(ne); q = np.zeros(ne)
    ep = np.zeros((ne, 4)); T = np.full((ne, 4), mat[11])
    rec = np.zeros((n_rec, NREC))
    n_top = nz * (nr + 1)          # axis node of the top face
    n_rad = nr                     # outer node of the bottom face
    e0 = 0                         # axis element on the impact face
    x_init = x.copy()
    v_init0 = v.copy()
    t0 = time.perf_counter()
    steps, nrec, status = run_loop(x, v, mass, conn, fixr, fixz, zrate, s, p, q, ep, T,
                                   emass, mat, visc, plastic, t_end, cfl,
                                   t_end / (n_rec - 1), rec, n_top, n_rad, e0, max_steps)
    wall = time.perf_counter() - t0
    return dict(nr=nr, nz=nz, x=x, x0=x_init, v0=v_init0, v=v, conn=conn, mass=mass,
                emass=emass, fixr=fixr, fixz=fixz, s=s, p=p, q=q, ep=ep, T=T, hist=rec[:nrec],
                steps=steps, status=status, wall_s=wall, elements=ne)


def outline(res: dict) -> np.ndarray:
    """Closed outline (r, z) of the deformed bar: axis bottom -> outer bottom -> outer top
    -> axis top -> back along the axis."""
    nr, nz, x = res["nr"], res["nz"], res["x"]
    idx = list(range(0, nr + 1))
    idx += [j * (nr + 1) + nr for j in range(1, nz + 1)]
    idx += [nz * (nr + 1) + i for i in range(nr - 1, -1, -1)]
    idx += [j * (nr + 1) for j in range(nz - 1, -1, -1)]
    return x[idx]


def region1_mean(res: dict, field: str) -> float:
    """Mass-weighted mean of an element field (4-point means) over the material that forms
    element 1 of the 5 x 50 mesh (initial centroids at r < R0/5, z < L0/50): the same
    material region on every mesh, unlike element 1 itself, which shrinks with refinement."""
    c = res["x0"][res["conn"]].mean(axis=1)
    sel = (c[:, 0] < R0 / 5) & (c[:, 1] < L0 / 50)
    w = res["emass"][sel]
    return float((res[field].mean(axis=1)[sel] * w).sum() / w.sum())


def taylor_measures(res: dict) -> dict:
    h = res["hist"][-1]
    return dict(mesh=f"{res['nr']}x{res['nz']}", elements=res["elements"],
                steps=res["steps"], wall_s=res["wall_s"],
                length_mm=h[3] * 1e3, diameter_mm=2e3 * h[4],
                e1_gp0_strain=h[5], e1_mean_strain=h[6],
                max_elem_strain=h[9], max_gp_strain=h[10],
                e1_gp0_T_C=h[7], e1_mean_T_C=h[8], max_elem_T_C=h[11], max_gp_T_C=h[12],
                region1_strain=region1_mean(res, "ep"), region1_T_C=region1_mean(res, "T"),
                energy_drift=float(np.max(np.abs((res["hist"][:, 1] + res["hist"][:, 2])
                                                 / res["hist"][0, 1] - 1))),
                status=res["status"])


FIELDS = ["mesh", "elements", "steps", "wall_s", "length_mm", "diameter_mm", "e1_gp0_strain",
          "e1_mean_strain", "max_elem_strain", "max_gp_strain", "e1_gp0_T_C", "e1_mean_T_C",
          "max_elem_T_C", "max_gp_T_C", "region1_strain", "region1_T_C", "energy_drift",
          "status"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--meshes", nargs="+", default=["5x50", "10x100", "20x200"])
    ap.add_argument("--out", default=os.path.join("out", "benchmarks"))
    ap.add_argument("--cfl", type=float, default=0.9)
    ap.add_argument("--no-visc", action="store_true", help="switch the bulk viscosity off")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    simulate(1, 2, t_end=1e-7)                     # compile outside the timings
    rows, results = [], []
    print(f"reference (DynELA 5x50): length {REFERENCE['length_mm']} mm, diameter "
          f"{REFERENCE['diameter_mm']} mm, element-1 strain {REFERENCE['strain']}, "
          f"T {REFERENCE['temperature_C']} C")
    head = ("mesh", "elem", "steps", "wall s", "L mm", "D mm", "e1 gp0", "e1 mean", "max el",
            "max gp", "reg1", "T1 gp0", "T1 mean", "Tmax el", "Tmax gp", "T reg1")
    print(("{:>8}" * len(head)).format(*head))
    for m in args.meshes:
        nr, nz = (int(a) for a in m.lower().split("x"))
        res = simulate(nr, nz, cfl=args.cfl, visc=not args.no_visc)
        row = taylor_measures(res)
        rows.append(row)
        results.append(res)
        print(f"{row['mesh']:>8}{row['elements']:>8}{row['steps']:>8}{row['wall_s']:>8.1f}"
              f"{row['length_mm']:>8.3f}{row['diameter_mm']:>8.3f}{row['e1_gp0_strain']:>8.3f}"
              f"{row['e1_mean_strain']:>8.3f}{row['max_elem_strain']:>8.3f}"
              f"{row['max_gp_strain']:>8.3f}{row['region1_strain']:>8.3f}"
              f"{row['e1_gp0_T_C']:>8.1f}{row['e1_mean_T_C']:>8.1f}"
              f"{row['max_elem_T_C']:>8.1f}{row['max_gp_T_C']:>8.1f}{row['region1_T_C']:>8.1f}"
              + ("" if row["status"] == 0 else f"  status {row['status']}"), flush=True)
    path = os.path.join(args.out, "fe_taylor_axisymmetric.csv")
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS)
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{row[k]:.6g}" if isinstance(row[k], float) else row[k])
                        for k in FIELDS})
    print("wrote", path)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:                            # pragma: no cover
        return rows
    from matplotlib.collections import PolyCollection
    fig, axes = plt.subplots(1, 4, figsize=(15, 6.5),
                             gridspec_kw=dict(width_ratios=[1, 1.6, 1.1, 1.1]))
    for k, ax in enumerate(axes[:2]):
        for res in results:
            o = outline(res) * 1e3
            ax.plot(o[:, 0], o[:, 1], "-", lw=1.0, label=f"{res['nr']} x {res['nz']}")
        ax.axhline(REFERENCE["length_mm"], color="k", ls=":", lw=0.8, label="DynELA length")
        ax.axvline(0.5 * np.mean(REFERENCE["diameter_mm"]), color="k", ls="--", lw=0.8,
                   label="DynELA foot radius")
        ax.set_xlabel("r [mm]"); ax.set_ylabel("z [mm]"); ax.set_aspect("equal")
        if k == 0:
            ax.set_title("deformed outlines, t = 80 us", fontsize=9)
        else:
            ax.set_xlim(2.8, 5.9); ax.set_ylim(-0.1, 4.0)
            ax.set_title("foot (zoom)", fontsize=9)
            ax.legend(fontsize=8)
    for ax, res in zip(axes[2:], [results[0], results[-1]]):
        x = res["x"] * 1e3
        epm = res["ep"].mean(axis=1)
        fine = res["nr"] > 10
        pc = PolyCollection(x[res["conn"]], array=epm, cmap="viridis",
                            edgecolor="face" if fine else "k", linewidth=0.2)
        ax.add_collection(pc)
        ax.set_xlim(0, 6.0); ax.set_ylim(0, 8); ax.set_aspect("equal")
        ax.set_title(f"{res['nr']} x {res['nz']}: plastic strain\n(element means, bottom 8 mm)",
                     fontsize=9)
        fig.colorbar(pc, ax=ax, shrink=0.6)
    fig.tight_layout()
    png = os.path.join(args.out, "fe_taylor_axisymmetric.png")
    fig.savefig(png, dpi=110)
    print("wrote", png)
    return rows


if __name__ == "__main__":
    main()
