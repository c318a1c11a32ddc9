"""Drawable geometry of the rigid surfaces and symmetry planes of a run: pure numpy.

The solver models fixed rigid bodies (the cutting tool, an anvil, a floor) as implicit
surfaces, ``chipsim.solvers.contact.RigidSurfaces``: a compiled signed distance ``phi`` per
body, evaluated in the body's frame at ``t = 0``, and the body's offset since then
(``x_world = x_body + offset``). Viewers need the surface itself, so this module extracts it
once per surfaces object from their public members (``programs[b].evaluate``, ``blo``/``bhi``,
``bodies``, ``names``, ``roles``, ``offset``) and hands out copies moved to the current offset:

- 2D (plane strain): the region ``phi < 0`` as filled triangles (z = 0) plus its outline, from
  a grid of ``phi`` values (marching squares: each cell cut by the zero line with linear
  interpolation along its edges; runs of inside cells merged into one quad per row);
- 3D: a triangle mesh of ``phi = 0`` by surface nets (one vertex per cell the surface
  crosses, placed by dual contouring so sharp edges stay sharp; one quad per crossed grid
  edge), normals ``grad phi``.

Infinite bodies (a half-space floor) are cut to the box of the scene's particles grown by
``MARGIN`` of its size. Symmetry planes (project key ``symmetryPlanes``) are kept as point and
normal; the renderer spans them over the scene's bounds at each frame.

Shapes: ``triangles (t, 3, 3) float32`` [m] (vertices of each triangle, z = 0 in 2D),
``normals (t, 3, 3) float32``, ``outline (2 e, 3) float32`` line-segment ends [m].
This module must not import Qt or OpenGL.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, replace

import numpy as np

#: cells along the longest side of a body's box (2D) / of a body's box (3D)
CELLS_2D = 320
CELLS_3D = 72
#: infinite bodies are cut to the particles' box grown by this fraction of its size
MARGIN = 0.15
#: dual-contouring regularisation: weight of the crossings' mean against the tangent planes
QEF_REG = 1.0
#: 3D: vertex normals more than this off a triangle's own normal are replaced by it [deg]
CREASE_DEG = 30.0

_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


@dataclass(frozen=True, eq=False)
class RigidSurface:
    """One rigid body's surface in its own frame (t = 0) and its offset at the snapshot time.

    ``body``: the state body index; ``material``: index into the snapshot's
    ``material_names`` (-1 unknown); ``offset (3,)`` [m]: where the body is now relative to
    t = 0 (it moves with the tool's prescribed velocity).
    """

    name: str
    role: str
    body: int
    material: int
    dim: int
    triangles: np.ndarray
    normals: np.ndarray
    outline: np.ndarray
    offset: np.ndarray

    def moved(self, offset) -> RigidSurface:
        """The same surface at another offset (arrays shared, not copied)."""
        off = np.zeros(3)
        o = np.asarray(offset, np.float64).ravel()
        off[:o.size] = o[:3]
        off.flags.writeable = False
        return replace(self, offset=off)

    def world_triangles(self) -> np.ndarray:
        """(t, 3, 3) float32 triangle vertices where the body is now [m]."""
        return (self.triangles + self.offset.astype(np.float32)).astype(np.float32)

    def world_outline(self) -> np.ndarray:
        """(2 e, 3) float32 outline segment ends where the body is now [m]."""
        return (self.outline + self.offset.astype(np.float32)).astype(np.float32)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) (3,) of the drawn surface where the body is now [m]."""
        if self.triangles.shape[0] == 0:
            return self.offset.copy(), self.offset.copy()
        t = self.triangles.reshape(-1, 3).astype(np.float64)
        return t.min(axis=0) + self.offset, t.max(axis=0) + self.offset


@dataclass(frozen=True, eq=False)
class SymmetryPlane:
    """A mirror plane: ``point (3,)`` [m] on it, unit ``normal (3,)`` towards the material."""

    point: np.ndarray
    normal: np.ndarray


def _ro(a, dtype=np.float32) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype)
    a.flags.writeable = False
    return a


# ----------------------------------------------------------------------------------------------
# extraction
# ----------------------------------------------------------------------------------------------

