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
    int64`` cells per axis (``nc[2] == 1`` in 2D). Particle ``i`` is in cell
    ``floor((x[i] - lo) * (1 / h))`` per axis; one whose cell falls outside the grid goes to the
    overflow cell ``ncells = prod(nc)``.

    Returns ``order: (n,) int64`` (sorted slot -> particle, stable: ascending within a cell),
    ``cell_start: (ncells + 2,) int64`` (the particles of cell ``c`` are
    ``order[cell_start[c]:cell_start[c + 1]]``; the overflow cell is ``c = ncells``) and
    ``xt: (d, n)`` the positions in sorted order, one contiguous row per axis.
    """
    n, d = x.shape
    inv = 1.0 / h
    ncells = nc[0] * nc[1] * nc[2]
    cell = np.empty(n, np.int64)
    for i in prange(n):
        c = 0
        mul = 1
        inside = True
        for k in range(d):
            f = math.floor((x[i, k] - lo[k]) * inv)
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
    xt = np.empty((d, n))
    for s in prange(n):
        o = order[s]
        for k in range(d):
            xt[k, s] = x[o, k]
    return order, cell_start, xt


@njit(cache=True)
def _cell_range(f, w, inv, m):
    """Cells ``[a, b]`` of an axis with ``m`` cells that ``[f - w, f + w]`` touches (``f`` is
    the coordinate relative to the grid origin [m], ``inv`` the inverse cell size [1/m]).

    Returns ``(a, b, exits)``: ``a > b`` when the interval misses the grid; ``exits`` is True when
    it reaches outside the grid (so the overflow cell must be searched too).
    """
    fa = math.floor((f - w) * inv)
    fb = math.floor((f + w) * inv)
    exits = fa < 0.0 or fb > m - 1
    if fa < 0.0:
        fa = 0.0
    if fb > m - 1:
        fb = m - 1.0
    if fa > fb:
        return 1, 0, exits
    return int(fa), int(fb), exits


@njit(cache=True)
def _gap(f, c, h):
    """Distance [m] from the relative coordinate ``f`` to cell ``c`` of an axis (0 inside)."""
    a = c * h
    if f < a:
        return a - f
    b = a + h
    if f > b:
        return f - b
    return 0.0


@njit(cache=True)
def _segment(a, b, i, xt, order, px, py, pz, r2, half, store, buf, c):
    """Test the sorted slots ``[a, b)`` against particle ``i`` at ``(px, py, pz)``.

    Keeps ``j = order[s]`` when ``j > i`` (``half``) or ``j != i``, and
    ``dx*dx + dy*dy (+ dz*dz) <= r2``; returns the running count ``c``. With ``store``, the kept
    indices are written to ``buf[c]`` without branches (``buf`` needs one spare element).
    Unsigned slot indices let the compiler drop negative-index handling.
    """
    three = xt.shape[0] == 3
    for s in range(np.uint64(a), np.uint64(b)):
        j = order[s]
        dx = px - xt[0, s]
        dy = py - xt[1, s]
        if three:
            dz = pz - xt[2, s]
            d2 = dx * dx + dy * dy + dz * dz
        else:
            d2 = dx * dx + dy * dy
        keep = (d2 <= r2) & ((j > i) if half else (j != i))
        if store:
            buf[c] = j
        c += keep
    return c


@njit(cache=True)
def _scan(k, xt, order, cell_start, lo, h, nc, reach, r2, half, store, buf):
    """Neighbours of the particle in sorted slot ``k``; returns their number.

    Visits the grid rows (y, z) whose distance to the particle is within ``reach`` [m] (the
    radius plus a rounding pad) and in each only the x-cells the sphere reaches, then the overflow
    cell if the sphere leaves the grid or the particle is in it. See :func:`_segment`.
    """
    n = xt.shape[1]
    three = xt.shape[0] == 3
    i = order[k]
    px = xt[0, k]
    py = xt[1, k]
    pz = xt[2, k] if three else 0.0
    fx = px - lo[0]
    fy = py - lo[1]
    fz = pz - lo[2]
    inv = 1.0 / h
    nx = nc[0]
    ny = nc[1]
    nz = nc[2]
    over0 = cell_start[nx * ny * nz]
    _, _, ex = _cell_range(fx, reach, inv, nx)
    ya, yb, ey = _cell_range(fy, reach, inv, ny)
    if three:
        za, zb, ez = _cell_range(fz, reach, inv, nz)
    else:
        za, zb, ez = 0, 0, False
    reach2 = reach * reach
    c = 0
    for cz in range(za, zb + 1):
        gz = _gap(fz, cz, h) if three else 0.0
        qz = reach2 - gz * gz
        for cy in range(ya, yb + 1):
            gy = _gap(fy, cy, h)
            q = qz - gy * gy
            if q < 0.0:
                continue
            xa, xb, _ = _cell_range(fx, math.sqrt(q), inv, nx)
            if xa > xb:
                continue
            row = nx * (cy + ny * cz)
            c = _segment(cell_start[row + xa], cell_start[row + xb + 1], i, xt, order,
                         px, py, pz, r2, half, store, buf, c)
    if k >= over0 or ex or ey or ez:
        c = _segment(over0, n, i, xt, order, px, py, pz, r2, half, store, buf, c)
    return c


@njit(cache=True)
def _sorted_copy(src, c, dst, b):
    """``dst[b:b + c] = sorted(src[:c])`` for distinct values: rank counting (branch-free, fast
    for short rows), or an in-place sort of ``src[:c]`` for long rows."""
    if c <= 48:
        for p in range(c):
            v = src[p]
            rank = 0
            for q in range(c):
                rank += src[q] < v
            dst[b + rank] = v
    else:
        src[:c].sort()
        for p in range(c):
            dst[b + p] = src[p]


@njit(cache=True, parallel=True)
def _pairs_csr(xt, order, cell_start, lo, h, nc, reach, r2, half, want_rows):
    """CSR neighbour lists in the original particle order.

    ``xt: (d, n)`` cell-sorted positions [m] with ``order``, ``cell_start`` from ``_cell_sort``;
    ``r2`` the squared radius [m^2]; ``half``: only ``j > i`` (else every ``j != i``).

    Returns ``start: (n + 1,) int64``, ``index: (nnz,) int64`` (row ``i`` is
    ``index[start[i]:start[i + 1]]``, ascending) and, if ``want_rows``, ``rows: (nnz,) int64``
    with the row of every entry (else an empty array). Count pass, prefix sum, fill pass; the
    passes run over the particles in sorted order (memory locality) and each writes only its own
    particle's count or row. The fill pass runs over chunks of particles so that each thread owns
    one scratch row.
    """
    n = xt.shape[1]
    count = np.empty(n, np.int64)
    nobuf = np.empty(1, np.int64)
    for k in prange(n):
        count[order[k]] = _scan(k, xt, order, cell_start, lo, h, nc, reach, r2, half, False,
                                nobuf)
    start = np.empty(n + 1, np.int64)
    start[0] = 0
    for i in range(n):
        start[i + 1] = start[i] + count[i]
    index = np.empty(start[n], np.int64)
    rows = np.empty(start[n] if want_rows else 0, np.int64)
    nchunk = min(n, _NCHUNK * 4)
    for ch in prange(nchunk):
        k0 = ch * n // nchunk
        k1 = (ch + 1) * n // nchunk
        cap = 0
        for k in range(k0, k1):
            cap = max(cap, count[order[k]])
        buf = np.empty(cap + 1, np.int64)
        for k in range(k0, k1):
            i = order[k]
            b = start[i]
            c = _scan(k, xt, order, cell_start, lo, h, nc, reach, r2, half, True, buf)
            _sorted_copy(buf, c, index, b)
            if want_rows:
                for p in range(b, b + c):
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
    """Validated positions -> ``(lo3, h, nc3, order, cell_start, xt)``; raises for NaN/inf."""
    bad, lo, hi = _bounds(x)
    if bad >= 0:
        _raise_non_finite(x, int(bad))
    lo3, h, nc3 = _plan_grid(x, lo, hi, cell_size, reach)
    order, cell_start, xt = _cell_sort(x, lo3, h, nc3)
    return lo3, h, nc3, order, cell_start, xt


def _lists(x, radius, half, want_rows):
    n, d = x.shape
    empty = np.zeros(0, np.int64)
    if n == 0:
        return np.zeros(1, np.int64), empty, empty
    h0 = radius / CELLS_PER_RADIUS
    lo3, h, nc3, order, cell_start, xt = _sorted_grid(x, h0, radius)
    reach = _reach(radius, lo3, nc3, h)
    return _pairs_csr(xt, order, cell_start, lo3, h, nc3, reach, radius * radius, half, want_rows)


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
