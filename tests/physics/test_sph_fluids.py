"""Weakly compressible SPH fluids against hydrostatics and the Martin & Moyce (1952) dam break
(VALIDATION.md section 4). Walls: one layer of boundary particles (Ihmsen et al. 2010, seed 4.2).
"""

import numpy as np
import pytest
import sph_cases as S

G = 9.81
RHO = 998.2          # library water


def hydrostatic_profile(sim, width, height, t_from, t_to, every=0.01):
    """Time-averaged linear fit p(y) = p0 + slope y of the fluid pressure in the interior of the
    column (x in the middle 60 %, y in [0.15, 0.7] of the height), sampled every ``every`` s."""
    st = sim.state
    fluid = ~st.fixed
    fits = []
    t = t_from
    while t <= t_to + 1e-12:
        sim.run(until=t)
        x, y = st.x[fluid, 0], st.x[fluid, 1]
        p = st.extra["sph_pressure"][fluid]
        inner = (x > 0.2 * width) & (x < 0.8 * width) & (y > 0.15 * height) & (y < 0.7 * height)
        fits.append(np.polyfit(y[inner], p[inner], 1))
        t += every
    slope, p0 = np.mean(fits, axis=0)
    return p0, slope


@pytest.mark.parametrize("method, eos", [("continuity", "tait"), ("summation", "tait"),
                                         ("continuity", "linear")])
def test_hydrostatic_column(method, eos):
    """A 0.292 m water column (30 particles high) in a tank of boundary particles,
    c0 = 20 m/s >= 10 sqrt(g H): after settling, the time-averaged pressure extrapolated to the
    bottom is rho g H within 3 % (VALIDATION.md 4: 2864.5 Pa for rho = 1000), and the pressure
    gradient is rho g within 5 %."""
    H = 0.292
    s = H / 30
    W = 15 * s
    sim = S.tank(W, H + 4 * s, W, H, s, 20.0, densityMethod=method, equationOfState=eos)
    p0, slope = hydrostatic_profile(sim, W, H, 0.4, 1.2)
    assert p0 == pytest.approx(RHO * G * H, rel=0.03)
    assert -slope == pytest.approx(RHO * G, rel=0.05)
    st = sim.state
    fluid = ~st.fixed
    # settled and contained: slow, nobody below the floor or outside the walls
    assert np.abs(st.v[fluid]).max() < 0.2
    assert st.x[fluid, 1].min() > 0.0
    assert 0.0 < st.x[fluid, 0].min() and st.x[fluid, 0].max() < W


@pytest.mark.parametrize("method, solver", [("continuity", "wcsph"), ("summation", "wcsph"),
                                            ("summation", "pcisph")])
def test_dam_break_against_martin_moyce(method, solver):
    """Water column a wide and 2a high (a = 0.05715 m, 20 particles per a) released at t = 0:
    the surge front Z = x/a follows Martin & Moyce (1952) within 10 % for T = t sqrt(2g/a) <= 2
    (WCSPH with c0 = 25 m/s, and PCISPH at its much larger time step)."""
    a = 0.05715
    sim, s = S.dam_break(a=a, per_a=20, c0=25.0, densityMethod=method, pressureSolver=solver)
    tscale = np.sqrt(a / (2 * G))
    for T, Z in S.MARTIN_MOYCE:
        if T > 2.0:
            break
        sim.run(until=T * tscale)
        z = S.surge_front(sim, s) / a
        assert z == pytest.approx(Z, rel=0.10), f"T = {T}: Z = {z:.3f}, experiment {Z}"
    st = sim.state
    assert st.x[~st.fixed, 1].min() > 0.0


def test_pcisph_keeps_density_error_bound_at_large_steps():
    """PCISPH (seed 3.3.3): every step ends with the largest density error below
    pcisphDensityError (or the iteration limit), at time steps far above the WCSPH ones."""
    a = 0.05715
    sim, s = S.dam_break(a=a, per_a=20, c0=25.0, densityMethod="summation",
                         pressureSolver="pcisph", pcisphDensityError=0.01)
    wc, _ = S.dam_break(a=a, per_a=20, c0=25.0, densityMethod="summation")
    fluid = ~sim.state.fixed
    worst, dts = [], []

    def cb(sm):
        w = sm.solver.pcisph_solver
        if w.iterations < sm.spec["pcisphMaxIterations"]:
            worst.append(w.err[fluid].max())
        dts.append(sm.dt)

    sim.run(until=2.0 * np.sqrt(a / (2 * G)), callback=cb)
    assert len(worst) > 0.9 * len(dts)
    assert max(worst) < 0.01
    assert np.median(dts) > 10 * wc.dt


def test_no_slip_wall_stokes_first_problem():
    """Walls are no-slip for the physical viscosity (Morris, Fox & Zhu 1997): a layer of
    viscous fluid (mu = 1 Pa s, nu = 1.0e-3 m^2/s) at rest on a wall of boundary particles that
    moves along itself at U = 1 cm/s from t = 0 follows Stokes' first problem,
    u(y, t) = U erfc(y / (2 sqrt(nu t))) (Schlichting, Boundary-Layer Theory, section 5.1), within
    5 % of U over the first 8 mm at t = 0.02 s (measured within 3.1 %). No artificial viscosity,
    sound speed 1 m/s (100 U)."""
    from scipy.special import erfc

    from chipsim import Simulation
    s, Lx, D, U, mu = 0.001, 0.06, 0.02, 0.01, 1.0
    t = s * (1 + 1e-9)
    d = {"sceneType": "SPH_BODIES", "dimension": 2, "sphSoundSpeed": 1.0,
         "artificialViscosityAlpha": 0.0,
         "bodies": [{"name": "water", "material": "Water",
                     "geometry": S.box([0, 0.5 * D], [Lx, D])},
                    {"name": "plate", "material": "Floor", "boundary": True,
                     "velocity": [U, 0, 0], "geometry": S.box([0, -0.5 * t], [Lx + 0.02, t])}],
         "sampleDistanceTable": [{"material": "Water", "value": s},
                                 {"material": "Floor", "value": s}],
         "viscosityTable": [{"material": "Water", "value": mu}]}
    sim = Simulation.from_dict(d)
    T = 0.02
    sim.run(until=T)
    st = sim.state
    f = ~st.fixed
    x, y = st.x[f, 0], st.x[f, 1]
    nu = mu / RHO
    for yc in np.arange(0.5e-3, 8e-3, 1e-3):
        row = (np.abs(x) < 0.01) & (np.abs(y - yc) < 0.5 * s)
        u = st.v[f, 0][row].mean()
        assert u / U == pytest.approx(erfc(yc / (2 * np.sqrt(nu * T))), abs=0.05), yc
