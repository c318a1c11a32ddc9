"""CSG shapes (chipsim.generator.geometry) and their JSON form (chipsim.generator.csg_json).

Known answers: exact signed distances at chosen points, set operations on points, transforms
against shapes built directly, the ripple's top surface against the sine, JSON errors by path.
"""

import json
import math

import numpy as np
import pytest

from chipsim.errors import ProjectError
from chipsim.generator.csg_json import shape_from_json, shape_to_json
from chipsim.generator.geometry import (
    Box,
    Cylinder,
    Difference,
    HalfSpace,
    Intersection,
    Ripple,
    Rotate,
    Scale,
    Shell,
    Sphere,
    Translate,
    Union,
    Wedge,
    rotation_matrix,
)
from chipsim.generator.sampling import sample

RNG = np.random.default_rng(7)


def random_points(lo, hi, n=4000, d=3):
    return np.asarray(lo) + RNG.random((n, d)) * (np.asarray(hi) - np.asarray(lo))


# ---------------------------------------------------------------------------------- primitives


def test_box_sdf_exact_at_chosen_points():
    b = Box([1.0, 2.0, 3.0], [2.0, 4.0, 6.0])  # x in [0, 2], y in [0, 4], z in [0, 6]
    p = np.array([
        [1.0, 2.0, 3.0],   # centre: nearest face x at 1
        [3.0, 2.0, 3.0],   # 1 beyond the x face
        [3.0, 5.0, 3.0],   # beyond an edge: sqrt(1 + 1)
        [3.0, 6.0, 8.0],   # beyond a corner: sqrt(1 + 4 + 4)
        [0.5, 2.0, 3.0],   # inside, 0.5 from x = 0
        [2.0, 2.0, 3.0],   # on a face
    ])
    np.testing.assert_allclose(b.sdf(p), [-1.0, 1.0, math.sqrt(2), 3.0, -0.5, 0.0], atol=1e-15)
    np.testing.assert_array_equal(b.contains(p), [True, False, False, False, True, True])
    lo, hi = b.bounds(3)
    np.testing.assert_array_equal(lo, [0, 0, 0])
    np.testing.assert_array_equal(hi, [2, 4, 6])
    # 2D: the x-y rectangle
    np.testing.assert_allclose(b.sdf([[3.0, 5.0], [1.0, 0.5]]), [math.sqrt(2), -0.5])
    np.testing.assert_array_equal(b.bounds(2)[1], [2, 4])


def test_sphere_and_circle_sdf():
    s = Sphere([0.0, 0.0, 1.0], 2.0)
    np.testing.assert_allclose(s.sdf([[0, 0, 1], [3, 4, 1], [0, 0, -1]]), [-2.0, 3.0, 0.0])
    # 2D: the disc of the same radius about (0, 0)
    np.testing.assert_allclose(s.sdf([[3.0, 4.0], [1.0, 0.0]]), [3.0, -1.0])


def test_cylinder_sdf_3d_and_2d():
    c = Cylinder([0.0, 0.0, 0.0], 1.0, 4.0, axis="z")  # r = 1, z in [-2, 2]
    p = np.array([[0, 0, 0], [3, 0, 0], [0, 0, 5], [4, 0, 6], [0.5, 0, 1.9]], float)
    np.testing.assert_allclose(c.sdf(p), [-1.0, 2.0, 3.0, 5.0, -0.1], atol=1e-12)
    cx = Cylinder([0.0, 0.0, 0.0], 1.0, 4.0, axis="x")  # axis along x
    np.testing.assert_allclose(cx.sdf([[0, 0, 3], [3, 0, 0]]), [2.0, 1.0])
    lo, hi = cx.bounds(3)
    np.testing.assert_array_equal(hi, [2, 1, 1])
    # 2D: along z a disc, along x a 4 x 2 rectangle
    np.testing.assert_allclose(c.sdf([[2.0, 0.0]]), [1.0])
    np.testing.assert_allclose(cx.sdf([[2.5, 0.0], [0.0, 1.5], [0.0, 0.0]]), [0.5, 0.5, -1.0])
    np.testing.assert_array_equal(cx.bounds(2)[1], [2, 1])


