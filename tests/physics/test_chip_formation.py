"""Chip formation in a small 2D orthogonal cut (chip-formation issue, acceptance "geometry"):
the shipped AISI 1045 case (projects/cutting/aisi1045_oxley.json) at a coarse resolution that CI
affords, h / 5 = 30 um (the shipped default is h / 10), a short workpiece, 0.7 mm of cut; every
other key as shipped (with the shipped friction, mu = 0.43 with frictional heating, the chip
root keeps growing until about 0.35 mm of cut: the second-half volume slope below is 1.12 h
after 0.5 mm of cut and 1.07 h after 0.7 mm; with mu = 0.35 and no frictional heat the volume
rate was steady from about 0.25 mm on).

- material separates at the edge: the particles that started above the edge height are
  carried up, those below it stay below it (the machined surface);
- the chip rises above the uncut surface ahead of the tool;
- no particle centre inside the tool; no particle lost (all finite, inside a box around the
  scene);
- rake trend: from -7 to +20 deg rake the forces and the chip ratio fall, the shear angle
  rises;
- the volume of material above the uncut surface grows by h per unit cut length within 10 %
  (plane strain conserves volume; the elastic compression is below 1 %): the slope of a
  straight-line fit of that volume against the cut length over the second half of the cut.
  The volume itself is not h x cut length: the chip root between the edge and the free
  surface is still below the surface, and the uncut material ahead of the shear zone is
  pushed up, both of a size that stays constant in a steady cut (mu = 0.35 without frictional
  heat: at 0.3 mm of cut here the volume is 1.17 h x cut length, at 0.5 mm 1.12; its slope
  over 0.1-0.3 mm 1.14 h, over 0.3-0.5 mm 0.96 h, over 0.4-0.6 mm 1.00 h).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from chipsim import Simulation
from chipsim.analysis import cutting as CU
from chipsim.analysis.cutting_recorder import CuttingRecorder
from chipsim.generator.scenes import tool_shape
from chipsim.project import parse_project

PROJECT = Path(__file__).resolve().parents[2] / "projects" / "cutting" / "aisi1045_oxley.json"
CUT = 0.7e-3


def run_cut(cut_length=CUT, out=None, **keys):
    """The coarse cut of the module docstring, run for ``cut_length`` [m] with the project
    keys ``keys`` changed; ``(spec, setup, sim)``, the run's cutting summary in
    ``sim.cutting``; ``out``: save the final state there."""
    data = json.loads(PROJECT.read_text())
    s = 30e-6
    data["sampleDistanceTable"] = [{"material": "Steel", "value": s},
                                   {"material": "Tool", "value": s}]
    data["workpieceDimensions"] = [cut_length + 0.8e-3, 0.36e-3, 0.1e-3]
    data["fixedLayerHeight"] = data["fixedColumnWidth"] = 3.0 * s
    data.pop("uncutChipThickness")
    data["uncutChipThickness"] = 0.15e-3
    data["cuttingEdgeCenter"] = [0.04e-3, 0.0, 0.0]
    data.update(keys)
    spec = parse_project(data, source="test_chip_formation")
    su = CU.CuttingSetup.from_spec(spec)
    sim = Simulation.from_spec(spec)
    st = sim.state
    until = (cut_length + su.edge0[0] - su.front) / su.speed
    series = []
    rec = CuttingRecorder(sim, None)

    def volume_above(s):
        rec(s)
        if s.steps % 500 == 0:
            a = (st.body == 0) & ~st.fixed & (st.x[:, 1] > su.y_top)
            series.append((su.cut_length(st.time), float(np.sum(st.m[a] / st.rho[a]))))

    sim.run(until=until, callback=volume_above)
    if out is not None:
        sim.save(out)
    sim.volume_series = np.array(series)
    sim.cutting = rec.finish(sim)
    return spec, su, sim


@pytest.fixture(scope="module")
def cut():
    return run_cut()


def test_material_separates_at_the_edge(cut):
    spec, su, sim = cut
    st = sim.state
    y0 = st.x0[:, 1]        # the reference positions travel with the particles when sorted
    wp = (st.body == 0) & ~st.fixed
    edge = su.edge(st.time)
    passed = wp & (st.x[:, 0] > edge[0] + 2 * st.radius)        # behind the tool: machined
    below = passed & (y0 < edge[1] - st.radius)
    # the machined surface stays below the edge height (within a particle radius)
    assert below.any()
    assert st.x[below, 1].max() < edge[1] + st.radius.max()
    # material that started above the edge and has been cut rose into the chip
    cut_x = st.x0[:, 0] > su.front - CUT + su.h
    above = wp & (y0 > edge[1] + st.radius) & cut_x
    assert above.any()
    assert np.all(st.x[above, 1] > edge[1])


def test_chip_rises_above_the_uncut_surface(cut):
    spec, su, sim = cut
    st = sim.state
    wp = (st.body == 0) & ~st.fixed
    edge = su.edge(st.time)
    ahead = wp & (st.x[:, 0] < edge[0]) & (st.x[:, 0] > edge[0] - 6 * su.h)
    assert st.x[ahead, 1].max() > su.y_top + 0.5 * su.h


def test_no_particle_inside_the_tool_and_none_lost(cut):
    spec, su, sim = cut
    st = sim.state
    wp = st.body == 0
    assert np.isfinite(st.x).all() and np.isfinite(st.v).all()
    L = spec["workpieceDimensions"][0]
    lo = np.array([su.front - L - 0.5e-3, -0.5e-3])
    hi = np.array([su.front + 0.5e-3, su.y_top + 2e-3])
    assert np.all((st.x[wp] > lo) & (st.x[wp] < hi))
    offset = su.velocity * st.time
    phi = tool_shape(spec).sdf(st.x[wp] - offset)
    assert phi.min() > 0.0, f"{int((phi <= 0).sum())} particle centres inside the tool"


def test_the_tool_takes_heat_and_the_exchange_conserves_energy(cut):
    """The shipped case conducts heat into the tool (toolHeatConduction follows
    heatConduction, on in CUTTING scenes): the tool holds heat, its hottest cell is hotter
    than the start and cooler than the hottest the chip was (heat flows down the gradient),
    and one more contact exchange on the final state moves heat from the particles' internal
    energy into the tool's without creating or losing any."""
    spec, su, sim = cut
    assert spec["toolHeatConduction"] is True
    st, solver = sim.state, sim.solver
    e0 = solver.energy(st)
    assert e0["tool_heat"] > 0.0
    c = sim.cutting
    T0 = float(spec.materials["Steel"].initialTemperature)
    assert T0 + 50.0 < c["tool_peak_temperature"] < c["peak_temperature"]
    idx, heat = solver.tool_heat.exchange(st, float(st.dt))
    assert heat.sum() < 0.0                                    # the chip is the hotter one
    solver.solid_model.add_heat(st, idx, heat)
    e1 = solver.energy(st)
    assert e1["tool_heat"] - e0["tool_heat"] == pytest.approx(-heat.sum(), rel=1e-9)
    assert e1["dissipated"] + e1["tool_heat"] == pytest.approx(
        e0["dissipated"] + e0["tool_heat"], rel=1e-12)


