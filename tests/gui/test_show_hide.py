"""Hide and show bodies and materials in the view (issue 16): the Show list of the controls
has every body and every material; unticking one removes its particles and its rigid surface
from the picture, ticking it brings the same picture back; a Reset keeps what was hidden."""

from __future__ import annotations

import numpy as np
from gui_helpers import ROOT, background_rgb, fraction_of, image_array, wait_loaded
from PySide6.QtCore import Qt
from PySide6.QtGui import QFont, QImage, QPainter

from chipsim.render import colormap as cm
from chipsim.render.overlay import backdrop_rect

OXLEY = ROOT / "projects" / "cutting" / "aisi1045_oxley.json"


def _legend_box(win):
    img = QImage(1, 1, QImage.Format.Format_RGB32)
    p = QPainter(img)
    font = QFont()
    font.setPixelSize(12)
    p.setFont(font)
    r = backdrop_rect(p, win.view.width(), win.view.height(), win.view.data.legend)
    p.end()
    return np.s_[max(r.top(), 0):r.bottom() + 1, max(r.left(), 0):r.right() + 1]


def _green(img, win) -> int:
    """Pixels of the tool's lit surface (the green palette colour, shaded), the legend's
    swatch left out."""
    i = img.astype(int)
    green = (i[:, :, 1] > i[:, :, 0] + 40) & (i[:, :, 1] > i[:, :, 2] + 40)
    green[_legend_box(win)] = False
    return int(green.sum())


def _picture(qtbot, win):
    qtbot.wait(30)
    return image_array(win.view.grab_image())


def test_hide_and_show_bodies_and_materials(qtbot, window):
    win = window
    wait_loaded(qtbot, win, OXLEY)
    win.flat.setChecked(True)                         # exact material colours
    texts = [win.shown_list.item(k).text() for k in range(win.shown_list.count())]
    assert texts == ["body: workpiece", "body: tool", "material: Steel", "material: Tool"]
    steel = cm.palette_color(0)
    full = _picture(qtbot, win)
    n_all = win.view.data.count
    assert fraction_of(full, steel) > 0.05 and _green(full, win) > 2000
    assert win.view.data.mesh_opaque > 0

    # the workpiece's material off: no Steel particle drawn, the tool still there
    win.set_shown("material", "Steel", False)
    img = _picture(qtbot, win)
    assert win.view.data.count == 0 < n_all
    assert fraction_of(img, steel) == 0.0 and _green(img, win) > 2000
    # back on: the same picture
    win.set_shown("material", "Steel", True)
    assert np.array_equal(_picture(qtbot, win), full)

    # the tool body off (a click on its box in the list): its rigid surface is not drawn,
    # where it was is background; the workpiece stays
    item = win.shown_list.item(1)
    rect = win.shown_list.visualItemRect(item)
    box = rect.topLeft() + type(rect.topLeft())(10, rect.height() // 2)
    qtbot.mouseClick(win.shown_list.viewport(), Qt.MouseButton.LeftButton, pos=box)
    qtbot.waitUntil(lambda: item.checkState() == Qt.CheckState.Unchecked, timeout=2000)
    img = _picture(qtbot, win)
    assert win.view.data.mesh_opaque == 0 and _green(img, win) == 0
    assert win.view.data.count == n_all and fraction_of(img, steel) > 0.05
    tool_pixels = (full.astype(int) - img.astype(int)).any(axis=2)
    bg = background_rgb(win.view.settings)
    assert tool_pixels.sum() > 2000
    # where the tool was: background
    same = np.abs(img.astype(int) - bg).max(axis=2) <= 3
    tool_pixels[_legend_box(win)] = False          # under the legend's backdrop: darker
    assert same[tool_pixels].mean() > 0.99, same[tool_pixels].mean()

    # a Reset rebuilds the scene and keeps the tool hidden
    with qtbot.waitSignal(win.project_loaded, timeout=60000):
        qtbot.mouseClick(win.reset_button, Qt.MouseButton.LeftButton)
    assert win.shown_list.item(1).checkState() == Qt.CheckState.Unchecked
    assert win.view.data is None or win.view.data.mesh_opaque == 0
    img = _picture(qtbot, win)
    assert _green(img, win) == 0
    win.set_shown("body", "tool", True)
    assert np.array_equal(_picture(qtbot, win), full)
