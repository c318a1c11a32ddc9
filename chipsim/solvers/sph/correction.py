"""Kernel-gradient correction (Bonet & Lok 1999) for solids.

The plain SPH gradient of a field ``f`` at particle ``i``,
``sum_j V_j (f_j - f_i) (x) grad_i W_ij``, is exact for linear fields only where the neighbourhood
is complete and symmetric; at free surfaces and corners it is not. Bonet & Lok (1999, "Variational
and momentum preservation aspects of Smooth Particle Hydrodynamic formulations", CMAME 180,
eq. 43) multiply the kernel gradient by the inverse of the moment matrix

    M_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij            [-], (d, d)
    g_ij = M_i^-T grad_i W_ij                               [1/m^(d+1) m^d = 1/m]

so that ``sum_j V_j (f_j - f_i) (x) g_ij = A`` exactly for every linear field ``f = A x + b`` and
every particle with at least ``d`` independent neighbours.

With ``grad_i W_ij = (dW/dr)/r (x_i - x_j)`` the corrected gradient is a weighted least-squares
fit: ``sum_j V_j (f_j - f_i) (x) g_ij`` minimises
``sum_j w_ij |f_j - f_i - A (x_j - x_i)|^2`` over ``A`` with the weights
``w_ij = V_j c_ij``, ``c_ij = -(dW/dr)/r >= 0`` (symmetric in ``i, j``). The corotated solid uses
this to make its hourglass control a true potential (see ``solid.py``).

Shapes: ``x: (n, d) float64 [m]``, ``V: (n,) float64 [m^d]`` particle volumes, CSR neighbour
rows ``start: (n + 1,) int64``, ``index: (nnz,) int64`` (``j != i``); per-pair outputs
``(nnz, d)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from chipsim.solvers import shared_kernels as SK
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.linalg import inv_transpose

#: a moment matrix with |det M| below this is treated as singular (fewer than d independent
#: neighbours); its particle keeps the uncorrected gradient and is flagged
SINGULAR_DET = 1e-8


@njit(cache=True, inline="always")
def _linear_correction(i, M, Minv, x, c, start, index, g):
    """Corrected gradients of row ``i`` (Bonet & Lok 1999): ``Minv = M^-T`` (the identity when
    ``|det M| <= SINGULAR_DET``), ``g_p = Minv c_p (x_j - x_i)`` for the pairs ``p`` of row
    ``i``; ``Minv`` comes in as the identity. Returns True when ``M`` is regular."""
    d = M.shape[0]
    regular = abs(inv_transpose(M, Minv)) > SINGULAR_DET
    if not regular:
        Minv[:, :] = 0.0
        for a in range(d):
            Minv[a, a] = 1.0
    for p in range(start[i], start[i + 1]):
        j = index[p]
        for a in range(d):
            acc = 0.0
            for b in range(d):
                acc += Minv[a, b] * c[p] * (x[j, b] - x[i, b])
            g[p, a] = acc
    return regular


@njit(cache=True, parallel=True)
def _corrected(x, V, start, index, kind, H, g, c, L, ok):
    n, d = x.shape
    for i in prange(n):
        M = np.zeros((d, d))
        for p in range(start[i], start[i + 1]):
            j = index[p]
            r = np.sqrt(SK.dist2(x, i, j))
            cij = 0.0
            if r > 0.0:
                cij = -K.dw_over_r(kind, r, H, d)
            c[p] = cij
            # grad_i W_ij = (dW/dr)/r (x_i - x_j) = c_ij (x_j - x_i), so
            # M = sum_j V_j c_ij (x_j - x_i)(x_j - x_i)^T: symmetric positive semi-definite
            for a in range(d):
                xa = V[j] * cij * (x[j, a] - x[i, a])
                for b in range(d):
                    M[a, b] += xa * (x[j, b] - x[i, b])
        Linv = np.eye(d)
        ok[i] = _linear_correction(i, M, Linv, x, c, start, index, g)
        for a in range(d):
            for b in range(d):
                L[i, a, b] = Linv[a, b]


def corrected_gradients(x, V, start, index, kernel: str, H: float):
    """Bonet-Lok corrected kernel gradients of every pair.

    Returns ``(g, c, L, ok)``: ``g: (nnz, d)`` the corrected ``grad_i W_ij`` [1/m^(d+1)],
    ``c: (nnz,)`` the least-squares weights ``-(dW/dr)/r`` [1/m^(d+2)], ``L: (n, d, d)`` the
    correction matrices ``M_i^-T`` and ``ok: (n,) bool`` (False: singular moment matrix, the
    uncorrected gradient is kept for that particle).
    """
    x = np.ascontiguousarray(x, np.float64)
    n, d = x.shape
    nnz = int(index.shape[0])
    g = np.zeros((nnz, d))
    c = np.zeros(nnz)
    L = np.zeros((n, d, d))
    ok = np.zeros(n, np.bool_)
    _corrected(x, np.ascontiguousarray(V, np.float64), start, index, K.code(kernel), float(H),
               g, c, L, ok)
    return g, c, L, ok


@njit(cache=True, parallel=True)
def _gradient(f, V, start, index, g, out):
    n, m = f.shape
    d = g.shape[1]
    for i in prange(n):
        for a in range(m):
            for b in range(d):
                out[i, a, b] = 0.0
        for p in range(start[i], start[i + 1]):
            j = index[p]
            for a in range(m):
                df = f[j, a] - f[i, a]
                for b in range(d):
                    out[i, a, b] += V[j] * df * g[p, b]


def field_gradient(f, V, start, index, g) -> np.ndarray:
    """``(grad f)_i = sum_j V_j (f_j - f_i) (x) g_ij`` for ``f: (n, m)``; returns ``(n, m, d)``.

    With corrected ``g`` this is exact for linear ``f``; with the plain gradient it is the
    standard SPH estimate.
    """
    f = np.ascontiguousarray(f, np.float64)
    if f.ndim == 1:
        f = f[:, None]
    out = np.zeros((f.shape[0], f.shape[1], g.shape[1]))
    _gradient(f, np.ascontiguousarray(V, np.float64), start, index,
              np.ascontiguousarray(g), out)
    return out


@njit(cache=True, parallel=True)
def _plain(x, start, index, kind, H, g):
    n, d = x.shape
    for i in prange(n):
        for p in range(start[i], start[i + 1]):
            j = index[p]
            r = np.sqrt(SK.dist2(x, i, j))
            f = K.dw_over_r(kind, r, H, d) if r > 0.0 else 0.0
            for k in range(d):
                g[p, k] = f * (x[i, k] - x[j, k])


def plain_gradients(x, start, index, kernel: str, H: float) -> np.ndarray:
    """Uncorrected ``grad_i W_ij = (dW/dr)/r (x_i - x_j)`` of every pair, ``(nnz, d)``."""
    x = np.ascontiguousarray(x, np.float64)
    g = np.zeros((index.shape[0], x.shape[1]))
    _plain(x, start, index, K.code(kernel), float(H), g)
    return g


# ----------------------------------------------------------------------------------------------
# second-order (quadratic) consistency
# ----------------------------------------------------------------------------------------------

#: quadratic fits whose scaled moment matrix has a condition number above this fall back to
#: the linear (Bonet-Lok) correction
MAX_CONDITION = 1e8


@njit(cache=True, inline="always")
def _monomials(X, H, out):
    """Scaled basis ``[X / H, q(X) / H^2]``; q: 2D (x^2, xy, y^2), 3D (x^2, xy, xz, y^2, yz,
    z^2)."""
    d = X.shape[0]
    for a in range(d):
        out[a] = X[a] / H
    k = d
    for a in range(d):
        for b in range(a, d):
            out[k] = X[a] * X[b] / (H * H)
            k += 1


@njit(cache=True, parallel=True)
def _quadratic(x, V, start, index, kind, H, g, hq, c, order_used):
    n, d = x.shape
    nq = d * (d + 1) // 2
    m = d + nq
    for i in prange(n):
        G = np.zeros((m, m))
        phi = np.zeros(m)
        X = np.zeros(d)
        M = np.zeros((d, d))
        for p in range(start[i], start[i + 1]):
            j = index[p]
            r2 = 0.0
            for a in range(d):
                X[a] = x[j, a] - x[i, a]
                r2 += X[a] * X[a]
            r = np.sqrt(r2)
            cij = -K.dw_over_r(kind, r, H, d) if r > 0.0 else 0.0
            c[p] = cij
            w = V[j] * cij
            _monomials(X, H, phi)
            for a in range(m):
                for b in range(m):
                    G[a, b] += w * phi[a] * phi[b]
            for a in range(d):
                for b in range(d):
                    M[a, b] += w * X[a] * X[b]
        order_used[i] = 0
        if start[i + 1] - start[i] >= m:
            ev = np.linalg.eigvalsh(G)
            if ev[0] > 0.0 and ev[m - 1] < MAX_CONDITION * ev[0]:
                order_used[i] = 2
        if order_used[i] == 2:
            Gi = np.linalg.inv(G)
            for p in range(start[i], start[i + 1]):
                j = index[p]
                for a in range(d):
                    X[a] = x[j, a] - x[i, a]
                _monomials(X, H, phi)
                for a in range(m):
                    acc = 0.0
                    for b in range(m):
                        acc += Gi[a, b] * phi[b]
                    if a < d:
                        g[p, a] = c[p] * acc / H
                    else:
                        hq[p, a - d] = c[p] * acc / (H * H)
            continue
        # linear (Bonet-Lok) fallback
        Minv = np.eye(d)
        if _linear_correction(i, M, Minv, x, c, start, index, g):
            order_used[i] = 1
        for p in range(start[i], start[i + 1]):
            for a in range(nq):
                hq[p, a] = 0.0


def quadratic_gradients(x, V, start, index, kernel: str, H: float):
    """Second-order consistent gradient operators of every pair.

    A weighted least-squares fit (weights ``w_ij = V_j c_ij``, ``c_ij = -(dW/dr)/r``) of
    ``f_j - f_i = A X_ij + C q(X_ij)`` with ``X_ij = x_j - x_i`` and the quadratic monomials ``q``
    gives ``A = sum_j V_j (f_j - f_i) (x) g_ij`` and ``C = sum_j V_j (f_j - f_i) (x) h_ij``: the
    gradient is exact for every quadratic field, also at free surfaces, where the linear
    (Bonet-Lok) correction is only first-order accurate. Where the quadratic moment matrix is
    ill-conditioned (fewer than ``d + d(d+1)/2`` neighbours, or condition above
    ``MAX_CONDITION``) the linear correction is used (``h = 0``).

    Returns ``(g, h, c, order)``: ``g: (nnz, d)``, ``h: (nnz, d(d+1)/2)``, ``c: (nnz,)`` and
    ``order: (n,) int8``: 2 quadratic, 1 linear, 0 singular (uncorrected gradient kept).
    """
    x = np.ascontiguousarray(x, np.float64)
    n, d = x.shape
    nnz = int(index.shape[0])
    g = np.zeros((nnz, d))
    h = np.zeros((nnz, d * (d + 1) // 2))
    c = np.zeros(nnz)
    order = np.zeros(n, np.int8)
    _quadratic(x, np.ascontiguousarray(V, np.float64), start, index, K.code(kernel), float(H),
               g, h, c, order)
    return g, h, c, order
