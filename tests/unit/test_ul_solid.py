"""Updated-Lagrangian SPH solid (``ul_solid.py``, ``ul_kernels.py``) at kernel level: velocity
gradient and continuity against brute-force sums, exactness for affine fields with the
correction, the Jaumann update of a rigid rotation, zero net force, the artificial stress against
a hand computation, plasticity and damage of homogeneous deformations, heat conduction, the first
force evaluation, save -> load -> continue bit-identical. (The P-wave speed is in
tests/physics/test_sph_ul_rotation.py.)"""

import math

import numpy as np
import pytest

from chipsim import Simulation
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph import ul_kernels as UK
from chipsim.solvers.sph.solid import lame
from chipsim.solvers.sph.ul_solid import conduction_interval

E, NU, RHO = 2.0e6, 0.3, 1000.0


def project(dim, n=(6, 5, 4), s=1e-3, material="M", **extra):
    size = [n[k] * s for k in range(dim)]
    d = {"sceneType": "SPH_BODIES", "dimension": dim, "smoothingLength": 3.0 * s,
         "sphSolidModel": "updated-lagrangian", "artificialViscosityAlpha": 0.0,
         "hourglassViscosity": 0.0,
         "materialTable": [{"material": "M", "baseMaterial": "Rubber"}],
         "densityTable": [{"material": "M", "value": RHO}],
         "youngsModulusTable": [{"material": "M", "value": E}],
         "poissonRatioTable": [{"material": "M", "value": NU}],
         "gravityTable": [{"material": "M", "value": 0.0}, {"material": "Steel", "value": 0.0}],
         "viscosityTable": [{"material": "M", "value": 0.0}],
         "sampleDistanceTable": [{"material": "M", "value": s}, {"material": "Steel", "value": s}],
         "bodies": [{"name": "b", "material": material,
                     "geometry": {"box": {"center": [0.0] * dim, "size": size}}}]}
    d.update(extra)
    return d


def block(dim, jitter=0.0, seed=0, **kw):
    sim = Simulation.from_dict(project(dim, **kw))
    st = sim.state
    if jitter:
        rng = np.random.default_rng(seed)
        st.x += jitter * 1e-3 * rng.uniform(-1, 1, st.x.shape)
        sim.solver.solid_model._seen = (None, -1)
        if sim.solver.solid_model._own is not None:
            sim.solver.solid_model._own.invalidate()
    return sim


def evaluate(sim, dt=0.0):
    """One force evaluation with step ``dt`` (0: the state is not advanced)."""
    st = sim.state
    model = sim.solver.solid_model
    st.a[:] = 0.0
    old = st.dt
    st.dt = dt
    model._primed = dt > 0.0
    model.forces(st)
    st.dt = old
    return model


def grad_w(xi, xj, H, d):
    """grad_i W_ij of the cubic spline with the Thomas-Couchman inner part (|dW/dr| held at
    its maximum, -2 s_d / H, for r < H/3; key kernelGradient, the default)."""
    r = np.linalg.norm(xi - xj)
    dw = K.dw_array("cubic", [r], H, d)[0]
    if 3 * r < H:
        dw = -2.0 * K.sigma(K.CUBIC, H, d) / H
    return dw / r * (xi - xj)


def test_thomas_couchman_gradient():
    """The modified gradient equals the kernel's own beyond H/3 (and so on the undeformed
    lattice with H = 3 dx) and is |dW/dr| = max inside."""
    H = 3e-3
    for d in (2, 3):
        r = np.linspace(1e-5, H, 301)
        own = K.dw_array("cubic", r, H, d) / r
        tc = np.array([UK.grad_factor.py_func(K.CUBIC, x, H, K.sigma(K.CUBIC, H, d), True)
                       for x in r])
        plain = np.array([UK.grad_factor.py_func(K.CUBIC, x, H, K.sigma(K.CUBIC, H, d), False)
                          for x in r])
        assert np.allclose(plain, own, rtol=1e-12)
        out = r >= H / 3
        assert np.allclose(tc[out], own[out], rtol=1e-12)
        assert np.all(np.abs(tc * r) <= np.abs(tc * r)[np.argmin(np.abs(r - H / 3))] * (1 + 1e-12))
        assert np.allclose((tc * r)[~out], np.abs(own * r).max() * -1, rtol=1e-3)


