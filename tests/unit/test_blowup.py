"""The one blow-up detector (``chipsim.simulation``): non-finite positions, particles moving
several diameters per step, and energy growth that nothing paid for; what ``chipsim run`` and a
sweep make of it.

The seed's cube at rest (``projects/mca_cube_rest.json``, stable bound 1.35e-7 s) is the
blown-up run: with stepTime 2e-5 s its automata reach 1e19 m/s within 100 steps (caught by
speed); with 5e-6 s they stay below a diameter per step, and the total energy has grown from
1.9 mJ to 0.90 J by step 100, 25 times the scene's energy scale plus the energy put in (caught
by the energy rule).
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from chipsim.batch import runner
from chipsim.simulation import ENERGY_GROWTH_LIMIT, BlowUpError, Simulation
from chipsim.solvers.base import GravitySolver

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from mca_scenes import pushed_block  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CUBE = ROOT / "projects" / "mca_cube_rest.json"


def cube(step_time: float) -> dict:
    d = json.loads(CUBE.read_text())
    d["stepTime"] = step_time
    return d


def test_shipped_cube_at_rest_does_not_trip_the_energy_rule():
    sim = Simulation.from_dict(cube(1e-7))
    sim.run(steps=300)
    assert abs(sim.energy_growth) < 1e-6 and sim.energy_growth_peak < 1e-6


def test_energy_growth_stops_a_run_whose_speeds_are_still_moderate():
    sim = Simulation.from_dict(cube(5e-6))
    with pytest.raises(BlowUpError, match=r"the run blew up at step 100 .*the total energy "
                                          r"grew from .* times the energy scale"):
        sim.run(steps=1000)
    st = sim.state
    speed = np.linalg.norm(st.v[~st.fixed], axis=1).max()
    assert speed * st.dt < 2.0 * st.radius.max()         # not a diameter per step
    assert sim.energy_growth > ENERGY_GROWTH_LIMIT


def test_chipsim_run_stops_with_one_line_and_exit_code_3(tmp_path, capsys):
    from chipsim.cli import EXIT_UNSTABLE, main
    project = tmp_path / "cube.json"
    project.write_text(json.dumps(cube(2e-5)))
    out = tmp_path / "out"
    code = main(["run", str(project), "--steps", "300", "--quiet", "--out", str(out)])
    assert code == EXIT_UNSTABLE == 3
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err
    assert lines[0].startswith("chipsim: unstable: the run blew up at step 100 ")
    assert "moves at" in lines[0]                   # the speed rule caught this one
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "unstable" and info["reason"].startswith("the run blew up")
    assert (out / "series.csv").exists()


def test_a_sweep_run_that_blows_up_is_unstable(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    d = cube(5e-6)
    d["maxSimulationTime"] = 5e-3                  # 1000 steps; it stops at step 100
    (folder / "project.json").write_text(json.dumps(d))
    res = runner.run_one(folder, log=lambda line: None, energy_limit=math.inf)
    assert res["status"] == "unstable" and res["stable"] is False
    assert res["reason"].startswith("the run blew up at step 100 ")
    assert "total energy grew" in res["reason"] and res["steps"] == 100


def pushed(model: str) -> dict:
    """The free block pushed by an MCA tool of tests/physics/test_mca_body_forces.py."""
    return pushed_block(2, model)


def test_the_work_of_a_tool_and_the_energy_of_new_links_are_paid_for():
    """A tool pushing a free block puts work in, and links that form at r_min bring their
    potential (calibrated springs: about 30 times the scene's energy scale here); neither
    trips the rule."""
    sim = Simulation.from_dict(pushed("calibrated"))
    sim.run(steps=1500)
    e_in = sim.solver.energy_input(sim.state)
    assert sim._work > 0.0 and e_in > ENERGY_GROWTH_LIMIT * sim._energy_scale
    assert sim.energy_growth_peak < 1.0


class Unreported(GravitySolver):
    """Reports no body force: the work of a moving fixed body is unknown."""

    def body_forces(self, state):
        return {}


def test_an_unreported_force_on_a_moving_body_turns_the_energy_rule_off(monkeypatch):
    monkeypatch.setattr("chipsim.simulation.solver_for",
                        lambda spec, name=None: ("unreported", Unreported, ""))
    sim = Simulation.from_dict(pushed("seed"))
    sim.run(steps=100)
    assert any("checks no energy growth" in n for n in sim.notes)
    assert math.isnan(sim.energy_growth)


def test_a_sweep_run_is_not_unstable_for_energy_that_was_put_in(tmp_path):
    """The sweep's energyGrowthLimit counts the same energy put in: the pushed block's new
    links bring far more than 10 times the scene's energy scale, and the run is "ok"."""
    folder = tmp_path / "run"
    folder.mkdir()
    d = pushed("calibrated")
    d["maxSimulationTime"] = 3.2e-5                    # 1500 steps
    (folder / "project.json").write_text(json.dumps(d))
    res = runner.run_one(folder, log=lambda line: None, energy_limit=10.0)
    assert res["energy_growth_peak"] > 10.0            # (E - E0) / E_s, the metric
    assert res["status"] == "ok" and res["energy_growth_paid"] < 1.0
    assert res["energy_put_in"] > 10.0 * res["energy_scale"]
