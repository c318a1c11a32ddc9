"""MCA pair states and the pair list they live in (seed 3.4.1, eqs. 3.48-3.51; seed 6.6).

Two automata ``i``, ``j`` at distance ``r_ij`` are *unlinked*, *linked* or *contacted*:

    unlinked -> linked      when r_ij <= r_min        (minLinkedRadius, eq. 3.48)
    linked   -> unlinked    when r_ij >  r_max        (maxLinkedRadius, eq. 3.50); the
                                                      deformation angle is reset to 0
    contacted               while r_ij <= r0          (contactedRadius, eq. 3.49; r0 <= r_min,
                                                      so contact implies a link)

otherwise the state is kept (hysteresis between ``r_min`` and ``r_max``). The overlap is
``h_ij = r_ij - r0`` (eq. 3.51).

Pair list
---------
The candidate pairs are a Verlet list (Verlet 1967) of every pair within
``cutoff = max r_max + skin``, each pair once (``i < j`` at build time), without pairs of two
fixed particles (they never move relative to each other). It is stored as the CSR
``state.pairs["mca"]`` (``PairTable``) with the per-pair fields

    linked  (nnz,)   int8     1 for a link (eq. 3.48-3.50)
    contact (nnz,)   int8     1 while r_ij < r0 at the last force evaluation (collisions)
    gamma   (nnz, 3) float64  accumulated deformation angle vector (eq. 3.61) [rad], in the
                              tangent plane of the pair, global axes (z = 0 in 2D)

so the pair state survives neighbour rebuilds (copied pair by pair, :func:`transfer`) and state
files. The positions at the last build are ``state.extra["mca_xref"]``: the list is rebuilt
only when a particle moved more than ``skin / 2`` since then, and a resumed run rebuilds exactly
when the unbroken one would.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from chipsim.neighbors.grid import neighbor_lists
from chipsim.state import PairTable

#: name of the pair table in ``state.pairs`` and of the reference positions in ``state.extra``
TABLE = "mca"
XREF = "mca_xref"


@njit(cache=True, nogil=True, inline="always")
def link_rule(linked, r, r_min, r_max):
    """New link state (0/1) of a pair at distance ``r`` [m] (eqs. 3.48 and 3.50)."""
    if linked:
        return 0 if r > r_max else 1
    return 1 if r <= r_min else 0


@njit(cache=True, nogil=True)
def _filter_fixed(start, index, fixed):
    """CSR without the pairs whose two particles are both fixed: ``(start, index)``."""
    n = start.shape[0] - 1
    out_start = np.zeros(n + 1, np.int64)
    for i in range(n):
        c = 0
        if fixed[i]:
            for p in range(start[i], start[i + 1]):
                if not fixed[index[p]]:
                    c += 1
        else:
            c = start[i + 1] - start[i]
        out_start[i + 1] = out_start[i] + c
    out = np.empty(out_start[n], np.int64)
    for i in range(n):
        w = out_start[i]
        for p in range(start[i], start[i + 1]):
            if not (fixed[i] and fixed[index[p]]):
                out[w] = index[p]
                w += 1
    return out_start, out


@njit(cache=True, nogil=True, parallel=True)
def _match(old_start, old_j, start, j):
    """For every pair of ``(start, j)`` the index of the same pair in ``(old_start, old_j)``, or
    -1 (rows of both sorted by ``j``). Parallel over rows, each writing its own pairs."""
    n = start.shape[0] - 1
    n_old = old_start.shape[0] - 1
    src = np.empty(j.shape[0], np.int64)
    for i in prange(n):
        q = old_start[i] if i < n_old else 0
        qe = old_start[i + 1] if i < n_old else 0
        for p in range(start[i], start[i + 1]):
            jj = j[p]
            while q < qe and old_j[q] < jj:
                q += 1
            src[p] = q if (q < qe and old_j[q] == jj) else -1
    return src


@njit(cache=True, nogil=True)
def _transpose(start, j, n):
    """For every particle the pairs where it is the partner ``j``: ``(tstart, tpair)`` CSR,
    pair indices ascending; and ``prow``, the row (first particle) of every pair."""
    nnz = j.shape[0]
    tstart = np.zeros(n + 1, np.int64)
    for p in range(nnz):
        tstart[j[p] + 1] += 1
    for i in range(n):
        tstart[i + 1] += tstart[i]
    fill = tstart[:-1].copy()
    tpair = np.empty(nnz, np.int64)
    prow = np.empty(nnz, np.int64)
    for i in range(n):
        for p in range(start[i], start[i + 1]):
            prow[p] = i
            tpair[fill[j[p]]] = p
            fill[j[p]] += 1
    return tstart, tpair, prow


@njit(cache=True, nogil=True)
def _sorted_rows(start, j):
    """True when every row of the CSR is strictly ascending (as :func:`transfer` needs)."""
    n = start.shape[0] - 1
    for i in range(n):
        for p in range(start[i] + 1, start[i + 1]):
            if j[p] <= j[p - 1]:
                return False
    return True


#: per-pair fields of the table: name -> (trailing shape, dtype)
FIELDS = {"linked": ((), np.int8), "contact": ((), np.int8), "gamma": ((3,), np.float64)}


def _zeros(nnz: int) -> dict:
    return {k: np.zeros((nnz,) + shape, dtype) for k, (shape, dtype) in FIELDS.items()}


def empty_table(n: int) -> PairTable:
    t = PairTable.empty(n)
    t.fields = _zeros(0)
    return t


def build_pairs(x: np.ndarray, fixed: np.ndarray, cutoff: float) -> tuple[np.ndarray, np.ndarray]:
    """Half CSR ``(start, j)`` of the pairs within ``cutoff`` [m], rows ascending, without pairs
    of two fixed particles."""
    start, index = neighbor_lists(x, cutoff, half=True)
    if fixed.any():
        start, index = _filter_fixed(start, index, fixed)
    return start, index


def transfer(old: PairTable | None, start: np.ndarray, j: np.ndarray) -> PairTable:
    """A new pair table on ``(start, j)`` carrying over the state of the pairs of ``old``; new
    pairs start unlinked, out of contact, with zero angle."""
    fields = _zeros(j.shape[0])
    if old is not None and old.nnz and j.shape[0]:
        o_start, o_j = old.start, old.j
        o_fields = old.fields
        if not _sorted_rows(o_start, o_j):        # e.g. after State.permute: sort each row
            rows = np.repeat(np.arange(o_start.shape[0] - 1), np.diff(o_start))
            order = np.lexsort((o_j, rows))
            o_j = o_j[order]
            o_fields = {k: v[order] for k, v in o_fields.items()}
        src = _match(o_start, np.ascontiguousarray(o_j), start, j)
        have = src >= 0
        for k in FIELDS:
            if k in o_fields:
                fields[k][have] = o_fields[k][src[have]]
    return PairTable(start, j, fields)


def normalise(table: PairTable) -> PairTable:
    """A table with every pair stored as (min, max) in ascending rows, fields following
    (after ``State.permute`` a pair may sit in the row of its larger index). Pair order of a
    table that is already normal is kept."""
    n = table.start.shape[0] - 1
    rows = table.rows()
    if table.nnz == 0 or (np.all(rows < table.j) and _sorted_rows(table.start, table.j)):
        return table
    lo = np.minimum(rows, table.j)
    hi = np.maximum(rows, table.j)
    order = np.lexsort((hi, lo))
    start = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(lo, minlength=n), out=start[1:])
    return PairTable(start, np.ascontiguousarray(hi[order]),
                     {k: np.ascontiguousarray(v[order]) for k, v in table.fields.items()})


def transpose(table: PairTable, n: int):
    """``(tstart, tpair, prow)`` of :func:`_transpose` for ``table``."""
    return _transpose(table.start, table.j, n)
