"""Probe (issue 16): the values of the particle under the mouse pointer, and the distance
between two Ctrl + click picks, in a real window; the particle is checked against a CPU
reference of what the sprites cover (gui_helpers.reference_discs)."""

from __future__ import annotations

import numpy as np
import pytest
from gui_helpers import CUBE, reference_discs, run_steps, wait_loaded
from PySide6.QtCore import QPoint, Qt


def interior_pixels(ids: np.ndarray) -> list[tuple[int, int, int]]:
    """(col, row, drawn id) of pixels whose 5 x 5 neighbourhood is one particle."""
    out = []
    h, w = ids.shape
    for row in range(3, h - 3, 7):
        for col in range(3, w - 3, 7):
            k = ids[row, col]
            if k >= 0 and (ids[row - 2:row + 3, col - 2:col + 3] == k).all():
                out.append((col, row, int(k)))
    return out


def probe(qtbot, view, col, row):
    with qtbot.waitSignal(view.probed, timeout=5000) as blocker:
        qtbot.mouseMove(view, QPoint(col, row))
    return blocker.args


def test_probe_shows_the_particle_under_the_pointer(qtbot, window):
    wait_loaded(qtbot, window, CUBE)
    snap = run_steps(qtbot, window, 3)
    window.set_attribute("speed")
    view = window.view
    view.repaint()
    data = view.data
    ids = reference_discs(view.camera, data.positions.astype(np.float64),
                          data.radius.astype(np.float64), view.width(), view.height())
    pixels = interior_pixels(ids)
    assert len(pixels) > 50
    rng = np.random.default_rng(3)
    for j in rng.choice(len(pixels), 6, replace=False):
        col, row, k = pixels[j]
        index, rows = probe(qtbot, view, col, row)
        expected = int(data.index[k])
        assert index == expected
        values = dict(rows)
        assert values["particle"].startswith(f"#{int(snap.id[expected])} ")
        assert values["material"] == snap.material_names[int(snap.material[expected])]
        speed = float(np.linalg.norm(snap.v[expected]))
        assert float(values["speed |v|"].split()[0]) == pytest.approx(speed, rel=1e-3,
                                                                        abs=1e-12)
        assert values["speed |v|"].endswith(" m/s")
        label = window.probe_label.text()
        assert label.startswith(f"#{int(snap.id[expected])} ") and "speed" in label
        assert "position" in window.probe_label.toolTip()
    # over the background: no particle, the label is cleared
    bg = np.argwhere(ids < 0)
    row, col = bg[len(bg) // 2]
    index, rows = probe(qtbot, view, int(col), int(row))
    assert index == -1 and rows == [] and window.probe_label.text() == ""

    # Ctrl + click on two particles: their distance
    (c1, r1, k1), (c2, r2, k2) = pixels[0], pixels[-1]
    with qtbot.waitSignal(view.distance_measured, timeout=5000) as blocker:
        qtbot.mouseClick(view, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.ControlModifier,
                         QPoint(c1, r1))
        qtbot.mouseClick(view, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.ControlModifier,
                         QPoint(c2, r2))
    p = snap.positions3()
    dist = 1e3 * float(np.linalg.norm(p[data.index[k2]] - p[data.index[k1]]))
    text = blocker.args[0]
    assert float(text.split()[1]) == pytest.approx(dist, rel=1e-4)
    assert text in window.statusBar().currentMessage()
