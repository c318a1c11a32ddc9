"""SPH fluid kernels against brute-force loops: summation density (seed 3.16), continuity rate
(3.17), equations of state (3.19, 3.20), pressure forces conserve momentum, boundary volumes."""

import math

import numpy as np
import pytest

from chipsim import Simulation
from chipsim.solvers.sph import fluid as FL
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.boundary import wall_calibration


def blob(n_fluid=(6, 5), s=1e-3, wall=True, c0=10.0, **extra):
    """A 2D block of water (jittered) above one layer of boundary particles."""
    w, h = n_fluid[0] * s, n_fluid[1] * s
    bodies = [{"name": "water", "material": "Water",
               "geometry": {"box": {"center": [0.0, 0.5 * h + s], "size": [w, h]}}}]
    if wall:
        bodies.append({"name": "floor", "material": "Floor", "boundary": True,
                       "geometry": {"box": {"center": [0.0, 0.0], "size": [w + 6 * s,
                                                                         s * (1 + 1e-9)]}}})
    d = {"sceneType": "SPH_BODIES", "dimension": 2, "smoothingLength": 2.6 * s,
         "sphSoundSpeed": c0, "bodies": bodies,
         "gravityTable": [{"material": "Water", "value": 0.0}],
         "sampleDistanceTable": [{"material": "Water", "value": s},
                                 {"material": "Floor", "value": s}]}
    d.update(extra)
    return Simulation.from_dict(d)


def brute_density(st, Vb, rho0, H, kernel="cubic"):
    fluid = ~st.fixed
    out = np.zeros(st.n)
    for i in np.flatnonzero(fluid):
        r = np.linalg.norm(st.x - st.x[i], axis=1)
        wv = K.w_array(kernel, r, H, 2)
        out[i] = np.sum(np.where(fluid, st.m, rho0 * Vb) * wv)
    return out[fluid]


def test_summation_density_matches_brute_force():
    sim = blob(densityMethod="summation")
    st = sim.state
    rng = np.random.default_rng(0)
    fluid = ~st.fixed
    st.x[fluid] += 0.2e-3 * rng.normal(size=(fluid.sum(), 2))
    sim.solver.pre_step(st)
    sim.solver.step(st)
    expect = brute_density(st, sim.solver.Vb, 998.2, sim.solver.H)
    np.testing.assert_allclose(st.rho[fluid], expect, rtol=1e-12)


def test_continuity_rate_is_time_derivative_of_summation_density():
    """d/dt sum_j m_j W(x_i - x_j) = sum_j m_j (v_i - v_j) . grad W: compare the continuity rate
    with a centred finite difference of the brute-force summation density along the motion."""
    sim = blob(densityMethod="continuity")
    st = sim.state
    rng = np.random.default_rng(1)
    fluid = ~st.fixed
    st.x[fluid] += 0.2e-3 * rng.normal(size=(fluid.sum(), 2))
    st.v[fluid] = rng.normal(size=(fluid.sum(), 2))
    sv = sim.solver
    sv._neighbours(st)
    v = sv.verlet
    FL.continuity_rate(st.x, st.v, st.m, sv.Vb, sv.rho0, st.material, sv.role, v.start, v.index,
                       sv.kernel_codes[1], sv.H, sv.drho)
    # the force pass computes the same rate from its own pair loop
    a = np.zeros_like(st.a)
    drho2 = np.zeros(st.n)
    FL.fluid_forces(st.x, st.v, st.m, st.rho, st.extra["sph_pressure"], sv.Vb, st.material,
                    sv.role, sv.free, sv.rho0, sv.c0, sv.visc, v.start, v.index,
                    sv.kernel_codes[1], sv.kernel_codes[2], sv.lap_mode, 0.1, 0.0, sv.H, True,
                    drho2, a)
    np.testing.assert_allclose(drho2[fluid], sv.drho[fluid], rtol=1e-12,
                               atol=1e-12 * np.abs(sv.drho).max())
    eps = 1e-7
    x0 = st.x.copy()
    st.x[:] = x0 + eps * st.v
    up = brute_density(st, sv.Vb, 998.2, sv.H)
    st.x[:] = x0 - eps * st.v
    dn = brute_density(st, sv.Vb, 998.2, sv.H)
    st.x[:] = x0
    np.testing.assert_allclose(sv.drho[fluid], (up - dn) / (2 * eps), rtol=1e-5,
                               atol=1e-6 * np.abs(sv.drho).max())


