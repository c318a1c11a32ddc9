"""The GUI thread while a run steps (issue 16, benchmarks/gui_event_gaps.py measures the
gaps): the legend and info text are two pre-painted images, repainted only when they change,
with the pixels direct painting gives; the next snapshot is taken only after a rest of
``paint_rest`` times what showing the last one cost (arrival to the swapped window)."""

from __future__ import annotations

import json
import time

import numpy as np
from gui_helpers import CUBE, image_array, wait_loaded
from PySide6.QtCore import Qt
from PySide6.QtGui import QColor, QImage, QPainter

from chipsim.render.overlay import OverlayCache, draw_info, draw_legend, legend_bar_rect
from chipsim.render.scene import Legend

W, H = 640, 480


def _frame() -> QImage:
    img = QImage(W, H, QImage.Format.Format_RGB32)
    img.fill(QColor(200, 120, 40))
    return img


def test_overlay_images_match_direct_painting_and_are_reused(qtbot):
    legend = Legend("speed", "m/s", "scalar", 0.0, 2.5, "viridis")
    lines = ["t = 0.001 s   step 10   particles 1,000"]
    direct = _frame()
    p = QPainter(direct)
    draw_legend(p, W, H, legend, 1.2)
    draw_info(p, W, H, lines)
    p.end()
    cache = OverlayCache()
    parts = cache.images(W, H, legend, lines, 1.2)
    cached = _frame()
    p = QPainter(cached)
    for corner, image in parts:
        p.drawImage(corner, image)
    p.end()
    a, b = image_array(direct).astype(int), image_array(cached).astype(int)
    bar = legend_bar_rect(W, H)
    # the colour bar exactly, the rest (translucent backdrop, antialiased text) within 2
    sl = np.s_[bar.top():bar.bottom() + 1, bar.left():bar.right() + 1]
    assert np.array_equal(a[sl], b[sl])
    assert np.abs(a - b).max() <= 2, np.abs(a - b).max()
    assert (np.abs(a - image_array(_frame()).astype(int)).max(axis=2) > 0).sum() > 1000
    # nothing changed: the same images; new info text: only the info image is repainted
    again = cache.images(W, H, legend, lines, 1.2)
    assert [img is old for (_c, img), (_o, old) in zip(again, parts)] == [True, True]
    moved = cache.images(W, H, legend, ["t = 0.002 s"], 1.2)
    assert moved[0][1] is parts[0][1] and moved[1][1] is not parts[1][1]
    assert len(cache.images(W, H, None, lines, 1.2)) == 1       # legend hidden


def test_next_snapshot_waits_a_rest_after_each_frame(qtbot, window):
    data = json.loads(CUBE.read_text())
    data["maxSimulationTime"] = 1.0
    wait_loaded(qtbot, window, data)
    shown, swapped = [], []
    window.snapshot_shown.connect(lambda s: shown.append(time.perf_counter()))
    window.view.frameSwapped.connect(
        lambda: swapped.append((time.perf_counter(), window.last_frame_cost_ms)))
    qtbot.mouseClick(window.start_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: len(shown) >= 6, timeout=30000)
    paced = len(shown)                    # the snapshot a Stop makes comes without a rest
    window.stop()
    qtbot.waitUntil(lambda: not window._running, timeout=10000)
    checked = 0
    for k in range(1, paced - 1):
        # the first swap after snapshot k, and the cost the window measured for it
        after = [(t, c) for t, c in swapped if t > shown[k]]
        if not after or after[0][0] > shown[k + 1]:
            continue
        t_swap, cost = after[0]
        assert cost > 0.0
        rest = shown[k + 1] - t_swap
        assert rest >= 0.9 * window.paint_rest * cost / 1e3, (k, rest, cost)
        checked += 1
    assert checked >= 3, (shown, swapped)


def test_a_run_asks_the_main_window_for_no_new_layout(qtbot, window):
    """The status bar's time, step, ms/step, fps, progress, ETA and probe change with every
    snapshot but keep their sizes: no layout request per snapshot reaches the main window while
    a run steps (each one had repainted the dock separator in a second composition of the whole
    window per frame), and the window composes about once per snapshot shown."""
    from PySide6.QtCore import QEvent, QObject

    data = json.loads(CUBE.read_text())
    data["maxSimulationTime"] = 1.0
    wait_loaded(qtbot, window, data)
    shown, swaps, layouts = [], [], []

    class Spy(QObject):
        def eventFilter(self, obj, event):
            if event.type() == QEvent.Type.LayoutRequest and obj is window:
                layouts.append(time.perf_counter())
            return False

    spy = Spy()
    window.installEventFilter(spy)
    window.snapshot_shown.connect(lambda s: shown.append(s.step))
    window.view.frameSwapped.connect(lambda: swaps.append(1))
    # Start without the pointer on a button (a hovered button's tooltip and hover state are
    # the user's doing, not the run's)
    from PySide6.QtGui import QCursor
    QCursor.setPos(window.mapToGlobal(window.rect().bottomRight()) + window.rect().bottomRight())
    window.start()
    qtbot.waitUntil(lambda: len(shown) >= 3, timeout=30000)
    layouts.clear()                       # Start itself relabels the button once
    swaps.clear()
    first = len(shown)
    qtbot.waitUntil(lambda: len(shown) >= first + 10, timeout=60000)
    frames, composed = len(shown) - first, len(swaps)
    window.stop()
    qtbot.waitUntil(lambda: not window._running, timeout=10000)
    window.removeEventFilter(spy)
    # one-off relayouts (a control that changes once during the run) may come; one per
    # snapshot was the fault (10 or more here before the fix)
    assert len(layouts) <= 2, f"{len(layouts)} layout requests over {frames} snapshots"
    assert composed <= frames + 4, (composed, frames)