@pytest.mark.parametrize("name", ["cubic", "wendland", "poly6"])
def test_fused_pair_kernel_matches_the_kernels(name):
    """The one-evaluation kernel value and gradient of the pair loops equal kernels.py's."""
    H = 3e-3
    code = K.code(name)
    for d in (2, 3):
        s = K.sigma(code, H, d)
        path = UK.fused_path.py_func(code, code)
        for r in np.linspace(1e-5, H * 1.01, 97):
            fr, w = UK._pair_kernel.py_func(code, code, path, r, H, s, s, False, True)
            assert fr == pytest.approx(K.dw_array(name, [r], H, d)[0] / r, rel=1e-12, abs=1e-300)
            assert w == pytest.approx(K.w_array(name, [r], H, d)[0], rel=1e-12, abs=1e-300)


def brute_force_L(x, v, m, rho, H, correct):
    """Reference velocity gradient, plain loops over all pairs (module docstring of
    ul_kernels): ``A = 1/rho_i sum_j m_j (v_j - v_i) (x) grad W``, ``M`` the same with x."""
    n, d = x.shape
    L = np.zeros((n, d, d))
    for i in range(n):
        A = np.zeros((d, d))
        M = np.zeros((d, d))
        for j in range(n):
            r = np.linalg.norm(x[i] - x[j])
            if j == i or r >= H:
                continue
            g = grad_w(x[i], x[j], H, d)
            A += m[j] / rho[i] * np.outer(v[j] - v[i], g)
            M += m[j] / rho[i] * np.outer(x[j] - x[i], g)
        L[i] = A @ np.linalg.inv(M) if correct else A
    return L


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("correct", [True, False])
def test_velocity_gradient_against_brute_force(dim, correct):
    sim = block(dim, jitter=0.2, n=(5, 4, 3), kernelCorrection=correct)
    st = sim.state
    rng = np.random.default_rng(3)
    st.v[:] = rng.normal(size=st.v.shape)
    st.rho[:] *= 1.0 + 0.01 * rng.uniform(-1, 1, st.n)
    model = evaluate(sim)
    ref = brute_force_L(st.x, st.v, st.m, st.rho, sim.solver.H, correct)
    assert np.allclose(model.L, ref, rtol=1e-11, atol=1e-11 * np.abs(ref).max())


@pytest.mark.parametrize("dim", [2, 3])
def test_affine_velocity_gives_exact_gradient_with_correction(dim):
    """L of v = A x + b is A at every particle, corners and faces included."""
    sim = block(dim, jitter=0.3, seed=5)
    st = sim.state
    rng = np.random.default_rng(4)
    A = rng.normal(size=(dim, dim)) * 100.0
    st.v[:] = st.x @ A.T + rng.normal(size=dim)
    model = evaluate(sim)
    assert np.abs(model.L - A).max() < 1e-9 * np.abs(A).max()
    # without the correction only the interior is exact (here: nowhere, the lattice is jittered)
    sim2 = block(dim, jitter=0.3, seed=5, kernelCorrection=False)
    sim2.state.v[:] = st.v
    assert np.abs(evaluate(sim2).L - A).max() > 0.05 * np.abs(A).max()


