"""Lattice sampling (chipsim.generator.sampling) against counts and volumes known exactly.

Tolerances: a sampled volume is ``count * lattice_volume``; for a body ``R`` spacings across the
lattice error is a surface effect ``O(1/R)``: within 3% at ``R = 10`` spacings.
"""

import math
import tracemalloc

import numpy as np
import pytest
from scipy.spatial import cKDTree

from chipsim.generator.geometry import (
    Box,
    Cylinder,
    HalfSpace,
    Intersection,
    Rotate,
    Shell,
    Sphere,
    Union,
    Wedge,
)
from chipsim.generator.sampling import (
    estimate_count,
    face_anchored_origin,
    lattice_volume,
    sample,
)


def test_seed_cube_is_10x10x10():
    # seed: "1000 particles in a 0.015 m cube" at spacing 0.0015 m
    box = Box([0.02, 0.0075, -0.01], [0.015, 0.015, 0.015])
    x = sample(box, 0.0015, "cubic", dim=3)
    assert x.shape == (1000, 3) and x.dtype == np.float64
    lo, hi = box.bounds(3)
    np.testing.assert_allclose(x.min(axis=0) - lo, 0.00075, rtol=1e-9)
    np.testing.assert_allclose(hi - x.max(axis=0), 0.00075, rtol=1e-9)
    for a in range(3):
        assert len(np.unique(np.round(x[:, a] / 0.0015, 6))) == 10
    # nearest neighbour distance is the spacing
    d, _ = cKDTree(x).query(x, 2)
    np.testing.assert_allclose(d[:, 1], 0.0015, rtol=1e-9)


@pytest.mark.parametrize("length, count", [(10.0, 10), (10.4, 10), (10.6, 11), (3.2, 3), (0.7, 1)])
def test_cubic_count_is_round_l_over_s_and_centred(length, count):
    x = sample(Box([1.0, 2.0], [length, 5.0]), 1.0, "cubic", dim=2)
    xs = np.unique(np.round(x[:, 0], 9))
    assert len(xs) == count and len(np.unique(np.round(x[:, 1], 9))) == 5
    # centred: equal margins on both sides
    np.testing.assert_allclose(xs.min() - (1.0 - length / 2), (1.0 + length / 2) - xs.max(),
                               atol=1e-12)


def test_origin_anchors_the_lattice():
    x = sample(Box([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]), 0.1, "cubic", origin=[0.03, 0.0, 0.0])
    np.testing.assert_allclose(np.mod(x[:, 0] - 0.03 + 0.05, 0.1), 0.05, atol=1e-9)
    np.testing.assert_allclose(np.mod(x[:, 1] + 0.05, 0.1), 0.05, atol=1e-9)


@pytest.mark.parametrize("lattice", ["cubic", "hcp"])
def test_face_anchored_lattice_fills_a_layer_below_the_top_with_whole_rows(lattice):
    """The top row lies half a row spacing below the top face (so a layer of n row spacings
    under it holds exactly n rows, and its lower face runs midway between two rows) and the
    first column within half a column period of the +x face; the other faces keep the
    centred placement's margins."""
    s = 1.0
    dy = s if lattice == "cubic" else s * math.sqrt(3.0) / 2.0
    box = Box([0.0, 0.0], [20.3, 10.37])
    lo, hi = box.bounds(2)
    o = face_anchored_origin(box, s, lattice, 2, faces={0: 1, 1: 1})
    x = sample(box, s, lattice, dim=2, origin=o)
    ys = np.unique(np.round(x[:, 1], 9))
    assert hi[1] - ys.max() == pytest.approx(0.5 * dy, abs=1e-9)
    depth = 4 * dy                                # a cut of four rows
    assert np.sum(ys > hi[1] - depth) == 4
    below = ys[ys < hi[1] - depth]
    assert (hi[1] - depth) - below.max() == pytest.approx(0.5 * dy, abs=1e-9)
    period = s if lattice == "cubic" else 0.5 * s
    assert hi[0] - x[:, 0].max() == pytest.approx(0.5 * period, abs=1e-9)
    # the faces not named: as sample() centres them
    o0 = face_anchored_origin(box, s, lattice, 2)
    np.testing.assert_allclose(sample(box, s, lattice, dim=2, origin=o0),
                               sample(box, s, lattice, dim=2), atol=1e-12)


