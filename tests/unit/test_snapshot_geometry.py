"""chipsim.snapshot_geometry: the drawable outline / surface of an implicit rigid body."""

from __future__ import annotations

import numpy as np
import pytest

from chipsim import snapshot_geometry as sg


def disc(p):
    r = np.linalg.norm(p, axis=1)
    return r - 1.0, p / np.maximum(r, 1e-300)[:, None]


def sphere(p):
    return disc(p)


def box(p, half=0.5):
    q = np.abs(p) - half
    m = np.maximum(q, 0.0)
    o = np.linalg.norm(m, axis=1)
    g = np.where(o[:, None] > 0, m / np.maximum(o, 1e-300)[:, None], 0.0)
    inner = o <= 0
    k = np.argmax(q, axis=1)
    g[np.flatnonzero(inner), k[inner]] = 1.0
    return o + np.minimum(q.max(axis=1), 0.0), g * np.where(p < 0, -1.0, 1.0)


ROT = np.array([[0.8, 0.6, 0.0], [-0.6, 0.8, 0.0], [0.0, 0.0, 1.0]])


def rotated_box(p):
    d, g = box(p @ ROT.T)
    return d, g @ ROT


def tri_area(t):
    t = np.asarray(t, np.float64)
    return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)


def test_contour_2d_fills_the_disc_and_outlines_it():
    tri, outline = sg.contour_2d(disc, [-1, -1], [1, 1], cells=200)
    assert tri_area(tri).sum() == pytest.approx(np.pi, rel=1e-3)
    assert np.all(tri[:, :, 2] == 0)
    seg = outline.reshape(-1, 2, 3)
    assert np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1).sum() == pytest.approx(2 * np.pi,
                                                                              rel=1e-3)
    assert np.abs(np.linalg.norm(outline[:, :2], axis=1) - 1).max() < 1e-4
    # counter-clockwise seen from +z (the legacy renderer's two-sided light needs no flip)
    t = tri.astype(np.float64)
    cross_z = (t[:, 1, 0] - t[:, 0, 0]) * (t[:, 2, 1] - t[:, 0, 1]) - \
        (t[:, 2, 0] - t[:, 0, 0]) * (t[:, 1, 1] - t[:, 0, 1])
    assert (cross_z >= -1e-15).all()


def test_surface_nets_sphere_and_a_sharp_rotated_box():
    tri, nrm = sg.surface_nets_3d(sphere, [-1, -1, -1], [1, 1, 1], cells=64)
    assert tri_area(tri).sum() == pytest.approx(4 * np.pi, rel=2e-3)
    assert np.abs(np.linalg.norm(tri.reshape(-1, 3), axis=1) - 1).max() < 1e-3
    assert np.allclose(np.linalg.norm(nrm, axis=2), 1.0)
    tri, _ = sg.surface_nets_3d(rotated_box, [-0.8, -0.8, -0.5], [0.8, 0.8, 0.5], cells=72)
    # (the regularisation rounds each edge by about a quarter cell: -2 % of the area here)
    assert tri_area(tri).sum() == pytest.approx(6.0, rel=0.03)
    cell = 1.6 / 72
    # dual contouring keeps the edges and corners: every vertex within 0.3 cells of the box
    assert np.abs(rotated_box(tri.reshape(-1, 3))[0]).max() < 0.3 * cell


def test_an_infinite_body_is_cut_to_the_box_and_closed():
    def floor(p):                                   # the half space y < 0
        g = np.zeros_like(p)
        g[:, 1] = 1.0
        return p[:, 1], g
    lo, hi = np.array([-1.0, -0.5, -1.0]), np.array([1.0, 0.5, 1.0])
    tri, _ = sg.surface_nets_3d(sg.clipped(floor, lo, hi), lo, hi, cells=40)
    # a closed slab 2 x 0.5 x 2: area 2 (2 x 2) + 4 (2 x 0.5), less the rounded edges
    assert tri_area(tri).sum() == pytest.approx(2 * 4 + 4 * 1.0, rel=0.05)
    v = tri.reshape(-1, 3)
    assert v[:, 1].max() == pytest.approx(0.0, abs=1e-12) and v[:, 1].min() >= -0.5 - 1e-12


def test_moved_surfaces_share_their_arrays():
    s = sg.RigidSurface("tool", "tool", 1, 0, 2, np.zeros((1, 3, 3), np.float32),
                        np.zeros((1, 3, 3), np.float32), np.zeros((0, 3), np.float32),
                        np.zeros(3))
    m = s.moved([1e-3, 2e-3])
    assert m.triangles is s.triangles and np.allclose(m.offset, [1e-3, 2e-3, 0])
    assert np.allclose(m.world_triangles()[0, 0], [1e-3, 2e-3, 0])
    (back,) = sg.moved_to((m,), {"offset": np.array([[0.0, 5e-3, 0.0]]), "body": [1]})
    assert np.allclose(back.offset, [0, 5e-3, 0])


@pytest.mark.parametrize("normal", [[0, 1, 0], [0, 0, -1], [1, 1, 0]])
def test_plane_quad_faces_the_material(normal):
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    plane = sg.SymmetryPlane(np.zeros(3), n)
    quad = sg.plane_quad(plane, -np.ones(3), np.ones(3), 3)
    for t in quad:
        face = np.cross(t[1] - t[0], t[2] - t[0])
        assert face @ n > 0                          # counter-clockwise from the material side
        assert np.allclose(t @ n, 0)
    band = sg.plane_quad(sg.SymmetryPlane(np.zeros(3), np.array([0.0, 1.0, 0.0])),
                         -np.ones(3), np.ones(3), 2, band=0.1)
    assert band[:, :, 1].min() == pytest.approx(-0.1) and band[:, :, 1].max() == 0
    assert all(np.cross(t[1] - t[0], t[2] - t[0])[2] > 0 for t in band)
