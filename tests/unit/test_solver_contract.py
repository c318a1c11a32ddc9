"""The solver contract (``chipsim.solvers.SolverContract``): every registered solver keeps it;
a newcomer's solver (``tiny_solver.py``: one module) runs after one registry line, through the
run pipeline and a state file; a method or name without a solver is an error."""

import math

import numpy as np
import pytest
from tiny_solver import OMEGA, TinySolver

from chipsim.errors import ChipSimError
from chipsim.recorders import standard
from chipsim.simulation import Simulation
from chipsim.solvers import SolverContract
from chipsim.solvers.registry import SOLVERS

V0 = 0.5          # initial speed of the block [m/s]

BLOCK = {"sceneType": "MCA_BLOCK", "dimension": 2, "blockDimensions": [0.004, 0.004, 0.004],
         "blockPosition": [0.0, 0.01, 0.0], "floorMaterial": "None", "courantNumber": 0.02,
         "useFixedVelocity": True, "fixedVelocity": [V0, 0.0, 0.0],
         "sampleDistanceTable": [{"material": "Steel", "value": 0.001}],
         "gravityTable": [{"material": "Steel", "value": 0.0}]}


@pytest.fixture
def tiny(monkeypatch):
    """The one registry line a newcomer adds to chipsim/solvers/registry.py."""
    monkeypatch.setitem(SOLVERS, "TINY", TinySolver)


def test_every_registered_solver_keeps_the_contract(tiny):
    for key in ("gravity", "MCA", "TINY"):
        sim = Simulation.from_dict(BLOCK, solver=key)
        assert isinstance(sim.solver, SolverContract), key
    sph = dict(BLOCK, sceneType="SPH_BLOCK", smoothingLength=0.0013)
    assert isinstance(Simulation.from_dict(sph).solver, SolverContract)


def test_a_new_solver_is_one_module_and_one_registry_line(tiny, tmp_path):
    sim = Simulation.from_dict(BLOCK, solver="TINY")
    assert sim.solver_name == "TINY" and any("anchored springs" in n for n in sim.notes)
    period = 2.0 * math.pi / OMEGA
    st = sim.state
    e0 = sim.energy()["total"]
    sim.run(until=1.25 * period, recorders=standard(sim, tmp_path, save_every=0))
    # a quarter period past one: the block is at its largest displacement V0 / omega, at rest
    u = st.x[:, 0] - st.x0[:, 0]
    np.testing.assert_allclose(u, V0 / OMEGA, rtol=1e-2)
    assert abs(sim.energy()["total"] / e0 - 1.0) < 1e-3
    header = (tmp_path / "series.csv").read_text().splitlines()[0].split(",")
    assert "energy_elastic" in header and "energy_total" in header
    # a state file resumes with the same solver, bit-identically
    path = sim.save(tmp_path / "state.h5")
    resumed = Simulation.load(path)
    assert isinstance(resumed.solver, TinySolver)
    sim.step(37)
    resumed.step(37)
    np.testing.assert_array_equal(resumed.state.x, sim.state.x)
    np.testing.assert_array_equal(resumed.state.v, sim.state.v)


def test_a_method_or_name_without_a_solver_is_an_error(monkeypatch):
    with pytest.raises(ChipSimError, match="unknown solver 'nope'"):
        Simulation.from_dict(BLOCK, solver="nope")
    monkeypatch.delitem(SOLVERS, "MCA")
    with pytest.raises(ChipSimError, match="no solver for the method 'MCA' of MCA_BLOCK"):
        Simulation.from_dict(BLOCK)


def test_the_contract_declares_every_member_simulation_uses():
    """``bodies``, ``fields``, ``search_radius``, ``advance`` and ``sync`` are part of the
    contract: a class without any one of them is no ``SolverContract``."""
    methods = ("init", "kick", "drift", "pre_step", "step", "post_step", "stable_dt", "energy",
               "body_forces", "energy_input", "advance", "sync")
    members = {name: (lambda self, *args, **kw: None) for name in methods}
    full = dict(members, name="bare", notes=[], surfaces=None, bodies=(), fields=(),
                search_radius=0.0)
    assert isinstance(type("Bare", (), full)(), SolverContract)
    for left_out in ("bodies", "fields", "search_radius", "advance", "sync"):
        bare = type("Bare", (), {k: v for k, v in full.items() if k != left_out})
        assert not isinstance(bare(), SolverContract), left_out


