"""Fixed colour ranges the user types (issue 16), in the real window: the min and max fields
of the visualisation controls fix the colour map's range (the legend shows them, values
outside clamp to the ends); empty fields are the automatic range again; an entry that is not
a number, or min >= max, is refused with a message and the view stays as it was."""

from __future__ import annotations

import numpy as np
from gui_helpers import CUBE, image_array, reference_discs, wait_loaded
from PySide6.QtCore import Qt

from chipsim.render import colormap as cm
from chipsim.render.overlay import _fmt

W, H = 640, 480


def _type(qtbot, edit, text):
    edit.clear()
    qtbot.keyClicks(edit, text)
    qtbot.keyClick(edit, Qt.Key.Key_Return)


def _matching(img, ids, values, lo, hi):
    """Fraction of the particle pixels (clear of legend and info text) whose colour is the
    map's colour of their particle's value over [lo, hi]."""
    covered = ids >= 0
    covered[:, W - 200:] = False
    covered[H - 60:, :] = False
    want = cm.map_scalars(values[ids[covered]], lo, hi, "viridis").astype(int)
    return float((np.abs(img[covered].astype(int) - want).max(axis=1) <= 2).mean()), covered


def test_a_typed_range_fixes_the_legend_and_the_colours(qtbot, window):
    wait_loaded(qtbot, window, CUBE)
    window.flat.setChecked(True)                         # exact colours
    window.set_attribute("height")
    assert window.range_unit.text() == "[m]"
    assert window.range_min.isEnabled()
    snap = window.snapshot
    y = snap.x[:, 1]
    img = image_array(window.view.grab_image())
    auto = window.view.data.legend
    assert (auto.vmin, auto.vmax) == (y.min(), y.max())
    ids = reference_discs(window.view.camera, snap.positions3(), snap.radius, W, H)
    ok, covered = _matching(img, ids, y, y.min(), y.max())
    assert covered.sum() > 5000 and ok > 0.95

    # the lower half of the heights spans the map; the upper half clamps to its top colour
    lo = float(y.min())
    hi = float(y.min() + 0.5 * (y.max() - y.min()))
    _type(qtbot, window.range_min, f"{lo:.6g}")
    _type(qtbot, window.range_max, f"{hi:.6g}")
    assert not window.range_message.isVisible()
    fixed_img = image_array(window.view.grab_image())
    legend = window.view.data.legend
    assert legend.kind == "scalar"
    assert (legend.vmin, legend.vmax) == (float(f"{lo:.6g}"), float(f"{hi:.6g}"))
    assert _fmt(legend.vmax) != _fmt(auto.vmax)          # the legend's top number changed
    ok, _ = _matching(fixed_img, ids, y, legend.vmin, legend.vmax)
    assert ok > 0.95
    top = covered.copy()
    top[covered] = y[ids[covered]] > hi + 0.05 * (y.max() - y.min())
    assert top.sum() > 2000
    assert (np.abs(fixed_img[top].astype(int) - cm.lut("viridis")[-1]).max(axis=1)
            <= 2).mean() > 0.97                          # clamped to the end
    # the legend's text (its numbers left of the bar) is drawn anew
    region = (slice(0, H // 2), slice(W - 200, W))
    assert (np.abs(fixed_img[region].astype(int) - img[region]).max(axis=2) > 40).sum() > 20

    # refused: not a number, min >= max; the view keeps its range, its picture unchanged
    for a, b, why in (("abc", "", "not a number"), (f"{hi:.6g}", f"{lo:.6g}", "below max"),
                      ("1", "1", "below max"), ("nan", "", "finite")):
        with qtbot.waitSignal(window.range_refused, timeout=5000) as blocker:
            window.range_min.setText(a)
            window.range_max.setText(b)
            qtbot.mouseClick(window.range_fix, Qt.MouseButton.LeftButton)
        assert why in blocker.args[0]
        assert window.range_message.isVisible() and why in window.range_message.text()
        assert why in window.statusBar().currentMessage()
        assert (window.view.settings.vmin, window.view.settings.vmax) == (legend.vmin,
                                                                          legend.vmax)
        again = image_array(window.view.grab_image())
        assert (again == fixed_img).all()

    # Auto: empty fields, the automatic range again
    qtbot.mouseClick(window.range_auto, Qt.MouseButton.LeftButton)
    assert window.range_min.text() == "" and window.range_max.text() == ""
    back = image_array(window.view.grab_image())
    assert (window.view.data.legend.vmin, window.view.data.legend.vmax) == (y.min(), y.max())
    assert (back == img).all()
    # materials have no range: the fields are off
    window.set_attribute("material")
    assert not window.range_min.isEnabled()