@pytest.mark.parametrize("dim", [2, 3])
def test_continuity_is_the_sph_sum(dim):
    """Without the correction rho tr(L) is the SPH continuity sum sum_j m_j v_ij . grad_i W_ij
    over the mid-step positions x - dt/2 v, and the update is
    rho' = rho (1 - dt tr L / 2) / (1 + dt tr L / 2)."""
    sim = block(dim, jitter=0.2, n=(5, 4, 3), kernelCorrection=False)
    st = sim.state
    rng = np.random.default_rng(6)
    st.v[:] = rng.normal(size=st.v.shape)
    rho0 = st.rho.copy()
    dt = 1e-6
    x, H = st.x - 0.5 * dt * st.v, sim.solver.H
    model = evaluate(sim, dt)
    for i in range(0, st.n, 7):
        acc = 0.0
        for j in range(st.n):
            r = np.linalg.norm(x[i] - x[j])
            if j != i and r < H:
                g = grad_w(x[i], x[j], H, dim)
                acc += st.m[j] * (st.v[i] - st.v[j]) @ g
        tr = np.trace(model.L[i])
        assert -rho0[i] * tr == pytest.approx(acc, rel=1e-12)
        h = 0.5 * dt * tr
        assert st.rho[i] == pytest.approx(rho0[i] * (1 - h) / (1 + h), rel=1e-14)


def _rotation(dim, omega):
    if dim == 2:
        return np.array([[0.0, -omega], [omega, 0.0]])
    w = omega * np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


@pytest.mark.parametrize("dim", [2, 3])
def test_jaumann_update_of_a_rigid_rotation(dim):
    """A rigid rotation, v = W x_mid (W antisymmetric, x_mid = x - dt/2 v the mid-step
    positions): D = 0, the stress rotates with the body: s' = Q s Q^T with the Cayley rotation
    Q = (I - dt W/2)^-1 (I + dt W/2); |s| and the pressure are unchanged."""
    sim = block(dim, jitter=0.2, n=(5, 4, 3))
    st = sim.state
    W = _rotation(dim, 2000.0)
    dt = 2e-5                     # a rotation of 0.04 rad per step
    st.v[:] = st.x @ np.linalg.solve(np.eye(dim) + 0.5 * dt * W, W).T
    rng = np.random.default_rng(7)
    s = st.extra["stress_deviator"]
    S = rng.normal(size=(3, 3)) * 1e4
    S = S + S.T
    S -= np.trace(S) / 3 * np.eye(3)
    if dim == 2:
        S[0, 2] = S[2, 0] = S[1, 2] = S[2, 1] = 0.0
    s[:] = S
    evaluate(sim, dt)
    W3 = np.zeros((3, 3))
    W3[:dim, :dim] = W
    Q = np.linalg.solve(np.eye(3) - 0.5 * dt * W3, np.eye(3) + 0.5 * dt * W3)
    expect = Q @ S @ Q.T
    assert np.abs(s - expect).max() < 1e-9 * np.abs(S).max()
    norms = np.sqrt((s ** 2).sum(axis=(1, 2)))
    assert np.abs(norms / np.sqrt((S ** 2).sum()) - 1).max() < 1e-12
    assert np.abs(st.extra["pressure"]).max() < 1e-9 * np.abs(S).max()


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("correct", [True, False])
def test_forces_sum_to_zero(dim, correct):
    """Random stresses, velocities and positions: the pair forces (stress, artificial stress,
    artificial viscosity) are equal and opposite, so sum m_i a_i = 0 to round-off."""
    sim = block(dim, jitter=0.3, kernelCorrection=correct, artificialViscosityAlpha=1.0,
                artificialViscosityBeta=1.0, artificialStress=0.3)
    st = sim.state
    rng = np.random.default_rng(8)
    st.v[:] = rng.normal(size=st.v.shape)
    s = rng.normal(size=(st.n, 3, 3)) * 1e5
    st.extra["stress_deviator"][:] = s + s.transpose(0, 2, 1)
    st.rho[:] *= 1.0 + 0.02 * rng.uniform(-1, 1, st.n)
    evaluate(sim, 1e-7)
    f = st.m[:, None] * st.a
    scale = np.abs(f).max()
    assert scale > 0
    assert np.abs(f.sum(axis=0)).max() < 1e-13 * scale * st.n
    assert np.abs(sim.solver.solid_model.R).max() > 0      # the artificial stress took part


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("correct", [True, False])
def test_forces_are_the_partner_of_the_stress_power(dim, correct):
    """The stress forces do exactly minus the stress power of the velocity gradient they go
    with: sum_i m_i v_i . a_i = -sum_i m_i / rho_i sigma_i : L_i (so kinetic + internal energy
    is conserved), with the corrected gradient (forces with sigma M^-1) and without."""
    sim = block(dim, jitter=0.3, seed=11, kernelCorrection=correct, artificialStress=0.0)
    st = sim.state
    rng = np.random.default_rng(12)
    st.v[:] = rng.normal(size=st.v.shape)
    s = rng.normal(size=(st.n, 3, 3)) * 1e5
    s = s + s.transpose(0, 2, 1)
    s -= np.einsum("ikk->i", s)[:, None, None] / 3 * np.eye(3)
    if dim == 2:
        s[:, 0, 2] = s[:, 2, 0] = s[:, 1, 2] = s[:, 2, 1] = 0.0
    st.extra["stress_deviator"][:] = s
    st.rho[:] *= 1.0 + 0.02 * rng.uniform(-1, 1, st.n)
    model = evaluate(sim)
    sig = st.extra["stress_deviator"][:, :dim, :dim] - st.extra["pressure"][:, None, None] \
        * np.eye(dim)
    power = np.einsum("i,iab,iab->", st.m / st.rho, sig, model.L)
    work = np.sum(st.m[:, None] * st.v * st.a)
    assert work == pytest.approx(-power, rel=1e-11)
    assert abs(power) > 0


