"""Uniform-grid neighbour search with cell-sorted particle arrays and CSR neighbour lists.

Algorithm (cell sorting, Green 2008 "Particle simulation using CUDA"; Ihmsen et al. 2014
"SPH fluids in computer graphics", section on compact uniform grids):

1. ``_bounds``: one parallel pass finds the bounding box and the first non-finite position.
2. ``_plan_grid`` (Python, O(d)): a uniform grid over the box, cell size ``h`` about half the search
   radius, cells numbered row-major (x fastest). The number of cells is capped (``_max_cells``: a
   few times ``n``, and bounded in memory). When the box is too large for the cap (a far outlier),
   the grid covers a robust core box (quantiles plus a margin) and the particles outside it go to
   one overflow cell that is searched by brute force; when even that does not fit (a genuinely
   sparse cloud) the cell size grows. Results are exact in every case.
3. ``_cell_sort``: a counting sort (histogram, prefix sum, stable scatter) gives the permutation
   ``order`` (sorted slot -> particle), the CSR cell table ``cell_start`` and a cell-sorted copy of
   the positions, so a row of neighbouring cells is one contiguous slice of memory.
4. ``_pairs_csr``: ``prange`` over particles in sorted order; each thread writes only the output
   row of its own particle. A count pass, a prefix sum over the original particle order, and a fill
   pass that writes each row and sorts it (rows are short), so the lists come out sorted by
   ``(i, j)`` by construction, without a global sort. For every particle, only grid rows (y, z)
   whose distance to the particle is within the search radius are visited, and within a row only
   the x-range of cells that the sphere reaches.

Compiled code never raises: non-finite positions come back as an index and the Python caller
raises :class:`chipsim.errors.SimulationError` naming the particle.

Distances are compared as ``dx*dx + dy*dy (+ dz*dz) <= r*r`` in float64 (no fused multiply-add),
so a pair at exactly the radius is included, the same way a brute-force reference computes it.

Shapes and units: positions ``x: (n, d) float64 [m]`` with ``d`` in {2, 3}; radii [m]; index
arrays ``int64``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from chipsim.errors import SimulationError

__all__ = ["find_pairs", "cell_order", "neighbor_lists"]

#: cell size as a fraction of the search radius (smaller cells fit the sphere more tightly)
CELLS_PER_RADIUS = 2
#: number of chunks the parallel reductions split the particles into
_NCHUNK = 64
#: upper bound on the number of grid cells, whatever n (int64 cell table of 256 MiB)
_MAX_CELLS_ABS = 1 << 25


# ---------------------------------------------------------------------------------------------
# compiled kernels
# ---------------------------------------------------------------------------------------------

@njit(cache=True, parallel=True)
def _bounds(x):
    """Bounding box and first non-finite particle of ``x: (n, d) float64 [m]``, n >= 1.

    Returns ``(bad, lo, hi)``: ``bad`` the smallest index with a non-finite coordinate or -1;
    ``lo, hi: (d,)`` the box of the finite coordinates. Parallel over ``_NCHUNK`` chunks, each
    chunk writing only its own row of the partial results.
    """
    n, d = x.shape
    nchunk = min(_NCHUNK, n)
    plo = np.empty((nchunk, d))
    phi = np.empty((nchunk, d))
    pbad = np.full(nchunk, -1, np.int64)
    for c in prange(nchunk):
        a = c * n // nchunk
        b = (c + 1) * n // nchunk
        for k in range(d):
            plo[c, k] = np.inf
            phi[c, k] = -np.inf
        for i in range(a, b):
            for k in range(d):
                v = x[i, k]
                if math.isfinite(v):
                    if v < plo[c, k]:
                        plo[c, k] = v
                    if v > phi[c, k]:
                        phi[c, k] = v
                elif pbad[c] < 0:
                    pbad[c] = i
    lo = np.full(d, np.inf)
    hi = np.full(d, -np.inf)
    bad = -1
    for c in range(nchunk):
        if pbad[c] >= 0 and bad < 0:
            bad = pbad[c]
        for k in range(d):
            lo[k] = min(lo[k], plo[c, k])
            hi[k] = max(hi[k], phi[c, k])
    return bad, lo, hi


@njit(cache=True, parallel=True)
def _cell_sort(x, lo, h, nc):
    """Counting sort of the particles into a row-major uniform grid.

    ``x: (n, d) float64 [m]``, ``lo: (3,)`` grid origin [m], ``h`` cell size [m], ``nc: (3,)
    int64`` cells per axis (``nc[2] == 1`` in 2D). A particle whose cell index falls outside the
    grid goes to the overflow cell ``ncells = prod(nc)``.

    Returns ``order: (n,) int64`` (sorted slot -> particle, stable: ascending within a cell),
    ``cell_start: (ncells + 2,) int64`` (the particles of cell ``c`` are
    ``order[cell_start[c]:cell_start[c + 1]]``; the overflow cell is ``c = ncells``) and
    ``xs: (n, d)`` the positions in sorted order.
    """
    n, d = x.shape
    ncells = nc[0] * nc[1] * nc[2]
    cell = np.empty(n, np.int64)
    for i in prange(n):
        c = 0
        mul = 1
        inside = True
        for k in range(d):
            f = np.floor((x[i, k] - lo[k]) / h)
            if f >= 0.0 and f < nc[k]:
                c += int(f) * mul
            else:
                inside = False
            mul *= nc[k]
        cell[i] = c if inside else ncells
    cell_start = np.zeros(ncells + 2, np.int64)
    for i in range(n):
        cell_start[cell[i] + 1] += 1
    for c in range(ncells + 1):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    xs = np.empty((n, d))
    for s in prange(n):
        for k in range(d):
            xs[s, k] = x[order[s], k]
    return order, cell_start, xs


@njit(cache=True)
def _cell_range(p, lo, w, h, m):
    """Cells ``[a, b]`` of an axis with ``m`` cells that the interval ``[p - w, p + w]`` touches.

    Returns ``(a, b, exits)``; ``a > b`` when the interval misses the grid; ``exits`` is True when
    the interval reaches outside the grid (so the overflow cell must be searched too).
    """
    fa = np.floor((p - lo - w) / h)
    fb = np.floor((p - lo + w) / h)
    exits = fa < 0.0 or fb > m - 1
    if fa < 0.0:
        fa = 0.0
    if fb > m - 1:
        fb = m - 1.0
    if fa > fb:
        return 1, 0, exits
    return int(fa), int(fb), exits


@njit(cache=True)
def _axis_gap(p, c, lo, h):
    """Distance [m] from coordinate ``p`` to cell ``c`` of an axis (0 inside the cell)."""
    a = lo + c * h
    if p < a:
        return a - p
    b = a + h
    if p > b:
        return p - b
    return 0.0


@njit(cache=True)
def _scan(k, xs, order, cell_start, lo, h, nc, reach, r2, half, out, base):
    """Neighbours of the particle in sorted slot ``k``; returns their number.

    Candidates come from the grid rows within ``reach`` [m] (the radius plus a rounding pad) and
    from the overflow cell when the search sphere leaves the grid. A candidate ``j`` is kept when
    ``j > i`` (``half``) or ``j != i`` (full list) and ``|x_i - x_j|^2 <= r2``. When ``out`` has
    room (the fill pass) the original indices are written to ``out[base:base + count]``.
    """
    n, d = xs.shape
    i = order[k]
    px = xs[k, 0]
    py = xs[k, 1]
    pz = xs[k, 2] if d == 3 else 0.0
    nx = nc[0]
    ny = nc[1]
    nz = nc[2]
    fill = out.shape[0] > 0
    ncells = nx * ny * nz
    over0 = cell_start[ncells]
    _, _, ex = _cell_range(px, lo[0], reach, h, nx)
    ya, yb, ey = _cell_range(py, lo[1], reach, h, ny)
    if d == 3:
        za, zb, ez = _cell_range(pz, lo[2], reach, h, nz)
    else:
        za, zb, ez = 0, 0, False
    reach2 = reach * reach
    cnt = 0
    for cz in range(za, zb + 1):
        gz = _axis_gap(pz, cz, lo[2], h) if d == 3 else 0.0
        for cy in range(ya, yb + 1):
            gy = _axis_gap(py, cy, lo[1], h)
            q = reach2 - gy * gy - gz * gz
            if q < 0.0:
                continue
            xa, xb, _ = _cell_range(px, lo[0], math.sqrt(q), h, nx)
            if xa > xb:
                continue
            row = nx * (cy + ny * cz)
            s1 = cell_start[row + xb + 1]
            for s in range(cell_start[row + xa], s1):
                j = order[s]
                if half:
                    if j <= i:
                        continue
                elif s == k:
                    continue
                dx = px - xs[s, 0]
                dy = py - xs[s, 1]
                if d == 3:
                    dz = pz - xs[s, 2]
                    d2 = dx * dx + dy * dy + dz * dz
                else:
                    d2 = dx * dx + dy * dy
                if d2 <= r2:
                    if fill:
                        out[base + cnt] = j
                    cnt += 1
    if k >= over0 or ex or ey or ez:
        for s in range(over0, n):
            j = order[s]
            if half:
                if j <= i:
                    continue
            elif s == k:
                continue
            dx = px - xs[s, 0]
            dy = py - xs[s, 1]
            if d == 3:
                dz = pz - xs[s, 2]
                d2 = dx * dx + dy * dy + dz * dz
            else:
                d2 = dx * dx + dy * dy
            if d2 <= r2:
                if fill:
                    out[base + cnt] = j
                cnt += 1
    return cnt


@njit(cache=True)
def _sort_short(a, lo, hi):
    """Insertion sort of ``a[lo:hi]`` in place (neighbour rows are short)."""
    for p in range(lo + 1, hi):
        v = a[p]
        q = p - 1
        while q >= lo and a[q] > v:
            a[q + 1] = a[q]
            q -= 1
        a[q + 1] = v


@njit(cache=True, parallel=True)
def _pairs_csr(xs, order, cell_start, lo, h, nc, reach, r2, half, want_rows):
    """CSR neighbour lists in the original particle order.

    ``xs: (n, d)`` cell-sorted positions [m] with ``order``, ``cell_start`` from ``_cell_sort``;
    ``r2`` the squared radius [m^2]; ``half``: only ``j > i`` (else every ``j != i``).

    Returns ``start: (n + 1,) int64``, ``index: (nnz,) int64`` (row ``i`` is
    ``index[start[i]:start[i + 1]]``, ascending) and, if ``want_rows``, ``rows: (nnz,) int64``
    with the row of every entry (else an empty array). Count pass, prefix sum, fill pass; each
    ``prange`` iteration writes only its own particle's row.
    """
    n = xs.shape[0]
    none = np.empty(0, np.int64)
    count = np.empty(n, np.int64)
    for k in prange(n):
        count[order[k]] = _scan(k, xs, order, cell_start, lo, h, nc, reach, r2, half, none, 0)
    start = np.empty(n + 1, np.int64)
    start[0] = 0
    for i in range(n):
        start[i + 1] = start[i] + count[i]
    nnz = start[n]
    index = np.empty(nnz, np.int64)
    rows = np.empty(nnz if want_rows else 0, np.int64)
    for k in prange(n):
        i = order[k]
        b = start[i]
        e = b + _scan(k, xs, order, cell_start, lo, h, nc, reach, r2, half, index, b)
        _sort_short(index, b, e)
        if want_rows:
            for p in range(b, e):
                rows[p] = i
    return start, index, rows


# ---------------------------------------------------------------------------------------------
# Python orchestration
# ---------------------------------------------------------------------------------------------

def _as_positions(x) -> np.ndarray:
    """``x`` as a C-contiguous ``(n, d) float64`` array, d in {2, 3}; ValueError otherwise."""
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ValueError(f"positions must have shape (n, 2) or (n, 3), got {a.shape}")
    return a


def _check_length(value, name: str, allow_zero: bool = False) -> float:
    v = float(value)
    ok = (v >= 0.0 if allow_zero else v > 0.0) and math.isfinite(v)
    if not ok:
        need = "finite and >= 0" if allow_zero else "finite and > 0"
        raise ValueError(f"{name} must be {need}, got {value!r}")
    return v


def _raise_non_finite(x: np.ndarray, i: int):
    coords = ", ".join(repr(float(v)) for v in x[i])
    raise SimulationError(f"particle {i} has a non-finite position ({coords})")


def _max_cells(n: int) -> int:
    return min(max(4 * n, 1024), _MAX_CELLS_ABS)


def _grow_cell_size(lo, hi, h, cap):
    """Smallest ``h' >= h`` (in steps) such that the grid over ``[lo, hi]`` has <= cap cells."""
    ext = hi - lo
    if not np.all(np.isfinite(ext)):
        raise SimulationError("particle positions span a range too large to grid (overflow)")

    def ncells(hh):
        return float(np.prod(np.floor(ext / hh) + 1.0))

    pos = ext[ext > 0]
    if pos.size:
        h = max(h, float(np.prod(pos)) ** (1.0 / pos.size) / cap ** (1.0 / pos.size))
    while ncells(h) > cap:
        h *= 1.25
    return h, np.floor(ext / h).astype(np.int64) + 1