def _phi_grid(evaluate, axes) -> np.ndarray:
    """phi on the grid nodes spanned by ``axes`` (list of 1D arrays), shape (len(a0), ...)."""
    mesh = np.meshgrid(*axes, indexing="ij")
    pts = np.stack([m.ravel() for m in mesh], axis=1)
    phi, _ = evaluate(pts)
    return np.asarray(phi, np.float64).reshape(mesh[0].shape)


def _grid_axes(lo, hi, cells: int):
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    size = hi - lo
    h = float(size.max()) / cells if size.max() > 0 else 1.0
    n = np.maximum(np.ceil(size / h).astype(int), 1)
    # one cell of margin so the zero line closes inside the grid
    return [lo[k] - h + h * np.arange(n[k] + 3) for k in range(lo.size)]


def contour_2d(evaluate, lo, hi, cells: int = CELLS_2D):
    """(triangles (t, 3, 3), outline (2 e, 3)) of the region ``phi < 0`` within [lo, hi] (2,).

    ``evaluate(p (n, 2)) -> (phi (n,), grad)``; see the module docstring."""
    ax = _grid_axes(lo, hi, cells)
    xs, ys = ax
    phi = _phi_grid(evaluate, ax)
    inside = phi < 0.0
    tris: list = []
    segs: list = []
    # corners of cell (i, j) counter-clockwise
    c00, c10 = inside[:-1, :-1], inside[1:, :-1]
    c11, c01 = inside[1:, 1:], inside[:-1, 1:]
    full = c00 & c10 & c11 & c01
    some = c00 | c10 | c11 | c01
    # runs of full cells along x in each row j: one quad each
    for j in range(full.shape[1]):
        row = full[:, j]
        if not row.any():
            continue
        d = np.diff(np.concatenate([[0], row.astype(np.int8), [0]]))
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        for s, e in zip(starts, ends):
            x0, x1, y0, y1 = xs[s], xs[e], ys[j], ys[j + 1]
            tris.append([(x0, y0), (x1, y0), (x1, y1)])
            tris.append([(x0, y0), (x1, y1), (x0, y1)])
    # cut cells: clip the square to phi < 0 (Sutherland-Hodgman with interpolated crossings)
    for i, j in zip(*np.nonzero(some & ~full)):
        corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
        poly, cross = [], []
        for k in range(4):
            a, b = corners[k], corners[(k + 1) % 4]
            pa, pb = phi[a], phi[b]
            xa = (xs[a[0]], ys[a[1]])
            if pa < 0.0:
                poly.append(xa)
            if (pa < 0.0) != (pb < 0.0):
                t = pa / (pa - pb)
                p = (xa[0] + t * (xs[b[0]] - xa[0]), xa[1] + t * (ys[b[1]] - xa[1]))
                poly.append(p)
                cross.append(p)
        for k in range(1, len(poly) - 1):
            tris.append([poly[0], poly[k], poly[k + 1]])
        for k in range(0, len(cross) - 1, 2):
            segs.append([cross[k], cross[k + 1]])
    t2 = np.asarray(tris, np.float64).reshape(-1, 3, 2)
    s2 = np.asarray(segs, np.float64).reshape(-1, 2)
    triangles = np.zeros((t2.shape[0], 3, 3))
    triangles[:, :, :2] = t2
    outline = np.zeros((s2.shape[0], 3))
    outline[:, :2] = s2
    return triangles, outline