def test_lattice_volume():
    assert lattice_volume(0.01, "cubic", 3) == pytest.approx(1e-6)
    assert lattice_volume(0.01, "cubic", 2) == pytest.approx(1e-4)
    assert lattice_volume(0.01, "hcp", 3) == pytest.approx(1e-6 / math.sqrt(2))
    assert lattice_volume(0.01, "hcp", 2) == pytest.approx(1e-4 * math.sqrt(3) / 2)
    with pytest.raises(ValueError, match="did you mean 'hcp'"):
        lattice_volume(0.01, "hpc", 3)
    with pytest.raises(ValueError, match="spacing"):
        sample(Box([0, 0, 0], [1, 1, 1]), 0.0)


@pytest.mark.parametrize("dim, neighbours", [(3, 12), (2, 6)])
def test_hcp_neighbours(dim, neighbours):
    s = 0.002
    x = sample(Box([0.0, 0.0, 0.0], [12 * s] * 3), s, "hcp", dim=dim)
    tree = cKDTree(x)
    d, _ = tree.query(x, 2)
    np.testing.assert_allclose(d[:, 1], s, rtol=1e-9)  # nearest neighbour distance = spacing
    centre = np.argmin(np.linalg.norm(x - x.mean(axis=0), axis=1))
    near = tree.query_ball_point(x[centre], 1.01 * s)
    assert len(near) - 1 == neighbours
    # next shell is clearly further out
    assert len(tree.query_ball_point(x[centre], 1.4 * s)) - 1 == neighbours


@pytest.mark.parametrize("dim, neighbours", [(3, 6), (2, 4)])
def test_cubic_neighbours(dim, neighbours):
    x = sample(Box([0.0, 0.0, 0.0], [8.0] * 3), 1.0, "cubic", dim=dim)
    tree = cKDTree(x)
    centre = np.argmin(np.linalg.norm(x - x.mean(axis=0), axis=1))
    assert len(tree.query_ball_point(x[centre], 1.01)) - 1 == neighbours


@pytest.mark.parametrize("lattice", ["cubic", "hcp"])
def test_volumes_from_counts(lattice):
    s = 1.0
    cell = lattice_volume(s, lattice, 3)
    # box: 20 x 16 x 12 spacings; hcp layer spacings do not divide the edges: 4%
    n = len(sample(Box([0.3, 0.1, 0.2], [20.0, 16.0, 12.0]), s, lattice))
    assert n * cell == pytest.approx(20 * 16 * 12, rel=0.04 if lattice == "hcp" else 1e-12)
    # sphere of radius 10 spacings: 3%
    n = len(sample(Sphere([0.17, -0.3, 0.05], 10.0), s, lattice))
    assert n * cell == pytest.approx(4.0 / 3.0 * math.pi * 1000.0, rel=0.03)
    # cylinder r = 10, h = 20 along y: 3%
    n = len(sample(Cylinder([0.0, 0.0, 0.0], 10.0, 20.0, axis="y"), s, lattice))
    assert n * cell == pytest.approx(math.pi * 100 * 20, rel=0.03)
    # a turned box keeps its volume: 4%
    n = len(sample(Rotate(Box([0, 0, 0], [20.0, 10.0, 10.0]), [30.0, 20.0, 10.0]), s, lattice))
    assert n * cell == pytest.approx(2000.0, rel=0.04)


@pytest.mark.parametrize("lattice", ["cubic", "hcp"])
def test_areas_in_2d(lattice):
    cell = lattice_volume(1.0, lattice, 2)
    n = len(sample(Sphere([0.2, 0.1, 5.0], 20.0), 1.0, lattice, dim=2))
    assert n * cell == pytest.approx(math.pi * 400.0, rel=0.02)
    # a 90 degree wedge cut by a box: a right triangle of legs 30
    tri = Intersection(Wedge([0.0, 0.0], 0.0, 90.0),
                       HalfSpace([30.0, 0.0], [1.0, 1.0]),
                       Box([15.0, 15.0], [30.0, 30.0]))
    n = len(sample(tri, 1.0, lattice, dim=2))
    assert n * cell == pytest.approx(450.0, rel=0.05)


def test_shell_count_matches_surface_area_times_thickness():
    # box: exactly the outer layers
    for t in (1.0, 2.0):
        n = len(sample(Shell(Box([0.0, 0.0, 0.0], [20.0, 20.0, 20.0]), t), 1.0))
        assert n == 20**3 - int(20 - 2 * t) ** 3
    # sphere: volume of the spherical shell (~ area * thickness) / cell volume, 3%
    for lattice in ("cubic", "hcp"):
        cell = lattice_volume(1.0, lattice, 3)
        n = len(sample(Shell(Sphere([0.0, 0.0, 0.0], 15.0), 2.0), 1.0, lattice))
        exact = 4.0 / 3.0 * math.pi * (15.0**3 - 13.0**3)
        assert n * cell == pytest.approx(exact, rel=0.03)
        assert n * cell == pytest.approx(4 * math.pi * 14.0**2 * 2.0, rel=0.03)  # area * t


