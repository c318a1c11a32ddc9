"""The MCA strain criterion of link breaking (``mcaLinkBreaking: "strain"``, fracture.py).

* The critical strain of the library's Steel is sigma_f / E from its Johnson-Cook constants
  (hand values: eps_f = 0.05 + 3.44 exp(-2.12 / 3) = 1.747, sigma_f = 553.1 + 600.8 eps_f^0.234
  MPa = 1238 MPa).
* A calibrated steel bar pulled along a lattice axis (both end layers held, one moving; the free
  automata start with the linear velocity profile of a homogeneous stretch) carries the stress
  E eps and breaks at the strain eps_c, i.e. at the fracture stress sigma_f: the bar's strain
  when its first link breaks is within 3 % of eps_c and the end force over the section is within
  3 % of sigma_f just before it (tension test, 3D cubic and 2D square lattice).
* Broken links stay broken: the two halves pressed back together repel but do not link.
* The seed pair model refuses the criterion (its springs are not derived from E).
"""

import math

import numpy as np
import pytest

from chipsim import Simulation
from chipsim.errors import ProjectError
from chipsim.materials import LIBRARY
from chipsim.solvers.mca.forces import KN, SIGMA
from chipsim.solvers.mca.fracture import critical_strain, tension_failure

STEEL = LIBRARY["Steel"]
S = 1e-3


def test_critical_strain_of_steel_from_johnson_cook():
    eps_f, sigma_f = tension_failure(STEEL)
    assert eps_f == pytest.approx(0.05 + 3.44 * math.exp(-2.12 / 3.0))
    assert eps_f == pytest.approx(1.747, abs=1e-3)
    assert sigma_f == pytest.approx(553.1e6 + 600.8e6 * eps_f ** 0.234)
    assert sigma_f == pytest.approx(1.2376e9, rel=1e-3)
    assert critical_strain(STEEL, 3) == pytest.approx(sigma_f / 200e9)
    assert critical_strain(STEEL, 2) == pytest.approx(sigma_f * (1 - 0.29 ** 2) / 200e9)
    assert critical_strain(LIBRARY["Tool"], 3) == math.inf        # no damage constants


def bar(dim, nx=12, ny=3, speed=1.0, **extra):
    """A steel bar of nx x ny (x ny) automata, its end layers held, the right one pulled at
    ``speed`` [m/s], the free automata moving with the homogeneous stretch's velocity."""
    size = [nx * S, ny * S, ny * S][:dim]
    d = {"sceneType": "MCA_BODIES", "dimension": dim, "mcaPairModel": "calibrated",
         "mcaLinkBreaking": "strain", "timeStepMode": "auto",
         "sampleDistanceTable": [{"material": "Steel", "value": S}],
         "gravityTable": [{"material": "Steel", "value": 0.0}],
         "frictionEtaTable": [{"material1": "Steel", "material2": "Steel", "value": 0.0}],
         "yieldAngleTable": [{"material1": "Steel", "material2": "Steel", "value": 1.0}],
         "bodies": [{"name": "bar", "material": "Steel",
                     "geometry": {"box": {"center": [0.0] * dim, "size": size}}}]}
    d.update(extra)
    sim = Simulation.from_dict(d)
    st = sim.state
    x = st.x[:, 0]
    left, right = x < x.min() + 0.5 * S, x > x.max() - 0.5 * S
    fixed = st.fixed.copy()
    fixed[left | right] = True
    st.fixed = fixed                      # a new array: the solver refreshes its index sets
    length = x.max() - x.min()
    st.v[:, 0] = speed * (x - x.min()) / length
    st.v[left, 0] = 0.0
    sim.solver._dt_dirty = True
    return sim, left, right, length


def end_force(sim, right):
    """x force of the links on the pulled end layer [N] (3D) or [N/m] (2D), normal springs."""
    st = sim.state
    t = st.pairs["mca"]
    rows = t.rows()
    lk = t.fields["linked"] == 1
    P = sim.solver.P
    f = 0.0
    for a, b in ((rows, t.j), (t.j, rows)):
        sel = lk & right[a] & ~right[b]
        d = st.x[b[sel]] - st.x[a[sel]]
        r = np.linalg.norm(d, axis=1)
        f += np.sum(P[KN, 0, 0] * (r - P[SIGMA, 0, 0]) * -d[:, 0] / r)
    return f                                              # tension positive


@pytest.mark.parametrize("dim", [3, 2])
def test_bar_in_tension_breaks_at_the_critical_strain(dim):
    ny = 3
    sim, left, right, length = bar(dim, ny=ny)
    st = sim.state
    eps_c = sim.solver.critical_strain["Steel"]
    area = (ny * S) ** 2 if dim == 3 else ny * S
    links0 = int(st.pairs["mca"].fields["linked"].sum())
    _, sigma_f = tension_failure(STEEL)
    x_r0 = st.x[right, 0].mean()
    last = None
    while True:
        stress = end_force(sim, right) / area
        strain = (st.x[right, 0].mean() - x_r0) / length
        sim.step(1)
        if int(st.pairs["mca"].fields["linked"].sum()) < links0:
            break
        last = (strain, stress)
        assert strain < 2 * eps_c, "the bar did not break"
    strain, stress = last
    print(f"{dim}D bar: first link broke at bar strain {strain:.5e} (eps_c {eps_c:.5e}), "
          f"stress {stress / 1e6:.1f} MPa (sigma_f {sigma_f / 1e6:.1f} MPa), {sim.steps} steps")
    assert strain == pytest.approx(eps_c, rel=0.03)
    assert stress == pytest.approx(sigma_f, rel=0.03)


def test_broken_links_do_not_form_again():
    sim, left, right, length = bar(3, speed=5.0)
    st = sim.state
    links0 = int(st.pairs["mca"].fields["linked"].sum())
    while int(st.pairs["mca"].fields["linked"].sum()) == links0:
        sim.step(10)
        assert sim.steps < 20000, "the bar did not break"
    sim.step(200)
    broken = int(st.pairs["mca"].fields["linked"].sum())
    # push the pulled end back through its start: the halves meet again under compression
    st.v[right, 0] = -5.0
    sim.solver._refresh(st)
    gap_closed = False
    for _ in range(400):
        sim.step(5)
        t = st.pairs["mca"]
        r = np.linalg.norm(st.x[t.j] - st.x[t.rows()], axis=1)
        unl = t.fields["linked"] == 0
        gap_closed |= bool(np.any(unl & (r < 1.0 * S)))
        assert int(t.fields["linked"].sum()) <= broken
        if gap_closed:
            break
    assert gap_closed                               # they did touch again
    free = ~st.fixed
    assert np.all(np.isfinite(st.x[free]))


def test_seed_pair_model_refuses_the_strain_criterion():
    with pytest.raises(ProjectError, match="calibrated"):
        bar(3, mcaPairModel="seed")
