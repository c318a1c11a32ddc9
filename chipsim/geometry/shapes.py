"""Constructive solid geometry evaluated on arrays of points (seed sections 4.1 and 6.3.1).

A ``Shape`` answers three questions about points ``p: (n, d) float64 [m]`` with ``d`` = 2 or 3:

- ``contains(p) -> (n,) bool``: is the point inside (the boundary counts as inside);
- ``sdf(p) -> (n,) float64 [m]``: signed distance, negative inside. Exact for the primitives,
  for translations, rotations and uniform scaling; for set operations the usual bound
  (``min`` for a union, ``max`` for an intersection, ``max(a, -b)`` for a difference), whose sign
  is always right and whose magnitude never exceeds the true distance outside the shape;
- ``bounds(d) -> (lo, hi)``: an axis-aligned box (arrays of length ``d``) that holds the shape;
  it may be larger than the shape, and it is infinite where the shape is (``HalfSpace``,
  ``Wedge``). Only shapes with finite bounds can be sampled.

Two and three dimensions
    A shape built from 3-component vectors works in both: on 2D points it is evaluated in the x-y
    plane with the z components of its parameters dropped (a Box gives its x-y rectangle, a
    Sphere its great circle, a Cylinder along z a circle, a Cylinder along x or y a rectangle).
    That is the plane-strain cross-section of the body. A shape built from 2-component vectors
    is 2D only; evaluating it on 3D points raises ``ValueError``.

Conventions
    Lengths in metres, angles in degrees. Rotations are active (they turn the shape, not the
    axes): ``Rotate(shape, a)`` with a scalar ``a`` turns about +z, counter-clockwise seen from +z
    (the only rotation with a 2D meaning); ``Rotate(shape, [ax, ay, az])`` applies Euler angles
    ``xyz`` about the fixed axes, first ``ax`` about x, then ``ay`` about y, then ``az`` about z,
    i.e. ``R = Rz(az) @ Ry(ay) @ Rx(ax)``; ``Rotate(shape, a, axis=[ux, uy, uz])`` turns by ``a``
    about the given axis (right-hand rule). All rotate about ``center`` (default: the origin).

Operators: ``a | b`` is ``Union(a, b)``, ``a & b`` is ``Intersection(a, b)``, ``a - b`` is
``Difference(a, b)``. Shapes are immutable; ``chipsim.geometry.csg_json`` reads and writes them
as JSON trees.
"""

from __future__ import annotations

import math
import operator

import numpy as np

__all__ = [
    "Shape",
    "Box",
    "Sphere",
    "Cylinder",
    "HalfSpace",
    "Wedge",
    "Union",
    "Intersection",
    "Difference",
    "Translate",
    "Rotate",
    "Scale",
    "Ripple",
    "Shell",
    "rotation_matrix",
]

_AXES = {"x": 0, "y": 1, "z": 2}
_BOTH = frozenset((2, 3))
_ONLY_2D = frozenset((2,))


# --------------------------------------------------------------------------------------------
# helpers


def _as_points(p) -> np.ndarray:
    """``p`` as a C-contiguous ``(n, d)`` float64 array, ``d`` in (2, 3); one point may be 1-D."""
    a = np.asarray(p, dtype=np.float64)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ValueError(f"points must be an (n, 2) or (n, 3) array, got shape {np.shape(p)}")
    return np.ascontiguousarray(a)


def _check_d(d) -> int:
    if d not in (2, 3):
        raise ValueError(f"dimension must be 2 or 3, got {d!r}")
    return int(d)


def _vec(name: str, v, lengths=(2, 3)) -> np.ndarray:
    """A finite 1-D float vector with one of the allowed lengths."""
    a = np.array(v, dtype=np.float64)
    if a.ndim != 1 or a.size not in lengths:
        want = " or ".join(str(n) for n in lengths)
        raise ValueError(f"{name} must have {want} components, got {v!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {v!r}")
    a.setflags(write=False)
    return a


def _num(name: str, v, positive: bool = False) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {v!r}") from None
    if isinstance(v, bool) or not math.isfinite(x):
        raise ValueError(f"{name} must be a finite number, got {v!r}")
    if positive and x <= 0.0:
        raise ValueError(f"{name} must be > 0, got {v!r}")
    return x


