"""The pair passes of the updated-Lagrangian solid written once for 2D and 3D.

``TEMPLATE`` is the source of ``pass1``, ``pass2``, ``pass2_pairs`` and ``pass2_gather`` (the
physics: ``ul_kernels``'s docstring) with the dimension ``D`` left open (the syntax: ``codegen``);
``load(D)`` expands it into the module ``_generated/ul_passes_{D}d.py`` and imports it. The
expanded code is plain scalar code, unrolled over the dimension, as one writes it by hand: no
loops over ``k`` or small arrays in the pair loops. The fields see the pack columns
(``columns``) and the helpers ``lsum`` and ``gradient9`` besides ``codegen``'s.

"""

from __future__ import annotations

from chipsim.solvers.sph import codegen


def columns(D: int) -> dict[str, int]:
    """The columns of the packed rows ``A`` (pass 1) and ``B`` (pass 2) in ``D`` dimensions.

    ``A``: ``AX`` position (D), ``AV`` velocity (D), ``AM`` mass, ``ARHO`` density, ``AC``
    sound speed, ``AT`` temperature; ``NA`` columns.
    ``B``: ``BX`` position (D), ``BM`` mass, ``BP`` P = sigma M^-1 / rho^2 (D x D row-major),
    ``BR`` artificial stress R M^-1 (D x D), ``BW`` 1/W(dp), ``BL`` the velocity gradient L
    (D x D); ``NB`` columns.
    """
    DD = D * D
    return dict(AX=0, AV=D, AM=2 * D, ARHO=2 * D + 1, AC=2 * D + 2, AT=2 * D + 3, NA=2 * D + 4,
                BX=0, BM=D, BP=D + 1, BR=D + 1 + DD, BW=D + 1 + 2 * DD, BL=D + 2 + 2 * DD,
                NB=D + 2 + 3 * DD)


