"""The seed's MCA test cases (seed 7.1) with the shipped projects and the seed's pair parameters.

* 7.1.1 cube at rest on a fixed floor (1000 + 3380 automata, stepTime 1e-7 s): no automaton
  moves more than 1 % of its radius. The seed ran 0.1462 s (12 hours); CI runs 2 ms, several
  periods of the slowest modes (the cube on its floor links: about 0.5 ms; a compression wave
  through the cube: 0.3 ms). The full run is benchmarks/mca_seed_cube.py.
* 7.1.2 (Versuch 1) cube dropped on the floor stays whole; 7.1.3 (Versuch 1) cube dropped on a
  wedge stays whole and does not pierce it; 7.1.4 bar dropped on two obstacle blocks stays whole.
  "Whole": no link of the body breaks and its extent changes less than 1 %. The landings are
  sticky and springy, as the seed's law makes them: a link to the floor forms at r_min, where the
  LJ potential is above its minimum, and the attraction turns that energy into motion (for the
  bar 500 times its impact energy). The energy after the impact stays within the initial energy
  plus what the new links brought (no numerical energy).
  The free fall before the impact is skipped: the body starts 50 um (the bar: 5 um) before its
  first link forms,
  with the speed the fall from the project's height gives (sqrt(2 g h)); CI runs the impact.

Runtime: about 40 s in all on 2 cores.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from chipsim import Simulation
from chipsim.generator.scenes import build_scene
from chipsim.project import parse_project
from chipsim.solvers.mca.forces import ALPHA, RMIN, SIGMA, lj_energy

PROJECTS = Path(__file__).resolve().parents[2] / "projects"
G = 9.81


def load(name):
    return json.loads((PROJECTS / name).read_text())


def internal_links(sim):
    """Number of linked pairs between two free automata (the body's own links)."""
    s = sim.state
    t = s.pairs["mca"]
    rows = t.rows()
    own = ~s.fixed[rows] & ~s.fixed[t.j]
    return int(t.fields["linked"][own].sum())


def landing_energy(sim):
    """Energy the links to fixed automata brought in [J]: a link forms at r_min, where the LJ
    potential (zero at its minimum r0) is U(r_min) > 0; the attraction turns it into motion. The
    seed's truncated potential makes every landing sticky and springy; this is its budget."""
    s = sim.state
    t = s.pairs["mca"]
    rows = t.rows()
    P = sim.solver.P
    total = 0.0
    for p in np.flatnonzero(t.fields["linked"] & (s.fixed[rows] | s.fixed[t.j])):
        a, b = s.material[rows[p]], s.material[t.j[p]]
        total += 0.5 * (lj_energy(P[RMIN, a, b], P[ALPHA, a, b], P[SIGMA, a, b])
                        + lj_energy(P[RMIN, a, b], P[ALPHA, b, a], P[SIGMA, b, a]))
    return total


def near_impact(d, gap=5e-5):
    """The project ``d`` with its block moved down to ``gap`` [m] before the first link with a
    fixed automaton forms, moving with the speed of the skipped fall."""
    spec = parse_project(d)
    st = build_scene(spec).state
    free, fixed = ~st.fixed, st.fixed
    names = st.material_names
    rmin = min(spec.pairs[(names[a], names[b])]["minLinkedRadius"]
               for a in np.unique(st.material[free]) for b in np.unique(st.material[fixed]))
    tree = cKDTree(st.x[fixed])
    shift = np.zeros(st.dim)

    def closest(drop):
        shift[1] = drop
        return tree.query(st.x[free] - shift)[0].min()

    hi = 0.0
    while closest(hi) > rmin:            # scan down in 0.1 mm steps, then bisect
        hi += 1e-4
        assert hi < 0.05, "the body never reaches a fixed automaton"
    lo = max(hi - 1e-4, 0.0)
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if closest(mid) > rmin else (lo, mid)
    fall = lo - gap
    d = dict(d)
    pos = list(d["blockPosition"])
    pos[1] -= fall
    d["blockPosition"] = pos
    d["useFixedVelocity"] = True
    d["fixedVelocity"] = [0.0, -math.sqrt(2 * G * fall), 0.0]
    return d, fall


def test_cube_at_rest_stays_put():
    sim = Simulation.from_dict(load("mca_cube_rest.json"))
    s = sim.state
    assert int((~s.fixed).sum()) == 1000 and int(s.fixed.sum()) == 3380
    assert sim.dt == 1e-7
    links0 = internal_links(sim)
    assert links0 == 3 * 10 * 10 * 9                     # every lattice neighbour pair
    x0 = s.x.copy()
    sim.run(until=2e-3)
    moved = np.linalg.norm(s.x - x0, axis=1)[~s.fixed]
    worst = moved.max() / 0.00075
    print(f"cube at rest: {sim.steps} steps, largest displacement {moved.max():.3e} m "
          f"= {100 * worst:.3f} % of the radius")
    assert worst < 0.01
    assert internal_links(sim) == links0


@pytest.mark.parametrize("mode, bound", [("on", 1e-4), ("always", None)])
def test_collision_correction_on_contact_conserves_energy(mode, bound):
    """Eqs. 3.68-3.70 applied when automata of different bodies come into contact keep the
    cube's energy; applied to every pair in every step of an overlap, as the seed did, they feed
    the overlap's potential energy back into the motion (collisions.py's docstring)."""
    d = load("mca_cube_rest.json")
    d["mcaCollisions"] = mode
    d["frictionEtaTable"] = [{"material1": a, "material2": b, "value": 0.0}
                             for a in ("Steel", "Floor") for b in ("Steel", "Floor")]
    sim = Simulation.from_dict(d)
    e0 = sim.energy()["total"]
    sim.step(1000)
    e1 = sim.energy()["total"]
    print(f"collisions {mode}: energy {e0:.6e} -> {e1:.6e} J after 1000 steps "
          f"({sim.solver.n_collisions} collisions)")
    if bound is not None:
        assert abs(e1 - e0) < bound * abs(e0)
    else:
        assert e1 > 5 * e0


def test_cube_dropped_on_the_floor_stays_whole():
    d, fall = near_impact(load("mca_cube_drop.json"))
    assert fall == pytest.approx(4.94e-3, abs=2e-5)       # the project's 5 mm drop
    sim = Simulation.from_dict(d)
    s = sim.state
    free = ~s.fixed
    links0 = internal_links(sim)
    ext0 = np.ptp(s.x[free], axis=0)
    v0 = math.sqrt(2 * G * fall)
    e0 = sim.energy()["total"]
    sim.run(until=1e-3)
    ext = np.ptp(s.x[free], axis=0)
    vy = s.v[free, 1].mean()
    t = s.pairs["mca"]
    rows = t.rows()
    to_floor = int(t.fields["linked"][s.fixed[rows] | s.fixed[t.j]].sum())
    e1, budget = sim.energy()["total"], landing_energy(sim)
    print(f"cube drop: impact at {v0:.3f} m/s, after 1 ms mean v_y {vy:.3f} m/s, links to the "
          f"floor {to_floor}, extent change {np.abs(ext / ext0 - 1).max():.2e}, energy "
          f"{e0:.4e} -> {e1:.4e} J (landing links bring {budget:.4e} J)")
    assert to_floor > 0                                    # it did hit the floor
    assert internal_links(sim) == links0                   # no link of the cube broke
    assert np.abs(ext / ext0 - 1).max() < 0.01             # still the same cube
    assert e1 <= e0 + budget                               # no numerical energy
    # nothing went through the floor: no cube automaton closer than 0.8 r0 to a floor one
    assert s.x[free, 1].min() > s.x[s.fixed, 1].max() + 0.8 * 1.25e-3 * 0.9


def test_cube_dropped_on_a_wedge_stays_whole_and_on_top():
    d, fall = near_impact(load("mca_cube_wedge.json"))
    sim = Simulation.from_dict(d)
    s = sim.state
    free = ~s.fixed
    wedge = next(b for b in sim.bodies if b.role == "wedge")
    wsl = slice(wedge.start, wedge.start + wedge.count)
    apex = s.x[wsl, 1].max()
    links0 = internal_links(sim)
    ext0 = np.ptp(s.x[free], axis=0)
    sim.run(until=1e-3)
    ext = np.ptp(s.x[free], axis=0)
    gap = np.inf
    xw = s.x[wsl]
    for k in range(0, 1000, 250):
        dd = np.linalg.norm(s.x[free][k:k + 250, None, :] - xw[None, :, :], axis=2)
        gap = min(gap, dd.min())
    print(f"cube on wedge: fell {fall * 1e3:.3f} mm, closest wedge automaton {gap * 1e3:.4f} mm "
          f"(r0 1.25 mm), extent change {np.abs(ext / ext0 - 1).max():.2e}")
    assert internal_links(sim) == links0
    assert np.abs(ext / ext0 - 1).max() < 0.01
    assert gap > 0.8 * 1.25e-3                              # no piercing
    assert s.x[free, 1].min() > apex                        # resting on the apex


def test_bar_dropped_on_two_obstacles_stays_whole():
    d = load("mca_bar_obstacles.json")
    assert d["timeStepMode"] == "auto"
    # the seed's fixed step is above the stability bound of these pair values: warned about
    fixed = Simulation.from_dict(dict(d, timeStepMode="fixed"))
    assert any("above the stability bound" in n for n in fixed.notes)
    assert fixed.solver.stable_dt(fixed.state) < 0.5 * 1e-7
    d, fall = near_impact(d, gap=5e-6)          # 0.5 mm fall: 0.1 m/s, 50 us to contact
    sim = Simulation.from_dict(d)
    s = sim.state
    free = ~s.fixed
    links0 = internal_links(sim)
    v0 = math.sqrt(2 * G * fall)
    e0 = sim.energy()["total"]
    sim.run(until=3e-4)
    t = s.pairs["mca"]
    rows = t.rows()
    to_obstacles = int(t.fields["linked"][s.fixed[rows] | s.fixed[t.j]].sum())
    vmax = np.abs(s.v[free]).max()
    e1, budget = sim.energy()["total"], landing_energy(sim)
    print(f"bar: {sim.steps} steps of {sim.dt:.3e} s, impact {v0:.3f} m/s, links to the "
          f"obstacles {to_obstacles}, largest speed {vmax:.3f} m/s, energy {e0:.4e} -> "
          f"{e1:.4e} J (landing links bring {budget:.4e} J)")
    assert to_obstacles > 0
    assert internal_links(sim) == links0
    assert e1 <= e0 + budget
    top = s.x[s.fixed, 1].max()
    assert s.x[free, 1].min() > top
