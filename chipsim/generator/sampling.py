"""Filling shapes with particles on a lattice (seed section 4.1; DESIGN: hcp against 7.4.1).

Two lattices, both given by their nearest-neighbour distance ``spacing = s [m]``:

``"cubic"``
    ``x = origin + (i, j, k) s``: 6 nearest neighbours in 3D (4 in 2D), ``s^3`` (``s^2``) per
    particle.
``"hcp"``
    Hexagonal close packing, 12 nearest neighbours at distance ``s``, ``s^3 / sqrt(2)`` per
    particle. Layers are triangular lattices in the x-y plane (rows along x, ``s sqrt(3)/2``
    apart, every other row shifted by ``s/2``), stacked ABAB along z ``s sqrt(2/3)`` apart, the B
    layers shifted by ``(s/2, s sqrt(3)/6)``. In 2D it is the triangular lattice of the z = 0
    layer: 6 neighbours, ``s^2 sqrt(3)/2`` per particle.
``"cylindrical"``
    Rings about an axis, for round bodies (bars, discs, workpieces of turning): in 3D the axis
    is the line along y through the origin, layers along y ``s`` apart; in 2D the rings are
    concentric about the origin. Ring ``k = 0, 1, ...`` covers the annulus ``k s <= r < (k+1) s``
    with ``n_k = 4 max(1, round(pi (2k + 1) / 4))`` particles at radius ``(k + 1/2) s`` and
    angles ``(j + 1/2) 2 pi / n_k`` from the x axis: a multiple of four, so the rings are
    mirror symmetric about the two planes through the axis (x = 0 and z = 0 in 3D) and no
    particle lies on them (quarter and half models with ``symmetryPlanes``). Each particle
    stands for its share of the annulus, ``pi (2k + 1) s^2 / n_k`` (times ``s`` in 3D): within
    4.1 % of ``s^d`` from the fifth ring on, 0.79-1.18 ``s^d`` in the first four
    (``particle_volumes``). A cylinder of radius ``N s`` about the axis gets exactly its
    volume. Unlike the cubic lattice, whose diagonals are ``sqrt(2) s`` apart, it has no
    preferred direction across the axis: a cubic-sampled bar spreads further along the
    lattice diagonals when it is upset (Taylor bar, VALIDATION.md 6).

Anchoring: unless ``origin`` (a lattice point; for the cylindrical lattice a point of its axis
and of one layer) is given, the lattice is centred on the shape's bounding box (the cylindrical
lattice's axis through the box centre) so that each box face lies half way between the last
particle inside and the first one outside. For a cubic lattice in a box of edge ``L`` this
gives ``round(L / s)`` particles per axis, starting ``s/2`` inside the faces when ``L / s`` is
whole (the seed's 1000 particles in a 0.015 m cube at ``s = 0.0015``). Candidate points are
generated and tested in chunks, so memory stays bounded by the particles kept.
"""

from __future__ import annotations

import math

import numpy as np

from chipsim.errors import did_you_mean
from chipsim.geometry.shapes import Shape

__all__ = ["LATTICES", "sample", "lattice_volume", "particle_volumes", "lattice_origin",
           "face_anchored_origin", "estimate_count"]

LATTICES = ("cubic", "hcp", "cylindrical")

_SQRT3 = math.sqrt(3.0)
_CHUNK = 1 << 18  # candidate points per chunk (6 MB of float64 coordinates in 3D)


def _check(spacing, lattice, dim) -> float:
    if lattice not in LATTICES:
        more = did_you_mean(lattice, LATTICES)
        raise ValueError(f"unknown lattice {lattice!r}{more}; choose one of {', '.join(LATTICES)}")
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    try:
        s = float(spacing)
    except (TypeError, ValueError):
        raise ValueError(f"spacing must be a number, got {spacing!r}") from None
    if not math.isfinite(s) or s <= 0.0:
        raise ValueError(f"spacing must be a finite number > 0 [m], got {spacing!r}")
    return s


def lattice_volume(spacing: float, lattice: str = "cubic", dim: int = 3) -> float:
    """Volume [m^3] (area [m^2] in 2D) per particle: the particle mass is ``rho * this``.

    cubic: ``s^d``; hcp: ``s^3 / sqrt(2)`` in 3D, ``s^2 sqrt(3) / 2`` in 2D (triangular);
    cylindrical: ``s^d`` on average (``particle_volumes`` gives each particle's).
    """
    s = _check(spacing, lattice, dim)
    if lattice in ("cubic", "cylindrical"):
        return s**dim
    return s**3 / math.sqrt(2.0) if dim == 3 else s * s * _SQRT3 / 2.0


