"""Camera presets (issue 16): cutting scenes open on a front view of the cutting zone that
frames the workpiece; front, side, top, along the clip axis and fit all refit the view; 2D
scenes stay face-on."""

from __future__ import annotations

import numpy as np
from gui_helpers import ROOT, fraction_of, image_array, project, run_steps, wait_loaded
from PySide6.QtCore import QPoint, Qt

from chipsim.render import colormap as cm

W, H = 640, 480
MCA_CUTTING = ROOT / "projects" / "mca_cutting.json"
AISI = ROOT / "projects" / "cutting" / "aisi1045_oxley.json"


def workpiece_columns(img, band):
    """Fraction of the view's columns with workpiece-coloured pixels (material 0, flat)."""
    hit = np.abs(img.astype(int) - cm.palette_color(0).astype(int)).max(axis=2) <= 2
    return float(hit[band].any(axis=0).mean())


def test_cutting_scene_opens_on_the_cutting_zone_framing_the_workpiece(qtbot, window):
    wait_loaded(qtbot, window, MCA_CUTTING, timeout=120000)
    items = [window.view_box.itemText(i) for i in range(window.view_box.count())]
    assert items == ["fit all", "front", "side", "top", "along the clip axis", "cutting zone",
                     "follow tool"]
    assert window.view_box.currentText() == "cutting zone"
    window.flat.setChecked(True)
    cam = window.view.camera
    assert cam.forward()[2] < -0.98                            # from the front (+z), a
    assert 0.0 < cam.yaw < 0.2 and 0.0 < cam.pitch < 0.2       # little from the right, above
    zone = image_array(window.view.grab_image())
    snap = window.snapshot
    work = snap.body == 0
    lo, hi = snap.x[work].min(axis=0), snap.x[work].max(axis=0)
    corners = np.array([[lo[0], lo[1], hi[2]], [hi[0], hi[1], hi[2]]])
    cols = project(cam, corners, W, H)[:, 0]
    assert cols.min() > 0 and cols.max() < W                   # all of it in the view...
    assert cols.max() - cols.min() > 0.7 * W      # ...filling its width (the tool the rest)
    band = slice(80, H - 60)                                   # not the legend, not the info
    assert workpiece_columns(zone, band) > 0.7

    window.set_view("fit all")                                 # the oblique overview
    fit = image_array(window.view.grab_image())
    assert window.view_box.currentText() == "fit all"
    assert window.view.camera.yaw != 0.0
    assert workpiece_columns(fit, band) < 0.6

    window.set_view("front")
    np.testing.assert_allclose(window.view.camera.forward(), [0.0, 0.0, -1.0], atol=1e-12)
    window.set_view("side")
    np.testing.assert_allclose(window.view.camera.forward(), [-1.0, 0.0, 0.0], atol=1e-12)
    window.set_view("top")
    assert window.view.camera.forward()[1] < -0.99
    side = image_array(window.view.grab_image())
    assert fraction_of(side, cm.palette_color(0)) > 0.05       # the workpiece seen from above

    window.view.camera.rotate(40, 10)
    qtbot.keyClick(window.view, Qt.Key.Key_Home)               # Home refits with the preset
    assert window.view.camera.forward()[1] < -0.99

    window.set_view("along the clip axis")                     # onto the slab: z by default
    np.testing.assert_allclose(window.view.camera.forward(), [0.0, 0.0, -1.0], atol=1e-12)
    window.clip_axis.setCurrentIndex(0)                        # slab across x: from the side
    np.testing.assert_allclose(window.view.camera.forward(), [-1.0, 0.0, 0.0], atol=1e-12)
    window.clip_axis.setCurrentIndex(1)                        # across y: from above
    assert window.view.camera.forward()[1] < -0.99


def test_2d_cutting_scene_is_face_on_and_not_orbitable(qtbot, window):
    wait_loaded(qtbot, window, AISI, timeout=120000)
    assert [window.view_box.itemText(i) for i in range(window.view_box.count())] == \
        ["fit all", "front", "cutting zone", "follow tool"]
    assert window.view_box.currentText() == "cutting zone"
    view = window.view
    cam = view.camera
    target = cam.target.copy()
    qtbot.mousePress(view, Qt.MouseButton.LeftButton, pos=QPoint(300, 240))
    qtbot.mouseMove(view, QPoint(360, 260))
    qtbot.mouseRelease(view, Qt.MouseButton.LeftButton, pos=QPoint(360, 260))
    assert (cam.yaw, cam.pitch) == (0.0, 0.0)                  # still face-on
    assert not np.allclose(cam.target, target)                 # the drag panned instead
    window.flat.setChecked(True)
    window.set_view("cutting zone")
    img = image_array(view.grab_image())
    assert workpiece_columns(img, slice(80, H - 60)) > 0.65

    # follow tool: the cutting zone's view, moving with the tool's surface
    window.set_view("follow tool")
    assert window.view_box.currentText() == "follow tool"
    t0, off0 = view.camera.target.copy(), window.snapshot.surfaces[0].offset.copy()
    snap = run_steps(qtbot, window, 30)
    moved = snap.surfaces[0].offset - off0
    assert moved[0] < 0                                        # the tool cuts along -x
    np.testing.assert_allclose(view.camera.target - t0, moved, rtol=1e-9, atol=1e-18)
    window.set_view("cutting zone")                            # a fixed view stays put
    t1 = view.camera.target.copy()
    run_steps(qtbot, window, 5)
    np.testing.assert_array_equal(view.camera.target, t1)
