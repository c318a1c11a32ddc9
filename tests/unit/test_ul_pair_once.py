"""The pair-once pass 2 of the 2D updated-Lagrangian solid (``ul_kernels.pass2_2d_pairs`` +
``pass2_2d_gather``, ``ul_solid.HALF_PAIRS``: 2D with the hourglass viscosity): the pair slots
of ``half_map`` against a brute force, the same accelerations and heating as the pass over
every pair twice (``pass2_2d``) to round-off, over a run of a sheared, hourglass-damped block,
serial = parallel to the bit, and where it is not used."""

import numpy as np
import pytest

from chipsim import Simulation
from chipsim.solvers.sph import ul_kernels as UK
from chipsim.solvers.sph import ul_solid as U


def _block(n=(20, 16), s=1e-3):
    """A rubber block with artificial stress, viscosity and hourglass viscosity, in shear."""
    d = {"sceneType": "SPH_BODIES", "dimension": 2, "smoothingLength": 3.0 * s,
         "sphSolidModel": "updated-lagrangian", "artificialViscosityAlpha": 1.0,
         "artificialViscosityBeta": 1.0, "hourglassViscosity": 1.0, "artificialStress": 0.3,
         "materialTable": [{"material": "M", "baseMaterial": "Rubber"}],
         "densityTable": [{"material": "M", "value": 1000.0}],
         "youngsModulusTable": [{"material": "M", "value": 2.0e6}],
         "poissonRatioTable": [{"material": "M", "value": 0.3}],
         "gravityTable": [{"material": "M", "value": 0.0}],
         "viscosityTable": [{"material": "M", "value": 0.0}],
         "sampleDistanceTable": [{"material": "M", "value": s}],
         "bodies": [{"name": "b", "material": "M",
                     "geometry": {"box": {"center": [0.0, 0.0],
                                          "size": [n[0] * s, n[1] * s]}}}]}
    sim = Simulation.from_dict(d)
    x = sim.state.x
    rng = np.random.default_rng(1)
    sim.state.v[:, 0] += 3e4 * x[:, 1] * (1.0 + 50.0 * x[:, 0])
    sim.state.v += 0.5 * rng.uniform(-1.0, 1.0, sim.state.v.shape)      # hourglass modes
    return sim


def test_half_map_against_brute_force():
    rng = np.random.default_rng(0)
    n = 60
    pairs = {(i, j) for i in range(n) for j in range(n)
             if i != j and rng.random() < 0.2}
    pairs |= {(j, i) for i, j in pairs}
    rows = [sorted(j for (a, j) in pairs if a == i) for i in range(n)]
    start = np.zeros(n + 1, np.int64)
    start[1:] = np.cumsum([len(r) for r in rows])
    index = np.array([j for r in rows for j in r], np.int32)
    upper, mirror, ok = UK.half_map(start, index)
    assert ok
    for i in range(n):
        row = index[start[i]:start[i + 1]]
        assert upper[i] == start[i] + int(np.sum(row < i))
        for q in range(start[i], start[i + 1]):
            j = index[q]
            c = mirror[q]
            assert start[j] <= c < start[j + 1] and index[c] == i
    # not symmetric: refused
    _, _, ok = UK.half_map(start, np.where(np.arange(index.size) == 3, (index + 1) % n,
                                           index).astype(np.int32))
    assert not ok


def test_pair_once_matches_the_pass_over_every_pair_twice(monkeypatch):
    """50 steps, both ways: the same state to round-off (the terms are grouped differently)."""
    runs = {}
    for half in (False, True):
        monkeypatch.setattr(U, "HALF_PAIRS", half)
        sim = _block()
        assert sim.solver.solid_model.half == half
        sim.run(steps=50)
        runs[half] = sim.state
    a, b = runs[False], runs[True]
    assert np.abs(a.extra["stress_deviator"]).max() > 0.0
    for key in ("x", "v", "rho"):
        ref = np.abs(getattr(a, key)).max()
        assert np.abs(getattr(a, key) - getattr(b, key)).max() <= 1e-11 * ref, key
    for key in ("stress_deviator", "pressure", "internal_energy"):
        ref = np.abs(a.extra[key]).max()
        assert np.abs(a.extra[key] - b.extra[key]).max() <= 1e-10 * ref, key


def test_pair_once_kernels_serial_equals_parallel():
    sim = _block()
    sim.run(steps=10)
    m = sim.solver.solid_model
    st = sim.state
    active, free, _ = m._ext
    start, index = m.pairs(st)
    outs = []
    for f_pairs, f_gather in ((UK.pass2_2d_pairs.serial, UK.pass2_2d_gather.serial),
                              (UK.pass2_2d_pairs.parallel, UK.pass2_2d_gather.parallel)):
        W = np.zeros_like(m.W2)
        f_pairs(m.B, free, start, index, m._upper, m._mirror_slot, m.kg, m.kw, m.H, m.sg,
                m.sw, m.tc, m.as_eps, m.as_n, m.A, m.hg, W)
        a = st.a.copy()
        e = st.extra["internal_energy"].copy()
        f_gather(active, free, start, W, st.rho.copy(), m.rho_new, st.extra["temperature"].copy(),
                 m.T_new, a, m.hg, e, st.dt)
        outs.append((W[:index.shape[0]], a, e))
    for x, y in zip(*outs):
        assert np.array_equal(x, y)
    assert np.abs(outs[0][1]).max() > 0.0


def test_without_hourglass_viscosity_2d_keeps_the_pass_over_every_pair():
    d = {"sceneType": "SPH_BODIES", "dimension": 2, "smoothingLength": 3e-3,
         "sphSolidModel": "updated-lagrangian", "hourglassViscosity": 0.0,
         "materialTable": [{"material": "M", "baseMaterial": "Rubber"}],
         "gravityTable": [{"material": "M", "value": 0.0}],
         "sampleDistanceTable": [{"material": "M", "value": 1e-3}],
         "bodies": [{"name": "b", "material": "M",
                     "geometry": {"box": {"center": [0.0, 0.0], "size": [6e-3, 6e-3]}}}]}
    assert not Simulation.from_dict(d).solver.solid_model.half


@pytest.mark.parametrize("dim", [3])
def test_3d_keeps_the_pass_over_every_pair(dim):
    d = {"sceneType": "SPH_BODIES", "dimension": dim, "smoothingLength": 3e-3,
         "sphSolidModel": "updated-lagrangian", "hourglassViscosity": 1.0,
         "materialTable": [{"material": "M", "baseMaterial": "Rubber"}],
         "gravityTable": [{"material": "M", "value": 0.0}],
         "sampleDistanceTable": [{"material": "M", "value": 1e-3}],
         "bodies": [{"name": "b", "material": "M",
                     "geometry": {"box": {"center": [0.0, 0.0, 0.0],
                                          "size": [4e-3, 4e-3, 4e-3]}}}]}
    sim = Simulation.from_dict(d)
    assert not sim.solver.solid_model.half