def test_energy_balance_of_the_cut_without_the_artificial_stress():
    """Kinetic + elastic + internal (plastic work, viscous heating, frictional heat) + contact
    energy + the heat the tool took equals the work the tool did, within 1 % of that work,
    over 0.3 mm of cut with the artificial stress off. (Its work has no partner in the energy
    equation: with the default eps = 0.3 the total runs 2.4 % above the tool's work here, and
    3 % over the 0.7 mm of the fixture; ul_kernels.py.)"""
    _, _, sim = run_cut(0.3e-3, artificialStress=0.0)
    e = sim.solver.energy(sim.state)
    work = -e["rigid_work"]
    assert work > 0.0 and e["tool_heat"] > 0.0
    assert abs(e["total"]) < 0.01 * work, (e["total"], work)


def test_volume_above_the_surface_grows_by_h_per_cut_length(cut):
    spec, su, sim = cut
    cl, vol = sim.volume_series.T                          # [m], [m^2] per unit depth
    late = cl >= 0.5 * cl[-1]
    slope = np.polyfit(cl[late], vol[late], 1)[0]
    assert slope == pytest.approx(su.h, rel=0.10)


def test_rake_trend_forces_and_chip_ratio_fall_shear_angle_rises(cut):
    """Rake angle -7 deg (the fixture) against +20 deg (wedge 63 deg, clearance 7 deg): the
    cutting force, the thrust force and the chip ratio fall and the shear angle rises, as in
    Merchant's and Oxley's theories (VALIDATION.md 7; benchmarks/oxley_model.py: F'c 332 ->
    194 N/mm, h_c/h 2.64 -> 1.46), and the tool-chip contact shortens (Oxley: 0.442 -> 0.192
    mm; ``rake_contact_length``). Steady-state means of the second half of the cut."""
    _, _, sim_neg = cut
    _, _, sim_pos = run_cut(cuttingAngle=20.0, wedgeAngle=63.0)
    neg, pos = sim_neg.cutting, sim_pos.cutting
    assert pos["cutting_force"] < 0.9 * neg["cutting_force"]
    assert pos["thrust_force"] < 0.7 * neg["thrust_force"]
    assert pos["chip_ratio"] < neg["chip_ratio"]
    assert pos["shear_angle"] > neg["shear_angle"] + 3.0
    print("contact length", neg["contact_length"], pos["contact_length"])
    assert neg["contact_length"] > sim_neg.spec["uncutChipThickness"] * 1e3
    assert pos["contact_length"] < 0.8 * neg["contact_length"]