def test_advance_is_the_step_loop_and_sync_costs_nothing(tiny):
    """``Simulation.step(n)`` is ``Solver.advance(state, n, ...)``: the same arrays as the
    stages called one by one; ``sync`` is a no-op for the CPU solvers."""
    a = Simulation.from_dict(BLOCK, solver="TINY")
    b = Simulation.from_dict(BLOCK, solver="TINY")
    a.step(25)
    s, sv = b.state, b.solver
    for _ in range(25):
        dt = s.dt
        sv.kick(s, 0.5 * dt)
        sv.drift(s, dt)
        sv.pre_step(s)
        sv.step(s)
        sv.kick(s, 0.5 * dt)
        sv.post_step(s)
        s.time += dt
        s.step += 1
        s.dt = b._next_dt()
    for key in ("x", "v", "a"):
        np.testing.assert_array_equal(getattr(a.state, key), getattr(s, key))
    assert (a.state.time, a.state.step, a.state.dt) == (s.time, s.step, s.dt)
    x = a.state.x.copy()
    assert a.solver.sync(a.state) is None
    np.testing.assert_array_equal(a.state.x, x)


def test_the_solver_declares_its_fields_for_viewers(tiny):
    """``fields`` names the per-particle arrays a solver offers (the snapshot shows those):
    the tiny solver's own ``tiny_stretch``, MCA's rotations, SPH's pressure."""
    from chipsim.snapshot import Snapshot
    sim = Simulation.from_dict(BLOCK, solver="TINY")
    assert sim.solver.fields == ("tiny_stretch",)
    sim.step(3)
    snap = Snapshot.from_simulation(sim)
    assert set(snap.fields) == {"tiny_stretch"}
    np.testing.assert_array_equal(snap.fields["tiny_stretch"],
                                  np.linalg.norm(sim.state.x - sim.state.x0, axis=1))
    mca = Simulation.from_dict(BLOCK)
    assert {"omega", "theta", "torque", "inertia"} <= set(mca.solver.fields)
    sph = Simulation.from_dict(dict(BLOCK, sceneType="SPH_BLOCK", smoothingLength=0.0013))
    assert sph.solver.search_radius == 0.0013
    for s in (mca, sph):
        n = s.state.n
        s.step(2)
        per_particle = {k for k, a in s.state.extra.items() if np.shape(a)[:1] == (n,)}
        assert set(s.solver.fields) == per_particle
        assert set(Snapshot.from_simulation(s).fields) >= set(s.solver.fields) - {"link_count"}


def test_the_solver_gets_the_scene_bodies_before_init(tiny, tmp_path):
    """``Simulation`` hands the scene's bodies to the solver before ``init`` (the tiny solver
    names them in its note and reports the force on the fixed floor from them), in a new run
    and in one resumed from a state file; the force reaches ``series.csv``."""
    sim = Simulation.from_dict(dict(BLOCK, floorMaterial="Steel"), solver="TINY")
    names = [b.name for b in sim.solver.bodies]
    assert names == sim.body_names and "floor" in names
    assert any(n.endswith("bodies " + ", ".join(names)) for n in sim.notes)
    sim.run(steps=40, recorders=standard(sim, tmp_path, save_every=0))
    lines = (tmp_path / "series.csv").read_text().splitlines()
    header = lines[0].split(",")
    cols = [header.index(f"force_floor_{c}") for c in "xyz"]
    rows = [line.split(",") for line in lines[1:]]
    assert rows and all(float(r[k]) == 0.0 for r in rows for k in cols)
    resumed = Simulation.load(sim.save(tmp_path / "state.h5"))
    assert [b.name for b in resumed.solver.bodies] == names
    assert set(resumed.body_forces()) == {"floor"}
    np.testing.assert_array_equal(resumed.body_forces()["floor"], np.zeros(3))