def _gray_R(sig2, eps, rho):
    """Gray et al. (2001) eqs. 3.6-3.8 in the rotated frame, written out with the angle."""
    sxx, sxy, syy = sig2[0, 0], sig2[0, 1], sig2[1, 1]
    th = 0.5 * math.atan2(2 * sxy, sxx - syy)
    c, s = math.cos(th), math.sin(th)
    pxx = c * c * sxx + 2 * c * s * sxy + s * s * syy
    pyy = s * s * sxx - 2 * c * s * sxy + c * c * syy
    rxx = -eps * pxx / rho ** 2 if pxx > 0 else 0.0
    ryy = -eps * pyy / rho ** 2 if pyy > 0 else 0.0
    return np.array([c * c * rxx + s * s * ryy, c * s * (rxx - ryy), s * s * rxx + c * c * ryy])


def test_artificial_stress_against_hand_computation():
    """R of a particle (2D: Gray et al.'s rotated-frame formulas; 3D: numpy's eigh) and the
    acceleration of a two-particle system against the formula written out by hand."""
    rng = np.random.default_rng(9)
    eps, rho = 0.3, 1100.0
    for _ in range(20):
        sig = rng.normal(size=(2, 2)) * 1e5
        sig = sig + sig.T + rng.normal() * 1e5 * np.eye(2)
        got = UK._artificial_stress_2d.py_func(sig[0, 0], sig[0, 1], sig[1, 1], eps / rho ** 2)
        assert np.allclose(got, _gray_R(sig, eps, rho), rtol=1e-10, atol=1e-12 * np.abs(got).max())
    work = np.zeros((1, 2, 3, 3))
    R = np.zeros((1, 6))
    for _ in range(20):
        sig = rng.normal(size=(3, 3)) * 1e5
        sig = sig + sig.T
        p = rng.normal() * 1e5
        UK._artificial_stress_3d.py_func(0, sig[None] + p * np.eye(3), p, eps / rho ** 2, work, R,
                                         0)
        lam, V = np.linalg.eigh(sig)
        ref = V @ np.diag(np.where(lam > 0, -eps * lam / rho ** 2, 0.0)) @ V.T
        assert np.allclose(R[0], ref[np.triu_indices(3)], atol=1e-10 * np.abs(lam).max() / rho ** 2)

    # two particles along a skew line, both under uniaxial tension along it
    s = 1e-3
    sim = Simulation.from_dict(project(2, n=(2, 1), s=s, artificialStress=eps,
                                       kernelCorrection=False))
    st = sim.state
    assert st.n == 2
    e_ = np.array([math.cos(0.3), math.sin(0.3)])
    r = 0.8 * s
    st.x[0] = -0.5 * r * e_
    st.x[1] = 0.5 * r * e_
    sig = 2e5 * np.outer(e_, e_)
    dev = sig - np.trace(sig) / 3 * np.eye(2)           # s_zz = -tr/3, p = -tr/3
    for i in range(2):
        st.extra["stress_deviator"][i, :2, :2] = dev
        st.extra["stress_deviator"][i, 2, 2] = -np.trace(sig) / 3
        st.rho[i] = RHO * (1.0 - (np.trace(sig) / 3) / sim.solver.solid_model.mat[0, UK.M_K])
    evaluate(sim)
    H = sim.solver.H
    rho = st.rho[0]
    Rm = -eps * 2e5 / rho ** 2 * np.outer(e_, e_)
    f = (K.w_array("cubic", [r], H, 2)[0] / K.w_array("cubic", [s], H, 2)[0]) ** 4
    # r < H/3: the Thomas-Couchman gradient, dW/dr = -2 s_2 / H
    gradW = -2.0 * K.sigma(K.CUBIC, H, 2) / H * (st.x[0] - st.x[1]) / r
    expect = st.m[1] * (2 * sig / rho ** 2 + f * 2 * Rm) @ gradW
    assert np.allclose(st.a[0], expect, rtol=1e-9)
    assert np.allclose(st.a[1], -expect, rtol=1e-9)
    # the tension pulls the pair together; at 0.8 s the artificial stress takes away
    # eps f^4 = 70 % of the pull (closer, it turns into a repulsion)
    pull = (st.m[1] * 2 * sig / rho ** 2 @ gradW) @ e_
    assert 0.25 * pull < st.a[0] @ e_ < 0.35 * pull


