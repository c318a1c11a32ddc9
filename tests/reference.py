"""Slow, obvious reference implementations that the fast kernels are tested against.

Keep each one short enough to check by eye. Others may append their own below.
"""

from __future__ import annotations

import numpy as np


def squared_distances(x: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``d2[a, j] = |x[rows[a]] - x[j]|^2`` for ``x: (n, d)`` [m], as ``(len(rows), n)`` [m^2].

    Written out as ``dx*dx + dy*dy (+ dz*dz)`` with ``d = x_i - x_j``, in that order, so the
    floating-point result is bit-identical to the compiled neighbour search (exactly-at-radius
    pairs then agree).
    """
    d2 = np.zeros((len(rows), x.shape[0]))
    for a in range(x.shape[1]):
        diff = x[rows, a][:, None] - x[None, :, a]
        d2 = d2 + diff * diff if a else diff * diff
    return d2


def brute_force_pairs(x, radius, block: int = 512):
    """All pairs ``i < j`` with ``|x_i - x_j|^2 <= radius^2``: ``(i, j)`` int64, sorted by (i, j).

    ``x: (n, d) float64`` [m]; O(n^2) time, O(block * n) memory.
    """
    x = np.asarray(x, dtype=np.float64)
    n = x.shape[0]
    r2 = radius * radius
    out_i, out_j = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)]
    for b0 in range(0, n, block):
        rows = np.arange(b0, min(n, b0 + block))
        d2 = squared_distances(x, rows)
        ii, jj = np.nonzero(d2 <= r2)
        ii = rows[ii]
        keep = jj > ii
        out_i.append(ii[keep].astype(np.int64))
        out_j.append(jj[keep].astype(np.int64))
    i = np.concatenate(out_i)
    j = np.concatenate(out_j)
    order = np.lexsort((j, i))
    return i[order], j[order]


def brute_force_lists(x, radius, half: bool = False):
    """CSR neighbour lists ``(start, index)``: row ``i`` holds every ``j != i`` (``j > i`` when
    ``half``) with ``|x_i - x_j|^2 <= radius^2``, ascending."""
    x = np.asarray(x, dtype=np.float64)
    n = x.shape[0]
    i, j = brute_force_pairs(x, radius)
    if not half:
        i, j = np.concatenate([i, j]), np.concatenate([j, i])
    order = np.lexsort((j, i))
    i, j = i[order], j[order]
    start = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(i, minlength=n), out=start[1:])
    return start, j.astype(np.int64)