def test_shell_is_the_outer_layer_of_the_filled_sample():
    shape = Box([0.0, 0.0, 0.0], [10.0, 7.0, 5.0])
    full = sample(shape, 1.0, "hcp")
    layer = sample(Shell(shape, 1.0), 1.0, "hcp")
    keys = {tuple(np.round(p, 9)) for p in full}
    assert all(tuple(np.round(p, 9)) in keys for p in layer)
    assert 0 < len(layer) < len(full)


def test_unbounded_shapes_refuse_to_sample():
    with pytest.raises(ValueError, match="unbounded"):
        sample(HalfSpace([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]), 0.1)
    with pytest.raises(ValueError, match="unbounded"):
        sample(Wedge([0.0, 0.0, 0.0], 10.0, 60.0), 0.1)
    with pytest.raises(ValueError, match="unbounded"):
        estimate_count(HalfSpace([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]), 0.1)
    # intersected with a box it is fine: the lower half of a 10 x 10 square
    cut = Box([0.0, 0.0], [10.0, 10.0]) & HalfSpace([0.0, 0.0], [0.0, 1.0])
    assert len(sample(cut, 1.0, dim=2)) == 50


def test_empty_and_disjoint():
    empty = Intersection(Box([0, 0, 0], [1, 1, 1]), Box([5, 0, 0], [1, 1, 1]))
    assert sample(empty, 0.1).shape == (0, 3)
    assert estimate_count(empty, 0.1) == 0


def test_chunking_gives_the_same_points():
    shape = Sphere([0.0, 0.0, 0.0], 6.0) - Box([0.0, 0.0, 0.0], [3.0, 3.0, 20.0])
    a = sample(shape, 1.0, "hcp")
    b = sample(shape, 1.0, "hcp", chunk=97)
    np.testing.assert_array_equal(a, b)


def test_memory_stays_bounded_for_1e7_candidates():
    # two small spheres in opposite corners: ~1.1e7 candidate points, few kept
    s = 1.0
    shape = Union(Sphere([0.0, 0.0, 0.0], 3.0), Sphere([220.0, 220.0, 220.0], 3.0))
    tracemalloc.start()
    try:
        x = sample(shape, s)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(x) == 2 * len(sample(Sphere([0.0, 0.0, 0.0], 3.0), s))
    assert peak < 100e6  # all candidates at once would take > 260 MB