def test_half_space():
    h = HalfSpace([0.0, 1.0, 0.0], [0.0, 2.0, 0.0])  # y <= 1
    np.testing.assert_allclose(h.sdf([[5, 3, 1], [0, -1, 0]]), [2.0, -2.0])
    lo, hi = h.bounds(3)
    assert hi[1] == 1.0 and np.isinf(lo).all() and np.isinf(hi[[0, 2]]).all()
    tilted = HalfSpace([0.0, 0.0, 0.0], [1.0, 1.0, 0.0])
    np.testing.assert_allclose(tilted.sdf([[1.0, 1.0, 7.0]]), [math.sqrt(2)])
    assert np.isinf(tilted.bounds(3)[1]).all()


def test_wedge_contains_and_exact_sdf():
    w = Wedge([0.0, 0.0, 0.0], 0.0, 90.0)  # the first quadrant
    p = np.array([[1, 1, 0], [2, 0.5, 5], [-1, 1, 0], [-1, -1, 0], [3, -2, 0], [0, 0, 0]], float)
    np.testing.assert_array_equal(w.contains(p), [True, True, False, False, False, True])
    # inside: distance to the nearer ray; outside: to the ray or to the apex
    np.testing.assert_allclose(w.sdf(p), [-1.0, -0.5, 1.0, math.sqrt(2), 2.0, 0.0], atol=1e-15)
    lo, hi = w.bounds(3)
    np.testing.assert_array_equal(lo[:2], [0, 0])
    assert np.isinf(hi).all() and np.isinf(lo[2])
    # a 60 degree wedge from 30 to 90 about (1, 1), 2D; across 0 degrees too
    w2 = Wedge([1.0, 1.0], 30.0, 90.0)
    q = np.array([[1 + math.cos(math.radians(60)), 1 + math.sin(math.radians(60))],
                  [1 + math.cos(math.radians(10)), 1 + math.sin(math.radians(10))]])
    np.testing.assert_array_equal(w2.contains(q), [True, False])
    np.testing.assert_allclose(w2.sdf(q[:1]), [-math.sin(math.radians(30))], atol=1e-12)
    w3 = Wedge([0.0, 0.0], 340.0, 20.0)
    np.testing.assert_array_equal(w3.contains([[1.0, 0.1], [1.0, -0.1], [-1.0, 0.0]]),
                                  [True, True, False])
    with pytest.raises(ValueError, match="opening"):
        Wedge([0, 0, 0], 0.0, 200.0)


# --------------------------------------------------------------------------- set operations


