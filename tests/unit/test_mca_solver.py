"""The MCA solver in the step loop: state files (save -> load -> continue bit-identical), fixed
automata, the pair list, conservation laws, the time step, permutations."""

import math

import numpy as np
import pytest

from chipsim import Simulation
from chipsim.solvers.mca import MCASolver, links

STEEL = [{"material1": "Steel", "material2": "Steel", "value": 0.0}]


def small_drop(dim=3, mode="auto", **extra):
    """A 4 x 4 (x 4) steel cube of the seed's parameters hitting a small fixed floor."""
    d = {"sceneType": "MCA_BLOCK", "dimension": dim, "timeStepMode": mode, "stepTime": 5e-8,
         "blockDimensions": [0.006, 0.006, 0.006], "blockPosition": [0.0, 0.00312, 0.0],
         "floorDimensions": [0.008, 0.002, 0.008], "useFixedVelocity": True,
         "fixedVelocity": [0.3, -3.0, 0.1], "dryFriction": 0.6,
         "sampleDistanceTable": [{"material": "Steel", "value": 0.0015},
                                 {"material": "Floor", "value": 0.001}],
         "shearModulusTable": [{"material": "Steel", "value": 79.3e9}]}
    d.update(extra)
    return Simulation.from_dict(d)


def assert_states_equal(a, b):
    for name in ("x", "v", "a", "x0", "m", "radius", "fixed", "material"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.time == b.time and a.step == b.step and a.dt == b.dt
    assert set(a.extra) == set(b.extra)
    for k in a.extra:
        np.testing.assert_array_equal(a.extra[k], b.extra[k], err_msg=k)
    ta, tb = a.pairs["mca"], b.pairs["mca"]
    np.testing.assert_array_equal(ta.start, tb.start)
    np.testing.assert_array_equal(ta.j, tb.j)
    for k in ta.fields:
        np.testing.assert_array_equal(ta.fields[k], tb.fields[k], err_msg=k)


def test_registered():
    sim = small_drop()
    assert isinstance(sim.solver, MCASolver)
    assert any("MCA (seed pair model, 3D)" in n for n in sim.notes)


@pytest.mark.parametrize("dim", [3, 2])
def test_save_load_continue_is_bit_identical(tmp_path, dim):
    n1, n2 = 700, 900
    ref = small_drop(dim)
    ref.step(n1 + n2)
    assert ref.solver.n_rebuilds > 0                 # the pair list was rebuilt on the way
    # links were made between cube and floor during the run
    t = ref.state.pairs["mca"]
    rows = t.rows()
    assert np.any(t.fields["linked"][ref.state.fixed[rows] | ref.state.fixed[t.j]] == 1)

    sim = small_drop(dim)
    sim.step(n1)
    path = sim.save(tmp_path / "state.h5")
    resumed = Simulation.load(path)
    assert isinstance(resumed.solver, MCASolver)
    resumed.step(n2)
    assert_states_equal(resumed.state, ref.state)


def test_fixed_automata_never_move_and_have_no_pairs_among_themselves():
    sim = small_drop()
    s = sim.state
    floor0 = s.x[s.fixed].copy()
    sim.step(300)
    np.testing.assert_array_equal(s.x[s.fixed], floor0)
    np.testing.assert_array_equal(s.v[s.fixed], 0.0)
    np.testing.assert_array_equal(s.extra["omega"][s.fixed], 0.0)
    t = s.pairs["mca"]
    rows = t.rows()
    assert not np.any(s.fixed[rows] & s.fixed[t.j])
    # every pair within the cutoff that involves a free automaton is listed
    from scipy.spatial import cKDTree
    pairs = cKDTree(s.extra[links.XREF]).query_pairs(sim.solver.cutoff, output_type="ndarray")
    pairs = pairs[~(s.fixed[pairs[:, 0]] & s.fixed[pairs[:, 1]])]
    listed = set(zip(rows.tolist(), t.j.tolist()))
    assert listed == set(map(tuple, np.sort(pairs, axis=1).tolist()))


def free_block(model="seed", dim=3, **extra):
    d = {"sceneType": "MCA_BLOCK", "dimension": dim, "timeStepMode": "auto", "mcaPairModel": model,
         "blockDimensions": [0.006, 0.0045, 0.006], "blockPosition": [0.0, 0.01, 0.0],
         "floorMaterial": "None", "useFixedVelocity": False,
         "sampleDistanceTable": [{"material": "Steel", "value": 0.0015}],
         "gravityTable": [{"material": "Steel", "value": 0.0}],
         "dryFriction": 0.4}
    d.update(extra)
    sim = Simulation.from_dict(d)
    rng = np.random.default_rng(5)
    s = sim.state
    s.v[:] = rng.normal(0, 0.05, s.v.shape)
    if dim == 2:
        s.extra["omega"][:, 2] = rng.normal(0, 50.0, s.n)
    else:
        s.extra["omega"][:] = rng.normal(0, 50.0, (s.n, 3))
    return sim


@pytest.mark.parametrize("model", ["seed", "calibrated"])
def test_free_body_conserves_momentum_and_angular_momentum(model):
    # friction is on (viscous and dry) but the pairs are symmetric: no net force or torque
    sim = free_block(model, mcaCollisions="on", dryFriction=0.0)
    s = sim.state

    def momenta():
        p = (s.m[:, None] * s.v).sum(axis=0)
        L = np.cross(s.x, s.m[:, None] * s.v).sum(axis=0) + \
            (s.extra["inertia"][:, None] * s.extra["omega"]).sum(axis=0)
        return p, L

    p0, L0 = momenta()
    sim.step(400)
    p1, L1 = momenta()
    scale_p = np.abs(s.m[:, None] * s.v).sum()
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-12 * scale_p)
    scale_L = np.abs(np.cross(s.x, s.m[:, None] * s.v)).sum()
    # angular momentum: conserved up to the O(dt^2) splitting error of leapfrog rotations
    np.testing.assert_allclose(L1, L0, rtol=0, atol=1e-6 * scale_L)


