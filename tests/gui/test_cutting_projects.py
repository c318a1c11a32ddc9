"""The shipped cutting projects open in the real window, step and show the workpiece and the
tool (chip-formation issue: "each runs with chipsim run and opens in the GUI")."""

from __future__ import annotations

import pytest
from gui_helpers import ROOT, nonbackground, read_png, run_steps, wait_loaded

CUTTING = sorted((ROOT / "projects" / "cutting").glob("*.json"))


@pytest.mark.parametrize("path", CUTTING, ids=[p.stem for p in CUTTING])
def test_cutting_project_opens_steps_and_shows_particles(qtbot, window, tmp_path, path):
    info = wait_loaded(qtbot, window, path, timeout=120000)
    assert info["particles"] > 1000
    snap = run_steps(qtbot, window, 3, timeout=120000)
    assert snap.step == 3
    img = read_png(window.save_screenshot(tmp_path / f"{path.stem}.png"))
    drawn = nonbackground(img, window.view.settings)
    # the scene fills a good part of the view, and it is not one flat colour
    assert drawn.mean() > 0.05
    assert len({tuple(c) for c in img[drawn][::97]}) > 3


@pytest.mark.parametrize("name, reported", [("aisi1045_oxley", True),
                                            ("seed_sph_cutting", True),
                                            ("seed_mca_cutting", True)])
def test_plotter_shows_the_tool_force_where_the_solver_reports_it(qtbot, window, name,
                                                                  reported):
    """The plotter's force chart reads the worker's series rows (``Simulation.body_forces``):
    the rigid-surface tool, the SPH tool of boundary particles and, since MCASolver.body_forces
    (516f0d6), the MCA particle tool report it (a solver that does not says so in the chart:
    test_plotter_history.py)."""
    wait_loaded(qtbot, window, ROOT / "projects" / "cutting" / f"{name}.json", timeout=120000)
    window.show_plotter.setChecked(True)
    run_steps(qtbot, window, 40, timeout=120000)
    assert window.plotter.has_force is reported
    assert bool(window.plotter.force_rows["time"]) is reported
    window.plotter.grab()
