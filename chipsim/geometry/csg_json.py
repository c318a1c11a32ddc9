"""CSG trees in JSON: ``shape_from_json`` (strict, errors name the key path) and ``shape_to_json``.

A tree node is an object with exactly one key, the shape name; keys are camelCase like the
seed's project files. Lengths in metres, angles in degrees, frequencies in 1/m. A vector has 3
numbers (2 are accepted for 2D-only shapes; a node's vectors all have the same length).
``[...]`` marks optional keys and their defaults.

```
{"box":          {"center": vec, "size": vec}}                          size > 0
{"sphere":       {"center": vec, "radius": r}}                          r > 0
{"cylinder":     {"center": vec, "radius": r, "height": h, ["axis": "z"]}}   axis "x" | "y" | "z"
{"halfSpace":    {"point": vec, "normal": vec}}         inside: (p - point) . normal <= 0
{"wedge":        {"apex": vec, "angles": [a1, a2], ["edgeRadius": 0]}}
                 0 < (a2 - a1) mod 360 < 180; edgeRadius >= 0 rounds the apex (an arc
                 tangent to both faces)
{"union":        [tree, tree, ...]}                     at least one
{"intersection": [tree, tree, ...]}                     at least one
{"difference":   [tree, tree, ...]}                     the first minus all others; at least two
{"translate":    {"offset": vec, "shape": tree}}
{"rotate":       {"angles": a | [ax, ay, az], ["axis": vec3], ["center": vec], "shape": tree}}
                 a: about z; [ax, ay, az]: Euler xyz about fixed axes; with axis: a about axis
{"scale":        {"factor": f | vec, ["center": vec], "shape": tree}}   f > 0
{"ripple":       {"amplitude": A, "frequency": f, ["axisAlong": "x"], ["up": "y"], "shape": tree}}
{"shell":        {"thickness": t, "shape": tree}}                      t > 0
```

Errors are ``ProjectError(message, key=path)`` with paths like
``bodies[0].geometry.union[1].sphere.radius``; the caller passes the path of the tree as
``key`` and adds the file name (``ProjectError.located``).
"""

from __future__ import annotations

import json
import math

from chipsim.errors import ProjectError, did_you_mean
from chipsim.geometry import shapes as g

__all__ = ["shape_from_json", "shape_to_json", "SHAPE_NAMES"]


def shape_to_json(shape: g.Shape) -> dict:
    """The JSON tree (plain dicts, lists, floats, strings) of ``shape``; inverse of
    ``shape_from_json`` in behaviour."""
    if not isinstance(shape, g.Shape):
        raise TypeError(f"expected a Shape, got {type(shape).__name__}")
    return shape.to_json()


def shape_from_json(obj, key: str = "geometry", dim: int | None = None) -> g.Shape:
    """Build the ``Shape`` of the JSON tree ``obj`` (already parsed by ``json``).

    ``key``: the JSON path of ``obj`` in its file, the prefix of every error path.
    ``dim``: if 3, every vector must have 3 components; if 2 or None, 2 or 3.
    Raises ``ProjectError`` naming the offending key.
    """
    if dim not in (None, 2, 3):
        raise ValueError(f"dim must be None, 2 or 3, got {dim!r}")
    return _node(obj, key, dim)


# --------------------------------------------------------------------------------------------
# value readers


def _got(v) -> str:
    try:
        text = json.dumps(v, ensure_ascii=False, allow_nan=True)
    except (TypeError, ValueError):
        text = repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _number(v, path: str, positive: bool = False) -> float:
    if not _is_number(v):
        raise ProjectError(f"expected a number, got {_got(v)}", key=path)
    x = float(v)
    if not math.isfinite(x):
        raise ProjectError(f"expected a finite number, got {_got(v)}", key=path)
    if positive and x <= 0.0:
        raise ProjectError(f"must be > 0, got {_got(v)}", key=path)
    return x


def _vector(v, path: str, dim, length=None, positive=False, what="numbers") -> list:
    """A list of 2 or 3 finite numbers (exactly ``length`` if given, 3 when dim is 3)."""
    if length is not None:
        allowed = (length,)
    elif dim == 3:
        allowed = (3,)
    else:
        allowed = (2, 3)
    want = " or ".join(str(n) for n in allowed)
    if not isinstance(v, list):
        raise ProjectError(f"expected a list of {want} {what}, got {_got(v)}", key=path)
    if len(v) not in allowed:
        extra = " (the scene is 3D)" if dim == 3 and len(v) == 2 else ""
        raise ProjectError(
            f"expected a list of {want} {what}, got {len(v)}: {_got(v)}{extra}", key=path
        )
    return [_number(x, f"{path}[{i}]", positive=positive) for i, x in enumerate(v)]