def surface_nets_3d(evaluate, lo, hi, cells: int = CELLS_3D):
    """(triangles (t, 3, 3), normals (t, 3, 3)) of ``phi = 0`` within [lo, hi] (3,).

    Surface nets (Gibson 1998) with the vertex of each crossed cell placed as in dual
    contouring (Ju et al. 2002): the point nearest, in least squares, to the tangent planes
    at the cell's edge crossings (normals ``grad phi``), pulled towards their mean
    (regularisation ``QEF_REG``) and kept inside the cell; sharp edges and corners stay sharp,
    flat faces flat. One quad per crossed grid edge; vertex normals ``grad phi``."""
    ax = _grid_axes(lo, hi, cells)
    phi = _phi_grid(evaluate, ax)
    inside = phi < 0.0
    ncell = np.array(phi.shape) - 1
    node = [np.asarray(a) for a in ax]
    quads, lin_all, pts_all = [], [], []
    for axis in range(3):
        lo_sl = [slice(None)] * 3
        hi_sl = [slice(None)] * 3
        lo_sl[axis], hi_sl[axis] = slice(0, -1), slice(1, None)
        pa, pb = phi[tuple(lo_sl)], phi[tuple(hi_sl)]
        crossed = inside[tuple(lo_sl)] != inside[tuple(hi_sl)]
        idx = np.argwhere(crossed)                    # edge start nodes (k, 3)
        if idx.size == 0:
            continue
        t = pa[crossed] / (pa[crossed] - pb[crossed])
        p = np.stack([node[c][idx[:, c]] for c in range(3)], axis=1)
        h = node[axis][idx[:, axis] + 1] - node[axis][idx[:, axis]]
        p[:, axis] += t * h
        # the four cells around the edge
        others = [c for c in range(3) if c != axis]
        around = []
        for da, db in ((0, 0), (-1, 0), (-1, -1), (0, -1)):
            cell = idx.copy()
            cell[:, others[0]] += da
            cell[:, others[1]] += db
            around.append(cell)
        for cell in around:
            ok = np.all((cell >= 0) & (cell < ncell), axis=1)
            lin_all.append(np.ravel_multi_index(cell[ok].T, tuple(ncell)))
            pts_all.append(p[ok])
        valid = np.all([np.all((cell >= 0) & (cell < ncell), axis=1) for cell in around],
                       axis=0)
        # (the winding is not used: the renderers light both sides, normals are grad phi)
        q = np.stack(around, axis=1)[valid]           # (k, 4, 3) cell indices
        quads.append(np.ravel_multi_index(q.reshape(-1, 3).T, tuple(ncell)).reshape(-1, 4))
    if not quads:
        return np.zeros((0, 3, 3)), np.zeros((0, 3, 3))
    lin = np.concatenate(lin_all)
    pts = np.concatenate(pts_all)
    _, gp = evaluate(pts)
    n = np.asarray(gp, np.float64)
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    cells_used, inv = np.unique(lin, return_inverse=True)
    m = cells_used.size
    count = np.bincount(inv, minlength=m).astype(np.float64)
    mass = np.stack([np.bincount(inv, pts[:, c], m) for c in range(3)], axis=1) / count[:, None]
    ata = np.zeros((m, 3, 3))
    np.add.at(ata, inv, n[:, :, None] * n[:, None, :])
    rhs = np.zeros((m, 3))
    np.add.at(rhs, inv, n * np.sum(n * (pts - mass[inv]), axis=1)[:, None])
    reg = QEF_REG * count[:, None, None] * np.eye(3)
    vert = mass + np.linalg.solve(ata + reg, rhs[..., None])[..., 0]
    # inside the cell
    ijk = np.stack(np.unravel_index(cells_used, tuple(ncell)), axis=1)
    clo = np.stack([node[c][ijk[:, c]] for c in range(3)], axis=1)
    chi = np.stack([node[c][ijk[:, c] + 1] for c in range(3)], axis=1)
    vert = np.clip(vert, clo, chi)
    q = np.searchsorted(cells_used, np.concatenate(quads))          # (k, 4) vertex numbers
    _, gr = evaluate(vert)
    gr = np.asarray(gr, np.float64)
    gr /= np.maximum(np.linalg.norm(gr, axis=1), 1e-300)[:, None]
    v, nv = vert[q], gr[q]                                          # (k, 4, 3)

    def bend(a, b, c, d):
        """cos of the angle between the normals of triangles abc and acd."""
        n1 = np.cross(v[:, b] - v[:, a], v[:, c] - v[:, a])
        n2 = np.cross(v[:, c] - v[:, a], v[:, d] - v[:, a])
        den = np.linalg.norm(n1, axis=1) * np.linalg.norm(n2, axis=1)
        return np.where(den > 0, np.sum(n1 * n2, axis=1) / np.maximum(den, 1e-300), 1.0)

    # split each quad along the diagonal that folds it least (a quad across a sharp edge
    # split the other way folds into a spike)
    other = bend(1, 2, 3, 0) > bend(0, 1, 2, 3)
    split = np.where(other[:, None], np.array([1, 2, 3, 0]), np.array([0, 1, 2, 3]))
    rows = np.arange(q.shape[0])[:, None]
    v, nv = v[rows, split], nv[rows, split]
    tri = np.concatenate([v[:, [0, 1, 2]], v[:, [0, 2, 3]]])
    nrm = np.concatenate([nv[:, [0, 1, 2]], nv[:, [0, 2, 3]]])
    # creases: a vertex on a sharp edge has the gradient of one of its faces; where that is
    # more than CREASE_DEG off the triangle's own normal, the triangle's normal shades it
    face = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(face, axis=1)
    ok = length > 0
    face[ok] /= length[ok, None]
    face *= np.where(np.sum(face * nrm.sum(axis=1), axis=1) < 0, -1.0, 1.0)[:, None]
    off = (np.sum(nrm * face[:, None, :], axis=2) < np.cos(np.radians(CREASE_DEG))) & \
        ok[:, None]
    nrm = np.where(off[..., None], face[:, None, :], nrm)
    return tri, nrm


