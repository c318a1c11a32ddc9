"""The seed's Solenthaler solid (seed 3.3.4): rest state, forces as the exact energy gradient,
the rotation failure of the plain gradient at surfaces (seed 3.3.5), plasticity (3.42-3.47) and
bond breaking."""

import numpy as np
import pytest

from chipsim import Simulation
from chipsim.solvers.sph.seed_solid import PLASTIC

E, NU, RHO = 2.0e6, 0.3, 1000.0


def seed_block(dim=2, n=(8, 4, 3), s=1e-3, yield_gamma=0.01, creep_gamma=0.1, model="seed",
               fixed_left=False, **extra):
    size = [n[k] * s for k in range(dim)]
    bodies = [{"name": "b", "material": "M",
               "geometry": {"box": {"center": [0.5 * size[0]] + [0.0] * (dim - 1),
                                    "size": size}}}]
    if fixed_left:
        bodies.append({"name": "clamp", "material": "M", "fixed": True,
                       "geometry": {"box": {"center": [-1.5 * s] + [0.0] * (dim - 1),
                                            "size": [3 * s] + size[1:]}}})
    d = {"sceneType": "SPH_BODIES", "dimension": dim, "smoothingLength": 2.6 * s,
         "sphSolidModel": model, "artificialViscosityAlpha": 0.0,
         "yieldGamma": yield_gamma, "creepGamma": creep_gamma,
         "materialTable": [{"material": "M", "baseMaterial": "Rubber"}],
         "densityTable": [{"material": "M", "value": RHO}],
         "youngsModulusTable": [{"material": "M", "value": E}],
         "poissonRatioTable": [{"material": "M", "value": NU}],
         "gravityTable": [{"material": "M", "value": 0.0}],
         "viscosityTable": [{"material": "M", "value": 0.0}],
         "sampleDistanceTable": [{"material": "M", "value": s}],
         "bodies": bodies}
    d.update(extra)
    return Simulation.from_dict(d)


def accel(sim):
    st = sim.state
    st.a[:] = 0.0
    sim.solver.solid_model.forces(st)
    return st.a.copy()


@pytest.mark.parametrize("dim", [2, 3])
def test_rest_state_is_force_free(dim):
    sim = seed_block(dim)
    a = accel(sim)
    assert np.abs(a).max() < 1e-12 * E / (RHO * 1e-3)      # round-off of the elastic scale
    F = sim.solver.solid_model.F
    np.testing.assert_allclose(F, np.broadcast_to(np.eye(dim), F.shape), atol=1e-14)


@pytest.mark.parametrize("dim", [2, 3])
def test_forces_are_minus_energy_gradient(dim):
    sim = seed_block(dim, n=(5, 4, 3))
    st = sim.state
    rng = np.random.default_rng(5)
    st.x[:] = st.x0 + 0.03e-3 * rng.normal(size=st.x.shape)
    st.extra[PLASTIC][:] = 0.002 * rng.normal(size=st.extra[PLASTIC].shape)
    st.extra[PLASTIC][:] = 0.5 * (st.extra[PLASTIC] + np.swapaxes(st.extra[PLASTIC], 1, 2))
    f = accel(sim) * st.m[:, None]
    eps = 1e-9
    for i in rng.choice(st.n, 5, replace=False):
        for k in range(dim):
            old = st.x[i, k]
            st.x[i, k] = old + eps
            up = sim.solver.solid_model.energy(st)["elastic"]
            st.x[i, k] = old - eps
            dn = sim.solver.solid_model.energy(st)["elastic"]
            st.x[i, k] = old
            assert f[i, k] == pytest.approx(-(up - dn) / (2 * eps), rel=2e-5,
                                            abs=1e-6 * np.abs(f).max())
    assert np.abs(f.sum(axis=0)).max() < 1e-12 * np.abs(f).max() * st.n


def test_plain_gradient_is_not_rotation_invariant_at_surfaces():
    """Seed 3.3.5: a rigid rotation gives the seed model strain energy at the surface (its
    gradient is not corrected), none for the corotated model with corrected gradients."""
    energies = {}
    for model in ("seed", "corotated"):
        sim = seed_block(2, model=model)
        st = sim.state
        c, s = np.cos(0.5), np.sin(0.5)
        st.x[:] = st.x0 @ np.array([[c, -s], [s, c]]).T
        energies[model] = sim.solver.solid_model.energy(st)["elastic"]
    lam_mu_volume = E * (8e-3 * 4e-3)
    assert energies["seed"] > 1e-4 * lam_mu_volume
    assert energies["corotated"] < 1e-18 * lam_mu_volume


def test_plasticity_leaves_permanent_strain():
    """Stretch a clamped bar 3 % (yieldGamma 1 %) and let go: plastic strain remains, the
    material does not return to its reference length (seed 3.46-3.47)."""
    sim = seed_block(2, n=(10, 4), fixed_left=True, yield_gamma=0.005, creep_gamma=0.5,
                     artificialViscosityAlpha=1.0)
    st = sim.state
    free = ~st.fixed
    # impose a uniform 3 % stretch on the bar, then run with the far end free
    st.x[free, 0] = st.x0[free, 0] * 1.03
    sim.solver.pre_step(st)
    sim.solver.step(st)
    sim.solver.post_step(st)
    ep = st.extra[PLASTIC]
    assert np.abs(ep[free]).max() > 0.005
    norms = np.sqrt((ep ** 2).sum(axis=(1, 2)))
    assert norms.max() <= 0.5 + 1e-12                      # capped by creepGamma (eq. 3.47)
    sim.run(steps=4000)
    length = st.x[free, 0].max() - st.x[free, 0].min()
    length0 = st.x0[free, 0].max() - st.x0[free, 0].min()
    assert length > length0 * 1.003                          # it stays longer


def test_bonds_break_beyond_creep_gamma():
    sim = seed_block(2, n=(10, 4), creep_gamma=0.1)
    st = sim.state
    model = sim.solver.solid_model
    before = st.pairs["sph_bonds"].nnz
    # pull the right half away by 0.05 s: below creepGamma x s, nothing breaks
    right = st.x0[:, 0] > 5e-3
    st.x[right, 0] += 0.05e-3
    sim.solver.step(st)
    sim.solver.post_step(st)
    assert model.broken == 0
    st.x[right, 0] += 0.2e-3                  # now 0.25 s: bonds across the cut break
    sim.solver.step(st)
    sim.solver.post_step(st)
    assert model.broken > 0
    alive = st.pairs["sph_bonds"].fields["alive"]
    rev = model.rev
    np.testing.assert_array_equal(alive, alive[rev])         # broken on both sides
    assert st.pairs["sph_bonds"].nnz == before                # kept, marked dead
    rows = st.pairs["sph_bonds"].rows()
    j = st.pairs["sph_bonds"].j
    cross = right[rows] != right[j]
    assert np.all(alive[~cross] == 1.0)