TEMPLATE = r'''
@twin(fastmath=FMA)
def pass1(A, active, free, material, start, index, kg, kw, H, sg, sw, tc, correct, dt,
          alpha, beta, xeps, dt_cond, as_eps, mat, x, m, rho, T,
          s, p, e, vm, eps_p, eps_dot, dmg, failed, flow, eos, prm,
          rho_new, T_new, B, L, xsph, mumax, a{", work" if D == 3 else ""}):
    """Pass 1 in {D}D ({"plane strain" if D == 2 else "work: (n, 2, 3, 3) scratch"}), see the
    ``ul_kernels`` docstring: pair sums over the pack ``A`` (``pack1``, mid-step positions),
    the material update, the pass-2 row ``B_i``; adds the artificial-viscosity accelerations of
    the free particles to ``a``."""
    n = A.shape[0]
    h = 0.5 * H
    eps2 = 0.01 * h * h
    H2 = H * H
    use_av = alpha > 0.0 or beta > 0.0
    use_w = xeps > 0.0
    conduct = dt_cond > 0.0
    fused = fused_path(kg, kw)
    for i in prange(n):
        if not active[i]:
            continue
        mi = material[i]
        xi{k} = A[i, {AX + k}]  #@ k
        vi{k} = A[i, {AV + k}]  #@ k
        rhoi = A[i, {ARHO}]
        ci = A[i, {AC}]
        Ti = A[i, {AT}]
        ki = mat[mi, M_COND]
        a{k}{l} = 0.0  #@ kl
        m{k}{l} = 0.0  #@ k<=l
        av{k} = 0.0  #@ k
        heat = 0.0
        xs{k} = 0.0  #@ k
        cond = 0.0
        mux = 0.0
        for q in range(start[i], start[i + 1]):
            #@use NEIGHBOUR PACK=A WANT=use_w
            g{k} = fr * dx{k}  #@ k
            mj = A[j, {AM}]
            dv{k} = vi{k} - A[j, {AV + k}]  #@ k
            # v_j - v_i = -dv, x_j - x_i = -dx; weights m_j (the 1/rho_i comes at the end)
            t{k} = mj * dv{k}  #@ k
            a{k}{l} -= t{k} * g{l}  #@ kl
            if correct:
                # (the last row without the product u in a local: 1.5 % faster in the 2D pass,
                # measured; the same numbers)
                {f"u{k} = mj * dx{k}" if k < D - 1 else ""}  #@ k
                m{k}{l} -= {f"u{k}" if k < D - 1 else f"mj * dx{k}"} * g{l}  #@ k<=l
            if use_av:
                vr = {dot("dv# * dx#")}
                if vr < 0.0:
                    sr = rhoi + A[j, {ARHO}]
                    inv = 1.0 / ((r2 + eps2) * sr)
                    mu = h * vr * sr * inv                  # h v.x / (r^2 + 0.01 h^2)
                    if mu < mux:
                        mux = mu
                    # m_j Pi_ij with the mean density (rho_i + rho_j)/2
                    f = mj * (-alpha * 0.5 * (ci + A[j, {AC}]) * mu + beta * mu * mu) \
                        * 2.0 * (r2 + eps2) * inv
                    av{k} -= f * g{k}  #@ k
                    heat += 0.5 * f * ({dot("dv# * g#")})
            if use_w:
                f = 2.0 * mj / (rhoi + A[j, {ARHO}]) * wv
                xs{k} -= f * dv{k}  #@ k
            if conduct:
                kj = mat[material[j], M_COND]
                if ki + kj > 0.0:
                    cond += (4.0 * mj * ki * kj / (A[j, {ARHO}] * (ki + kj)) * (Ti - A[j, {AT}])
                             * fr * r2 / (r2 + eps2))
        # velocity gradient L = A M^-1 (or A), A and M with the weights m_j / rho_i
        irho = 1.0 / rhoi
        a{k}{l} *= irho  #@ kl
        i{k}{l} = {1.0 if k == l else 0.0}  #@ k<=l
#@if D == 3
        l{k}{l} = a{k}{l}  #@ kl
#@end
        if correct:
            m{k}{l} *= irho  #@ k<=l
#@if D == 2
            det = m00 * m11 - m01 * m01
            if abs(det) > SINGULAR_DET:
                idt = 1.0 / det
                i00 = m11 * idt
                i01 = -m01 * idt
                i11 = m00 * idt
        # (2D: the product also with M^-1 = I, without a branch: 2-3 % faster in the pass
        # than the 3D form, measured; the same numbers)
        #@use L_PRODUCT
#@else
            c00 = m11 * m22 - m12 * m12
            c01 = m12 * m02 - m01 * m22
            c02 = m01 * m12 - m11 * m02
            det = m00 * c00 + m01 * c01 + m02 * c02
            if abs(det) > SINGULAR_DET:
                idt = 1.0 / det
                i00 = c00 * idt
                i01 = c01 * idt
                i02 = c02 * idt
                i11 = (m00 * m22 - m02 * m02) * idt
                i12 = (m02 * m01 - m00 * m12) * idt
                i22 = (m00 * m11 - m01 * m01) * idt
                #@use L_PRODUCT
#@end
        L[i, {k}, {l}] = l{k}{l}  #@ kl
        B[i, {BL + D * k + l}] = l{k}{l}  #@ kl
        if free[i]:
            a[i, {k}] += av{k}  #@ k
        mumax[i] = -mux
        xsph[i, {k}] = xeps * xs{k}  #@ k
        dTc = 0.0
        if conduct and mat[mi, M_CP] > 0.0:
            dTc = dt_cond * cond / (rhoi * mat[mi, M_CP])
        res = _material_update(
            ({gradient9()}), dt, heat, dTc, rho[i], T[i],
            (s[i, 0, 0], s[i, 0, 1], s[i, 0, 2], s[i, 1, 1], s[i, 1, 2], s[i, 2, 2]), p[i], e[i],
            eps_p[i], eps_dot[i], dmg[i], failed[i], mat[mi, M_G], mat[mi, M_K],
            mat[mi, M_RHO0], flow[mi], eos[mi], prm, mi)
        _store_update(i, res, rho_new, s, p, e, vm, eps_p, eps_dot, dmg, failed, T_new)
        rn = rho_new[i]
        ir2 = 1.0 / (rn * rn)
        pr = p[i]
        B[i, {BX + k}] = x[i, {k}]  #@ k
        B[i, {BM}] = m[i]
        s{k}{l} = s[i, {k}, {l}]{" - pr" if k == l else ""}  #@ k<=l
        # P = sigma M^-1 / rho^2, row-major (M^-1 = I without the correction)
        B[i, {BP + D * k + l}] = ({dot(lambda t: f"s{sym(k, t)} * i{sym(t, l)}")}) * ir2  #@ kl
        if as_eps > 0.0:
#@if D == 2
            q00, q01, q11 = _artificial_stress_2d(s00, s01, s11, as_eps * ir2)
#@else
            _artificial_stress_3d(i, s, pr, as_eps * ir2, work, B, {BR})
            q00 = B[i, {BR}]
            q01 = B[i, {BR + 1}]
            q02 = B[i, {BR + 2}]
            q11 = B[i, {BR + 3}]
            q12 = B[i, {BR + 4}]
            q22 = B[i, {BR + 5}]
#@end
            # R M^-1 (row-major), corrected like the stress
            B[i, {BR + D * k + l}] = {dot(lambda t: f"q{sym(k, t)} * i{sym(t, l)}")}  #@ kl
        B[i, {BW}] = mat[mi, M_WDPI]


@twin(fastmath=FMA)
def pass2(B, active, free, start, index, kg, kw, H, sg, sw, tc, as_eps, n_exp,
          rho, rho_new, T, T_new, a, A, hg, e, dt):
    """Pass 2 in {D}D: the stress, artificial-stress and hourglass-viscosity (``hg`` its alpha;
    ``A`` the pass-1 rows, ``e`` the specific internal energy that takes its heating over
    ``dt``) accelerations from the packs ``B`` (``ul_kernels`` docstring); copies ``rho_new``,
    ``T_new`` back."""
    #@use PASS2_SETUP
    for i in prange(n):
        #@use COPY_BACK
        #@use OWN_ROWS
        acc{k} = 0.0  #@ k
        heat = 0.0
        for q in range(start[i], start[i + 1]):
            #@use NEIGHBOUR PACK=B WANT=use_as
            #@use PAIR_STRESS
            mf = B[j, {BM}] * fr
            g{k} = mf * dx{k}  #@ k
            acc{k} += {dot(f"b{k}# * g#")}  #@ k
            if use_hg:
                #@use HOURGLASS
                acc{k} -= pi * g{k}  #@ k
                heat += 0.5 * pi * ({dot("dv# * g#")})
        #@use ADD_ACCELERATION


@twin(fastmath=FMA)
def pass2_pairs(B, free, start, index, upper, mirror, kg, kw, H, sg, sw, tc, as_eps, n_exp,
                A, hg, W):
    """Pass 2 in {D}D, the pair terms, each pair ``i < j`` once (by the thread of ``i``):
    ``U = fr ((P_i + P_j + f^n (R_i + R_j)) x_ij - Pi_ij x_ij)`` and the hourglass heating
    ``h = 1/2 Pi_ij fr v_ij . x_ij``, the same terms as ``pass2`` grouped so that the mass
    comes last; written to both entries of the pair in ``W: (nnz, D + 1)``: ``(m_j U, m_j h)``
    to the entry ``(i, j)`` of row ``i``, ``(-m_i U, m_i h)`` to the entry ``(j, i)`` of row
    ``j`` (``mirror``), zeros for a pair beyond the support. Every entry has one writer (its
    pair): no races. Rows of fixed particles are not written (the gather skips them)."""
    #@use PASS2_SETUP
    for i in prange(n):
        e = start[i + 1]
        if upper[i] >= e:
            continue
        fi = free[i]
        # (the particle's own values in locals: the stores to W would otherwise reload them)
        mi = B[i, {BM}]
        #@use OWN_ROWS
        for q in range(upper[i], e):
            j = index[q]
            fj = free[j]
            if not (fi or fj):
                continue
            c = mirror[q]
            dx{k} = xi{k} - B[j, {BX + k}]  #@ k
            r2 = {dot("dx# * dx#")}
            if r2 >= H2:
                W[q, {k}] = 0.0  #@ k
                W[q, {D}] = 0.0
                W[c, {k}] = 0.0  #@ k
                W[c, {D}] = 0.0
                continue
            r = math.sqrt(r2)
            fr, wv = _pair_kernel(kg, kw, fused, r, H, sg, sw, tc, use_as)
            #@use PAIR_STRESS
            u{k} = {dot(f"b{k}# * dx#")}  #@ k
            hh = 0.0
            if use_hg:
                #@use HOURGLASS
                u{k} -= pi * dx{k}  #@ k
                hh = 0.5 * pi * fr * ({dot("dv# * dx#")})
            u{k} *= fr  #@ k
            mj = B[j, {BM}]
            W[q, {k}] = mj * u{k}  #@ k
            W[q, {D}] = mj * hh
            W[c, {k}] = -mi * u{k}  #@ k
            W[c, {D}] = mi * hh


@twin(fastmath=FMA)
def pass2_gather(active, free, start, W, rho, rho_new, T, T_new, a, hg, e, dt):
    """Pass 2 in {D}D, the sums over the row of each free active particle in its order:
    ``a_i += sum W[:, :D]``, the hourglass heating ``e_i += dt sum W[:, D]``
    (``pass2_pairs``); copies ``rho_new``, ``T_new`` back."""
    n = active.shape[0]
    use_hg = hg > 0.0
    for i in prange(n):
        #@use COPY_BACK
        acc{k} = 0.0  #@ k
        heat = 0.0
        for q in range(start[i], start[i + 1]):
            acc{k} += W[q, {k}]  #@ k
            heat += W[q, {D}]
        #@use ADD_ACCELERATION
'''