def _finite_bounds(shape: Shape, dim: int):
    if not isinstance(shape, Shape):
        raise TypeError(f"expected a Shape, got {type(shape).__name__}")
    lo, hi = shape.bounds(dim)
    bad = [("xyz"[a]) for a in range(dim) if not (math.isfinite(lo[a]) and math.isfinite(hi[a]))]
    if bad:
        raise ValueError(
            f"cannot sample {shape!r}: it is unbounded along {', '.join(bad)} "
            f"(a HalfSpace or Wedge needs to be intersected with a finite shape such as a Box)"
        )
    return lo, hi


def _ring_count(k):
    """Particles on ring ``k`` of the cylindrical lattice (array or int)."""
    return 4 * np.maximum(1, np.round(np.pi * (2 * np.asarray(k) + 1) / 4.0)).astype(np.int64)


def _axis_distance(x, o, dim):
    """Distance [m] of the points ``x`` from the cylindrical lattice's axis through ``o``."""
    return np.hypot(x[:, 0] - o[0], x[:, 2] - o[2] if dim == 3 else x[:, 1] - o[1])


def particle_volumes(x, spacing: float, lattice: str = "cubic", dim: int = 3,
                     origin=None) -> np.ndarray:
    """Volume [m^3] (area [m^2] in 2D) of each particle ``x`` of ``sample(..., origin=o)``
    (``origin``: the lattice origin ``lattice_origin`` returned): ``lattice_volume`` for the
    cubic and hcp lattices; for the cylindrical one the particle's share of its ring,
    ``pi (2k + 1) s^2 / n_k`` (times ``s`` in 3D)."""
    s = _check(spacing, lattice, dim)
    x = np.asarray(x, np.float64).reshape(-1, dim)
    if lattice != "cylindrical":
        return np.full(x.shape[0], lattice_volume(s, lattice, dim))
    r = _axis_distance(x, np.asarray(origin, np.float64), dim)
    k = np.floor(r / s).astype(np.int64)
    area = np.pi * (2 * k + 1) * s * s / _ring_count(k)
    return area * s if dim == 3 else area


def _sample_cylindrical(shape, s, dim, lo, hi, o) -> np.ndarray:
    """The cylindrical lattice's points inside ``shape`` (bounds ``lo``, ``hi``)."""
    far = np.maximum(np.abs(lo - o), np.abs(hi - o))       # the bounds' farthest corner
    r_max = math.hypot(far[0], far[-1])                    # across the axis: x, z (x, y in 2D)
    rings = []
    for k in range(int(r_max / s) + 2):
        n = int(_ring_count(k))
        t = (np.arange(n) + 0.5) * (2.0 * np.pi / n)
        rings.append((k + 0.5) * s * np.stack([np.cos(t), np.sin(t)], axis=1))
    disc = np.concatenate(rings)
    if dim == 2:
        p = disc + o[:2]
        p = p[np.all((p >= lo) & (p <= hi), axis=1)]
        return np.ascontiguousarray(p[shape.contains(p)]) if len(p) else np.empty((0, 2))
    j0 = int(np.floor((lo[1] - o[1]) / s)) - 1
    j1 = int(np.ceil((hi[1] - o[1]) / s)) + 1
    kept = []
    for j in range(j0, j1 + 1):
        p = np.empty((disc.shape[0], 3))
        p[:, 0] = o[0] + disc[:, 0]
        p[:, 1] = o[1] + j * s
        p[:, 2] = o[2] + disc[:, 1]
        p = p[np.all((p >= lo) & (p <= hi), axis=1)]
        if len(p):
            kept.append(p[shape.contains(p)])
    kept = [p for p in kept if len(p)]
    return np.ascontiguousarray(np.concatenate(kept)) if kept else np.empty((0, 3))


def _steps(lattice: str, dim: int, s: float) -> np.ndarray:
    """Step of the index along each axis (x: i, y: j, z: k)."""
    if lattice == "cubic":
        return np.full(dim, s)
    h = s * _SQRT3 / 2.0
    return np.array([s, h]) if dim == 2 else np.array([s, h, s * math.sqrt(2.0 / 3.0)])