def test_estimate_count():
    # small: exact
    sp = Sphere([0.0, 0.0, 0.0], 8.0)
    assert estimate_count(sp, 1.0, "hcp") == len(sample(sp, 1.0, "hcp"))
    # large: from probes, within 2%
    big = Sphere([0.0, 0.0, 0.0], 40.0) - Box([0.0, 0.0, 0.0], [40.0, 40.0, 100.0])
    n = len(sample(big, 1.0))
    assert estimate_count(big, 1.0) == pytest.approx(n, rel=0.02)
    assert estimate_count(big, 1.0, exact_below=0) == pytest.approx(n, rel=0.02)
    # 2D, forced estimate
    disc = Sphere([0.0, 0.0], 30.0)
    n2 = len(sample(disc, 1.0, "hcp", dim=2))
    assert estimate_count(disc, 1.0, "hcp", dim=2, exact_below=0) == pytest.approx(n2, rel=0.02)
    # a scene far too big is estimated without sampling it (1e12 cells)
    huge = Box([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
    assert estimate_count(huge, 1e-4) == pytest.approx(1e12, rel=1e-6)


# --- the cylindrical lattice ------------------------------------------------------------------

def _cylindrical(shape, s=1.0, dim=3, origin=None):
    from chipsim.generator.sampling import lattice_origin, particle_volumes
    x = sample(shape, s, "cylindrical", dim, origin=origin)
    o = lattice_origin(shape, s, "cylindrical", dim, origin)
    return x, particle_volumes(x, s, "cylindrical", dim, o), o


def test_cylindrical_rings_and_volumes():
    """A cylinder of radius 9 s about the lattice axis gets its volume exactly (whole layers:
    height 20 s); every ring k holds 4 max(1, round(pi (2k + 1)/4)) particles at radius
    (k + 1/2) s, equally spaced; each particle's volume is its share of the annulus."""
    x, vol, o = _cylindrical(Cylinder([0.0, 10.0, 0.0], 9.0, 20.0, axis="y"))
    assert o[0] == 0.0 and o[2] == 0.0
    assert vol.sum() == pytest.approx(math.pi * 81.0 * 20.0, rel=1e-12)
    layer = x[np.abs(x[:, 1] - x[:, 1].min()) < 1e-9]
    assert len(x) == 20 * len(layer)
    r = np.hypot(layer[:, 0], layer[:, 2])
    for k in range(9):
        ring = layer[np.abs(r - (k + 0.5)) < 1e-9]
        n = 4 * max(1, round(math.pi * (2 * k + 1) / 4))
        assert len(ring) == n
        t = np.sort(np.arctan2(ring[:, 2], ring[:, 0]) % (2 * math.pi))
        assert np.allclose(np.diff(t), 2 * math.pi / n) and t[0] == pytest.approx(math.pi / n)
    assert len(layer) == sum(4 * max(1, round(math.pi * (2 * k + 1) / 4)) for k in range(9))
    # from the fifth ring on, within 4.1 % of s^3 (ring 5: 11 pi / 36)
    outer = np.hypot(x[:, 0], x[:, 2]) > 4.0
    assert np.all(np.abs(vol[outer] - 1.0) < 0.041)
    assert vol.min() == pytest.approx(math.pi / 4) and vol.max() == pytest.approx(3 * math.pi / 8)


def test_cylindrical_quarter_is_a_quarter_off_the_planes():
    """With the axis on the planes x = 0 and z = 0 (origin [0, s/2, 0]) the quarter x, z > 0 of a
    bar holds exactly a quarter of the full bar's particles, mirror images of each other, and
    no particle closer than s/(2 sqrt 2) to either plane."""
    bar = Cylinder([0.0, 10.0, 0.0], 6.0, 20.0, axis="y")
    quarter = Intersection(bar, Box([3.0, 10.0, 3.0], [6.0, 40.0, 6.0]))
    full, _, _ = _cylindrical(bar, origin=[0.0, 0.5, 0.0])
    q, vq, _ = _cylindrical(quarter, origin=[0.0, 0.5, 0.0])
    assert 4 * len(q) == len(full)
    assert min(q[:, 0].min(), q[:, 2].min()) == pytest.approx(0.5 / math.sqrt(2))
    mirrored = np.concatenate([q, q * [-1, 1, 1], q * [1, 1, -1], q * [-1, 1, -1]])
    d, _ = cKDTree(full).query(mirrored)
    assert d.max() < 1e-9
    assert 4 * vq.sum() == pytest.approx(math.pi * 36.0 * 20.0, rel=1e-12)


def test_cylindrical_in_2d_is_concentric_rings():
    x, vol, o = _cylindrical(Sphere([0.3, -0.2, 0.0], 10.0), dim=2)
    assert np.allclose(o, [0.3, -0.2])
    assert vol.sum() == pytest.approx(math.pi * 100.0, rel=1e-12)
    r = np.hypot(x[:, 0] - 0.3, x[:, 1] + 0.2)
    assert np.allclose(np.sort(np.unique(np.round(r, 9))), np.arange(10) + 0.5)


def test_cylindrical_lattice_is_for_sph(tmp_path):
    """An MCA scene refuses it, naming the key; an SPH scene's particle masses are the
    particles' volumes times the density."""
    from chipsim import Simulation
    from chipsim.errors import ProjectError
    base = {"dimension": 3, "samplingLattice": "cylindrical",
            "bodies": [{"name": "bar", "material": "Steel",
                        "geometry": {"cylinder": {"center": [0.0, 0.01, 0.0], "radius": 0.004,
                                                  "height": 0.01, "axis": "y"}}}],
            "sampleDistanceTable": [{"material": "Steel", "value": 0.001}]}
    with pytest.raises(ProjectError, match="samplingLattice"):
        Simulation.from_dict(dict(base, sceneType="MCA_BODIES"))
    sim = Simulation.from_dict(dict(base, sceneType="SPH_BODIES",
                                    sphSolidModel="updated-lagrangian"))
    st = sim.state
    assert st.m.sum() == pytest.approx(7850.0 * math.pi * 16e-6 * 0.01, rel=1e-9)
    assert st.m.max() / st.m.min() == pytest.approx(1.5)