#: the pass-2 pair stress ``b = P_i + P_j + f^n (R_i + R_j)`` (``b{k}{l}``), in ``pass2`` and
#: ``pass2_pairs``, at the indentation of the pair loop
PAIR_STRESS = r'''
b{k}{l} = P{k}{l} + B[j, {BP + D * k + l}]  #@ kl
if use_as:
    f = wv * (wi + 0.5 * B[j, {BW}])
    if n4:
        f = f * f
        f = f * f
    else:
        f = f ** n_exp
    b{k}{l} += f * (R{k}{l} + B[j, {BR + D * k + l}])  #@ kl
'''

#: the hourglass viscosity ``Pi_ij`` (``pi``) of a pair from the pass-1 rows ``A`` and the
#: velocity gradients in ``B``: the non-affine part of the mid-step relative velocity
HOURGLASS = r'''
# hourglass viscosity: the non-affine part of the mid-step relative velocity
e{k} = yi{k} - A[j, {AX + k}]  #@ k
dv{k} = vi{k} - A[j, {AV + k}]  #@ k
w{k} = dv{k} - 0.5 * ({lsum(k)})  #@ k
pi = (-hg * (ci + A[j, {AC}]) * 0.5 * H * ({dot("w# * e#")})
      / (({dot("e# * e#")} + eps2) * (rhoi + A[j, {ARHO}])))
'''