def homogeneous_strain(sim, Lv, dt, steps):
    """Apply the constant velocity gradient ``Lv`` (positions held, v = Lv x_mid with the
    mid-step positions x_mid = x - dt/2 v) for ``steps`` evaluations; every particle sees
    exactly ``Lv`` (corrected gradient)."""
    st = sim.state
    d = st.dim
    st.v[:] = st.x @ np.linalg.solve(np.eye(d) + 0.5 * dt * Lv, Lv).T
    for _ in range(steps):
        evaluate(sim, dt)


def test_elastic_perfectly_plastic_pure_shear():
    """Pure shear D = diag(r, -r), W = 0, perfectly plastic (yield stress Y): s_xx = 2 G r t
    until sigma_eq = sqrt(3) s_xx (plane strain: s_zz = 0) reaches Y, then it stays at Y; the
    plastic strain grows at 2 r / sqrt(3), the temperature by chi Y d eps_p / (rho cp)."""
    Y, cp, chi = 3e4, 500.0, 0.9
    sim = block(2, n=(4, 4), plasticityTable=[{"material": "M", "model": "perfectly-plastic",
                                               "yieldStress": Y}],
                thermalTable=[{"material": "M", "specificHeat": cp, "taylorQuinney": chi,
                               "initialTemperature": 300.0}])
    st = sim.state
    G = lame(E, NU)[1]
    rate, dt = 10.0, 1e-6
    ex = st.extra
    t_yield = Y / (math.sqrt(3) * 2 * G * rate)
    n_el = int(t_yield / dt)
    homogeneous_strain(sim, np.diag([rate, -rate]), dt, n_el - 2)
    sxx = ex["stress_deviator"][:, 0, 0]
    assert np.allclose(sxx, 2 * G * rate * (n_el - 2) * dt, rtol=1e-9)
    assert np.all(ex["plastic_strain"] == 0.0)
    homogeneous_strain(sim, np.diag([rate, -rate]), dt, 400)
    t = (n_el + 398) * dt
    assert np.allclose(ex["von_mises"], Y, rtol=1e-12)
    assert np.allclose(ex["stress_deviator"][:, 2, 2], 0.0, atol=1e-9 * Y)
    eps_p = 2 * rate / math.sqrt(3) * (t - t_yield)
    assert np.allclose(ex["plastic_strain"], eps_p, rtol=0.01)
    assert np.allclose(ex["plastic_strain_rate"], 2 * rate / math.sqrt(3), rtol=1e-6)
    dT = chi * Y * ex["plastic_strain"] / (st.rho * cp)
    assert np.allclose(ex["temperature"] - 300.0, dT, rtol=1e-3)