def _axis_patterns(lattice: str, dim: int, s: float):
    """Per axis, the set of coordinate values the lattice uses, relative to its origin.

    ``(period, offsets, centres)``: values ``offset + n * period``; ``centres`` are the points
    about which that value set is mirror symmetric (one period's worth).
    """
    if lattice == "cubic":
        return [(s, (0.0,), (0.0, s / 2.0))] * dim
    if lattice == "cylindrical":
        # the axis through the box centre; the layers (3D, along y) like the cubic lattice's
        mid = (s, (0.0,), (0.0,))
        return [mid, (s, (0.0,), (0.0, s / 2.0)), mid] if dim == 3 else [mid, mid]
    h = s * _SQRT3 / 2.0
    x = (s / 2.0, (0.0,), (0.0, s / 4.0))  # rows and layers shift by s/2
    if dim == 2:
        return [x, (h, (0.0,), (0.0, h / 2.0))]
    b = s * _SQRT3 / 6.0  # y shift of the B layers
    c = s * math.sqrt(2.0 / 3.0)
    return [x, (h, (0.0, b), (b / 2.0, b / 2.0 + h / 2.0)), (c, (0.0,), (0.0, c / 2.0))]


def _centred_origin(lo: float, hi: float, period: float, offsets, centres) -> float:
    """Origin along one axis so that the faces ``lo``, ``hi`` sit midway between lattice values.

    Among the mirror-symmetric placements about the box centre, take the one whose faces are
    closest to the midpoints between the last value inside and the first outside.
    """
    mid = 0.5 * (lo + hi)
    n = int(math.ceil(0.5 * (hi - lo) / period)) + 2
    steps = np.arange(-n, n + 1) * period
    best_score, best_origin = math.inf, mid
    for sigma in centres:
        origin = mid - sigma
        v = np.sort(np.add.outer(steps, np.asarray(offsets)).ravel() + origin)
        inside = v[(v >= lo) & (v <= hi)]
        below, above = v[v < lo], v[v > hi]
        if inside.size:
            m_lo = 0.5 * (below[-1] + inside[0])
            m_hi = 0.5 * (inside[-1] + above[0])
        else:
            m_lo = m_hi = 0.5 * (below[-1] + above[0])
        score = abs(lo - m_lo) + abs(hi - m_hi)
        if score < best_score - 1e-9 * period:
            best_score, best_origin = score, origin
    return best_origin


def face_anchored_origin(shape: Shape, spacing: float, lattice: str = "cubic", dim: int = 3,
                         faces=None) -> np.ndarray:
    """A lattice origin that puts chosen faces of the shape's bounding box half a row spacing
    outside the nearest row of particles, so that a whole number of rows fills a layer of the
    body measured from that face (a cut of depth ``h`` below the top face takes exactly
    ``h / dy`` rows when that is whole, its cutting edge passing midway between two rows).

    ``faces``: ``{axis: side}`` with side +1 for the upper face (``hi``) and -1 for the lower
    (``lo``); the other axes are centred as ``sample`` centres them. An axis whose lattice
    values have more than one offset per period (the 3D hcp lattice's y, the cylindrical
    lattice) stays centred.
    """
    s = _check(spacing, lattice, dim)
    lo, hi = _finite_bounds(shape, dim)
    o = _origin(lo, hi, lattice, dim, s, None)
    if lattice == "cylindrical":
        return o
    for axis, side in (faces or {}).items():
        period, offsets, _ = _axis_patterns(lattice, dim, s)[axis]
        if len(offsets) != 1:
            continue
        face = hi[axis] if side > 0 else lo[axis]
        o[axis] = face - math.copysign(0.5 * period, side)
    return o


def lattice_origin(shape: Shape, spacing: float, lattice: str = "cubic", dim: int = 3,
                   origin=None) -> np.ndarray:
    """The origin ``sample`` anchors its lattice at (``origin`` itself when given)."""
    s = _check(spacing, lattice, dim)
    lo, hi = _finite_bounds(shape, dim)
    return _origin(lo, hi, lattice, dim, s, origin)


def _origin(lo, hi, lattice, dim, s, origin) -> np.ndarray:
    if origin is not None:
        o = np.asarray(origin, dtype=np.float64).reshape(-1)
        if o.size not in (dim, 3) or not np.all(np.isfinite(o)):
            raise ValueError(f"origin must be a finite point with {dim} components, got {origin!r}")
        return o[:dim].copy()
    return np.array([
        _centred_origin(lo[a], hi[a], *pattern)
        for a, pattern in enumerate(_axis_patterns(lattice, dim, s))
    ])


