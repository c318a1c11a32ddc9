"""Make the README pictures of replay and drawn rigid surfaces (docs/gui_replay*.png).

    xvfb-run -a -s "-screen 0 1600x1200x24" .venv/bin/python docs/make_replay_screenshots.py

First a real run, unless its folder is there: the AISI 1045 cut of
``projects/cutting/aisi1045_oxley.json`` at h/5 (30 um, 1,110 particles) over 0.4 mm of cut,
a state file every 3,000 steps (``chipsim run ... --save-every 3000 --out out/readme_cut``,
about three minutes on two cores). Then the real main window replays that folder
(``chipsim gui out/readme_cut``): the whole window at the last state coloured by temperature
with the plotter (the run's tool force and energies, a cursor at the state's time), and the
view alone at an earlier state in the legacy GL 1.4 renderer. The tool is the solver's
implicit rigid surface, drawn as its outline polygon. Where ``benchmarks/cutting.py slice``
has left its 3D slice (four particles thick between two mirror planes), its last state too:
the tool as a shaded surface, the back mirror plane translucent behind the material.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "docs"))
from make_screenshots import wait  # noqa: E402  (the event loop until a condition holds)

DOCS = ROOT / "docs"
RUN = ROOT / "out" / "readme_cut"
#: the 3D slice of ``benchmarks/cutting.py`` (case 'slice'): tool and mirror planes in 3D
SLICE = ROOT / "benchmarks" / "out" / "cutting_slice" / "runs" / "slice_3d"


def make_run() -> None:
    if list(RUN.glob("state_*.h5")):
        return
    data = json.loads((ROOT / "projects" / "cutting" / "aisi1045_oxley.json").read_text())
    data["sampleDistanceTable"] = [{"material": "Steel", "value": 3e-5},
                                   {"material": "Tool", "value": 3e-5}]
    data["fixedLayerHeight"] = data["fixedColumnWidth"] = 6e-5
    data["maxSimulationTime"] = 1.2e-4
    data["comment"] = ("projects/cutting/aisi1045_oxley.json at h/5 (30 um) for the README "
                       "replay pictures: 0.4 mm of cut")
    RUN.mkdir(parents=True, exist_ok=True)
    project = RUN.parent / "readme_cut.json"
    project.write_text(json.dumps(data, indent=1))
    subprocess.run([sys.executable, "-m", "chipsim", "run", str(project), "--save-every",
                    "3000", "--out", str(RUN), "--quiet"], check=True, cwd=ROOT,
                   env={**os.environ, "NUMBA_NUM_THREADS": os.environ.get("NUMBA_NUM_THREADS",
                                                                          "1")})


def main() -> int:
    from PySide6.QtCore import QSettings
    from PySide6.QtWidgets import QApplication

    from chipsim.gui.main_window import MainWindow
    make_run()
    app = QApplication.instance() or QApplication(["chipsim"])
    settings = QSettings(str(DOCS / ".screenshots.ini"), QSettings.Format.IniFormat)
    win = MainWindow(settings=settings)
    win.resize(1400, 900)
    win.show()
    win.show_plotter.setChecked(True)
    shown = []
    win.replay_shown.connect(shown.append)
    win.error_shown.connect(lambda title, msg: shown.append(f"error: {msg}"))
    win.open_project(RUN)
    wait(app, lambda: bool(shown))
    if isinstance(shown[-1], str):
        raise RuntimeError(shown[-1])
    last = len(win.replay_index) - 1

    def show(k):
        shown.clear()
        win.replay_seek(k)
        wait(app, lambda: k in shown)
        for _ in range(20):
            app.processEvents()

    show(last)
    win.set_attribute("temperature")
    win.view.update()
    app.processEvents()
    win.grab_window().save(str(DOCS / "gui_replay.png"))
    snap = win.snapshot
    print(f"replay: {len(win.replay_index)} steps, shown step {snap.step} (t = {snap.time:.4g} "
          f"s), tool at x offset {1e3 * snap.surfaces[0].offset[0]:.3f} mm")
    show(max(last // 2, 0))
    win.set_renderer("legacy")
    win.save_screenshot(DOCS / "gui_replay_legacy.png")
    print(f"legacy: step {win.snapshot.step}")
    names = ["gui_replay.png", "gui_replay_legacy.png"]
    win.set_renderer("modern")
    if list(SLICE.glob("state_*.h5")):            # benchmarks/cutting.py slice, when made
        shown.clear()
        win.open_project(SLICE)
        wait(app, lambda: bool(shown))
        win.set_attribute("temperature")
        win.set_view("fit all")
        win.view.camera.yaw, win.view.camera.pitch = -0.65, 0.30     # from the chip side
        win.view.camera.zoom(3)
        for _ in range(20):
            app.processEvents()
        win.save_screenshot(DOCS / "gui_rigid_3d.png")
        names.append("gui_rigid_3d.png")
    win.close()
    (DOCS / ".screenshots.ini").unlink(missing_ok=True)
    for name in names:
        print(f"wrote docs/{name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