def test_equations_of_state():
    rho0, c0 = 1000.0, 20.0
    for rho in (990.0, 1000.0, 1012.0):
        tait = FL.pressure_of(rho, rho0, c0, FL.TAIT, False)
        assert tait == pytest.approx(c0 ** 2 * rho0 / 7 * ((rho / rho0) ** 7 - 1), rel=1e-12)
        lin = FL.pressure_of(rho, rho0, c0, FL.LINEAR, False)
        assert lin == pytest.approx(c0 ** 2 * (rho - rho0), rel=1e-12, abs=1e-12)
        # both have dp/drho = c0^2 at the rest density
    e = 1e-6
    dp = (FL.pressure_of(rho0 + e, rho0, c0, FL.TAIT, False)
          - FL.pressure_of(rho0 - e, rho0, c0, FL.TAIT, False)) / (2 * e)
    assert dp == pytest.approx(c0 ** 2, rel=1e-6)
    assert FL.pressure_of(990.0, rho0, c0, FL.TAIT, True) == 0.0


def test_fluid_energy_is_integral_of_pressure():
    """e(rho) = int p / rho^2 drho: d e / d rho = p / rho^2 (both equations of state)."""
    rho0, c0 = 1000.0, 20.0
    rho = np.array([1003.0])
    for eos in (FL.TAIT, FL.LINEAR):
        out = np.zeros(1)
        e = 1e-4
        vals = []
        for r in (rho - e, rho + e):
            FL.fluid_energy.serial(r, np.ones(1), np.zeros(1, np.int32),
                                   np.ones(1, np.int8), np.array([rho0]), np.array([c0]), eos,
                                   False, out)
            vals.append(out[0])
        p = FL.pressure_of(rho[0], rho0, c0, eos, False)
        assert (vals[1] - vals[0]) / (2 * e) == pytest.approx(p / rho[0] ** 2, rel=1e-6)


def test_pressure_and_viscous_forces_conserve_momentum():
    """Fluid only, no walls, no gravity: sum_i m_i a_i = 0 for a random state (pressure,
    artificial viscosity and seed-3.22 viscosity are all antisymmetric pair forces)."""
    sim = blob(wall=False, artificialViscosityAlpha=0.5, artificialViscosityBeta=0.5,
               viscosityTable=[{"material": "Water", "value": 0.5}], densityMethod="summation")
    st = sim.state
    rng = np.random.default_rng(2)
    st.x += 0.2e-3 * rng.normal(size=st.x.shape)
    st.v[:] = rng.normal(size=st.v.shape)
    sim.solver.pre_step(st)
    sim.solver.step(st)
    f = st.m[:, None] * st.a
    assert np.abs(f.sum(axis=0)).max() < 1e-12 * np.abs(f).max() * st.n


def test_boundary_volumes_and_wall_calibration():
    """Akinci volumes of a straight line of boundary particles are s^(d-1) / sum W (line); the
    calibration makes the first fluid row of a flat wall exactly the rest density."""
    sim = blob(densityMethod="summation")
    sv, st = sim.solver, sim.state
    wall = st.boundary
    xs = st.x[wall]
    mid = np.argmin(np.abs(xs[:, 0]))
    r = np.linalg.norm(xs - xs[mid], axis=1)
    expect = 1.0 / K.w_array("cubic", r, sv.H, 2).sum()
    assert sv.Vb[wall][mid] == pytest.approx(expect * sv.gamma, rel=1e-12)
    assert 0.3 < sv.gamma < 1.0
    # the calibration reproduces the rest density in the first row of a deep flat layer
    g = wall_calibration("cubic", sv.H, 1e-3, 1e-3, 2)
    assert g == pytest.approx(sv.gamma, rel=1e-12)


def test_fluid_at_rest_in_summation_starts_at_rest_density():
    sim = blob(n_fluid=(12, 10), densityMethod="summation")
    st = sim.state
    fluid = ~st.fixed
    x = st.x[fluid]
    deep = (np.abs(x[:, 0]) < 2e-3) & (x[:, 1] > 3e-3) & (x[:, 1] < 7e-3)
    np.testing.assert_allclose(st.rho[fluid][deep], 998.2, rtol=1e-6)
    assert math.isfinite(sim.dt) and sim.dt > 0