def test_johnson_cook_damage_fails_the_particle():
    """D1 = eps_f constant: the particle fails when eps_p reaches it; then it carries no shear
    and no tension (s = 0, p >= 0)."""
    ef = 0.004
    sim = block(2, n=(4, 4), plasticityTable=[{"material": "M", "model": "perfectly-plastic",
                                               "yieldStress": 3e4}],
                johnsonCookDamageTable=[{"material": "M", "D1": ef, "D2": 0.0}])
    st = sim.state
    ex = st.extra
    rate, dt = 10.0, 1e-6
    # pure shear with a little volumetric tension
    Lv = np.diag([rate, -0.9 * rate])
    for _ in range(3000):
        homogeneous_strain(sim, Lv, dt, 1)
        if ex["failed"].any():
            break
    assert np.all(ex["failed"] == 1.0)
    assert np.all(ex["damage"] >= 1.0)
    assert ex["plastic_strain"][0] == pytest.approx(ef, rel=0.05)
    homogeneous_strain(sim, Lv, dt, 5)
    assert np.all(ex["stress_deviator"] == 0.0)
    assert np.all(ex["pressure"] >= 0.0)
    assert np.all(ex["von_mises"] == 0.0)


def hot_spot_plate(s, nx, k=50.0, cp=500.0):
    """A 2D plate of nx x nx particles at rest with heat conduction and a Gaussian hot spot
    (10 K, width 2 s) in the middle: ``(sim, |x|^2 per particle, kappa = k / (rho cp))``."""
    sim = block(2, n=(nx, nx), s=s, heatConduction=True,
                thermalTable=[{"material": "M", "specificHeat": cp, "conductivity": k,
                               "initialTemperature": 300.0}])
    st = sim.state
    r2 = (st.x ** 2).sum(axis=1)
    st.extra["temperature"][:] = 300.0 + 10.0 * np.exp(-r2 / (2 * (2 * s) ** 2))
    return sim, r2, k / (RHO * cp)


def test_heat_conduction_spreads_a_hot_spot():
    """A plate at rest with a Gaussian hot spot in the middle: with heat conduction the second
    moment of the excess temperature grows as d/dt <|x|^2> = 2 d kappa, kappa = k / (rho cp)
    (d = 2), within 3 %, and the pairwise exchange conserves the heat exactly."""
    s, nx = 1e-3, 24
    sim, r2, kappa = hot_spot_plate(s, nx)
    st = sim.state
    T = st.extra["temperature"]
    heat0 = (st.m * T).sum()
    dt = 0.05 * s * s / kappa
    moments = []
    for _ in range(100):
        evaluate(sim, dt)
        w = st.m * (T - 300.0)
        moments.append((w * r2).sum() / w.sum())
    t = dt * np.arange(1, 101)
    rate = np.polyfit(t, moments, 1)[0]
    assert rate == pytest.approx(4.0 * kappa, rel=0.03)
    assert (st.m * T).sum() == pytest.approx(heat0, rel=1e-12)
    # the spot stayed away from the edges (where the free surfaces would bias the moment)
    assert (T[r2 > (0.45 * nx * s) ** 2] - 300.0).max() < 0.05 * (T.max() - 300.0)


