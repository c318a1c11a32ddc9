"""Verlet neighbour lists with a skin: rebuilt only when some particle moved far enough.

A list built with the search radius ``radius + skin`` stays a superset of the true neighbours
within ``radius`` as long as no particle moved more than ``skin / 2`` since the build (two
particles then approach by at most ``skin``). :meth:`VerletList.update` checks the largest
displacement in one parallel pass and rebuilds (uniform grid, :mod:`chipsim.neighbors.grid`) only
when it exceeds ``skin / 2`` or the number of particles changed (Verlet 1967; Allen & Tildesley,
"Computer Simulation of Liquids", section 5.3).

Shapes and units: ``x: (n, d) float64 [m]``, ``d`` in {2, 3}; CSR arrays ``int64``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from chipsim.neighbors.grid import (
    _NCHUNK,
    _as_positions,
    _check_length,
    _lists,
    _raise_non_finite,
)

__all__ = ["VerletList"]


@njit(cache=True, parallel=True, nogil=True)
def _max_displacement2(x, x_ref):
    """``(bad, m)``: first particle with a non-finite position (or -1) and
    ``m = max_i |x_i - x_ref_i|^2`` [m^2] over ``x, x_ref: (n, d) float64 [m]``, n >= 1."""
    n, d = x.shape
    nchunk = min(_NCHUNK, n)
    pm = np.zeros(nchunk)
    pbad = np.full(nchunk, -1, np.int64)
    for c in prange(nchunk):
        a = c * n // nchunk
        b = (c + 1) * n // nchunk
        m = 0.0
        for i in range(a, b):
            s = 0.0
            for k in range(d):
                v = x[i, k]
                if not math.isfinite(v):
                    if pbad[c] < 0:
                        pbad[c] = i
                    v = x_ref[i, k]
                dv = v - x_ref[i, k]
                s += dv * dv
            if s > m:
                m = s
        pm[c] = m
    bad = -1
    m = 0.0
    for c in range(nchunk):
        if pbad[c] >= 0 and bad < 0:
            bad = pbad[c]
        m = max(m, pm[c])
    return bad, m


@njit(cache=True, parallel=True, nogil=True)
def _half_from_full(start, index):
    """Half list (``j > i``) from a full CSR list with ascending rows: ``(half_start, half_index)``.

    Row ``i`` of the half list is the tail of row ``i`` of the full list after the entries
    ``<= i``; ``start: (n + 1,)``, ``index: (nnz,)`` int64.
    """
    n = start.shape[0] - 1
    first = np.empty(n, np.int64)
    for i in prange(n):
        p = start[i]
        e = start[i + 1]
        while p < e and index[p] <= i:
            p += 1
        first[i] = p
    half_start = np.empty(n + 1, np.int64)
    half_start[0] = 0
    for i in range(n):
        half_start[i + 1] = half_start[i] + start[i + 1] - first[i]
    half_index = np.empty(half_start[n], np.int64)
    for i in prange(n):
        b = half_start[i]
        f = first[i]
        for p in range(start[i + 1] - f):
            half_index[b + p] = index[f + p]
    return half_start, half_index


class VerletList:
    """Neighbour lists within ``radius + skin`` [m], rebuilt only when needed.

    After :meth:`update`: ``start: (n + 1,) int64`` and ``index: (nnz,) int64`` are the full list
    (row ``i`` = ``index[start[i]:start[i + 1]]``: every ``j != i`` with
    ``|x_i - x_j| <= radius + skin`` at the last build, ascending), ``half_start`` and
    ``half_index`` the same rows restricted to ``j > i`` (each pair once). ``n_builds`` counts the
    rebuilds. The lists refer to the particle order of the last build: if the particles are
    permuted (cell sorting), call :meth:`invalidate` so the next update rebuilds.
    """

    def __init__(self, radius: float, skin: float):
        self.radius = _check_length(radius, "radius")
        self.skin = _check_length(skin, "skin", allow_zero=True)
        self.n_builds = 0
        self.x_ref = None
        self.start = np.zeros(1, np.int64)
        self.index = np.zeros(0, np.int64)
        self.half_start = np.zeros(1, np.int64)
        self.half_index = np.zeros(0, np.int64)

    @property
    def cutoff(self) -> float:
        """The list radius ``radius + skin`` [m]."""
        return self.radius + self.skin

    def invalidate(self) -> None:
        """Force a rebuild at the next :meth:`update` (particles reordered, added or removed)."""
        self.x_ref = None

    def needs_rebuild(self, x) -> bool:
        """True when ``x`` differs in size from the last build or some particle moved more than
        ``skin / 2``; raises :class:`chipsim.errors.SimulationError` for a non-finite position."""
        x = _as_positions(x)
        if self.x_ref is None or self.x_ref.shape != x.shape:
            return True
        if x.shape[0] == 0:
            return False
        bad, m2 = _max_displacement2(x, self.x_ref)
        if bad >= 0:
            _raise_non_finite(x, int(bad))
        if m2 == 0.0:
            return False            # nothing moved: the lists are exact, whatever the skin
        # a few ulp of slack, so rounding in |x - x_ref| never lets a true neighbour slip out
        limit = 0.5 * self.skin - 8.0 * np.finfo(np.float64).eps * self.cutoff
        return limit <= 0.0 or m2 > limit * limit

    def update(self, x) -> bool:
        """Rebuild the lists for positions ``x: (n, d) float64 [m]`` if needed; True if rebuilt."""
        x = _as_positions(x)
        if not self.needs_rebuild(x):
            return False
        self.build(x)
        return True

    def build(self, x) -> None:
        """Rebuild the lists for ``x: (n, d) float64 [m]`` now."""
        x = _as_positions(x)
        self.start, self.index, _ = _lists(x, self.cutoff, False, False)
        self.half_start, self.half_index = _half_from_full(self.start, self.index)
        self.x_ref = x.copy()
        self.n_builds += 1

    @property
    def n(self) -> int:
        """Number of particles of the last build."""
        return self.start.shape[0] - 1

    def __repr__(self) -> str:
        return (f"VerletList(radius={self.radius!r}, skin={self.skin!r}, n={self.n}, "
                f"pairs={self.half_index.shape[0]}, n_builds={self.n_builds})")
