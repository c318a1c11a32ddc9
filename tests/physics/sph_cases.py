"""Validation set-ups for the SPH solver, shared by tests/physics/test_sph_*.py and benchmarks/.

Each builder returns a ready ``Simulation`` (and what the measurement needs). Reference values:
../shared/reference/VALIDATION.md (sections given per case).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from chipsim import Simulation
from chipsim.generator.scenes import build_scene
from chipsim.project import parse_project
from chipsim.solvers.sph.solid import lame

ROOT = Path(__file__).resolve().parents[2]
PLATE_FILE = ROOT / "projects" / "validation" / "oscillating_plate_2d.json"


def material(name, base, rho, E, nu, s, gravity=0.0, viscosity=0.0):
    """Project-file tables defining material ``name`` from a library ``base``."""
    return {
        "materialTable": [{"material": name, "baseMaterial": base}],
        "densityTable": [{"material": name, "value": rho}],
        "youngsModulusTable": [{"material": name, "value": E}],
        "poissonRatioTable": [{"material": name, "value": nu}],
        "gravityTable": [{"material": name, "value": gravity}],
        "viscosityTable": [{"material": name, "value": viscosity}],
        "sampleDistanceTable": [{"material": name, "value": s}],
    }


def box(center, size):
    return {"box": {"center": list(center), "size": list(size)}}


def sim_with_velocity(project: dict, velocity_fn=None):
    """Build the scene of ``project``, set ``v = velocity_fn(x, state)`` on the free particles,
    then start the simulation (so the first time step already sees the velocity)."""
    spec = parse_project(project)
    scene = build_scene(spec)
    st = scene.state
    if velocity_fn is not None:
        free = ~st.fixed
        st.v[free] = velocity_fn(st.x[free], st)
    return Simulation(spec, st, bodies=scene.bodies)


# ----------------------------------------------------------------------------------------------
# VALIDATION.md section 2: oscillating plate (Gray, Monaghan & Swift 2001), plane strain
# ----------------------------------------------------------------------------------------------

PLATE = dict(L=0.2, H=0.02, rho=1000.0, E=2.0e6, nu=0.3975, kL=1.875)


def plate_theory(plane_strain: bool = True) -> dict:
    """Euler-Bernoulli cantilever: omega^2 = E' H^2 k^4 / (12 rho), E' = E/(1 - nu^2) in plane
    strain; c0 = sqrt(K / rho) the bulk sound speed of the initial velocity scale."""
    p = PLATE
    k = p["kL"] / p["L"]
    Ep = p["E"] / (1 - p["nu"] ** 2) if plane_strain else p["E"]
    omega = math.sqrt(Ep * p["H"] ** 2 * k ** 4 / (12 * p["rho"]))
    K = p["E"] / (3 * (1 - 2 * p["nu"]))
    return dict(omega=omega, period=2 * math.pi / omega, c0=math.sqrt(K / p["rho"]), k=k)


def plate_velocity(x, vf: float):
    """v_y(x) of VALIDATION.md section 2 (1 at the tip times V_f c0), zero in the clamp."""
    th = plate_theory()
    k, L = th["k"], PLATE["L"]
    kL = k * L
    M = math.sin(kL) + math.sinh(kL)
    N = math.cos(kL) + math.cosh(kL)
    Q = 2 * (math.cos(kL) * math.sinh(kL) - math.sin(kL) * math.cosh(kL))
    kx = k * x[:, 0]
    shape = (M * (np.cos(kx) - np.cosh(kx)) - N * (np.sin(kx) - np.sinh(kx))) / Q
    v = np.zeros_like(x)
    v[:, 1] = np.where(x[:, 0] > 0, vf * th["c0"] * shape, 0.0)
    return v


def plate(spacing=0.004, h_factor=1.3, vf=0.01, **overrides):
    """The shipped plate project at sample distance ``spacing`` (layers through the thickness:
    H / spacing), smoothing length 2 h_factor spacing, initial velocity V_f."""
    d = json.loads(PLATE_FILE.read_text())
    d["sampleDistanceTable"] = [{"material": "PlateRubber", "value": spacing}]
    d["smoothingLength"] = 2 * h_factor * spacing
    d.update(overrides)
    sim = sim_with_velocity(d, lambda x, st: plate_velocity(x, vf))
    return sim


def tip_index(sim) -> int:
    x = sim.state.x0
    free = ~sim.state.fixed
    cand = np.flatnonzero(free)
    # right end, closest to the mid-plane
    score = x[cand, 0] - 0.01 * np.abs(x[cand, 1])
    return int(cand[np.argmax(score)])


def plate_period(sim, periods: float = 1.05, record=None) -> float:
    """First period of the tip's vertical motion [s]: twice the time between the first two
    zero crossings of its displacement (linear interpolation), run for ``periods`` periods."""
    th = plate_theory()
    i = tip_index(sim)
    y0 = sim.state.x0[i, 1]
    crossings = []
    prev_t, prev_y = sim.time, sim.state.x[i, 1] - y0

    def cb(s):
        nonlocal prev_t, prev_y
        y = s.state.x[i, 1] - y0
        if record is not None:
            record.append((s.time, y))
        if prev_y > 0 >= y or prev_y < 0 <= y:
            if s.time > 0.1 * th["period"]:
                crossings.append(prev_t + (s.time - prev_t) * prev_y / (prev_y - y))
        prev_t, prev_y = s.time, y
        return len(crossings) >= 2

    sim.run(until=periods * 1.5 * th["period"], callback=cb)
    if len(crossings) < 2:
        raise AssertionError(f"tip did not cross zero twice (crossings {crossings})")
    return 2.0 * (crossings[1] - crossings[0])


# ----------------------------------------------------------------------------------------------
# VALIDATION.md section 1: elastic waves
# ----------------------------------------------------------------------------------------------

def wave_speeds(E, nu, rho) -> dict:
    lam, mu = lame(E, nu)
    return dict(bar=math.sqrt(E / rho), plane=math.sqrt(E / (rho * (1 - nu ** 2))),
                p=math.sqrt((lam + 2 * mu) / rho), shear=math.sqrt(mu / rho))


def strip(length, width, spacing, E=2.0e6, nu=0.3, rho=1000.0, h_factor=1.3, dim=2,
          velocity=None, driver=0, **overrides):
    """A 2D strip x in [0, length], y in [-width/2, width/2]; ``driver`` columns at the left end
    are fixed particles moving with ``velocity`` (a velocity step at t = 0)."""
    d = {"sceneType": "SPH_BODIES", "dimension": dim, "smoothingLength": 2 * h_factor * spacing,
         "artificialViscosityAlpha": 0.0, "maxSimulationTime": 1.0,
         "bodies": [{"name": "strip", "material": "M",
                     "geometry": box([0.5 * length, 0.0], [length, width])}]}
    if driver:
        d["bodies"].append({"name": "driver", "material": "M", "fixed": True,
                            "velocity": list(velocity),
                            "geometry": box([-0.5 * driver * spacing, 0.0],
                                            [driver * spacing, width])})
    d.update(material("M", "Rubber", rho, E, nu, spacing))
    d.update(overrides)
    return Simulation.from_dict(d)


# ----------------------------------------------------------------------------------------------
# VALIDATION.md section 4: fluids
# ----------------------------------------------------------------------------------------------

def tank(width, height, fill_width, fill_height, spacing, c0, walls="boundary", **overrides):
    """2D open tank x in [0, width], y >= 0 with a water block [0, fill_width] x
    [0, fill_height]; walls (bottom, left, right up to ``height``) one layer of boundary
    particles (Ihmsen et al. 2010, ``walls="boundary"``) or three layers of fixed particles
    (``walls="fixed"``)."""
    s = spacing
    layers = 1 if walls == "boundary" else 3
    t = layers * s * (1.0 + 1e-9)          # (a body must be at least one sample distance thick)
    flag = {"boundary": True} if walls == "boundary" else {"fixed": True}
    bodies = [
        {"name": "water", "material": "Water",
         "geometry": box([0.5 * fill_width, 0.5 * fill_height], [fill_width, fill_height])},
        {"name": "bottom", "material": "Floor", **flag,
         "geometry": box([0.5 * width, -0.5 * t], [width + 2 * t, t])},
        {"name": "left", "material": "Floor", **flag,
         "geometry": box([-0.5 * t, 0.5 * height], [t, height])},
        {"name": "right", "material": "Floor", **flag,
         "geometry": box([width + 0.5 * t, 0.5 * height], [t, height])},
    ]
    d = {"sceneType": "SPH_BODIES", "dimension": 2, "smoothingLength": 2.6 * s,
         "sphSoundSpeed": c0, "maxSimulationTime": 10.0, "bodies": bodies,
         "sampleDistanceTable": [{"material": "Water", "value": s},
                                 {"material": "Floor", "value": s}]}
    d.update(overrides)
    return Simulation.from_dict(d)


MARTIN_MOYCE = np.array([
    [0.41, 1.11], [0.84, 1.22], [1.19, 1.44], [1.43, 1.67], [1.63, 1.89], [1.83, 2.11],
    [1.98, 2.33], [2.20, 2.56], [2.32, 2.78], [2.51, 3.00], [2.65, 3.22], [2.83, 3.44],
    [2.98, 3.67], [3.11, 3.89], [3.33, 4.11]])


def dam_break(a=0.05715, per_a=20, c0=25.0, tank_length=5.0, **overrides):
    """Martin & Moyce (1952) dam break, 2D: water a wide, 2a high at the left wall of a tank
    ``tank_length`` a long."""
    s = a / per_a
    return tank(tank_length * a, 3 * a, a, 2 * a, s, c0, **overrides), s


def surge_front(sim, spacing) -> float:
    """x of the surge front [m]: the right edge (particle centre + s/2) of the fluid particles
    in the two rows above the floor."""
    st = sim.state
    fluid = ~st.fixed & (st.x[:, 1] < 2.0 * spacing)
    return float(st.x[fluid, 0].max() + 0.5 * spacing)


def arrival_times(sim, gauges, spacing, v0, until, half_width=None):
    """Time at which the mean x-velocity of the particles in the column at each gauge first
    reaches v0/2 (linear interpolation between steps)."""
    st = sim.state
    cols = []
    for xg in gauges:
        sel = np.flatnonzero(~st.fixed & (np.abs(st.x0[:, 0] - xg) < 0.51 * spacing))
        if half_width is not None:
            sel = sel[np.abs(st.x0[sel, 1]) <= half_width]
        cols.append(sel)
    times = [None] * len(gauges)
    prev = [0.0] * len(gauges)
    prev_t = [sim.time]

    def cb(s):
        for k, sel in enumerate(cols):
            if times[k] is None:
                vx = s.state.v[sel, 0].mean()
                if vx >= 0.5 * v0:
                    frac = (0.5 * v0 - prev[k]) / (vx - prev[k])
                    times[k] = prev_t[0] + (s.time - prev_t[0]) * frac
                prev[k] = vx
        prev_t[0] = s.time
        return all(t is not None for t in times)

    sim.run(until=until, callback=cb)
    return times