@pytest.mark.parametrize("laplacian", ["brookshaw", "kernel"])
def test_viscous_acceleration_is_nu_laplacian(laplacian):
    """Seed eq. 3.22 on a uniform lattice: for v_x = y^2 (a Poiseuille-like profile) the viscous
    acceleration of interior particles is nu * laplacian(v_x) = 2 nu: within 5 % with the
    Brookshaw (1985) form (the default); the kernel's own Laplacian, as the seed wrote it, is
    11 % high at h = 1.3 dx on the cubic lattice (measured), bounded here at 15 %."""
    mu = 0.5
    sim = blob(n_fluid=(16, 16), wall=False, densityMethod="summation", sphSoundSpeed=1e-6,
               artificialViscosityAlpha=0.0, viscosityLaplacian=laplacian,
               viscosityTable=[{"material": "Water", "value": mu}])
    st = sim.state
    y = st.x[:, 1] - st.x[:, 1].mean()
    st.v[:, 0] = (y / 1e-3) ** 2          # [m/s], second derivative 2e6 1/(m s)
    st.v[:, 1] = 0.0
    sim.solver.pre_step(st)
    sim.solver.step(st)
    x = st.x - st.x.mean(axis=0)
    inner = (np.abs(x[:, 0]) < 4.5e-3) & (np.abs(x[:, 1]) < 4.5e-3)
    nu = mu / st.rho[inner]
    expect = nu * 2.0 / 1e-6
    # pressure is negligible (c0 = 1e-6 m/s); the x-acceleration is viscous only
    np.testing.assert_allclose(st.a[inner, 0], expect, rtol=0.05 if laplacian == "brookshaw"
                               else 0.15)


# --- defaults chosen from the scene, density diffusion (issue 17) -------------------------------

def column(s=0.01, w=0.1, h=0.2, **extra):
    """A 2D water column ``w`` x ``h`` on a floor of boundary particles, default gravity and no
    sphSoundSpeed (only geometry and resolution given)."""
    bodies = [{"name": "water", "material": "Water",
               "geometry": {"box": {"center": [0.5 * w, 0.5 * h], "size": [w, h]}}},
              {"name": "floor", "material": "Floor", "boundary": True,
               "geometry": {"box": {"center": [0.5 * w, -0.5 * s], "size": [w + 6 * s,
                                                                          s * (1 + 1e-9)]}}}]
    d = {"sceneType": "SPH_BODIES", "dimension": 2, "bodies": bodies,
         "sampleDistanceTable": [{"material": "Water", "value": s},
                                 {"material": "Floor", "value": s}]}
    d.update(extra)
    return Simulation.from_dict(d)


def test_sound_speed_chosen_from_the_scene(tmp_path):
    """No sphSoundSpeed: c0 = 10 max(sqrt(2 g H), v0) with H from the fluid's top particle to
    the scene's lowest particle (the floor's centre line), and the run log says so; a resumed
    run keeps it although the fluid has moved."""
    s, h = 0.01, 0.2
    sim = column(s=s, h=h)
    H = (h - 0.5 * s) - (-0.5 * s)
    expect = 10.0 * math.sqrt(2.0 * 9.81 * H)
    k = sim.state.material_names.index("Water")
    assert sim.solver.c0[k] == pytest.approx(expect, rel=1e-12)
    assert sim.solver.speed == pytest.approx(expect, rel=1e-12)
    assert any("chosen from the scene" in n and "free fall" in n for n in sim.notes)
    sim.run(steps=50)
    path = tmp_path / "state.h5"
    sim.save(path)
    back = Simulation.load(path)
    assert back.solver.c0[k] == sim.solver.c0[k]
    # a given sound speed is used as it is, and the artificial viscosity uses it unless told
    given = column(s=s, h=h, sphSoundSpeed=50.0)
    assert given.solver.c0[k] == 50.0 and given.solver.c_av[k] == 50.0
    assert any("artificialViscositySpeed" in n for n in given.notes)
    capped = column(s=s, h=h, sphSoundSpeed=50.0, artificialViscositySpeed=19.0)
    assert capped.solver.c0[k] == 50.0 and capped.solver.c_av[k] == 19.0


