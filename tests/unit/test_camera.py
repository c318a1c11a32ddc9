"""Camera matrices against their definitions, the sprite size formula, orbit and free modes."""

import math

import numpy as np
import pytest

from chipsim.render.camera import Camera, look_at, perspective


def to_clip(m, p):
    q = m @ np.r_[p, 1.0]
    return q[:3] / q[3]


def test_look_at_and_perspective():
    view = look_at([1.0, 2.0, 5.0], [1.0, 2.0, 0.0])
    np.testing.assert_allclose(view @ [1.0, 2.0, 5.0, 1.0], [0, 0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(view @ [1.0, 2.0, 0.0, 1.0], [0, 0, -5, 1], atol=1e-15)
    np.testing.assert_allclose(view @ [2.0, 2.0, 5.0, 1.0], [1, 0, 0, 1], atol=1e-15)  # +x right
    proj = perspective(60.0, 2.0, 0.5, 10.0)
    np.testing.assert_allclose(to_clip(proj, [0, 0, -0.5])[2], -1.0)
    np.testing.assert_allclose(to_clip(proj, [0, 0, -10.0])[2], 1.0)
    # the top edge of the view at depth z is at y = z tan(30 deg); the right edge at aspect 2
    z = 3.0
    np.testing.assert_allclose(to_clip(proj, [0, z * math.tan(math.radians(30)), -z])[1], 1.0)
    np.testing.assert_allclose(to_clip(proj, [2 * z * math.tan(math.radians(30)), 0, -z])[0], 1.0)


def test_pixel_diameter_matches_projecting_the_sphere_edge():
    cam = Camera(fov_y=40.0)
    cam.scene_radius = 1.0
    cam.distance = 4.0
    h = 600
    r = 0.05
    proj = cam.projection_matrix(1.0)
    view = cam.view_matrix()
    # the exact silhouette half-angle of a sphere is asin(r / d); small-angle D = 2 r f (H/2) / d
    d = cam.distance
    edge = np.array([d * math.tan(math.asin(r / d)), 0.0, 0.0])
    ndc = to_clip(proj @ view, edge)
    exact = 2 * ndc[0] * h / 2
    approx = cam.pixel_diameter(r, d, h)
    assert approx == pytest.approx(exact, rel=(r / d) ** 2)


def test_fit_puts_the_box_in_view():
    cam = Camera()
    lo, hi = np.array([-1.0, 0.0, -0.5]), np.array([3.0, 1.0, 0.5])
    for aspect in (0.5, 1.0, 2.0):
        cam.fit(lo, hi, aspect, yaw=0.5, pitch=0.3)
        m = cam.projection_matrix(aspect) @ cam.view_matrix()
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        ndc = np.array([to_clip(m, c) for c in corners])
        assert np.abs(ndc[:, :2]).max() < 1.0
        assert np.abs(ndc[:, 2]).max() < 1.0                 # between the clip planes
        np.testing.assert_allclose(cam.target, [1.0, 0.5, 0.0])


def test_orbit_pan_zoom_and_free_mode():
    cam = Camera()
    cam.fit([-1, -1, -1], [1, 1, 1], 1.0, yaw=0.0, pitch=0.0)
    d0 = cam.distance
    np.testing.assert_allclose(cam.eye(), [0, 0, d0], atol=1e-12)
    cam.rotate(-100, 0)                                   # yaw 1 rad
    np.testing.assert_allclose(np.linalg.norm(cam.eye() - cam.target), d0)
    assert cam.yaw == pytest.approx(1.0)
    cam.rotate(0, 1e6)
    assert cam.pitch == pytest.approx(Camera.MAX_PITCH)
    cam.zoom(1)
    assert cam.distance == pytest.approx(0.9 * d0)
    cam.rotate(0, -Camera.MAX_PITCH / 0.01)              # back to pitch 0
    assert cam.pitch == pytest.approx(0.0, abs=1e-12)
    t0 = cam.target.copy()
    cam.pan(10, 0, 500)
    assert not np.allclose(cam.target, t0)
    eye, fwd = cam.eye(), cam.forward()
    cam.set_free(True)
    np.testing.assert_allclose(cam.eye(), eye)
    np.testing.assert_allclose(cam.forward(), fwd)
    cam.move(forward=2.0)
    np.testing.assert_allclose(cam.eye(), eye + 0.1 * cam.scene_radius * fwd)
    cam.set_free(False)                                   # orbit again around the target
    np.testing.assert_allclose(cam.eye(), eye + 0.1 * cam.scene_radius * fwd, atol=1e-12)