#: a neighbour ``j = index[q]`` of ``i`` in the pack ``$PACK``: ``dx = x_i - x_j``, ``r2``, ``r``
#: and the kernel's ``fr, wv`` (``wv`` with ``$WANT``), or on to the next beyond the support
#: (the positions are the first D columns of both packs)
NEIGHBOUR = r'''
j = index[q]
dx{k} = xi{k} - $PACK[j, {k}]  #@ k
r2 = {dot("dx# * dx#")}
if r2 >= H2:
    continue
r = math.sqrt(r2)
fr, wv = _pair_kernel(kg, kw, fused, r, H, sg, sw, tc, $WANT)
'''

#: pass 1: the velocity gradient ``L = A M^-1``
L_PRODUCT = r'''
l{k}{l} = {dot(lambda t: f"a{k}{t} * i{sym(t, l)}")}  #@ kl
'''

#: pass 2 and its gather: copy the new density and temperature back, on to the next particle
#: unless it is free and active
COPY_BACK = r'''
if not active[i]:
    continue
rho[i] = rho_new[i]
T[i] = T_new[i]
if not free[i]:
    continue
'''

#: pass 2 and its gather: the sums to the acceleration and the hourglass heating
ADD_ACCELERATION = r'''
a[i, {k}] += acc{k}  #@ k
if use_hg:
    e[i] += dt * heat
'''