def test_automatic_time_step_is_courant_times_leapfrog_limit_of_the_bound():
    sim = small_drop()
    w, c = sim.solver.frequency_bound(sim.state)
    assert sim.dt == pytest.approx(0.25 * 2.0 / (w + c), rel=1e-14)
    # seed cube: the shear springs dominate, k_t = G S / r0 = 79.3e9 * (1.5 mm)^2 / 1.5 mm
    k_t = 79.3e9 * 1.5e-3
    m = 7850 * 1.5e-3 ** 3
    assert w > math.sqrt(2 * k_t / m)


def test_fixed_step_above_the_bound_is_warned_about_once():
    sim = small_drop(mode="fixed", stepTime=2e-7)
    sim.step(5)
    warnings = [n for n in sim.notes if "above the stability bound" in n]
    assert len(warnings) == 1


def test_energy_includes_the_pair_potentials():
    sim = free_block("calibrated")
    s = sim.state
    s.v[:] = 0.0
    s.extra["omega"][:] = 0.0
    sim.step(1)
    assert sim.energy()["elastic"] == pytest.approx(0.0, abs=1e-18)
    centre = s.x.mean(axis=0)
    s.x[:] = centre + 1.01 * (s.x - centre)            # 1 % uniform stretch
    cal = sim.solver.calibrations["Steel"]
    t = s.pairs["mca"]
    nlinks = int(t.fields["linked"].sum())
    e = sim.energy()
    assert e["elastic"] == pytest.approx(nlinks * 0.5 * cal.kn * (0.01 * 1.5e-3) ** 2, rel=1e-9)
    assert e["total"] == pytest.approx(e["kinetic"] + e["gravitational"] + e["elastic"])


def test_permuted_state_gives_the_same_forces():
    sim = small_drop()
    sim.step(200)
    s = sim.state
    ref = s.copy()
    order = np.random.default_rng(0).permutation(s.n)
    s.permute(order)
    sim.solver.step(s)
    other = small_drop()
    other.step(200)
    other.solver.step(other.state)
    np.testing.assert_allclose(s.a, other.state.a[order], rtol=1e-9,
                               atol=1e-9 * np.abs(other.state.a).max())
    np.testing.assert_allclose(s.extra["torque"], other.state.extra["torque"][order], rtol=1e-9,
                               atol=1e-9 * np.abs(other.state.extra["torque"]).max())
    assert ref.n == s.n


def test_two_dimensional_rotations_stay_in_plane():
    sim = free_block("seed", dim=2)
    sim.step(200)
    om = sim.state.extra["omega"]
    np.testing.assert_array_equal(om[:, :2], 0.0)
    np.testing.assert_array_equal(sim.state.pairs["mca"].fields["gamma"][:, 2], 0.0)