def test_conduction_interval_sums_to_the_elapsed_time():
    """The lumped conduction (``conduction_interval``): over steps of varying length the
    applied times add up to the elapsed time within one interval, only steps that cross a
    multiple of the interval conduct, and a step longer than the interval conducts over itself."""
    rng = np.random.default_rng(3)
    every, t, applied, steps_on = 1e-7, 0.0, 0.0, 0
    for dt in rng.uniform(0.5e-9, 1.5e-9, 20000):
        c = conduction_interval(t, dt, every)
        assert c in (0.0, every)
        applied += c
        steps_on += c > 0.0
        t += dt
    assert abs(applied - t) <= every
    assert steps_on == pytest.approx(t / every, abs=1)
    assert conduction_interval(0.3, 2e-7, every) == 2e-7
    assert conduction_interval(0.0, 0.0, every) == 0.0


def test_heat_conduction_in_short_steps_spreads_like_every_step():
    """The hot spot of the test above in steps 7 times shorter than the conduction interval
    (so conduction acts in lumps, every 7th step): the same second-moment rate 4 kappa within
    3 %, heat conserved."""
    sim, r2, kappa = hot_spot_plate(1e-3, 24)
    s = 1e-3
    st = sim.state
    model = sim.solver.solid_model
    T = st.extra["temperature"]
    heat0 = (st.m * T).sum()
    dt = model.conduction_every / 7.0
    times, moments = [], []
    st.time = 0.0
    while st.time < 5.0 * s * s / kappa:
        evaluate(sim, dt)
        st.time += dt
        w = st.m * (T - 300.0)
        times.append(st.time)
        moments.append((w * r2).sum() / w.sum())
    rate = np.polyfit(times, moments, 1)[0]
    assert rate == pytest.approx(4.0 * kappa, rel=0.03)
    assert (st.m * T).sum() == pytest.approx(heat0, rel=1e-12)


def test_first_evaluation_does_not_advance():
    """Simulation calls pre_step + step once at construction: that evaluation leaves density,
    stress and energy as they are (dt = 0)."""
    d = project(2, n=(6, 6))
    d["bodies"][0]["velocity"] = [0.0, 0.0]
    sim = Simulation.from_dict(d)
    st = sim.state
    assert np.all(st.extra["stress_deviator"] == 0.0)
    assert np.all(st.rho == RHO)
    assert np.all(st.extra["internal_energy"] == 0.0)
    assert sim.solver.solid_model._primed


