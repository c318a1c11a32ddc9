"""One sweep run: metrics against mechanics, unstable runs, wall-clock limits, crashes.

The runs are in this process (``run_one``) or in one child process (``execute_run``); no Dask.
Scenes are 400 particles, a few hundred steps.
"""

import json
import math
import os
import signal
import threading
import time

import pytest

from chipsim.batch import metrics, runner
from chipsim.solvers.base import GravitySolver
from chipsim.state import State

T = 2e-3          # simulated time [s]
DT = 1e-5         # fixed step [s]
TINY = {"sceneType": "MCA_BLOCK", "dimension": 2, "timeStepMode": "fixed", "stepTime": DT,
        "maxSimulationTime": T, "blockDimensions": [0.01, 0.01, 0.01],
        "blockPosition": [0.0, 0.01, 0.0], "blockMaterial": "Steel", "floorMaterial": "None",
        "sampleDistanceTable": [{"material": "Steel", "value": 0.0005}],
        # a soft steel (E = 100 kPa): dt = 1e-5 s is below the stability bound (1.3e-5 s) of
        # an interacting solver too, and the unstressed block falls as a rigid body
        "youngsModulusTable": [{"material": "Steel", "value": 1e5}]}


@pytest.fixture(autouse=True)
def one_numba_thread():
    """Runs in this process use one numba thread, as a sweep's runs on a 2-core machine do
    (parallel kernels on a loaded machine wait for the busy core)."""
    import numba
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)


def run_dir(tmp_path, **changes):
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "project.json").write_text(json.dumps({**TINY, **changes}))
    return folder


def quiet(_line):
    pass


def test_free_fall_run_matches_mechanics_and_writes_its_folder(tmp_path):
    """Leapfrog with constant g is exact: u = g t^2 / 2, energy conserved to round-off."""
    g = 9.81
    folder = run_dir(tmp_path, gravityTable=[{"material": "Steel", "value": g}],
                     saveIntervall=100, screenshotIntervall=100)
    res = runner.run_one(folder, digest="abc", log=quiet)
    assert res["status"] == "ok" and res["stable"] is True and res["hash"] == "abc"
    assert res["steps"] == round(T / DT)
    assert res["max_displacement"] == pytest.approx(0.5 * g * T ** 2, rel=1e-9)
    assert res["peak_displacement"] == pytest.approx(0.5 * g * T ** 2, rel=1e-9)
    assert abs(res["energy_growth_peak"]) < 1e-12
    m = 400 * 7850.0 * 0.0005 ** 2            # 2D: mass per unit depth of 400 particles
    assert res["energy_final"]["kinetic"] == pytest.approx(0.5 * m * (g * T) ** 2, rel=1e-6)
    assert res["tool_force_source"] == "no tool in the scene" and res["tool_force_mean"] is None
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["frames", "particles.pvd", "particles_000000.vtu", "particles_000100.vtu",
                     "particles_000200.vtu", "project.json", "result.json", "run.json",
                     "series.csv", "state_00000100.h5", "state_00000200.h5"]
    frames = sorted(p.name for p in (folder / "frames").glob("frame_*.png"))
    assert frames == ["frame_00000000.png", "frame_00000100.png", "frame_00000200.png"]
    assert res["frames"] == [f"frames/{f}" for f in frames]
    assert json.loads((folder / "result.json").read_text()) == json.loads(json.dumps(res))
    rows = (folder / "series.csv").read_text().splitlines()
    # header, the start, a row every seriesIntervall (default 20) steps; the end is one of them
    assert len(rows) == 1 + 1 + 200 // runner.MONITOR_EVERY


def test_positions_going_non_finite_make_the_run_unstable(tmp_path):
    """g = 1e308 with dt = 1 s overflows v and x within a few steps."""
    folder = run_dir(tmp_path, gravityTable=[{"material": "Steel", "value": 1e308}],
                     stepTime=1.0, maxSimulationTime=1000.0)
    res = runner.run_one(folder, log=quiet, monitor_every=10_000)
    assert res["status"] == "unstable" and res["stable"] is False
    assert res["reason"].startswith("the run blew up at step")
    assert res["steps"] <= 100                # Simulation checks positions every 100 steps
    text = (folder / "result.json").read_text()
    json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in result.json"))
    assert res["max_displacement"] is None or not math.isfinite(res["max_displacement"])


