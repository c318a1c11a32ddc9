"""DFSPH (``pressureSolver`` "dfsph", Bender & Koschier 2015, 2017; issue 17) on the scenes of
``dam_break_cases``: every other fluid key at its default (continuity density, Akinci walls of
one layer of boundary particles, smoothing length 2.6 dx).

References: a fluid at rest has p = rho g (H - y); Martin & Moyce (1952) for the surge front
(``sph_cases.MARTIN_MOYCE``). Finer resolutions and the time to solution against WCSPH and
PCISPH: ``benchmarks/dam_break.py --solvers wcsph pcisph dfsph``.
"""

import dam_break_cases as D
import numpy as np
import pytest
from scipy.spatial import cKDTree

from chipsim.errors import ProjectError
from chipsim.solvers.sph.fluid import FLUID

L = 0.146                      # issue 17's column: 0.146 m wide, 0.292 m high, tank 0.584 m
W, DEPTH = 0.2, 0.1            # the still tank of test_fluid_defaults


@pytest.fixture(scope="module")
def still_tank():
    """Water 0.1 m deep in a 0.2 m tank at 20 particles per depth with DFSPH, run to 2 s;
    every 0.01 s over 1.5-2 s: the linear fit of the interior pressure, the step's density
    errors (about 15 s)."""
    sim, s = D.still_tank(width=W, depth=DEPTH, per_depth=20, pressureSolver="dfsph")
    st = sim.state
    f = ~st.fixed
    ds = sim.solver.dfsph_solver
    errors = []
    sim.run(until=1.5, callback=lambda sm: errors.append((ds.iterations, ds.density_error,
                                                           ds.density_error_max)))
    fits = []
    t = 1.5
    while t <= 2.0 + 1e-12:
        sim.run(until=t, callback=lambda sm: errors.append((ds.iterations, ds.density_error,
                                                               ds.density_error_max)))
        x, y = st.x[f, 0], st.x[f, 1]
        p = st.extra["sph_pressure"][f]
        inner = (x > 0.2 * W) & (x < 0.8 * W) & (y > 0.15 * DEPTH) & (y < 0.7 * DEPTH)
        fits.append(np.polyfit(y[inner], p[inner], 1))
        t += 0.01
    return sim, s, np.array(fits), np.array(errors)


@pytest.mark.xfail(strict=True, reason="DFSPH misses issue 17's still-tank bar: the bottom "
                   "pressure (interior fit, 1.5-2 s) reads 0.869 rho g H (-13 %), the single "
                   "fits 0.6-1.3 rho g H; the pressure impulses do carry the weight (over 100 "
                   "steps from 1.5 s: density solver 9.41 m/s^2, divergence solver 0.32, "
                   "artificial viscosity 0.05, against g = 9.81), on a particle arrangement "
                   "that has drifted (9 % of the particles more than 1 % below rho0)")
def test_still_tank_bottom_pressure_within_2_percent(still_tank):
    """Issue 17: the bottom pressure (linear fit of the interior pressure extrapolated to
    y = 0, time-averaged over 1.5-2 s) within 2 % of rho g H."""
    _, _, fits, _ = still_tank
    slope, p0 = fits.mean(axis=0)
    assert p0 == pytest.approx(D.RHO * D.G * DEPTH, rel=0.02)


def test_still_tank_flat_and_in_one_piece(still_tank):
    """Issue 17: the free surface flat within a particle after settling (2 s), no particle
    torn off (every particle has fluid neighbours within 1.5 sample distances) and none
    outside the tank."""
    sim, s, _, _ = still_tank
    st = sim.state
    f = ~st.fixed
    x, y = st.x[f, 0], st.x[f, 1]
    tops = np.array([y[np.abs(x - xc) < s].max() for xc in np.arange(0.5 * s, W, s)])
    assert tops.max() - tops.min() < s
    counts = cKDTree(st.x[f]).query_ball_point(st.x[f], 1.5 * s, return_length=True) - 1
    assert counts.min() >= 2
    assert y.min() > 0.0 and 0.0 < x.min() and x.max() < W


def test_still_tank_density_error_within_tolerance(still_tank):
    """Every step that ended below the iteration limit has its mean compression below
    dfsphDensityError and its largest below dfsphMaxDensityError; nearly every step does; at
    2 s no particle is compressed by more than dfsphMaxDensityError (continuity density).
    Expansion is not corrected (no tension): at 2 s 9 % of the particles are more than 1 %
    below rho0 (the least -2.5 % inside, -7.5 % at the top corners)."""
    sim, _, _, errors = still_tank
    eta, eta_max = sim.spec["dfsphDensityError"], sim.spec["dfsphMaxDensityError"]
    done = errors[:, 0] < sim.spec["dfsphMaxIterations"]
    assert done.mean() > 0.98
    assert errors[done, 1].max() < eta
    assert errors[done, 2].max() < eta_max
    st = sim.state
    fl = sim.solver.role == FLUID
    assert (st.rho[fl] / D.RHO - 1).max() < eta_max


@pytest.fixture(scope="module")
def dam_break_L20():
    sim, s = D.dam_break(L=L, per_L=20, pressureSolver="dfsph")
    area0 = D.fluid_area(sim, s)
    rows = D.front_errors(sim, s, L, T_max=3.0)
    return sim, s, area0, rows


@pytest.mark.xfail(strict=True, reason="issue 17 acceptance not met by DFSPH either: at L/20 "
                   "the surge front runs +8.4 % / +11.1 % / +9.9 % ahead of Martin & Moyce at "
                   "T = 0.84 / 1.19 / 1.43 (the largest errors of WCSPH +11.2 %, PCISPH +8.0 %, "
                   "PySPH +9.9 %: benchmarks/dam_break.py), within 6.4 % from T = 1.8 on")
def test_dfsph_dam_break_front_within_10_percent_at_L20(dam_break_L20):
    """Issue 17: the surge front within 10 % of Martin & Moyce for T <= 3 at L/20."""
    _, _, _, rows = dam_break_L20
    bad = [(T, z, Z) for T, z, Z in rows if abs(z / Z - 1) > 0.10]
    assert not bad, bad


def test_dfsph_dam_break_after_the_collapse_and_contained(dam_break_L20):
    """What holds: from T = 1.8 on the front is within 10 % of Martin & Moyce at L/20
    (measured within 6.4 %), the column stays in the tank, and DFSPH takes far fewer steps
    than WCSPH (222 against 3,592, benchmarks/dam_break.py)."""
    sim, s, area0, rows = dam_break_L20
    late = [(T, z, Z) for T, z, Z in rows if T >= 1.8]
    assert len(late) >= 7
    for T, z, Z in late:
        assert z == pytest.approx(Z, rel=0.10), f"T = {T}: Z = {z:.3f}, experiment {Z}"
    st = sim.state
    f = ~st.fixed
    assert st.x[f, 1].min() > 0.0
    assert 0.0 < st.x[f, 0].min() and st.x[f, 0].max() < 4 * L
    assert sim.steps < 500


def test_dfsph_refuses_free_solids():
    """DFSPH models the fluid's pressure on walls only: a free solid in the scene is an
    error naming the key, not a silently wrong coupling."""
    s = 0.005
    d = D.tank_project(0.1, 0.08, 0.1, 0.05, s, pressureSolver="dfsph")
    d["bodies"].append({"name": "block", "material": "Rubber",
                        "geometry": D.box([0.05, 0.065], [0.02, 0.01])})
    d["sampleDistanceTable"].append({"material": "Rubber", "value": s})
    from chipsim import Simulation
    with pytest.raises(ProjectError, match="dfsph"):
        Simulation.from_dict(d)