def _continue_identical(sim, tmp_path, steps=60):
    sim.run(steps=steps)
    path = tmp_path / "ul.h5"
    sim.save(path)
    sim.run(steps=steps)
    other = Simulation.load(path)
    other.run(steps=steps)
    a, b = sim.state, other.state
    for name in ("x", "v", "a", "rho"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for name in a.extra:
        assert np.array_equal(a.extra[name], b.extra[name]), name
    assert a.time == b.time and a.dt == b.dt
    return a


def test_no_damage_below_the_triaxiality_cut_off():
    """Bao & Wierzbicki's cut-off: shear under growing pressure (eta = -p / sigma_eq far below
    -1/3) piles up plastic strain beyond D1 = eps_f but no damage with the default cut-off;
    with the cut-off moved out of the way (-1e9) the same history fails the particles, at the
    strain the constant eps_f gives."""
    ef = 0.004
    failed_at = {}
    for cutoff in (None, -1e9):
        dmg = {"material": "M", "D1": ef, "D2": 0.0}
        if cutoff is not None:
            dmg["cutoff"] = cutoff
        sim = block(2, n=(4, 4), plasticityTable=[{"material": "M",
                                                   "model": "perfectly-plastic",
                                                   "yieldStress": 3e4}],
                    johnsonCookDamageTable=[dmg])
        ex = sim.state.extra
        rate, dt = 10.0, 1e-6
        Lv = np.array([[-0.5 * rate, rate], [0.0, -0.5 * rate]])    # shear, compression
        for _ in range(3000):
            homogeneous_strain(sim, Lv, dt, 1)
            if ex["failed"].any():
                break
        assert np.all(-ex["pressure"] / ex["von_mises"] < -1.0 / 3.0) or ex["failed"].all()
        failed_at[cutoff] = (bool(ex["failed"].all()), float(ex["plastic_strain"][0]),
                             float(ex["damage"].max()))
    ok, eps, d = failed_at[None]
    assert not ok and d == 0.0 and eps > 1.5 * ef
    ok, eps, d = failed_at[-1e9]
    assert ok and d >= 1.0 and eps == pytest.approx(ef, rel=0.05)


def test_save_load_continue_is_bit_identical(tmp_path):
    """Two steel blocks (Johnson-Cook plasticity and damage, plastic heating, XSPH) colliding
    at 2 x 150 m/s (the solver's Verlet list, shared with the contact): plastic strain and
    temperature grow; 60 steps, save, 60 more, against a run loaded from the file."""
    s = 1e-3
    d = project(2, n=(6, 6), material="Steel", artificialViscosityAlpha=1.0,
                artificialViscosityBeta=1.0, xsphEpsilon=0.3)
    d["bodies"] = [
        {"name": "a", "material": "Steel", "velocity": [150.0, 0.0],
         "geometry": {"box": {"center": [-3.6 * s, 0.0], "size": [6 * s, 6 * s]}}},
        {"name": "b", "material": "Steel", "velocity": [-150.0, 0.0],
         "geometry": {"box": {"center": [3.6 * s, 0.0], "size": [6 * s, 6 * s]}}}]
    a = _continue_identical(Simulation.from_dict(d), tmp_path)
    assert a.extra["plastic_strain"].max() > 0.0
    assert a.extra["temperature"].max() > 293.15 + 1.0


def test_save_load_continue_is_bit_identical_3d(tmp_path):
    """One 3D steel block in shear flow with heat conduction (the model's own Verlet list,
    rebuilt at other times after the load: the sums see the same pairs in the same order)."""
    d = project(3, n=(5, 5, 5), material="Steel", artificialViscosityAlpha=1.0,
                heatConduction=True)
    from chipsim.generator.scenes import build_scene
    from chipsim.project import parse_project
    spec = parse_project(d)
    scene = build_scene(spec)
    st = scene.state
    st.v[:, 0] = 4e4 * st.x[:, 1]                       # shear rate 4e4 1/s
    sim = Simulation(spec, st, bodies=scene.bodies)
    a = _continue_identical(sim, tmp_path, steps=80)
    assert a.extra["plastic_strain"].max() > 0.0
    assert sim.solver.solid_model._own is not None


def test_clamps_thinner_than_the_kernel_support_are_warned_about():
    """A CUTTING workpiece whose fixed layers are thinner than H gets a warning naming the key
    (one row of 15 um under H = 45 um let the AISI 1045 clamp give way); the shipped case
    (three rows) gets none."""
    import json
    from pathlib import Path
    d = json.loads((Path(__file__).parents[2] / "projects" / "cutting" /
                    "aisi1045_oxley.json").read_text())
    d["workpieceDimensions"] = [0.4e-3, 0.3e-3, 0.1e-3]
    d["cuttingEdgeCenter"] = [0.04e-3, 0.15e-3, 0.0]
    d["uncutChipThickness"] = 0.1e-3
    sim = Simulation.from_dict(d)
    assert not [n for n in sim.notes if "thinner than the kernel support" in n]
    d["fixedLayerHeight"] = 1e-5
    notes = [n for n in Simulation.from_dict(d).notes if "thinner than the kernel support" in n]
    assert len(notes) == 1 and notes[0].startswith("warning: fixedLayerHeight 1e-05 m")