class AntiDamped(GravitySolver):
    """a = +gamma v: kinetic energy grows as exp(2 gamma t), positions stay finite."""

    gamma = 5000.0

    def step(self, state):
        state.a[:] = self.gamma * state.v


def test_energy_growth_makes_the_run_unstable(tmp_path, monkeypatch):
    monkeypatch.setattr("chipsim.simulation.solver_for",
                        lambda spec, name=None: ("anti-damped", AntiDamped, ""))
    folder = run_dir(tmp_path, gravityTable=[{"material": "Steel", "value": 0.0}],
                     useFixedVelocity=True, fixedVelocity=[0.1, 0.0, 0.0])
    res = runner.run_one(folder, log=quiet, energy_limit=10.0)
    assert res["status"] == "unstable" and res["stable"] is False
    assert res["reason"].startswith("energy grew by")
    # E_s = E_kin(0) + M v^2/2 = 2 E_kin(0); growth > 10 once exp(2 gamma t) > 21
    t_limit = math.log(21.0) / (2 * AntiDamped.gamma)
    assert t_limit < res["time"] <= t_limit + (runner.MONITOR_EVERY + 1) * DT
    assert res["energy_scale"] == pytest.approx(2 * res["energy_initial"]["kinetic"])
    assert res["max_displacement"] is not None and math.isfinite(res["max_displacement"])
    assert res["steps"] < round(T / DT)


def test_energy_scale_has_a_floor_for_a_scene_at_rest():
    st = State.allocate(2, 2, ["Steel"])
    st.m[:] = 2.0
    e0 = {"kinetic": 0.0, "gravitational": 0.0, "elastic": 0.0, "total": 0.0}
    assert metrics.energy_scale(e0, st, 0.0) == pytest.approx(0.5 * 4.0 * 1e-6)
    st.x[1, 1] = 0.5
    st.v[0] = [3.0, 4.0]
    # sum |E_c| + M (g H + v_ref^2 / 2) = 0 + 4 (10 * 0.5 + 12.5)
    assert metrics.energy_scale(e0, st, 10.0) == pytest.approx(4.0 * (5.0 + 12.5))
    assert metrics.energy_growth({"total": float("nan")}, e0, 1.0) == math.inf


def test_a_run_past_its_wall_clock_limit_stops_itself(tmp_path):
    folder = run_dir(tmp_path, maxSimulationTime=100.0)          # 10 million steps
    res = runner.run_one(folder, timeout=0.5, log=quiet)
    assert res["status"] == "timeout" and res["stable"] is None
    assert "wall-clock limit of 0.5 s" in res["reason"]
    assert 0 < res["steps"] < 10_000_000 and res["wall_seconds"] < 30


def test_a_run_that_does_not_stop_is_killed(tmp_path, monkeypatch):
    """The task kills the child after timeout + KILL_GRACE (a hang inside a kernel)."""
    monkeypatch.setattr(runner, "KILL_GRACE", 0.2)
    folder = run_dir(tmp_path, maxSimulationTime=100.0)
    start = time.perf_counter()
    res = runner.execute_run(str(folder), "h1", timeout=0.01, energy_limit=10.0, threads=1)
    assert time.perf_counter() - start < 20
    assert res["status"] == "timeout" and res["hash"] == "h1"
    assert res["reason"].startswith("killed after")
    assert runner.read_result(folder)["status"] == "timeout"
    assert not runner.FINISHED.__contains__(res["status"])