def _coords(lattice, dim, s, o, i, j, k):
    """Positions of lattice indices ``(i, j, k)`` (``k`` unused in 2D) as an ``(m, dim)`` array."""
    out = np.empty((i.size, dim))
    if lattice == "cubic":
        out[:, 0] = o[0] + i * s
        out[:, 1] = o[1] + j * s
        if dim == 3:
            out[:, 2] = o[2] + k * s
        return out
    h = s * _SQRT3 / 2.0
    if dim == 2:
        out[:, 0] = o[0] + (i + 0.5 * (j & 1)) * s
        out[:, 1] = o[1] + j * h
        return out
    b_layer = k & 1
    out[:, 0] = o[0] + (i + 0.5 * ((j + k) & 1)) * s
    out[:, 1] = o[1] + j * h + b_layer * (s * _SQRT3 / 6.0)
    out[:, 2] = o[2] + k * (s * math.sqrt(2.0 / 3.0))
    return out


def sample(
    shape: Shape,
    spacing: float,
    lattice: str = "cubic",
    dim: int = 3,
    origin=None,
    chunk: int = _CHUNK,
) -> np.ndarray:
    """Lattice points inside ``shape``: ``(n, dim) float64 [m]``, ordered by z, then y, then x.

    ``spacing [m]``: nearest-neighbour distance; ``lattice``: "cubic", "hcp" or "cylindrical"
    (ordered by layer, then ring); ``dim``: 2 or 3;
    ``origin``: a point the lattice passes through (default: centred on the bounds, see the
    module docstring); ``chunk``: candidates tested at a time. Raises ``ValueError`` for an
    unbounded shape.
    """
    s = _check(spacing, lattice, dim)
    lo, hi = _finite_bounds(shape, dim)
    if np.any(lo > hi):
        return np.empty((0, dim))
    o = _origin(lo, hi, lattice, dim, s, origin)
    if lattice == "cylindrical":
        return _sample_cylindrical(shape, s, dim, lo, hi, o)
    step = _steps(lattice, dim, s)
    # index ranges, one step of slack for the row/layer shifts
    first = np.floor((lo - o) / step).astype(np.int64) - 1
    last = np.ceil((hi - o) / step).astype(np.int64) + 1
    counts = last - first + 1
    if dim == 2:
        counts = np.append(counts, 1)
        first = np.append(first, 0)
    ni, nj, nk = (int(c) for c in counts)
    total = ni * nj * nk
    plane = ni * nj
    chunk = max(int(chunk), 1)
    kept = []
    for start in range(0, total, chunk):
        flat = np.arange(start, min(start + chunk, total), dtype=np.int64)
        k = flat // plane
        rest = flat - k * plane
        j = rest // ni
        i = rest - j * ni
        p = _coords(lattice, dim, s, o, i + first[0], j + first[1], k + first[2])
        inb = np.all((p >= lo) & (p <= hi), axis=1)
        if not inb.all():
            p = p[inb]
        if len(p):
            kept.append(p[shape.contains(p)])
    if not kept:
        return np.empty((0, dim))
    return np.ascontiguousarray(np.concatenate(kept))


def estimate_count(
    shape: Shape,
    spacing: float,
    lattice: str = "cubic",
    dim: int = 3,
    exact_below: int = 200_000,
    probes: int = 64_000,
) -> int:
    """Particles ``sample(shape, spacing, lattice, dim)`` would give, without sampling a big body.

    If the bounding box holds at most ``exact_below`` lattice cells the shape is sampled and the
    exact count returned. Otherwise the fill fraction of the bounding box is measured with
    ``probes`` stratified random points (fixed seed, so repeatable) and the estimate is
    ``fraction * box volume / lattice_volume``: within a few per cent for solid bodies
    (standard error ``~ sqrt(f (1 - f) / probes)`` of the fraction), coarser for thin shells.
    Used to refuse scenes too large for memory before sampling them.
    """
    s = _check(spacing, lattice, dim)
    lo, hi = _finite_bounds(shape, dim)
    if np.any(lo > hi):
        return 0
    extent = hi - lo
    cells = float(np.prod(extent)) / lattice_volume(s, lattice, dim)
    if cells <= exact_below:
        return int(len(sample(shape, s, lattice, dim)))
    per_axis = max(2, int(round(probes ** (1.0 / dim))))
    rng = np.random.default_rng(20240611)
    grid = np.stack(np.meshgrid(*[np.arange(per_axis)] * dim, indexing="ij"), axis=-1)
    grid = grid.reshape(-1, dim).astype(np.float64)
    u = (grid + rng.random(grid.shape)) / per_axis
    fraction = float(np.mean(shape.contains(lo + u * extent)))
    return int(round(fraction * cells))