def _plan_grid(x, lo, hi, cell_size, reach):
    """Grid origin ``(3,)``, cell size and cells per axis ``(3,) int64`` for ``x``.

    Cells of ``cell_size`` over the bounding box ``[lo, hi]`` when they fit the cap. Otherwise a
    core box from quantiles (plus a margin) if that allows clearly smaller cells than the whole
    box; particles outside it land in the overflow cell. ``reach`` is the search radius (for the
    margin).
    """
    n, d = x.shape
    cap = _max_cells(n)
    h0 = cell_size
    h_box, nc_box = _grow_cell_size(lo, hi, h0, cap)
    glo, h, nc = lo, h_box, nc_box
    if h_box > h0 and n >= 8:
        k = min(max(n // 100, 16), (n - 1) // 4)
        qlo = np.empty(d)
        qhi = np.empty(d)
        for a in range(d):
            col = np.partition(x[:, a], (k, n - 1 - k))
            qlo[a], qhi[a] = col[k], col[n - 1 - k]
        margin = 0.1 * (qhi - qlo) + reach + h0
        clo = np.maximum(lo, qlo - margin)
        chi = np.minimum(hi, qhi + margin)
        h_core, nc_core = _grow_cell_size(clo, chi, h0, cap)
        if h_core * 2.0 <= h_box:
            glo, h, nc = clo, h_core, nc_core
    lo3 = np.zeros(3)
    lo3[:d] = glo
    nc3 = np.ones(3, np.int64)
    nc3[:d] = nc
    return lo3, float(h), nc3


def _reach(radius, lo3, nc3, h):
    """Search radius plus a pad that covers rounding in the cell arithmetic [m]."""
    scale = float(np.max(np.abs(lo3))) + float(np.max(nc3)) * h
    return radius * (1.0 + 1e-9) + 64.0 * np.finfo(np.float64).eps * scale


def _sorted_grid(x, cell_size, reach):
    """Validated positions -> ``(lo3, h, nc3, order, cell_start, xs)``; raises for NaN/inf."""
    bad, lo, hi = _bounds(x)
    if bad >= 0:
        _raise_non_finite(x, int(bad))
    lo3, h, nc3 = _plan_grid(x, lo, hi, cell_size, reach)
    order, cell_start, xs = _cell_sort(x, lo3, h, nc3)
    return lo3, h, nc3, order, cell_start, xs


def _lists(x, radius, half, want_rows):
    n, d = x.shape
    empty = np.zeros(0, np.int64)
    if n == 0:
        return np.zeros(1, np.int64), empty, empty
    h0 = radius / CELLS_PER_RADIUS
    lo3, h, nc3, order, cell_start, xs = _sorted_grid(x, h0, radius)
    reach = _reach(radius, lo3, nc3, h)
    return _pairs_csr(xs, order, cell_start, lo3, h, nc3, reach, radius * radius, half, want_rows)


def find_pairs(x, radius):
    """All pairs of particles within ``radius`` of each other.

    ``x: (n, d) float64 [m]`` with ``d`` in {2, 3}; ``radius > 0`` [m].
    Returns ``(i, j)``, two ``(npairs,) int64`` arrays with ``i < j`` and
    ``|x_i - x_j|^2 <= radius^2`` (computed as ``dx*dx + dy*dy + dz*dz`` in float64, so a pair at
    exactly the radius is included), sorted by ``(i, j)``. Uses the cell-sorted uniform grid of
    this module (Green 2008; Ihmsen et al. 2014).

    Raises ``ValueError`` for a bad shape or radius, :class:`chipsim.errors.SimulationError` naming
    the first particle with a NaN or infinite coordinate.
    """
    x = _as_positions(x)
    radius = _check_length(radius, "radius")
    _, index, rows = _lists(x, radius, True, True)
    return rows, index


def neighbor_lists(x, radius, half=False):
    """CSR neighbour lists: ``(start, index)``, row ``i`` is ``index[start[i]:start[i + 1]]``.

    ``x: (n, d) float64 [m]``, ``radius > 0`` [m]. Every ``j != i`` with
    ``|x_i - x_j| <= radius`` (or only ``j > i`` when ``half``), rows ascending;
    ``start: (n + 1,) int64``, ``index: (nnz,) int64``.
    """
    x = _as_positions(x)
    radius = _check_length(radius, "radius")
    start, index, _ = _lists(x, radius, bool(half), False)
    return start, index


def cell_order(x, cell_size):
    """Cell-sort permutation of the particles, for reordering them for memory locality.

    ``x: (n, d) float64 [m]``, ``cell_size > 0`` [m]. Returns ``order: (n,) int64``, a
    permutation with ``x[order]`` grouped by grid cell (cells row-major, x fastest; particles in
    ascending index within a cell), as in the cell-sorted arrays of Green 2008. Pass it to
    ``State.permute(order)``. The grid is the one ``find_pairs`` would build (capped in cells, far
    particles last, in an overflow cell). Raises like :func:`find_pairs`.
    """
    x = _as_positions(x)
    cell_size = _check_length(cell_size, "cell_size")
    if x.shape[0] == 0:
        return np.zeros(0, np.int64)
    order = _sorted_grid(x, cell_size, cell_size)[3]
    return order