def test_a_run_process_killed_mid_way_is_recorded_as_crashed(tmp_path):
    folder = run_dir(tmp_path, maxSimulationTime=100.0)
    killed = []

    def killer():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                info = json.loads((folder / runner.RUNNING).read_text())
            except (OSError, ValueError):
                time.sleep(0.02)
                continue
            if (folder / "series.csv").exists():          # stepping has begun
                os.kill(info["pid"], signal.SIGKILL)
                killed.append(info["pid"])
                return
            time.sleep(0.02)

    t = threading.Thread(target=killer)
    t.start()
    res = runner.execute_run(str(folder), "h2", timeout=60.0, energy_limit=10.0, threads=1)
    t.join()
    assert killed, "the run never started"
    assert res["status"] == "crashed" and "signal 9" in res["reason"]
    assert res["status"] not in runner.FINISHED


def test_execute_run_sets_numba_threads(tmp_path):
    folder = run_dir(tmp_path)
    res = runner.execute_run(str(folder), "h3", timeout=60.0, energy_limit=10.0, threads=1)
    assert res["status"] == "ok" and res["numba_threads"] == 1 and res["hash"] == "h3"
    assert "project" in (folder / "run.log").read_text()     # the child's log
    assert not (folder / runner.RUNNING).exists()


def test_mca_cutting_run_reports_the_force_on_its_particle_tool(tmp_path):
    """The MCA solver sums the reaction of the pair forces on its particle tool
    (``MCASolver.body_forces``): the run reports it, as for the other tools."""
    folder = tmp_path / "cut"
    folder.mkdir()
    (folder / "project.json").write_text(json.dumps({
        "sceneType": "MCA_CUTTING", "dimension": 2, "timeStepMode": "auto",
        "maxSimulationTime": 2e-6, "workpieceDimensions": [0.006, 0.003, 0.003],
        "toolDimensions": [0.002, 0.003, 0.003], "cuttingEdgeCenter": [0.0, 0.0025, 0.0],
        "fixedLayerHeight": 0.0005, "fixedColumnWidth": 0.0005,
        "sampleDistanceTable": [{"material": "Steel", "value": 0.00025},
                                {"material": "Tool", "value": 0.00025}]}))
    res = runner.run_one(folder, log=quiet)
    assert res["status"] in ("ok", "unstable")
    assert res["particles"] == 360 and res["particles_fixed"] == 140
    assert res["tool_force_source"] == "Simulation.body_forces"
    assert res["tool_force_peak"] > 0.0 and len(res["tool_force_mean"]) == 3
    with open(folder / "series.csv") as f:
        header = f.readline().strip().split(",")
    assert header[-3:] == ["force_tool_x", "force_tool_y", "force_tool_z"]


def test_sph_cutting_run_writes_forces_csv_and_the_cutting_summary(tmp_path):
    """A CUTTING run in a sweep writes forces.csv and the "cutting" object of result.json, as
    chipsim run does (rigid tool: the force is reported). The energy balance counts the work
    the tool does on the workpiece (``rigid_work``), so a cut is no energy growth: "ok"."""
    folder = tmp_path / "sphcut"
    folder.mkdir()
    (folder / "project.json").write_text(json.dumps({
        "sceneType": "SPH_CUTTING", "sphSolidModel": "updated-lagrangian",
        "maxSimulationTime": 1e-5, "workpieceDimensions": [0.0006, 0.0003, 0.0001],
        "uncutChipThickness": 0.0001, "cuttingEdgeCenter": [0.00003, 0.0, 0.0],
        "cuttingAngle": 0.0, "wedgeAngle": 80.0, "toolDimensions": [0.0003, 0.0003, 0.0001],
        "feedRate": [-10.0, 0.0, 0.0], "fixedLayerHeight": 1.6e-5, "fixedColumnWidth": 1.6e-5,
        "sampleDistanceTable": [{"material": "Steel", "value": 3e-5},
                                {"material": "Tool", "value": 3e-5}]}))
    res = runner.run_one(folder, log=quiet)
    assert res["status"] == "ok", res["reason"]
    assert res["energy_final"]["rigid_work"] < 0.0          # the tool fed energy in
    c = res["cutting"]
    assert c["tool_force_reported"] and c["cut_length"] > 0.0
    assert c["cutting_force"] > 0.0
    with open(folder / "forces.csv") as f:
        header = f.readline().strip().split(",")
    assert header[:7] == ["time", "cut_length", "Fx", "Fy", "Fz", "Fc", "Ft"]