def test_sound_speed_from_initial_velocity():
    """A fluid thrown faster than it can fall: c0 = 10 |v0|."""
    s = 0.01
    bodies = [{"name": "water", "material": "Water", "velocity": [6.0, -8.0, 0.0],
               "geometry": {"box": {"center": [0.0, 0.05], "size": [0.05, 0.05]}}}]
    sim = Simulation.from_dict({"sceneType": "SPH_BODIES", "dimension": 2, "bodies": bodies,
                                "sampleDistanceTable": [{"material": "Water", "value": s}]})
    k = sim.state.material_names.index("Water")
    assert sim.solver.c0[k] == pytest.approx(100.0, rel=1e-12)
    assert any("initial speed 10 m/s" in n for n in sim.notes)


def diffusion_of(sim, rho_field, renormalised=True):
    """D_i of density_diffusion.py for the density field ``rho_field(x)`` on ``sim``'s fluid."""
    from chipsim.solvers.sph import density_diffusion as DD
    st, sv = sim.state, sim.solver
    fluid = sv.role == FL.FLUID
    st.rho[fluid] = rho_field(st.x[fluid])
    sv._neighbours(st)
    v = sv.verlet
    grad = np.zeros_like(st.x)
    if renormalised:
        DD.density_gradient(st.x, st.m, st.rho, sv.role, v.start, v.index, sv.kernel_codes[1],
                            sv.H, grad)
    out = np.zeros(st.n)
    DD.add_density_diffusion(st.x, st.m, st.rho, grad, st.material, sv.role, sv.free, sv.c0,
                             v.start, v.index, sv.kernel_codes[1], sv.H, 0.1, out)
    return out, grad, fluid


def test_density_diffusion_is_exact_for_linear_fields_and_conserves_mass():
    """Antuono et al. (2010): the renormalised gradient is exact for a linear density field at
    every particle, free surface and corners included, so D = 0 there (a resting fluid's
    hydrostatic profile is not diffused); for any field sum_i V_i D_i = 0 (mass)."""
    sim = blob(n_fluid=(12, 10), wall=False, densityMethod="continuity")
    a = np.array([3.0e3, -7.0e3])                     # [kg/m^4]
    D, grad, fluid = diffusion_of(sim, lambda x: 998.2 + x @ a)
    np.testing.assert_allclose(grad[fluid], np.broadcast_to(a, grad[fluid].shape), rtol=1e-9)
    plain, _, _ = diffusion_of(sim, lambda x: 998.2 + x @ a, renormalised=False)
    assert np.abs(D[fluid]).max() < 1e-9 * np.abs(plain[fluid]).max()
    rng = np.random.default_rng(4)
    st = sim.state
    st.x[fluid] += 0.1e-3 * rng.normal(size=(fluid.sum(), 2))
    D, _, _ = diffusion_of(sim, lambda x: 998.2 * (1 + 0.01 * rng.normal(size=len(x))))
    V = st.m / st.rho
    assert abs(np.sum(V[fluid] * D[fluid])) < 1e-12 * np.sum(V[fluid] * np.abs(D[fluid]))


def test_density_diffusion_is_delta_h_c0_laplacian():
    """Molteni & Colagrossi (2009): without the gradient correction D = delta h c0
    laplacian(rho) inside the fluid (rho = rho0 (1 + k x^2): 2 k rho0 delta h c0, within 5 %,
    the Brookshaw Laplacian's accuracy on the lattice); with it, the quadratic part is removed
    too (trapezoidal rule: only the 4th-order remainder diffuses), |D| below 1 % of that."""
    sim = blob(n_fluid=(20, 20), wall=False, densityMethod="continuity")
    st, sv = sim.state, sim.solver
    k = 1e2                                           # [1/m^2]
    x0 = st.x[:, 0].mean()
    field = lambda x: 998.2 * (1 + k * (x[:, 0] - x0) ** 2)   # noqa: E731
    plain, _, fluid = diffusion_of(sim, field, renormalised=False)
    D, _, _ = diffusion_of(sim, field)
    c = st.x - st.x[fluid].mean(axis=0)
    inner = fluid & (np.abs(c[:, 0]) < 5e-3) & (np.abs(c[:, 1]) < 5e-3)
    expect = 0.1 * 0.5 * sv.H * 10.0 * 2 * k * 998.2
    np.testing.assert_allclose(plain[inner], expect, rtol=0.05)
    assert np.abs(D[inner]).max() < 0.01 * expect


