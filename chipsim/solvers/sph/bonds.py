"""Reference neighbours ("bonds") of elastic SPH particles, kept in ``state.pairs["sph_bonds"]``.

A total-Lagrangian SPH solid measures its deformation against the reference configuration
``x0`` (seed 3.3.4: "Referenznachbarn", eq. 3.29; Becker, Ihmsen & Teschner 2009). Two solid
particles are bonded when, in the reference configuration, they are closer than the support
radius ``H``, are made of the same material, and belong to the same body or one of them is
fixed (a clamp holds the body it touches). Bonds are built once at the start and saved with the
state, so a resumed run continues with exactly the same (possibly broken) bonds.

Per-pair fields (row ``i``, partner ``j``):

- ``g: (nnz, d)``  gradient operator: ``grad f_i = sum_j V_j (f_j - f_i) (x) g_ij`` [1/m^(d+1)],
  second-order consistent (``correction.quadratic_gradients``), Bonet-Lok corrected, or the
  plain kernel gradient of the seed model (seed eq. 3.34);
- ``h: (nnz, d(d+1)/2)`` the matching operator of the quadratic coefficients (zero unless
  quadratic);
- ``gt: (nnz, d)`` the partner's gradient ``g_ji`` (needed to gather forces without atomics);
- ``c: (nnz,)``    least-squares weight ``-(dW/dr)/r`` at the reference distance [1/m^(d+2)];
- ``w: (nnz,)``    kernel value ``W(|X_i - X_j|)`` [1/m^d];
- ``alive: (nnz,)`` 1.0 while the bond holds, 0.0 once broken (seed model, creepGamma).
"""

from __future__ import annotations

import numpy as np

from chipsim.neighbors import neighbor_lists
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.correction import (corrected_gradients, plain_gradients,
                                             quadratic_gradients)
from chipsim.state import PairTable

PAIR_NAME = "sph_bonds"


def build_bonds(state, solid: np.ndarray, V: np.ndarray, H: float, grad_kernel: str,
                value_kernel: str, order: str = "quadratic"):
    """Bonds between the particles flagged in ``solid`` (see the module docstring).

    ``order``: ``"quadratic"`` (second-order consistent gradients, ``correction.py``),
    ``"linear"`` (Bonet-Lok) or ``"plain"`` (the seed's uncorrected kernel gradient).
    Returns ``(table, ok)``: the ``PairTable`` over all ``state.n`` particles (rows of other
    particles are empty) and ``ok: (n,) int8``, the consistency order reached per particle
    (0: singular neighbourhood, the particle keeps no elastic interaction unless ``plain``).
    """
    n, d = state.n, state.dim
    nq = d * (d + 1) // 2
    idx = np.flatnonzero(solid)
    if idx.size < 2:
        empty = PairTable.empty(n)
        for name, shape in (("g", (0, d)), ("gt", (0, d)), ("h", (0, nq)), ("c", (0,)),
                            ("w", (0,)), ("alive", (0,))):
            empty.fields[name] = np.zeros(shape)
        return empty, np.zeros(n, np.int8)
    xs = np.ascontiguousarray(state.x0[idx])
    start_s, index_s = neighbor_lists(xs, H)
    rows = idx[np.repeat(np.arange(idx.size), np.diff(start_s))]
    cols = idx[index_s]
    r = np.linalg.norm(state.x0[rows] - state.x0[cols], axis=1)
    keep = ((r < H) & (r > 0.0) & (state.material[rows] == state.material[cols])
            & ((state.body[rows] == state.body[cols]) | state.fixed[rows] | state.fixed[cols]))
    rows, cols, r = rows[keep], cols[keep], r[keep]
    start = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(rows, minlength=n), out=start[1:])
    index = np.ascontiguousarray(cols, np.int64)
    counts = np.diff(start)
    if order == "quadratic":
        g, h, c, ok = quadratic_gradients(state.x0, V, start, index, grad_kernel, H)
    elif order == "linear":
        g, c, _L, okb = corrected_gradients(state.x0, V, start, index, grad_kernel, H)
        h = np.zeros((index.shape[0], nq))
        ok = okb.astype(np.int8)
    else:
        g = plain_gradients(state.x0, start, index, grad_kernel, H)
        h = np.zeros((index.shape[0], nq))
        c = -K.dw_array(grad_kernel, r, H, d) / r
        ok = (counts > 0).astype(np.int8)
    ok = np.where(counts > 0, ok, 0).astype(np.int8)
    # the reverse pair of every pair: keys sorted by (i, j) because CSR rows ascend
    key = rows.astype(np.int64) * n + cols
    rkey = cols.astype(np.int64) * n + rows
    rev = np.searchsorted(key, rkey)
    if not np.array_equal(key[np.minimum(rev, key.size - 1)], rkey):
        raise AssertionError("bond table is not symmetric")
    gt = np.ascontiguousarray(g[rev])
    wv = K.w_array(value_kernel, r, H, d)
    table = PairTable(start, index, {"g": g, "gt": gt, "h": h, "c": c, "w": wv,
                                     "alive": np.ones(index.shape[0])})
    return table, ok