def _axis(v, path: str) -> str:
    if v not in ("x", "y", "z"):
        raise ProjectError(f'expected one of "x", "y", "z", got {_got(v)}', key=path)
    return v


def _fields(body, path: str, name: str, required: tuple, optional: tuple = ()) -> dict:
    """Check that ``body`` is an object with the required keys and no others."""
    if not isinstance(body, dict):
        raise ProjectError(
            f"expected an object with {', '.join(required)}, got {_got(body)}", key=path
        )
    allowed = required + optional
    for k in body:
        if k not in allowed:
            more = did_you_mean(k, allowed)
            raise ProjectError(
                f"unknown key {k!r} for {name}{more}; allowed: {', '.join(allowed)}",
                key=_join(path, str(k)),
            )
    for k in required:
        if k not in body:
            raise ProjectError(
                f"missing key ({name} needs {', '.join(required)})", key=_join(path, k)
            )
    return body


def _build(path: str, make):
    """Run a geometry constructor; its ValueError becomes a ProjectError at ``path``."""
    try:
        return make()
    except ValueError as err:
        raise ProjectError(str(err), key=path) from None


# --------------------------------------------------------------------------------------------
# node parsers: (body, path of the body, dim) -> Shape


def _box(body, path, dim):
    b = _fields(body, path, "box", ("center", "size"))
    c = _vector(b["center"], _join(path, "center"), dim)
    size = _vector(b["size"], _join(path, "size"), dim, length=len(c), positive=True)
    return _build(path, lambda: g.Box(c, size))


def _sphere(body, path, dim):
    b = _fields(body, path, "sphere", ("center", "radius"))
    c = _vector(b["center"], _join(path, "center"), dim)
    r = _number(b["radius"], _join(path, "radius"), positive=True)
    return _build(path, lambda: g.Sphere(c, r))


def _cylinder(body, path, dim):
    b = _fields(body, path, "cylinder", ("center", "radius", "height"), ("axis",))
    c = _vector(b["center"], _join(path, "center"), dim)
    r = _number(b["radius"], _join(path, "radius"), positive=True)
    h = _number(b["height"], _join(path, "height"), positive=True)
    axis = _axis(b.get("axis", "z"), _join(path, "axis"))
    return _build(path, lambda: g.Cylinder(c, r, h, axis))


def _half_space(body, path, dim):
    b = _fields(body, path, "halfSpace", ("point", "normal"))
    point = _vector(b["point"], _join(path, "point"), dim)
    normal = _vector(b["normal"], _join(path, "normal"), dim, length=len(point))
    if not any(normal):
        raise ProjectError("the normal must not be zero", key=_join(path, "normal"))
    return _build(path, lambda: g.HalfSpace(point, normal))


def _wedge(body, path, dim):
    b = _fields(body, path, "wedge", ("apex", "angles"), ("edgeRadius",))
    apex = _vector(b["apex"], _join(path, "apex"), dim)
    angles = _vector(b["angles"], _join(path, "angles"), None, length=2, what="angles in degrees")
    span = (angles[1] - angles[0]) % 360.0
    if not 0.0 < span < 180.0:
        raise ProjectError(
            f"the wedge opens {span:g} degrees counter-clockwise from {angles[0]:g} to "
            f"{angles[1]:g}; it must open more than 0 and less than 180 degrees",
            key=_join(path, "angles"),
        )
    radius = _number(b.get("edgeRadius", 0.0), _join(path, "edgeRadius"))
    if radius < 0.0:
        raise ProjectError(f"must be >= 0, got {_got(b['edgeRadius'])}",
                           key=_join(path, "edgeRadius"))
    return _build(path, lambda: g.Wedge(apex, angles[0], angles[1], edge_radius=radius))


def _set_op(cls, name, at_least):
    def parse(body, path, dim):
        if not isinstance(body, list):
            raise ProjectError(f"expected a list of shapes, got {_got(body)}", key=path)
        if len(body) < at_least:
            raise ProjectError(
                f"{name} needs at least {at_least} shape{'s' if at_least > 1 else ''}, "
                f"got {len(body)}",
                key=path,
            )
        shapes = [_node(item, f"{path}[{i}]", dim) for i, item in enumerate(body)]
        return _build(path, lambda: cls(*shapes))

    return parse