def _dims_of(*vectors) -> frozenset:
    """2D-only if any parameter vector has 2 components."""
    return _ONLY_2D if any(v.size == 2 for v in vectors) else _BOTH


def _axis(name: str, v) -> int:
    if v not in _AXES:
        raise ValueError(f"{name} must be 'x', 'y' or 'z', got {v!r}")
    return _AXES[v]


def _fmt(v) -> str:
    if isinstance(v, np.ndarray):
        return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"
    if isinstance(v, float):
        return f"{v:.6g}"
    return repr(v)


def _tolist(v):
    if isinstance(v, np.ndarray):
        return [float(x) for x in v]
    return float(v)


def _fields_json(fields) -> dict:
    """The JSON body of a transform from its ``(name, value)`` fields in order: numbers and
    vectors as floats, a child shape as its JSON."""
    return {k: v.to_json() if isinstance(v, Shape) else _tolist(v) for k, v in fields}


def _box_sdf(q: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Exact signed distance of an origin-centred box with half extents ``half`` (Quilez)."""
    e = np.abs(q) - half
    outside = np.sqrt(np.sum(np.maximum(e, 0.0) ** 2, axis=1))
    inside = np.minimum(np.max(e, axis=1), 0.0)
    return outside + inside


# --------------------------------------------------------------------------------------------
# base class


class Shape:
    """A set of points in 2D or 3D; see the module docstring for the contract."""

    #: dimensions the shape can be evaluated in (set by each class)
    dims: frozenset = _BOTH

    # public API: validate once, then the private methods recurse on clean arrays

    def contains(self, p) -> np.ndarray:
        """``(n,) bool``: True where the point ``p: (n, d) [m]`` is inside or on the boundary."""
        p = _as_points(p)
        self._require(p.shape[1])
        return np.asarray(self._contains(p), dtype=bool)

    def sdf(self, p) -> np.ndarray:
        """``(n,) float64 [m]``: signed distance of ``p: (n, d) [m]``, negative inside."""
        p = _as_points(p)
        self._require(p.shape[1])
        return np.asarray(self._sdf(p), dtype=np.float64)

    def bounds(self, d: int = 3) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)``: float arrays of length ``d`` [m] with the shape inside ``[lo, hi]``.

        May be larger than the shape; ``-inf`` / ``inf`` where the shape is unbounded.
        """
        d = _check_d(d)
        self._require(d)
        lo, hi = self._bounds(d)
        return np.array(lo, dtype=np.float64), np.array(hi, dtype=np.float64)

    def _require(self, d: int) -> None:
        if d not in self.dims:
            if self.dims == _ONLY_2D:
                why = "it is a 2D shape (it has 2-component vectors)"
            elif self.dims == frozenset((3,)):
                why = "it names the z axis, which only exists in 3D"
            else:
                why = "it mixes 2D-only and 3D-only parts"
            raise ValueError(f"{self!r} cannot be evaluated on {d}D points: {why}")

    # to implement

    def _contains(self, p: np.ndarray) -> np.ndarray:
        return self._sdf(p) <= 0.0

    def _sdf(self, p: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def _bounds(self, d: int):  # pragma: no cover - abstract
        raise NotImplementedError

    def to_json(self) -> dict:  # pragma: no cover - abstract
        """The shape as a JSON-ready CSG tree (see ``chipsim.geometry.csg_json``)."""
        raise NotImplementedError

    # operators and conveniences

    def __or__(self, other: Shape) -> Union:
        return Union(self, other)

    def __and__(self, other: Shape) -> Intersection:
        return Intersection(self, other)

    def __sub__(self, other: Shape) -> Difference:
        return Difference(self, other)

    def translated(self, offset) -> Translate:
        return Translate(self, offset)

    def rotated(self, angles_deg, axis=None, center=None) -> Rotate:
        return Rotate(self, angles_deg, axis=axis, center=center)

    def scaled(self, factor, center=None) -> Scale:
        return Scale(self, factor, center=center)

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}={_fmt(v)}" for k, v in self._repr_fields())
        return f"{type(self).__name__}({fields})"

    def _repr_fields(self):
        return ()


# --------------------------------------------------------------------------------------------
# primitives


class Box(Shape):
    """Axis-aligned box: ``|p - center| <= size / 2`` componentwise.

    ``center: (d,) [m]``, ``size: (d,) [m]`` (edge lengths, > 0), d = 2 or 3.
    """

    def __init__(self, center, size):
        self.center = _vec("Box center", center)
        self.size = _vec("Box size", size, lengths=(self.center.size,))
        if np.any(self.size <= 0.0):
            raise ValueError(f"Box size must be > 0 in every component, got {list(self.size)}")
        self.dims = _dims_of(self.center)

    def _contains(self, p):
        d = p.shape[1]
        return np.all(np.abs(p - self.center[:d]) <= 0.5 * self.size[:d], axis=1)

    def _sdf(self, p):
        d = p.shape[1]
        return _box_sdf(p - self.center[:d], 0.5 * self.size[:d])

    def _bounds(self, d):
        h = 0.5 * self.size[:d]
        return self.center[:d] - h, self.center[:d] + h

    def to_json(self):
        return {"box": {"center": _tolist(self.center), "size": _tolist(self.size)}}

    def _repr_fields(self):
        return (("center", self.center), ("size", self.size))


class Sphere(Shape):
    """Ball ``|p - center| <= radius`` (a disc in 2D). ``center: (d,) [m]``, ``radius > 0 [m]``."""

    def __init__(self, center, radius):
        self.center = _vec("Sphere center", center)
        self.radius = _num("Sphere radius", radius, positive=True)
        self.dims = _dims_of(self.center)

    def _sdf(self, p):
        d = p.shape[1]
        return np.sqrt(np.sum((p - self.center[:d]) ** 2, axis=1)) - self.radius

    def _bounds(self, d):
        return self.center[:d] - self.radius, self.center[:d] + self.radius

    def to_json(self):
        return {"sphere": {"center": _tolist(self.center), "radius": self.radius}}

    def _repr_fields(self):
        return (("center", self.center), ("radius", self.radius))


class Cylinder(Shape):
    """Solid circular cylinder with its axis along ``axis`` ("x", "y" or "z").

    ``center: (d,) [m]`` is the middle of the axis, ``radius > 0 [m]``, ``height > 0 [m]`` the
    length along the axis. In 2D a cylinder along z is the disc of ``radius``; along x or y it is
    the rectangle ``height`` long and ``2 * radius`` wide (its cut through the axis).
    """

    def __init__(self, center, radius, height, axis: str = "z"):
        self.center = _vec("Cylinder center", center)
        self.radius = _num("Cylinder radius", radius, positive=True)
        self.height = _num("Cylinder height", height, positive=True)
        self.axis = axis
        self._a = _axis("Cylinder axis", axis)
        self.dims = _dims_of(self.center)

    def _half(self, d):
        """Half extents of the 2D rectangle (axis x or y)."""
        h = np.full(d, self.radius)
        h[self._a] = 0.5 * self.height
        return h

    def _sdf(self, p):
        d = p.shape[1]
        q = p - self.center[:d]
        if d == 2:
            if self._a == 2:
                return np.sqrt(np.sum(q * q, axis=1)) - self.radius
            return _box_sdf(q, self._half(2))
        radial = [i for i in range(3) if i != self._a]
        dr = np.sqrt(q[:, radial[0]] ** 2 + q[:, radial[1]] ** 2) - self.radius
        da = np.abs(q[:, self._a]) - 0.5 * self.height
        e = np.stack([dr, da], axis=1)
        return np.sqrt(np.sum(np.maximum(e, 0.0) ** 2, axis=1)) + np.minimum(e.max(axis=1), 0.0)

    def _bounds(self, d):
        h = np.full(d, self.radius)
        if self._a < d:
            h[self._a] = 0.5 * self.height
        return self.center[:d] - h, self.center[:d] + h

    def to_json(self):
        return {
            "cylinder": {
                "center": _tolist(self.center),
                "radius": self.radius,
                "height": self.height,
                "axis": self.axis,
            }
        }

    def _repr_fields(self):
        return (("center", self.center), ("radius", self.radius), ("height", self.height),
                ("axis", self.axis))


class HalfSpace(Shape):
    """Half space ``(p - point) . normal <= 0``: the normal points out of the shape.

    ``point: (d,) [m]``, ``normal: (d,)`` (any non-zero length; normalised). In 2D the z
    components are dropped and the x-y part of the normal is normalised (it must not vanish).
    Unbounded: it can only be sampled when intersected with a finite shape.
    """

    def __init__(self, point, normal):
        self.point = _vec("HalfSpace point", point)
        n = _vec("HalfSpace normal", normal, lengths=(self.point.size,))
        length = float(np.linalg.norm(n))
        if length == 0.0:
            raise ValueError("HalfSpace normal must not be zero")
        self.normal = n / length
        self.normal.setflags(write=False)
        self.dims = _dims_of(self.point)

    def _n(self, d):
        n = self.normal[:d]
        length = float(np.linalg.norm(n))
        if length < 1e-12:
            raise ValueError(f"{self!r}: the normal is along z; the half space has no 2D meaning")
        return n / length

    def _sdf(self, p):
        d = p.shape[1]
        return (p - self.point[:d]) @ self._n(d)

    def _bounds(self, d):
        n = self._n(d)
        lo = np.full(d, -np.inf)
        hi = np.full(d, np.inf)
        nonzero = np.flatnonzero(np.abs(n) > 1e-15)
        if nonzero.size == 1:  # axis aligned: one finite side
            a = nonzero[0]
            if n[a] > 0:
                hi[a] = self.point[a]
            else:
                lo[a] = self.point[a]
        return lo, hi

    def to_json(self):
        return {"halfSpace": {"point": _tolist(self.point), "normal": _tolist(self.normal)}}

    def _repr_fields(self):
        return (("point", self.point), ("normal", self.normal))


class Wedge(Shape):
    """Infinite angular sector in the x-y plane (extruded along z in 3D).

    The points whose direction from ``apex`` (measured counter-clockwise from +x, in degrees)
    lies between ``angle1_deg`` and ``angle2_deg``, going counter-clockwise from ``angle1_deg``.
    The opening ``(angle2_deg - angle1_deg) mod 360`` must be in (0, 180) degrees, so the wedge
    is convex. ``apex: (d,) [m]`` (its z component is ignored). The sdf is exact: the distance
    to the nearer of the two bounding rays.

    ``edge_radius [m]`` (default 0: sharp) rounds the apex with a circular arc tangent to both
    faces (a cutting edge radius): the faces stay where they are, the edge is the arc of radius
    ``edge_radius`` centred on the bisector at ``edge_radius / sin(span / 2)`` from ``apex``.
    The rounded sector is the sharp sector eroded by ``edge_radius`` (the same sector with its
    apex at that centre) and grown back by it, so its sdf is exact too:
    ``sdf = sdf_sector(apex') - edge_radius`` (a convex set grown by a ball).
    """

    def __init__(self, apex, angle1_deg, angle2_deg, edge_radius=0.0):
        self.apex = _vec("Wedge apex", apex)
        self.angle1 = _num("Wedge angle1", angle1_deg)
        self.angle2 = _num("Wedge angle2", angle2_deg)
        self.edge_radius = _num("Wedge edge radius", edge_radius)
        if self.edge_radius < 0.0:
            raise ValueError(f"Wedge edge radius must be >= 0, got {edge_radius!r}")
        span = (self.angle2 - self.angle1) % 360.0
        if not 0.0 < span < 180.0:
            raise ValueError(
                f"Wedge opening (angle2 - angle1) mod 360 must be in (0, 180) degrees, got "
                f"{span:g} (angles {self.angle1:g}, {self.angle2:g})"
            )
        self.span = span
        a1 = math.radians(self.angle1)
        a2 = math.radians(self.angle1 + span)
        self._r1 = np.array([math.cos(a1), math.sin(a1)])
        self._r2 = np.array([math.cos(a2), math.sin(a2)])
        # the apex of the eroded sector: on the bisector, edge_radius / sin(span / 2) inside
        bis = math.radians(self.angle1 + 0.5 * span)
        shift = self.edge_radius / math.sin(math.radians(0.5 * span))
        self._apex2 = np.array([self.apex[0] + shift * math.cos(bis),
                                self.apex[1] + shift * math.sin(bis)])
        self.dims = _dims_of(self.apex)

    def _rel(self, p):
        return p[:, :2] - self._apex2

    def _inside_sector(self, v):
        c1 = self._r1[0] * v[:, 1] - self._r1[1] * v[:, 0]  # r1 x v >= 0: left of ray 1
        c2 = v[:, 0] * self._r2[1] - v[:, 1] * self._r2[0]  # v x r2 >= 0: right of ray 2
        return (c1 >= 0.0) & (c2 >= 0.0)

    def _contains(self, p):
        if self.edge_radius > 0.0:
            return self._sdf(p) <= 0.0
        return self._inside_sector(self._rel(p))

    def _sdf(self, p):
        v = self._rel(p)
        dist = None
        for r in (self._r1, self._r2):
            t = np.maximum(v @ r, 0.0)
            di = np.sqrt(np.sum((v - t[:, None] * r) ** 2, axis=1))
            dist = di if dist is None else np.minimum(dist, di)
        return np.where(self._inside_sector(v), -dist, dist) - self.edge_radius

    def _bounds(self, d):
        # the sector's directions cover [a1, a1 + span]; a side is finite where no direction
        # in that range points that way
        a = np.radians(self.angle1 + np.linspace(0.0, self.span, 721))
        c, s = np.cos(a), np.sin(a)
        lo = np.full(d, -np.inf)
        hi = np.full(d, np.inf)
        eps = 1e-12
        for axis, comp in ((0, c), (1, s)):
            if comp.min() >= -eps:
                lo[axis] = self.apex[axis]
            if comp.max() <= eps:
                hi[axis] = self.apex[axis]
        return lo, hi

    def to_json(self):
        body = {"apex": _tolist(self.apex), "angles": [self.angle1, self.angle2]}
        if self.edge_radius > 0.0:
            body["edgeRadius"] = self.edge_radius
        return {"wedge": body}

    def _repr_fields(self):
        f = (("apex", self.apex), ("angles", [self.angle1, self.angle2]))
        return f + ((("edge_radius", self.edge_radius),) if self.edge_radius > 0.0 else ())


# --------------------------------------------------------------------------------------------
# set operations


def _shapes(args, name, at_least) -> tuple:
    if len(args) == 1 and isinstance(args[0], (list, tuple)):
        args = tuple(args[0])
    if len(args) < at_least:
        raise ValueError(f"{name} needs at least {at_least} shape(s), got {len(args)}")
    for s in args:
        if not isinstance(s, Shape):
            raise TypeError(f"{name}: expected Shape objects, got {type(s).__name__}")
    return tuple(args)


def _common_dims(shapes) -> frozenset:
    dims = _BOTH
    for s in shapes:
        dims = dims & s.dims
    return dims


class _SetOperation(Shape):
    """Common part of Union, Intersection and Difference: a tuple of child shapes."""

    _key = ""
    _at_least = 1

    def __init__(self, *shapes):
        self.shapes = _shapes(shapes, type(self).__name__, self._at_least)
        self.dims = _common_dims(self.shapes)

    def to_json(self):
        return {self._key: [s.to_json() for s in self.shapes]}

    def __repr__(self):
        return f"{type(self).__name__}({', '.join(repr(s) for s in self.shapes)})"


class _Fold(_SetOperation):
    """Union and Intersection: the children folded with one rule. ``_join``: how two
    ``_contains`` masks combine (``operator.or_`` / ``and_``); ``_pick``, ``_other``: the
    reduction of the children's sdf and lower bounds, and of their upper bounds (``np.min`` /
    ``np.max``)."""

    _join = staticmethod(operator.or_)
    _pick = staticmethod(np.min)
    _other = staticmethod(np.max)

    def _contains(self, p):
        out = self.shapes[0]._contains(p)
        for s in self.shapes[1:]:
            out = self._join(out, s._contains(p))
        return out

    def _sdf(self, p):
        return self._pick([s._sdf(p) for s in self.shapes], axis=0)

    def _bounds(self, d):
        b = [s._bounds(d) for s in self.shapes]
        return self._pick([x[0] for x in b], axis=0), self._other([x[1] for x in b], axis=0)


class Union(_Fold):
    """Points in any of the shapes; sdf = min of the children's sdf. Bounds: the box around all."""

    _key = "union"

    def __or__(self, other):
        return Union(*self.shapes, other)


class Intersection(_Fold):
    """Points in all of the shapes; sdf = max of the children's sdf. Bounds: the common box."""

    _key = "intersection"
    _join = staticmethod(operator.and_)
    _pick = staticmethod(np.max)
    _other = staticmethod(np.min)

    def __and__(self, other):
        return Intersection(*self.shapes, other)


class Difference(_SetOperation):
    """Points in the first shape and in none of the others; sdf = max(a, -b1, -b2, ...).

    Bounds are the first shape's.
    """

    _key = "difference"
    _at_least = 2

    def _contains(self, p):
        out = self.shapes[0]._contains(p)
        for s in self.shapes[1:]:
            out = out & ~s._contains(p)
        return out

    def _sdf(self, p):
        return np.max([self.shapes[0]._sdf(p)] + [-s._sdf(p) for s in self.shapes[1:]], axis=0)

    def _bounds(self, d):
        return self.shapes[0]._bounds(d)


# --------------------------------------------------------------------------------------------
# transforms


class Translate(Shape):
    """The shape moved by ``offset: (d,) [m]``."""

    def __init__(self, shape: Shape, offset):
        self.shape = _shapes((shape,), "Translate", 1)[0]
        self.offset = _vec("Translate offset", offset)
        self.dims = shape.dims & _dims_of(self.offset)

    def _sdf(self, p):
        return self.shape._sdf(p - self.offset[: p.shape[1]])

    def _contains(self, p):
        return self.shape._contains(p - self.offset[: p.shape[1]])

    def _bounds(self, d):
        lo, hi = self.shape._bounds(d)
        return lo + self.offset[:d], hi + self.offset[:d]

    def to_json(self):
        return {"translate": {"offset": _tolist(self.offset), "shape": self.shape.to_json()}}

    def _repr_fields(self):
        return (("offset", self.offset), ("shape", self.shape))


def rotation_matrix(angles_deg, axis=None) -> np.ndarray:
    """3x3 active rotation matrix, the convention of ``Rotate``.

    - scalar ``angles_deg``, no axis: about +z;
    - ``[ax, ay, az]``, no axis: Euler xyz about the fixed axes, ``Rz(az) @ Ry(ay) @ Rx(ax)``;
    - scalar ``angles_deg`` with ``axis: (3,)``: about that axis (right-hand rule).

    Entries below 1e-14 in magnitude are set to zero, so that quarter turns are exact
    permutations.
    """
    a = np.asarray(angles_deg, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"rotation angles must be finite, got {angles_deg!r}")
    if axis is not None:
        if a.ndim != 0:
            raise ValueError("with an axis, the rotation angle must be one number (degrees)")
        u = _vec("rotation axis", axis, lengths=(3,))
        n = float(np.linalg.norm(u))
        if n == 0.0:
            raise ValueError("rotation axis must not be zero")
        u = u / n
        t = math.radians(float(a))
        k = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
        r = np.eye(3) + math.sin(t) * k + (1.0 - math.cos(t)) * (k @ k)
    else:
        if a.ndim == 0:
            a = np.array([0.0, 0.0, float(a)])
        if a.shape != (3,):
            raise ValueError(
                f"rotation angles must be one number (about z) or three (Euler xyz), got "
                f"{angles_deg!r}"
            )
        cx, cy, cz = np.cos(np.radians(a))
        sx, sy, sz = np.sin(np.radians(a))
        rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
        ry = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
        rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
        r = rz @ ry @ rx
    r[np.abs(r) < 1e-14] = 0.0
    return r


def _affine_bounds(m: np.ndarray, lo, hi, shift):
    """Bounds of ``{m @ x + shift : lo <= x <= hi}`` by interval arithmetic (infinite-safe)."""
    d = len(lo)
    out_lo = np.array(shift, dtype=np.float64)
    out_hi = np.array(shift, dtype=np.float64)
    for i in range(d):
        for j in range(d):
            c = m[i, j]
            if c == 0.0:
                continue
            a, b = c * lo[j], c * hi[j]
            out_lo[i] += min(a, b)
            out_hi[i] += max(a, b)
    return out_lo, out_hi


class Rotate(Shape):
    """The shape turned about ``center`` (default origin); convention in ``rotation_matrix``.

    ``angles_deg``: one number (about z) or ``[ax, ay, az]`` (Euler xyz, degrees); ``axis``:
    optional ``(3,)`` axis for a single angle. In 2D only rotations about z are allowed.
    Bounds are the box around the turned bounds (larger than the shape in general).
    """

    def __init__(self, shape: Shape, angles_deg=0.0, axis=None, center=None):
        self.shape = _shapes((shape,), "Rotate", 1)[0]
        a = np.asarray(angles_deg, dtype=np.float64)
        self.angles = float(a) if a.ndim == 0 else _vec("Rotate angles", a, lengths=(3,))
        self.axis = None if axis is None else _vec("Rotate axis", axis, lengths=(3,))
        self.center = None if center is None else _vec("Rotate center", center)
        self.matrix = rotation_matrix(self.angles, self.axis)
        self.matrix.setflags(write=False)
        self.dims = shape.dims & (_BOTH if center is None else _dims_of(self.center))

    def _m(self, d):
        r = self.matrix
        if d == 2:
            if abs(r[2, 2] - 1.0) > 1e-12 or np.any(np.abs(r[:2, 2]) > 1e-12) \
                    or np.any(np.abs(r[2, :2]) > 1e-12):
                raise ValueError(f"{self!r} turns out of the x-y plane; it has no 2D meaning")
            return r[:2, :2]
        return r

    def _c(self, d):
        return np.zeros(d) if self.center is None else self.center[:d]

    def _local(self, p):
        d = p.shape[1]
        c = self._c(d)
        return (p - c) @ self._m(d) + c  # rows: R^T (p - c) + c

    def _sdf(self, p):
        return self.shape._sdf(self._local(p))

    def _contains(self, p):
        return self.shape._contains(self._local(p))

    def _bounds(self, d):
        lo, hi = self.shape._bounds(d)
        c = self._c(d)
        return _affine_bounds(self._m(d), lo - c, hi - c, c)

    def to_json(self):
        return {"rotate": _fields_json(self._repr_fields())}

    def _repr_fields(self):
        f = [("angles", self.angles)]
        if self.axis is not None:
            f.append(("axis", self.axis))
        if self.center is not None:
            f.append(("center", self.center))
        return f + [("shape", self.shape)]


class Scale(Shape):
    """The shape stretched by ``factor`` (a number or per-axis ``(d,)``, all > 0) about ``center``.

    The sdf is exact for a uniform factor (``f * sdf(p / f)``); for per-axis factors it is the
    bound ``min(f) * sdf(p / f)`` (right sign, never more than the true distance).
    """

    def __init__(self, shape: Shape, factor, center=None):
        self.shape = _shapes((shape,), "Scale", 1)[0]
        f = np.asarray(factor, dtype=np.float64)
        if f.ndim == 0:
            self.factor = _num("Scale factor", float(f), positive=True)
        else:
            self.factor = _vec("Scale factor", f)
            if np.any(self.factor <= 0.0):
                raise ValueError(f"Scale factor must be > 0 in every component, got {factor!r}")
        self.center = None if center is None else _vec("Scale center", center)
        dims = shape.dims
        if isinstance(self.factor, np.ndarray):
            dims = dims & _dims_of(self.factor)
        if self.center is not None:
            dims = dims & _dims_of(self.center)
        self.dims = dims

    def _f(self, d):
        if isinstance(self.factor, float):
            return np.full(d, self.factor)
        return self.factor[:d]

    def _c(self, d):
        return np.zeros(d) if self.center is None else self.center[:d]

    def _local(self, p):
        d = p.shape[1]
        c = self._c(d)
        return (p - c) / self._f(d) + c

    def _sdf(self, p):
        return float(self._f(p.shape[1]).min()) * self.shape._sdf(self._local(p))

    def _contains(self, p):
        return self.shape._contains(self._local(p))

    def _bounds(self, d):
        lo, hi = self.shape._bounds(d)
        c, f = self._c(d), self._f(d)
        return (lo - c) * f + c, (hi - c) * f + c

    def to_json(self):
        return {"scale": _fields_json(self._repr_fields())}

    def _repr_fields(self):
        f = [("factor", self.factor)]
        if self.center is not None:
            f.append(("center", self.center))
        return f + [("shape", self.shape)]


# --------------------------------------------------------------------------------------------
# surface operations


class Ripple(Shape):
    """A sine wave on the top face of a shape (seed 4.6, ``workpieceRippleAmplitude/Frequency``).

    With ``H`` the top of the shape's bounds along ``up`` and ``s`` the coordinate along
    ``axis_along``, the top face becomes ``H + amplitude * sin(2 pi frequency s)``:

    - where the sine is positive, points above ``H`` up to the wave are added, if the point
      straight below them on the plane ``up = H`` lies in the shape (the crest stands on the
      top face);
    - where it is negative, points of the shape above the wave are removed.

    ``amplitude [m]`` (any sign), ``frequency [1/m]`` (spatial: ``frequency * L`` waves over a
    length ``L``). Meant for shapes with a flat top at their bounds (a box workpiece); for a
    shape whose bounds are loose the top plane can lie above the body. The sdf has the right
    sign; its magnitude is a bound (``(up - wave) / sqrt(1 + (2 pi f A)^2)`` against the wave,
    the shape's sdf on the top plane inside a crest).
    """

    def __init__(self, shape: Shape, amplitude, frequency, axis_along: str = "x", up: str = "y"):
        self.shape = _shapes((shape,), "Ripple", 1)[0]
        self.amplitude = _num("Ripple amplitude", amplitude)
        self.frequency = _num("Ripple frequency", frequency)
        self.axis_along = axis_along
        self.up = up
        self._s = _axis("Ripple axis_along", axis_along)
        self._u = _axis("Ripple up", up)
        if self._s == self._u:
            raise ValueError(f"Ripple axis_along and up must differ, both are {up!r}")
        # an axis named "z" exists only in 3D
        self.dims = shape.dims if max(self._s, self._u) < 2 else shape.dims & frozenset((3,))

    def _top(self, d):
        lo, hi = self.shape._bounds(d)
        top = float(hi[self._u])
        if not math.isfinite(top):
            raise ValueError(f"{self!r}: the shape has no finite top along {self.up!r}")
        extent = float(hi[self._u] - lo[self._u])
        tol = 1e-9 * (extent if math.isfinite(extent) and extent > 0 else max(abs(top), 1.0))
        return top, tol

    def _wave(self, p):
        return self.amplitude * np.sin(2.0 * math.pi * self.frequency * p[:, self._s])

    def _split(self, p):
        top, tol = self._top(p.shape[1])
        high = p[:, self._u] > top
        q = p[high].copy()
        q[:, self._u] = top - tol  # just under the top face
        return top, high, q

    def _contains(self, p):
        top, high, q = self._split(p)
        inside = np.zeros(len(p), dtype=bool)
        low = ~high
        inside[low] = self.shape._contains(p[low])
        inside[high] = self.shape._contains(q)
        return inside & (p[:, self._u] <= top + self._wave(p))

    def _sdf(self, p):
        top, high, q = self._split(p)
        s = np.empty(len(p))
        low = ~high
        s[low] = self.shape._sdf(p[low])
        s[high] = self.shape._sdf(q)
        lip = math.sqrt(1.0 + (2.0 * math.pi * self.frequency * self.amplitude) ** 2)
        below = (p[:, self._u] - top - self._wave(p)) / lip
        return np.maximum(s, below)

    def _bounds(self, d):
        lo, hi = self.shape._bounds(d)
        hi = np.array(hi, dtype=np.float64)
        hi[self._u] += abs(self.amplitude)
        return lo, hi

    def to_json(self):
        return {
            "ripple": {
                "amplitude": self.amplitude,
                "frequency": self.frequency,
                "axisAlong": self.axis_along,
                "up": self.up,
                "shape": self.shape.to_json(),
            }
        }

    def _repr_fields(self):
        return (("amplitude", self.amplitude), ("frequency", self.frequency),
                ("axis_along", self.axis_along), ("up", self.up), ("shape", self.shape))


class Shell(Shape):
    """Carve-out: the part of a shape within ``thickness [m]`` of its surface.

    Defined with the shape's sdf: ``-thickness <= sdf <= 0`` (exact for primitives; for set
    operations the sdf is a bound, so near concave joins the shell can be thicker). sdf of the
    shell: ``max(sdf, -sdf - thickness)``. Bounds are the shape's.
    """

    def __init__(self, shape: Shape, thickness):
        self.shape = _shapes((shape,), "Shell", 1)[0]
        self.thickness = _num("Shell thickness", thickness, positive=True)
        self.dims = shape.dims

    def _sdf(self, p):
        s = self.shape._sdf(p)
        return np.maximum(s, -s - self.thickness)

    def _contains(self, p):
        s = self.shape._sdf(p)
        return (s <= 0.0) & (s >= -self.thickness)

    def _bounds(self, d):
        return self.shape._bounds(d)

    def to_json(self):
        return {"shell": {"thickness": self.thickness, "shape": self.shape.to_json()}}

    def _repr_fields(self):
        return (("thickness", self.thickness), ("shape", self.shape))