def test_density_diffusion_smooths_a_checkerboard():
    """A density checkerboard (the continuity equation's noise): D pulls every particle towards
    the mean, at the rate of the grid-scale Laplacian."""
    sim = blob(n_fluid=(16, 16), wall=False, densityMethod="continuity")
    st = sim.state
    s = 1e-3
    ij = np.round((st.x - st.x.min(axis=0)) / s).astype(int)
    sign = np.where((ij[:, 0] + ij[:, 1]) % 2 == 0, 1.0, -1.0)
    pattern = {tuple(p): sg for p, sg in zip(st.x.round(9).tolist(), sign)}
    D, _, fluid = diffusion_of(sim, lambda x: 998.2 + 2.0 * np.array(
        [pattern[tuple(p)] for p in x.round(9).tolist()]))
    c = st.x - st.x[fluid].mean(axis=0)
    inner = fluid & (np.abs(c[:, 0]) < 4e-3) & (np.abs(c[:, 1]) < 4e-3)
    assert np.all(D[inner] * sign[inner] < 0.0)


def test_particle_shifting_directions():
    """Lind et al. (2012) shifting: none inside a uniform lattice or at rest; at a free surface
    only along the surface; a particle pushed towards a neighbour is shifted back, away from
    the crowded side."""
    from chipsim.solvers.sph import shifting as SH
    sim = blob(n_fluid=(16, 12), wall=False, densityMethod="continuity", particleShifting=True)
    st, sv = sim.state, sim.solver
    assert sv.shifting and "particle shifting" in " ".join(sim.notes)
    fluid = sv.role == FL.FLUID
    st.v[:] = [0.3, 0.0]
    sv._neighbours(st)
    v = sv.verlet
    dr = np.zeros_like(st.x)
    args = (st.m, st.rho, sv.Vb, sv.role, sv.free, v.start, v.index, sv.kernel_codes[1], sv.H,
            1e-4, dr)
    SH.shifting_displacement(st.x, st.v, *args)
    c = st.x - st.x[fluid].mean(axis=0)
    inner = (np.abs(c[:, 0]) < 4e-3) & (np.abs(c[:, 1]) < 2e-3)
    assert np.abs(dr[inner]).max() < 1e-12
    top = fluid & (c[:, 1] > c[fluid, 1].max() - 1e-9) & (np.abs(c[:, 0]) < 4e-3)
    assert np.abs(dr[top, 1]).max() < 1e-12                 # the surface's normal is y
    # move one interior particle towards its right neighbour: it is shifted back to the left
    i = int(np.flatnonzero(inner)[0])
    st.x[i, 0] += 0.3e-3
    sv._neighbours(st)
    SH.shifting_displacement(st.x, st.v, *args)
    assert dr[i, 0] < 0.0 and abs(dr[i, 1]) < 1e-3 * abs(dr[i, 0])
    st.v[:] = 0.0
    SH.shifting_displacement(st.x, st.v, *args)
    assert not dr.any()


@pytest.mark.parametrize("solver_density", [("wcsph", "continuity"), ("pcisph", "summation"),
                                            ("dfsph", "continuity"), ("dfsph", "summation")])
def test_fluid_stages_resume_bit_identically(tmp_path, solver_density):
    """The pressure stages (PCISPH, DFSPH) keep what a resumed run needs in the state: N steps
    equal N/2 + save + load + N/2 to the last bit (a resumed DFSPH run builds the neighbour list
    its first constant-density solve needs; it read an unbuilt list before)."""
    solver, density = solver_density
    kw = dict(s=0.01, h=0.1, pressureSolver=solver, densityMethod=density)
    a = column(**kw)
    a.run(steps=40)
    b = column(**kw)
    b.run(steps=20)
    c = Simulation.load(b.save(tmp_path / "state.h5"))
    c.run(steps=20)
    for key in ("x", "v", "a", "rho"):
        np.testing.assert_array_equal(getattr(c.state, key), getattr(a.state, key), key)
    assert set(c.state.extra) == set(a.state.extra)
    for key, arr in a.state.extra.items():
        np.testing.assert_array_equal(c.state.extra[key], arr, key)
    assert c.energy() == a.energy()