def clipped(evaluate, lo, hi):
    """``evaluate`` of the shape intersected with the box [lo, hi]: ``max(phi, phi_box)``
    with the gradient of the one that is larger. An infinite body (a half-space floor) cut to
    the scene's box is a closed solid whose faces on the box are drawn too."""
    lo = np.asarray(lo, np.float64)
    hi = np.asarray(hi, np.float64)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)

    def ev(p):
        p = np.asarray(p, np.float64)
        phi, grad = evaluate(p)
        phi, grad = np.asarray(phi, np.float64), np.asarray(grad, np.float64)
        rel = p - centre
        q = np.abs(rel) - half
        out = np.maximum(q, 0.0)
        d_out = np.linalg.norm(out, axis=1)
        d = d_out + np.minimum(q.max(axis=1), 0.0)
        g = np.where(d_out[:, None] > 0, out / np.maximum(d_out, 1e-300)[:, None], 0.0)
        inner = d_out <= 0
        k = np.argmax(q, axis=1)
        g[np.flatnonzero(inner), k[inner]] = 1.0
        g *= np.where(rel < 0, -1.0, 1.0)
        box = d > phi
        return np.where(box, d, phi), np.where(box[:, None], g, grad)

    return ev


def _box_for(surfaces, b: int, scene_lo, scene_hi):
    d = surfaces.dim
    lo = np.array(surfaces.blo[b, :d], np.float64)
    hi = np.array(surfaces.bhi[b, :d], np.float64)
    off = np.asarray(surfaces.offset[b, :d], np.float64)
    # the scene box in the body frame (t = 0): world minus the offset now
    slo, shi = scene_lo[:d] - off, scene_hi[:d] - off
    lo = np.where(np.isfinite(lo), lo, slo)
    hi = np.where(np.isfinite(hi), hi, shi)
    lo, hi = np.maximum(lo, slo - (shi - slo)), np.minimum(hi, shi + (shi - slo))
    return lo, hi


def extract_surfaces(surfaces, state) -> tuple[RigidSurface, ...]:
    """The surfaces of a ``RigidSurfaces`` object in their body frame (offset zero).

    ``state``: the run's State (particle bounds for infinite bodies, body materials)."""
    d = int(surfaces.dim)
    x = np.asarray(state.x, np.float64)
    if x.shape[0]:
        plo, phi_ = x.min(axis=0), x.max(axis=0)
    else:
        plo, phi_ = np.zeros(d), np.ones(d)
    grow = MARGIN * max(float((phi_ - plo).max()), 1e-12)
    scene_lo, scene_hi = plo - grow, phi_ + grow
    out = []
    for b in range(int(surfaces.nb)):
        body = int(surfaces.bodies[b])
        mine = np.flatnonzero(np.asarray(state.body) == body)
        material = int(state.material[mine[0]]) if mine.size else -1
        lo, hi = _box_for(surfaces, b, scene_lo, scene_hi)
        grow = 1e-6 * float(np.max(hi - lo))
        evaluate = clipped(surfaces.programs[b].evaluate, lo - grow, hi + grow)
        if d == 2:
            tri, outline = contour_2d(evaluate, lo, hi)
            nrm = np.zeros_like(tri)
            nrm[:, :, 2] = 1.0
        else:
            tri, nrm = surface_nets_3d(evaluate, lo, hi)
            outline = np.zeros((0, 3))
        out.append(RigidSurface(
            name=str(surfaces.names[b]), role=str(surfaces.roles[b]), body=body,
            material=material, dim=d, triangles=_ro(tri), normals=_ro(nrm),
            outline=_ro(outline), offset=_ro(np.zeros(3), np.float64)))
    return tuple(out)