#: the set-up of the pass-2 kernels
PASS2_SETUP = r'''
n = B.shape[0]
H2 = H * H
eps2 = 0.0025 * H2
use_hg = hg > 0.0
use_as = as_eps > 0.0
fused = fused_path(kg, kw)
n4 = n_exp == 4.0
'''

#: the particle's own values in locals (``pass2``, ``pass2_pairs``): position, P, R, half its
#: 1/W(dp), L from ``B``, mid-step position, velocity, sound speed and density from ``A``
OWN_ROWS = r'''
xi{k} = B[i, {BX + k}]  #@ k
P{k}{l} = B[i, {BP + D * k + l}]  #@ kl
R{k}{l} = B[i, {BR + D * k + l}]  #@ kl
wi = 0.5 * B[i, {BW}]
L{k}{l} = B[i, {BL + D * k + l}]  #@ kl
yi{k} = A[i, {AX + k}]  #@ k
vi{k} = A[i, {AV + k}]  #@ k
ci = A[i, {AC}]
rhoi = A[i, {ARHO}]
'''

SNIPPETS = dict(L_PRODUCT=L_PRODUCT, NEIGHBOUR=NEIGHBOUR, COPY_BACK=COPY_BACK,
                ADD_ACCELERATION=ADD_ACCELERATION, PASS2_SETUP=PASS2_SETUP, OWN_ROWS=OWN_ROWS,
                PAIR_STRESS=PAIR_STRESS, HOURGLASS=HOURGLASS)

HEADER = '''"""Generated by chipsim.solvers.sph.ul_passes from its TEMPLATE for D = {D}: do not edit."""
import math

from numba import prange

from chipsim.solvers.sph.parallel import twin
from chipsim.solvers.sph.ul_kernels import (
    FMA, M_CP, M_COND, M_G, M_K, M_RHO0, M_WDPI, SINGULAR_DET, _artificial_stress_2d,
    _artificial_stress_3d, _material_update, _pair_kernel, _store_update, fused_path)
'''

def _extra(D: int) -> dict:
    def lsum(k: int) -> str:
        """Row ``k`` of ``(L_i + L_j) e`` in the hourglass viscosity."""
        bl = columns(D)["BL"]
        return " + ".join(f"(L{k}{t} + B[j, {bl + D * k + t}]) * e{t}" for t in range(D))

    def gradient9() -> str:
        """The velocity gradient as the 9-tuple of a 3 x 3 matrix (zeros out of plane)."""
        return ", ".join(f"l{k}{l}" if k < D and l < D else "0.0"
                         for k in range(3) for l in range(3))

    return dict(columns(D), lsum=lsum, gradient9=gradient9)


def source(D: int) -> str:
    """The text of the generated module for dimension ``D``."""
    return HEADER.format(D=D) + codegen.expand(TEMPLATE, D, SNIPPETS, _extra(D))


def load(D: int):
    """The generated module of dimension ``D`` (2 or 3): ``pass1``, ``pass2``,
    ``pass2_pairs``, ``pass2_gather``."""
    return codegen.load(f"ul_passes_{D}d", lambda: source(D), [__file__])
