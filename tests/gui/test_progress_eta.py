"""Progress towards maxSimulationTime with an ETA in the status bar (issue 16)."""

from __future__ import annotations

import json
import re
import time

from gui_helpers import CUBE, wait_loaded
from PySide6.QtCore import Qt

from chipsim.gui.main_window import format_duration


def test_format_duration():
    assert format_duration(42.4) == "42 s"
    assert format_duration(200) == "3 min 20 s"
    assert format_duration(2 * 3600 + 5 * 60) == "2 h 05 min"
    assert format_duration(3 * 86400 + 4 * 3600) == "3 d 4 h"


def test_progress_bar_and_eta_while_running_to_the_end(qtbot, window):
    data = json.loads(CUBE.read_text())
    data["timeStepMode"] = "fixed"
    data["maxSimulationTime"] = 2000 * data["stepTime"]
    wait_loaded(qtbot, window, data)
    assert window.progress.isVisible() and window.progress.value() == 0
    seen = []
    window.snapshot_shown.connect(
        lambda s: seen.append((s.time, window.progress.value(), window.eta_label.text(),
                               time.perf_counter())))
    messages, ended = [], []
    window.worker.finished.connect(messages.append)
    window.worker.finished.connect(lambda _m: ended.append(time.perf_counter()))
    qtbot.mouseClick(window.start_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: bool(messages) and not window._running, timeout=60000)
    qtbot.wait(100)
    end = data["maxSimulationTime"]
    # the bar follows t / maxSimulationTime, monotonically, and ends full
    values = [v for _t, v, _e, _w in seen]
    assert values == sorted(values) and window.progress.value() == 1000
    for t, v, _e, _w in seen:
        assert abs(v - 1000 * t / end) <= 1
    # while running: an ETA, shrinking towards the end, of the order of the time the run
    # really took (on two shared cores the run's pace changes with the GUI's painting, so
    # within a factor of three and a second)
    etas = [(e, w) for _t, _v, e, w in seen if e.startswith("ETA")]
    assert len(etas) >= 1, seen
    secs = []
    for e, w in etas:
        m = re.fullmatch(r"ETA (\d+) s", e)
        assert m, e
        secs.append(int(m.group(1)))
        left = ended[0] - w
        assert left / 3 - 1 <= secs[-1] <= 3 * left + 1, (e, left)
    assert secs[-1] <= secs[0]
    assert window.eta_label.text() == "done"