def rigid_surfaces(surfaces, state) -> tuple[RigidSurface, ...]:
    """The surfaces where the bodies are now (``surfaces.offset``); the extraction is done once
    per surfaces object and cached (a snapshot per batch costs a few small copies)."""
    if surfaces is None:
        return ()
    base = _CACHE.get(surfaces)
    if base is None:
        base = extract_surfaces(surfaces, state)
        _CACHE[surfaces] = base
    return tuple(s.moved(surfaces.offset[b]) for b, s in enumerate(base))


def moved_to(base: tuple[RigidSurface, ...], rigid: dict) -> tuple[RigidSurface, ...]:
    """``base`` surfaces moved to the offsets of a saved state's ``rigid`` arrays (replay of
    state files: ``rigid["offset"] (nb, 3)``, ``rigid["body"] (nb,)``); unchanged where the
    state has none."""
    off = rigid.get("offset") if rigid else None
    if off is None:
        return base
    off = np.asarray(off, np.float64)
    bodies = np.asarray(rigid.get("body", np.arange(off.shape[0])))
    out = []
    for s in base:
        k = np.flatnonzero(bodies == s.body)
        out.append(s.moved(off[k[0]]) if k.size else s)
    return tuple(out)


def symmetry_planes(spec) -> tuple[SymmetryPlane, ...]:
    """The project's ``symmetryPlanes`` as point and unit normal (3,) each."""
    try:
        planes = spec["symmetryPlanes"] or []
    except (KeyError, TypeError):
        return ()
    out = []
    for p in planes:
        point = np.zeros(3)
        normal = np.zeros(3)
        a = np.asarray(p["point"], np.float64).ravel()
        n = np.asarray(p["normal"], np.float64).ravel()
        point[:a.size], normal[:n.size] = a[:3], n[:3]
        length = float(np.linalg.norm(normal))
        if length > 0:
            out.append(SymmetryPlane(_ro(point, np.float64), _ro(normal / length, np.float64)))
    return tuple(out)


def plane_quad(plane: SymmetryPlane, lo, hi, dim: int, band: float = 0.0) -> np.ndarray:
    """(2, 3, 3) triangles of a symmetry plane drawn over the box [lo, hi] (3,) [m].

    3D: the rectangle of the plane that covers the box's projection onto it. 2D: the plane is
    a line in the x-y plane; a band of width ``band`` [m] on its far side (away from the
    material) along the part of the line within the box. The triangles wind counter-clockwise
    seen from the material's side (3D; 2D: from +z), so the renderers, culling back faces,
    draw a plane behind the material and never in front of it."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    n, p0 = plane.normal, plane.point
    if dim == 2:
        n2 = np.array([n[0], n[1], 0.0])
        t = np.array([-n2[1], n2[0], 0.0])
        corners = np.array([[x, y, 0.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
        s = (corners - p0) @ t
        a, b = p0 + s.min() * t, p0 + s.max() * t
        a2, b2 = a - band * n2, b - band * n2
        return np.array([[a, b, b2], [a, b2, a2]])
    # two tangents of the plane
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    su, sv = (corners - p0) @ u, (corners - p0) @ v
    q = [p0 + su.min() * u + sv.min() * v, p0 + su.max() * u + sv.min() * v,
         p0 + su.max() * u + sv.max() * v, p0 + su.min() * u + sv.max() * v]
    return np.array([[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
