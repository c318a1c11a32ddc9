"""The plotter in cutting scenes (issue 16): the chart of the force on the tool shows the
cutting force F'c and the thrust force F't per width in N/mm
(``CuttingSetup.per_width`` of the solver's tool force; 2D: per mm of depth), while stepping
and in a replay of the run's ``series.csv``; other scenes keep Fx, Fy, |F|."""

from __future__ import annotations

import json

import numpy as np
import pytest
from gui_helpers import CUBE, ROOT, run_steps, wait_loaded

from chipsim.analysis.cutting import CuttingSetup
from chipsim.gui.plotter import CUTTING_TITLE_2D, LABELS

OXLEY = ROOT / "projects" / "cutting" / "aisi1045_oxley.json"


def test_cutting_scene_charts_cutting_and_thrust_force_per_width(qtbot, window):
    """aisi1045_oxley with the cutting edge moved to the workpiece's front end (x = 0, from
    40 um ahead of it: 7,500 steps at this dt), so the tool pushes on it within the steps."""
    data = json.loads(OXLEY.read_text())
    data["cuttingEdgeCenter"][0] = 0.0
    info = wait_loaded(qtbot, window, data, timeout=120000)
    assert isinstance(info["cutting"], CuttingSetup)
    window.show_plotter.setChecked(True)
    plotter = window.plotter
    rows = []                                    # the worker's series rows, as handed over
    add_series = plotter.add_series

    def spy(columns, new_rows):
        rows.extend(dict(zip(columns, r)) for r in new_rows)
        add_series(columns, new_rows)

    plotter.add_series = spy
    run_steps(qtbot, window, 60, timeout=120000)
    sim = window.worker.sim                      # stopped: the worker does not touch it now
    setup = CuttingSetup.from_spec(sim.spec)

    plotter.grab()
    title, lines, t, values = plotter.force_chart()
    assert title == CUTTING_TITLE_2D and title.startswith("cutting, thrust force")
    assert "[N/mm]" in title and title in plotter.axes and plotter.axes[title] is not None
    assert [LABELS[name] for name, _c in lines] == ["F'c", "F't"]

    # the series rows of the solver's tool force (force_tool_x/y), per width
    assert len(rows) >= 2 and list(t) == [r["time"] for r in rows]
    want = np.array([setup.per_width((r["force_tool_x"], r["force_tool_y"])) for r in rows])
    assert np.array_equal(values["cutting_force"], want[:, 0])
    assert np.array_equal(values["thrust_force"], want[:, 1])
    assert np.array_equal(plotter.force_rows["cutting_force"], want[:, 0])
    # and the snapshot points: the last one is the solver's tool force now
    s = plotter.series
    assert s["time"][-1] == sim.time
    fc, ft = setup.per_width(sim.tool_force())
    assert (s["cutting_force"][-1], s["thrust_force"][-1]) == (fc, ft)
    # the tool has met the workpiece: a real force, against the cut (F'c > 0)
    assert np.isfinite(want).all() and want[:, 0].max() > 1.0


def test_replay_of_a_cut_charts_cutting_and_thrust_force(qtbot, window, tmp_path):
    from chipsim.simulation import Simulation
    sim = Simulation.from_file(OXLEY)
    sim.save(tmp_path / "state_00000000.h5")
    t = np.linspace(0.0, 1e-6, 5)
    fx, fy = 8e5 * np.arange(5), 1e5 * np.arange(5)    # N per m of depth, tool along -x
    lines = ["step,time,energy_kinetic,energy_elastic,force_tool_x,force_tool_y,force_tool_z"]
    lines += [f"{10 * k},{t[k]:.17g},0,0,{fx[k]:.17g},{fy[k]:.17g},0" for k in range(5)]
    (tmp_path / "series.csv").write_text("\n".join(lines) + "\n")
    with qtbot.waitSignal(window.replay_shown, timeout=60000):
        window.open_replay(tmp_path)
    plotter = window.plotter
    setup = CuttingSetup.from_spec(sim.spec)
    plotter.grab()
    title, _lines, tt, values = plotter.force_chart()
    assert title == CUTTING_TITLE_2D and title in plotter.axes
    want = np.array([setup.per_width((a, b)) for a, b in zip(fx, fy)])
    assert list(tt) == list(t)
    assert np.array_equal(values["cutting_force"], want[:, 0])
    assert np.array_equal(values["thrust_force"], want[:, 1])
    assert want[-1, 0] == pytest.approx(3200.0) and want[-1, 1] == pytest.approx(400.0)


def test_other_scenes_keep_fx_fy(qtbot, window):
    info = wait_loaded(qtbot, window, CUBE)
    assert info["cutting"] is None
    title, lines, _t, _v = window.plotter.force_chart()
    assert title == "force on the tool [N]"
    assert [name for name, _c in lines] == ["force_abs", "force_x", "force_y"]
    assert "cutting_force" not in window.plotter.series