def _translate(body, path, dim):
    b = _fields(body, path, "translate", ("offset", "shape"))
    offset = _vector(b["offset"], _join(path, "offset"), dim)
    shape = _node(b["shape"], _join(path, "shape"), dim)
    return _build(path, lambda: g.Translate(shape, offset))


def _rotate(body, path, dim):
    b = _fields(body, path, "rotate", ("angles", "shape"), ("axis", "center"))
    kpath = _join(path, "angles")
    axis = None
    if "axis" in b:
        axis = _vector(b["axis"], _join(path, "axis"), None, length=3)
        if not any(axis):
            raise ProjectError("the axis must not be zero", key=_join(path, "axis"))
        angles = _number(b["angles"], kpath)
    elif isinstance(b["angles"], list):
        angles = _vector(b["angles"], kpath, None, length=3, what="angles in degrees (Euler xyz)")
    else:
        angles = _number(b["angles"], kpath)
    center = None
    if "center" in b:
        center = _vector(b["center"], _join(path, "center"), dim)
    shape = _node(b["shape"], _join(path, "shape"), dim)
    return _build(path, lambda: g.Rotate(shape, angles, axis=axis, center=center))


def _scale(body, path, dim):
    b = _fields(body, path, "scale", ("factor", "shape"), ("center",))
    kpath = _join(path, "factor")
    if isinstance(b["factor"], list):
        factor = _vector(b["factor"], kpath, dim, positive=True)
    else:
        factor = _number(b["factor"], kpath, positive=True)
    center = None
    if "center" in b:
        center = _vector(b["center"], _join(path, "center"), dim)
    shape = _node(b["shape"], _join(path, "shape"), dim)
    return _build(path, lambda: g.Scale(shape, factor, center=center))


def _ripple(body, path, dim):
    b = _fields(body, path, "ripple", ("amplitude", "frequency", "shape"), ("axisAlong", "up"))
    amplitude = _number(b["amplitude"], _join(path, "amplitude"))
    frequency = _number(b["frequency"], _join(path, "frequency"))
    along = _axis(b.get("axisAlong", "x"), _join(path, "axisAlong"))
    up = _axis(b.get("up", "y"), _join(path, "up"))
    if along == up:
        raise ProjectError(f'axisAlong and up must differ, both are "{up}"', key=_join(path, "up"))
    shape = _node(b["shape"], _join(path, "shape"), dim)
    return _build(path, lambda: g.Ripple(shape, amplitude, frequency, along, up))


def _shell(body, path, dim):
    b = _fields(body, path, "shell", ("thickness", "shape"))
    t = _number(b["thickness"], _join(path, "thickness"), positive=True)
    shape = _node(b["shape"], _join(path, "shape"), dim)
    return _build(path, lambda: g.Shell(shape, t))


_PARSERS = {
    "box": _box,
    "sphere": _sphere,
    "cylinder": _cylinder,
    "halfSpace": _half_space,
    "wedge": _wedge,
    "union": _set_op(g.Union, "union", 1),
    "intersection": _set_op(g.Intersection, "intersection", 1),
    "difference": _set_op(g.Difference, "difference", 2),
    "translate": _translate,
    "rotate": _rotate,
    "scale": _scale,
    "ripple": _ripple,
    "shell": _shell,
}

#: the shape names a tree node may use
SHAPE_NAMES = tuple(_PARSERS)


def _node(obj, path: str, dim) -> g.Shape:
    if not isinstance(obj, dict) or len(obj) != 1:
        if isinstance(obj, dict) and len(obj) > 1:
            names = ", ".join(repr(k) for k in obj)
            msg = (f"a shape is an object with exactly one key (the shape name), got {names}; "
                   'combine shapes with {"union": [...]}')
        elif isinstance(obj, dict):
            msg = 'expected a shape like {"box": {...}}, got an empty object'
        else:
            msg = f'expected a shape like {{"box": {{...}}}}, got {_got(obj)}'
        raise ProjectError(msg, key=path)
    (name, body), = obj.items()
    parser = _PARSERS.get(name)
    if parser is None:
        lowered = {k.lower(): k for k in _PARSERS}
        more = did_you_mean(name, SHAPE_NAMES, cutoff=0.5)
        if not more and str(name).lower() in lowered:
            more = did_you_mean(lowered[str(name).lower()], SHAPE_NAMES)
        raise ProjectError(
            f"unknown shape {name!r}{more}; shapes: {', '.join(SHAPE_NAMES)}", key=path
        )
    return parser(body, _join(path, name), dim)