def test_booleans_on_points():
    a = Box([0.0, 0.0, 0.0], [2.0, 2.0, 2.0])
    b = Sphere([1.0, 0.0, 0.0], 1.0)
    p = random_points([-2, -2, -2], [3, 2, 2])
    ia, ib = a.contains(p), b.contains(p)
    np.testing.assert_array_equal((a | b).contains(p), ia | ib)
    np.testing.assert_array_equal((a & b).contains(p), ia & ib)
    np.testing.assert_array_equal((a - b).contains(p), ia & ~ib)
    np.testing.assert_array_equal(Union(a, b).sdf(p), np.minimum(a.sdf(p), b.sdf(p)))
    np.testing.assert_array_equal(Intersection(a, b).sdf(p), np.maximum(a.sdf(p), b.sdf(p)))
    np.testing.assert_array_equal(Difference(a, b).sdf(p), np.maximum(a.sdf(p), -b.sdf(p)))
    # sdf sign agrees with contains away from the surface
    for s in (a | b, a & b, a - b):
        sd = s.sdf(p)
        far = np.abs(sd) > 1e-9
        np.testing.assert_array_equal(s.contains(p)[far], sd[far] < 0)
    # specific points
    u = a - b
    np.testing.assert_array_equal(u.contains([[-0.5, 0, 0], [0.5, 0, 0], [1.5, 0, 0]]),
                                  [True, False, False])
    # bounds: union grows, intersection shrinks, difference keeps the first
    np.testing.assert_array_equal((a | b).bounds(3)[1], [2, 1, 1])
    np.testing.assert_array_equal((a & b).bounds(3)[0], [0, -1, -1])
    np.testing.assert_array_equal((a - b).bounds(3)[0], [-1, -1, -1])
    # a half space cut makes an infinite shape finite
    cut = a & HalfSpace([0.0, 0.5, 0.0], [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(cut.bounds(3)[1], [1, 0.5, 1])


def test_union_sdf_is_a_bound_outside():
    a = Box([0.0, 0.0], [1.0, 1.0])
    b = Box([3.0, 0.0], [1.0, 1.0])
    s = a | b
    np.testing.assert_allclose(s.sdf([[1.5, 0.0]]), [1.0])  # midway: exact here
    assert len((a | b | Sphere([0, 5], 1)).shapes) == 3


# ------------------------------------------------------------------------------- transforms


def test_translate():
    b = Translate(Box([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]), [1.0, 2.0, 3.0])
    ref = Box([1.0, 2.0, 3.0], [1.0, 1.0, 1.0])
    p = random_points([-1, 0, 1], [3, 4, 5])
    np.testing.assert_array_equal(b.contains(p), ref.contains(p))
    np.testing.assert_allclose(b.sdf(p), ref.sdf(p), atol=1e-14)
    np.testing.assert_allclose(b.bounds(3)[0], [0.5, 1.5, 2.5])


def test_rotate_box_90_degrees_swaps_size():
    box = Box([0.0, 0.0, 0.0], [2.0, 1.0, 0.5])
    p = random_points([-2, -2, -2], [2, 2, 2])
    # about z: x and y sizes swap
    r = Rotate(box, 90.0)
    ref = Box([0.0, 0.0, 0.0], [1.0, 2.0, 0.5])
    np.testing.assert_array_equal(r.contains(p), ref.contains(p))
    np.testing.assert_allclose(r.sdf(p), ref.sdf(p), atol=1e-12)
    np.testing.assert_allclose(r.bounds(3)[1], [0.5, 1.0, 0.25])
    # Euler xyz: 90 about x swaps y and z
    rx = Rotate(box, [90.0, 0.0, 0.0])
    ref_x = Box([0.0, 0.0, 0.0], [2.0, 0.5, 1.0])
    np.testing.assert_array_equal(rx.contains(p), ref_x.contains(p))
    # axis + angle equals the Euler form
    ra = Rotate(box, 90.0, axis=[1.0, 0.0, 0.0])
    np.testing.assert_allclose(ra.sdf(p), rx.sdf(p), atol=1e-12)
    # 2D: about z, the same swap
    p2 = p[:, :2]
    np.testing.assert_array_equal(r.contains(p2), ref.contains(p2))
    with pytest.raises(ValueError, match="x-y plane"):
        rx.contains(p2)


def test_rotation_convention_and_center():
    # Euler xyz about fixed axes: first x, then y, then z
    r = rotation_matrix([90.0, 90.0, 0.0])
    np.testing.assert_allclose(r @ [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], atol=1e-15)  # y -> z -> x
    np.testing.assert_allclose(rotation_matrix(90.0) @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    # a small disc at (2, 0) turned 90 degrees about (1, 0) lands at (1, 1)
    s = Rotate(Sphere([2.0, 0.0], 0.1), 90.0, center=[1.0, 0.0])
    assert s.contains([[1.0, 1.0]])[0] and not s.contains([[2.0, 0.0]])[0]
    # 45 degrees: bounds of the turned square contain it
    sq = Rotate(Box([0.0, 0.0], [2.0, 2.0]), 45.0)
    np.testing.assert_allclose(sq.bounds(2)[1], [math.sqrt(2)] * 2)
    np.testing.assert_allclose(sq.sdf([[math.sqrt(2) + 1.0, 0.0]]), [1.0], atol=1e-12)


def test_scale_uniform_exact_and_per_axis_bound():
    s = Scale(Sphere([0.0, 0.0, 0.0], 1.0), 3.0)
    np.testing.assert_allclose(s.sdf([[5.0, 0, 0], [0, 1.0, 0]]), [2.0, -2.0])
    e = Scale(Box([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]), [2.0, 4.0, 1.0])
    ref = Box([0.0, 0.0, 0.0], [2.0, 4.0, 1.0])
    p = random_points([-3, -3, -3], [3, 3, 3])
    np.testing.assert_array_equal(e.contains(p), ref.contains(p))
    sd, true = e.sdf(p), ref.sdf(p)
    assert np.all(np.sign(sd) == np.sign(true))
    assert np.all(np.abs(sd) <= np.abs(true) + 1e-12)  # a bound, never above the distance
    np.testing.assert_allclose(e.bounds(3)[1], [1.0, 2.0, 0.5])
    c = Scale(Box([2.0, 0.0], [1.0, 1.0]), 2.0, center=[2.0, 0.0])
    np.testing.assert_allclose(c.bounds(2)[0], [1.0, -1.0])


# ------------------------------------------------------------------------- ripple and shell


def test_ripple_top_follows_the_sine():
    amplitude, frequency = 0.002, 50.0  # 2 mm, one wave per 20 mm
    box = Box([0.05, 0.01], [0.1, 0.02])  # top at y = 0.02
    r = Ripple(box, amplitude, frequency)
    x = np.linspace(0.001, 0.099, 97)
    top = 0.02 + amplitude * np.sin(2 * math.pi * frequency * x)
    below = np.stack([x, top - 1e-6], axis=1)
    above = np.stack([x, top + 1e-6], axis=1)
    assert r.contains(below).all()
    assert not r.contains(above).any()
    # crests are added, troughs cut out
    assert r.contains([[0.005, 0.0215]])[0]          # sin = 1 at x = 5 mm: top 22 mm
    assert not r.contains([[0.015, 0.0185]])[0]      # sin = -1 at x = 15 mm: top 18 mm
    assert not r.contains([[0.11, 0.021]])[0]        # not beside the box
    np.testing.assert_allclose(r.bounds(2)[1], [0.1, 0.022])
    # sdf sign agrees with contains
    p = random_points([-0.01, -0.01], [0.11, 0.03], d=2)
    sd = r.sdf(p)
    far = np.abs(sd) > 1e-9
    np.testing.assert_array_equal(r.contains(p)[far], sd[far] < 0)
    # sampled: the highest particle of each column follows the sine within a spacing
    h = 0.0002
    pts = sample(r, h, "cubic", dim=2)
    cols = np.round((pts[:, 0] - pts[:, 0].min()) / h).astype(int)
    xs = np.array([pts[cols == c, 0][0] for c in np.unique(cols)])
    ys = np.array([pts[cols == c, 1].max() for c in np.unique(cols)])
    expect = 0.02 + amplitude * np.sin(2 * math.pi * frequency * xs)
    assert np.all(np.abs(ys - expect) <= h)


def test_ripple_3d_along_z_and_zero_amplitude():
    box = Box([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
    r = Ripple(box, 0.1, 1.0, axis_along="z", up="y")
    assert r.contains([[0.0, 0.55, 0.25]])[0] and not r.contains([[0.0, 0.45, -0.25]])[0]
    with pytest.raises(ValueError, match="z axis"):
        r.contains([[0.0, 0.0]])
    flat = Ripple(box, 0.0, 3.0)
    p = random_points([-1, -1, -1], [1, 1, 1])
    np.testing.assert_array_equal(flat.contains(p), box.contains(p))


def test_shell():
    s = Shell(Box([0.0, 0.0, 0.0], [2.0, 2.0, 2.0]), 0.25)
    np.testing.assert_array_equal(
        s.contains([[0, 0, 0], [0.9, 0, 0], [0.7, 0, 0], [1.1, 0, 0], [0.8, 0.8, 0.8]]),
        [False, True, False, False, True])
    np.testing.assert_allclose(s.sdf([[0.0, 0.0, 0.0], [0.875, 0, 0], [2.0, 0, 0]]),
                               [0.75, -0.125, 1.0])
    hollow = Shell(Sphere([0.0, 0.0], 1.0), 0.1)
    np.testing.assert_array_equal(hollow.contains([[0.95, 0], [0.85, 0], [0, 0]]),
                                  [True, False, False])


def test_dimension_rules():
    flat = Box([0.0, 0.0], [1.0, 1.0])
    assert flat.contains([[0.1, 0.2]])[0]
    with pytest.raises(ValueError, match="2D shape"):
        flat.contains([[0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="2D shape"):
        (flat | Sphere([0.0, 0.0, 0.0], 1.0)).bounds(3)
    with pytest.raises(ValueError, match="points"):
        Sphere([0, 0, 0], 1.0).contains(np.zeros((3, 4)))
    with pytest.raises(ValueError):
        Box([0, 0, 0], [1, -1, 1])
    with pytest.raises(ValueError):
        Sphere([0, 0, math.nan], 1.0)


# --------------------------------------------------------------------------------------- JSON


TREE = {
    "difference": [
        {"union": [
            {"ripple": {"amplitude": 0.001, "frequency": 40.0, "shape":
                        {"box": {"center": [0.05, 0.01, 0.0], "size": [0.1, 0.02, 0.01]}}}},
            {"translate": {"offset": [0.0, 0.03, 0.0],
                           "shape": {"sphere": {"center": [0.02, 0.0, 0.0], "radius": 0.01}}}},
        ]},
        {"rotate": {"angles": [0.0, 0.0, 30.0], "center": [0.06, 0.02, 0.0], "shape":
                    {"cylinder": {"center": [0.06, 0.02, 0.0], "radius": 0.004,
                                  "height": 0.05, "axis": "x"}}}},
        {"intersection": [
            {"wedge": {"apex": [0.09, 0.0, 0.0], "angles": [45.0, 135.0]}},
            {"halfSpace": {"point": [0.0, 0.015, 0.0], "normal": [0.0, 1.0, 0.0]}},
        ]},
        {"scale": {"factor": [1.0, 2.0, 1.0], "center": [0.03, 0.0, 0.0], "shape":
                   {"shell": {"thickness": 0.001, "shape":
                              {"sphere": {"center": [0.03, 0.0, 0.0], "radius": 0.004}}}}}},
    ]
}


def test_json_round_trip_equal_on_points():
    s = shape_from_json(TREE)
    again = shape_from_json(json.loads(json.dumps(shape_to_json(s))))
    for d in (2, 3):
        lo, hi = s.bounds(d)
        assert np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))
        p = random_points(lo - 0.005, hi + 0.005, n=20000, d=d)
        inside = s.contains(p)
        assert 0 < inside.sum() < len(p)
        np.testing.assert_array_equal(again.contains(p), inside)
        np.testing.assert_array_equal(again.sdf(p), s.sdf(p))
    assert shape_to_json(again) == shape_to_json(s)


def test_json_round_trip_of_every_kind():
    b = Box([0.0, 0.0, 0.0], [1.0, 2.0, 3.0])
    shapes = [
        Rotate(b, 20.0, axis=[1.0, 1.0, 0.0]), Rotate(b, 15.0), Scale(b, 2.0),
        Ripple(b, 0.1, 2.0, axis_along="z", up="x"), Cylinder([0.0, 0.0, 0.0], 1.0, 2.0),
    ]
    p = random_points([-3, -3, -3], [3, 3, 3])
    for s in shapes:
        t = shape_from_json(shape_to_json(s))
        np.testing.assert_array_equal(t.contains(p), s.contains(p))


def test_json_matches_direct_construction():
    s = shape_from_json({"rotate": {"angles": 90, "shape": {"box": {
        "center": [0, 0, 0], "size": [2, 1, 0.5]}}}})
    ref = Box([0, 0, 0], [1, 2, 0.5])
    p = random_points([-2, -2, -2], [2, 2, 2])
    np.testing.assert_array_equal(s.contains(p), ref.contains(p))


SPHERE = {"sphere": {"center": [0, 0, 0], "radius": 0.1}}


@pytest.mark.parametrize("tree, path, words", [
    ({"union": [SPHERE, {"sphre": {"center": [0, 0, 0], "radius": 1}}]},
     "bodies[0].geometry.union[1]", ["unknown shape 'sphre'", "did you mean 'sphere'"]),
    ({"union": [SPHERE, {"sphere": {"center": [0, 0, 0], "radius": "5°"}}]},
     "bodies[0].geometry.union[1].sphere.radius", ['expected a number, got "5°"']),
    ({"box": {"center": [0, 0, 0]}}, "bodies[0].geometry.box.size", ["missing"]),
    ({"box": {"center": [0, 0, 0], "sise": [1, 1, 1]}}, "bodies[0].geometry.box.sise",
     ["unknown key 'sise'", "did you mean 'size'"]),
    ({"box": {"center": [0, 0, 0], "size": [1, 1]}}, "bodies[0].geometry.box.size",
     ["3 numbers", "got 2"]),
    ({"box": {"center": [0, 0, 0], "size": [1, 0, 1]}}, "bodies[0].geometry.box.size[1]",
     ["must be > 0"]),
    ({"sphere": {"center": [0, 0, 0], "radius": -1}}, "bodies[0].geometry.sphere.radius",
     ["must be > 0"]),
    ({"sphere": {"center": [0, float("nan"), 0], "radius": 1}},
     "bodies[0].geometry.sphere.center[1]", ["finite", "NaN"]),
    ({"sphere": {"center": [0, 0, 0], "radius": float("inf")}},
     "bodies[0].geometry.sphere.radius", ["finite", "Infinity"]),
    ({"sphere": {"center": [0, 0, 0], "radius": True}},
     "bodies[0].geometry.sphere.radius", ["expected a number, got true"]),
    ({"wedge": {"apex": [0, 0, 0], "angles": [0, 270]}}, "bodies[0].geometry.wedge.angles",
     ["180"]),
    ({"difference": [SPHERE]}, "bodies[0].geometry.difference", ["at least 2"]),
    ({"union": {"a": 1}}, "bodies[0].geometry.union", ["list of shapes"]),
    ({"translate": {"offset": [0, 0, 0], "shape": {"box": 3}}},
     "bodies[0].geometry.translate.shape.box", ["expected an object"]),
    ({"rotate": {"angles": [1, 2], "shape": SPHERE}}, "bodies[0].geometry.rotate.angles",
     ["3 angles"]),
    ({"cylinder": {"center": [0, 0, 0], "radius": 1, "height": 1, "axis": "w"}},
     "bodies[0].geometry.cylinder.axis", ['"x", "y", "z"', '"w"']),
    ({"ripple": {"amplitude": 0.1, "frequency": 2, "up": "x", "shape": SPHERE}},
     "bodies[0].geometry.ripple.up", ["differ"]),
    ({"shell": {"thickness": 0, "shape": SPHERE}}, "bodies[0].geometry.shell.thickness",
     ["> 0"]),
    ({"box": {}, "sphere": {}}, "bodies[0].geometry", ["exactly one key"]),
    ("box", "bodies[0].geometry", ['got "box"']),
])
def test_json_errors_name_the_path(tree, path, words):
    with pytest.raises(ProjectError) as info:
        shape_from_json(tree, key="bodies[0].geometry", dim=3)
    err = info.value
    assert err.key == path, str(err)
    for w in words:
        assert w in err.message, err.message
    assert str(err).startswith(path + ": ")


def test_json_2d_vectors_allowed_without_dim_3():
    s = shape_from_json({"box": {"center": [0, 0], "size": [1, 1]}})
    assert s.contains([[0.2, 0.2]])[0]
    with pytest.raises(ProjectError, match="3D"):
        shape_from_json({"box": {"center": [0, 0], "size": [1, 1]}}, dim=3)
    with pytest.raises(ProjectError) as info:
        shape_from_json({"box": {"center": [0, 0, 0], "size": [1, 1]}})
    assert info.value.key == "geometry.box.size"
