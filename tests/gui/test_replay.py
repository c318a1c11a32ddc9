"""Replay of an output folder (issue 16): a time slider over the state files and frames of a
``chipsim run --out`` folder, playing forwards and backwards; ``chipsim gui OUTDIR`` opens it.

The folder is made by a real run in the test's tmp dir: a cube sliding at 60 m/s over the
floor (MCA, dt 1 us), a state every 10 steps and a frame every 20 (step 0 has a frame only)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from gui_helpers import ROOT, image_array, nonbackground, read_png

from chipsim.render import colormap as cm


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("replay")
    data = json.loads((ROOT / "projects" / "mca_cube_drop.json").read_text())
    data.update(useFixedVelocity=True, fixedVelocity=[60.0, 0.0, 0.0], stepTime=1e-6)
    project = tmp / "slide.json"
    project.write_text(json.dumps(data))
    out = tmp / "run"
    r = subprocess.run([sys.executable, "-m", "chipsim", "run", str(project), "--steps", "40",
                        "--save-every", "10", "--frames-every", "20", "--frame-size", "480x320",
                        "--out", str(out), "--quiet"], capture_output=True, text=True,
                       timeout=300, cwd=ROOT, env={**os.environ, "NUMBA_NUM_THREADS": "1"})
    assert r.returncode == 0, r.stdout + r.stderr
    assert len(list(out.glob("state_*.h5"))) == 4
    return out


def show(qtbot, win, position):
    with qtbot.waitSignal(win.replay_shown, timeout=30000,
                          check_params_cb=lambda k: k == position):
        win.replay_slider.setValue(position)
    qtbot.wait(50)


def steel_column(win) -> float:
    """Mean column of the cube's (flat, exact) colour in the view."""
    img = image_array(win.view.grab_image())
    hit = np.abs(img.astype(int) - cm.palette_color(0).astype(int)).max(axis=2) <= 2
    assert hit.sum() > 500
    return float(np.nonzero(hit)[1].mean())


def test_slider_plays_the_states_and_frames_of_a_run_folder(qtbot, window, run_folder,
                                                            tmp_path):
    with qtbot.waitSignal(window.replay_shown, timeout=60000):
        window.open_project(run_folder)                  # a folder: replay
    index = window.replay_index
    assert [e.step for e in index.entries] == [0, 10, 20, 30, 40]
    assert index[0].state is None and index[0].frame is not None       # a frame only
    assert window.replay_bar.isVisible() and window.replay_slider.maximum() == 4
    assert not window.start_button.isEnabled()          # a replay runs nothing
    # step 0: the frame (a picture of the run, not background)
    assert window.view_stack.currentWidget() is window.frame_label
    frame = read_png(window.save_screenshot(tmp_path / "frame0.png"))
    assert (np.abs(frame.astype(int) - frame[0, 0].astype(int)).max(axis=2) > 30).mean() > 0.05
    assert window.time_label.text() == "t = 0 s"

    # the slider to a state: the particles in the view, the time of that state
    window.flat.setChecked(True)
    show(qtbot, window, 1)
    assert window.view_stack.currentWidget() is window.view
    assert window.snapshot.step == 10 and window.time_label.text() == "t = 1e-05 s"
    assert "step 10" in window.replay_label.text()
    # the plotter shows the run's own series.csv (a row every 20 steps), a cursor at t
    assert window.plotter.series["time"] == pytest.approx([0.0, 2e-5, 4e-5])
    assert window.plotter.series["kinetic"][0] == pytest.approx(0.5 * 1000 * window.snapshot.m[
        window.snapshot.body == 0].mean() * 60.0 ** 2, rel=1e-6)
    assert window.plotter.cursor == pytest.approx(1e-5)
    col10 = steel_column(window)
    show(qtbot, window, 4)
    assert window.snapshot.step == 40 and window.time_label.text() == "t = 4e-05 s"
    col40 = steel_column(window)
    # 30 us at 60 m/s: the cube moved 1.8 mm (12 % of its size) to the right
    assert col40 > col10 + 5
    img40 = image_array(window.view.grab_image())
    show(qtbot, window, 1)
    assert steel_column(window) == pytest.approx(col10, abs=0.5)      # the same picture again
    assert (image_array(window.view.grab_image()) != img40).any(axis=2).sum() > 500

    # play backwards from the end, then forwards: every step in order
    show(qtbot, window, 4)
    seen = []
    window.replay_shown.connect(seen.append)
    window.replay_play(-1)
    qtbot.waitUntil(lambda: not window.replaying, timeout=30000)
    assert seen == [3, 2, 1, 0] and window.replay_position == 0
    seen.clear()
    window.replay_play(1)
    qtbot.waitUntil(lambda: not window.replaying, timeout=30000)
    assert seen == [1, 2, 3, 4] and window.snapshot.step == 40
    window.replay_shown.disconnect(seen.append)

    # resume from a state: the window runs on from there, the replay ends
    show(qtbot, window, 2)
    with qtbot.waitSignal(window.project_loaded, timeout=60000) as blocker:
        window.replay_resume.click()
    assert blocker.args[0]["kind"] == "state" and window.snapshot.step == 20
    assert not window.replay_bar.isVisible() and window.start_button.isEnabled()
    assert nonbackground(image_array(window.view.grab_image()), window.view.settings).any()


def test_chipsim_gui_opens_an_output_folder(run_folder, tmp_path):
    shot = tmp_path / "replay.png"
    r = subprocess.run([sys.executable, "-m", "chipsim", "gui", str(run_folder),
                        "--screenshot", str(shot), "--size", "400x300"], capture_output=True,
                       text=True, timeout=120, cwd=ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert read_png(shot).size                         # the first step: its frame
    empty = tmp_path / "empty"
    empty.mkdir()
    r = subprocess.run([sys.executable, "-m", "chipsim", "gui", str(empty), "--screenshot",
                        str(shot)], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert r.returncode == 2 and "no state files" in r.stderr and len(
        r.stderr.strip().splitlines()) == 1


def test_a_damaged_state_file_is_an_error_and_the_replay_goes_on(qtbot, window, run_folder,
                                                                 tmp_path):
    import shutil
    folder = tmp_path / "run"
    shutil.copytree(run_folder, folder)
    bad = folder / "state_00000030.h5"
    data = bad.read_bytes()
    bad.write_bytes(data[: len(data) // 2])             # cut short: not readable
    with qtbot.waitSignal(window.replay_shown, timeout=60000):
        window.open_project(folder)
    assert [e.step for e in window.replay_index.entries] == [0, 10, 20, 40]
    index = window.replay_index
    # a header that reads but arrays that do not: the dialog says so, the slider goes on
    bad2 = folder / "state_00000020.h5"
    good = bad2.read_bytes()
    bad2.write_bytes(good[:-4096])
    with qtbot.waitSignal(window.error_shown, timeout=30000) as blocker:
        window.replay_slider.setValue(2)
    assert "state_00000020.h5" in blocker.args[1]
    qtbot.waitUntil(lambda: window.replay_position == 2, timeout=10000)
    assert window.view_stack.currentWidget() is window.frame_label     # its frame instead
    show(qtbot, window, 3)
    assert window.snapshot.step == 40 and index is window.replay_index

