"""The parameter panel (issue 16): keys grouped as in docs/project-files.md with units and
defaults, the project reader's messages next to the field, Apply rebuilds the scene, Save as
writes a JSON that ``chipsim info`` accepts. A real window under Xvfb, driven with real clicks
and keystrokes."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
from gui_helpers import ROOT, image_array, run_steps, wait_loaded
from PySide6.QtCore import Qt

from chipsim.docs import SECTIONS
from chipsim.parameters import BY_KEY

OXLEY = ROOT / "projects" / "cutting" / "aisi1045_oxley.json"


def _type(qtbot, field, text):
    """Replace a field's text with real keystrokes."""
    line = field.line
    line.setFocus()
    line.selectAll()
    qtbot.keyClick(line, Qt.Key.Key_Delete)
    qtbot.keyClicks(line, text)


def _apply(qtbot, win):
    with qtbot.waitSignal(win.project_loaded, timeout=60000) as blocker:
        qtbot.mouseClick(win.parameters.apply_button, Qt.MouseButton.LeftButton)
    return blocker.args[0]


def test_panel_apply_rebuilds_the_scene_and_refuses_invalid_values(qtbot, window, tmp_path):
    win = window
    info = wait_loaded(qtbot, win, OXLEY)
    panel = win.parameters
    win.act_parameters.trigger()                      # Simulation > Parameters
    qtbot.waitUntil(lambda: win.parameters_dock.isVisible())
    n0, snap0 = info["particles"], win.snapshot
    # grouped as in docs/project-files.md: the scene's sections, in the reference's order
    titles = [box.title() for box in panel.groups.values()]
    order = [t for _s, t in SECTIONS]
    assert titles == sorted(titles, key=order.index)
    assert "CUTTING scenes (user guide 4.4)" in titles and "SPH parameters (user guide 4.6)" \
        in titles and "BLOCK scenes (user guide 4.3)" not in titles
    # units and defaults from chipsim.parameters; the file's values in the fields
    feed = panel.field("feedRate")
    assert feed.unit.text() == "m/s" and feed.text() == "[-3.3333333, 0.0, 0.0]"
    assert panel.field("cuttingEdgeRadius").line.placeholderText() == "default: 0.0"
    assert panel.field("cuttingEdgeRadius").unit.text() == BY_KEY["cuttingEdgeRadius"].unit == "m"
    assert panel.field("timeStepMode").line.placeholderText() == 'default: auto'

    # an invalid value: the reader's message next to its field, Apply refused, scene unchanged
    dens = panel.field("densityTable")
    _type(qtbot, dens, '[{"material": "Steel", "value": -7850}]')
    qtbot.waitUntil(lambda: dens.message.isVisible(), timeout=3000)
    expected = f"{OXLEY}: densityTable[0].value: must be greater than zero, got -7850"
    assert dens.message.text() == expected
    errors = len(win.errors)
    qtbot.mouseClick(panel.apply_button, Qt.MouseButton.LeftButton)
    qtbot.wait(300)
    assert win.snapshot is snap0 and len(win.errors) == errors
    assert panel.summary.text() == expected
    # an unknown enum: the reader's own words (as chipsim info prints them)
    model = panel.field("sphSolidModel")
    _type(qtbot, model, "elastoplastic")
    panel.check()
    assert model.message.text() == (f"{OXLEY}: sphSolidModel: 'elastoplastic' is not one of "
                                    "seed, corotated, updated-lagrangian")
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**json.loads(OXLEY.read_text()), "sphSolidModel": "elastoplastic"}))
    r = subprocess.run([sys.executable, "-m", "chipsim", "info", str(bad)], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 2 and "sphSolidModel: 'elastoplastic' is not one of seed, corotated, " \
        "updated-lagrangian" in r.stderr
    assert not panel.apply() and win.snapshot is snap0

    # valid values: Apply rebuilds the scene with them
    panel.revert()
    assert not dens.message.isVisible() and panel.changed_keys() == []
    _type(qtbot, panel.field("sampleDistanceTable"),
          '[{"material": "Steel", "value": 3e-05}, {"material": "Tool", "value": 3e-05}]')
    _type(qtbot, feed, "[-5, 0, 0]")
    panel.check()
    assert panel.summary.text() == "2 changed keys, valid"
    before = image_array(win.view.grab_image())
    info = _apply(qtbot, win)
    n1 = info["particles"]
    assert n1 < 0.4 * n0, (n0, n1)                      # twice the sample distance
    assert win.snapshot.n == n1 and panel.changed_keys() == []
    assert panel.field("feedRate").text() == "[-5, 0, 0]"
    assert win.windowTitle().startswith("ChipSim - aisi1045_oxley.json")
    after = image_array(win.view.grab_image())
    assert np.abs(after.astype(int) - before.astype(int)).max() > 40   # the picture changed
    snap = run_steps(qtbot, win, 5)
    surf = next(s for s in snap.surfaces if s.role == "tool")
    assert abs(surf.offset[0] / snap.time + 5.0) < 1e-6      # the tool moves at -5 m/s
    # Reset rebuilds the edited project, not the file
    with qtbot.waitSignal(win.project_loaded, timeout=60000) as blocker:
        qtbot.mouseClick(win.reset_button, Qt.MouseButton.LeftButton)
    assert blocker.args[0]["particles"] == n1

    # Save as: the user's other keys kept as written, the new value in, chipsim info accepts it
    out = tmp_path / "edited.json"
    panel.save_as(out)
    saved = json.loads(out.read_text())
    original = json.loads(OXLEY.read_text())
    assert list(saved) == list(original)
    assert saved["feedRate"] == [-5, 0, 0]
    assert saved["sampleDistanceTable"][0]["value"] == 3e-05
    assert {k: v for k, v in saved.items() if k not in ("feedRate", "sampleDistanceTable")} \
        == {k: v for k, v in original.items() if k not in ("feedRate", "sampleDistanceTable")}
    r = subprocess.run([sys.executable, "-m", "chipsim", "info", str(out)], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    count = re.search(r"^particles\s+([\d,]+)", r.stdout, re.M)
    assert count and int(count.group(1).replace(",", "")) == n1, r.stdout
    # an emptied field removes the key (its default applies)
    _type(qtbot, feed, "")
    panel.check()
    assert "feedRate" not in panel.values()
    # the panel in the window: wide enough for key, field and unit
    shot = win.grab_window()
    shot.save(str(tmp_path / "panel.png"))
    img = image_array(shot)
    dock = win.parameters_dock
    assert dock.width() >= panel.scroll.minimumWidth()
    unit = panel.field("maxSimulationTime").unit
    panel.scroll.ensureWidgetVisible(unit)
    qtbot.wait(50)
    assert unit.visibleRegion().boundingRect().width() > 0
    assert img.shape[1] == win.width()
