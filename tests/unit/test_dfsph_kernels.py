"""DFSPH kernels (``chipsim.solvers.sph.dfsph``) against a brute-force computation on a small
random cloud: dense numpy matrices of the pressure acceleration and of the rate of density
change, built pair by pair without the neighbour lists.

- ``alpha_i`` is the exact diagonal of the pressure system: the change of ``Drho_i/Dt`` from a
  pressure at ``i`` alone is ``-dt p_i / (rho_i alpha_i)``;
- the pressure kick is ``-dt M p`` and the predicted density ``rho + dt D v``;
- the Jacobi iteration of the constant-density solver reaches its tolerance on a compressed
  cloud, and the pressure it leaves produces the velocities it predicted;
- serial and parallel versions give the same bits.
"""

import math

import numpy as np
import pytest

from chipsim.neighbors import neighbor_lists
from chipsim.solvers.sph import dfsph as DF
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.fluid import FLUID, WALL

RHO0 = 1000.0
S = 0.01                     # sample distance [m]
H = 2.6 * S                  # support radius [m]
KG = K.code("cubic")


def cloud(seed=3, nx=7, ny=6, jitter=0.15):
    """A jittered 2D lattice of fluid (nx x ny) on a wall row and a wall column (boundary
    volumes ``S^2``-ish, random), masses and densities near ``RHO0``, random velocities."""
    rng = np.random.default_rng(seed)
    fx, fy = np.meshgrid((np.arange(nx) + 0.5) * S, (np.arange(ny) + 0.5) * S, indexing="ij")
    xf = np.stack([fx.ravel(), fy.ravel()], 1) + rng.uniform(-jitter, jitter, (nx * ny, 2)) * S
    wb = np.stack([(np.arange(-1, nx + 1) + 0.5) * S, np.full(nx + 2, -0.5 * S)], 1)
    wl = np.stack([np.full(ny, -0.5 * S), (np.arange(ny) + 0.5) * S], 1)
    x = np.ascontiguousarray(np.vstack([xf, wb, wl]))
    n = len(x)
    nf = nx * ny
    role = np.full(n, WALL, np.int8)
    role[:nf] = FLUID
    m = np.where(role == FLUID, RHO0 * S * S * rng.uniform(0.95, 1.05, n), 0.0)
    rho = np.where(role == FLUID, RHO0 * rng.uniform(0.99, 1.03, n), 0.0)
    Vb = np.where(role == FLUID, 0.0, S * S * rng.uniform(0.4, 0.8, n))
    v = np.where((role == FLUID)[:, None], rng.normal(0.0, 0.05, (n, 2)), 0.0)
    material = np.zeros(n, np.int64)
    free = role == FLUID
    start, index = neighbor_lists(x, H)
    return dict(x=x, m=m, rho=rho, Vb=Vb, v=np.ascontiguousarray(v), role=role,
                material=material, free=free, start=start, index=index,
                rho0=np.array([RHO0]))


def grad_w(xi, xj):
    """grad_i W(x_i - x_j) [1/m^3], brute force (numpy, no neighbour lists)."""
    r = xi - xj
    rn = float(np.hypot(*r))
    if rn == 0.0 or rn >= H:
        return np.zeros(2)
    return K.dw_array("cubic", np.array([rn]), H, 2)[0] / rn * r


def dense_operators(c, wf=DF.WALL_FACTOR):
    """``M`` (nf, 2, nf): dv_i = -dt sum_k M[i, :, k] p_k; ``Dm`` (nf, nf, 2):
    Drho_i/Dt = sum_k Dm[i, k] . v_k (fluid velocities; walls at rest)."""
    x, m, rho, Vb, role = c["x"], c["m"], c["rho"], c["Vb"], c["role"]
    fl = np.where(role == FLUID)[0]
    nf = len(fl)
    M = np.zeros((nf, 2, nf))
    Dm = np.zeros((nf, nf, 2))
    for a, i in enumerate(fl):
        for j in range(len(x)):
            g = grad_w(x[i], x[j])
            if not g.any():
                continue
            if role[j] == FLUID:
                b = int(np.where(fl == j)[0][0])
                M[a, :, a] += m[j] * g / rho[i] ** 2
                M[a, :, b] += m[j] * g / rho[j] ** 2
                Dm[a, a] += m[j] * g
                Dm[a, b] -= m[j] * g
            else:
                psi = RHO0 * Vb[j]
                M[a, :, a] += wf * psi * g / rho[i] ** 2
                Dm[a, a] += psi * g
    return fl, M, Dm


def run_factors(c, fn=DF.factors):
    n = len(c["x"])
    alpha = np.zeros(n)
    nnb = np.zeros(n, np.int64)
    fn(c["x"], c["m"], c["Vb"], c["rho"], c["rho0"], c["material"], c["role"], c["start"],
       c["index"], KG, H, DF.WALL_FACTOR, alpha, nnb)
    return alpha, nnb


def test_alpha_is_the_exact_diagonal_of_the_pressure_system():
    c = cloud()
    fl, M, Dm = dense_operators(c)
    A = np.einsum("ikd,kdl->il", Dm, M)        # Drho/Dt changes by -dt A p
    alpha, nnb = run_factors(c)
    rho = c["rho"][fl]
    assert np.allclose(np.diag(A) * rho * alpha[fl], 1.0, rtol=1e-12, atol=0)
    # the neighbour count: fluid and wall particles within H, self excluded
    x = c["x"]
    d = np.hypot(*(x[fl][:, None] - x[None]).transpose(2, 0, 1))
    assert np.array_equal(nnb[fl], ((d > 0) & (d < H)).sum(1))
    assert np.all(alpha[c["role"] != FLUID] == 0.0)


def test_pressure_kick_and_predicted_density_match_brute_force():
    c = cloud(seed=5)
    fl, M, Dm = dense_operators(c)
    n = len(c["x"])
    rng = np.random.default_rng(1)
    dp = np.where(c["role"] == FLUID, rng.uniform(0.0, 500.0, n), 0.0)
    dt = 2e-3
    v = c["v"].copy()
    DF.pressure_kick(c["x"], c["m"], c["Vb"], c["rho"], c["rho0"], c["material"], c["role"],
                     c["free"], c["start"], c["index"], KG, H, DF.WALL_FACTOR, dp, dt, v)
    dv = -dt * np.einsum("idk,k->id", M, dp[fl])
    assert np.allclose(v[fl] - c["v"][fl], dv, rtol=1e-10, atol=1e-14)
    assert np.array_equal(v[c["role"] != FLUID], c["v"][c["role"] != FLUID])
    # rho* = rho + dt Drho/Dt(v) and the Jacobi increment of the constant-density solver
    alpha, _ = run_factors(c)
    P = np.where(c["role"] == FLUID, 300.0, 0.0)
    P_in = P.copy()
    inc, err, rs = np.zeros(n), np.zeros(n), np.zeros(n)
    DF.density_increment(c["x"], c["v"], c["m"], c["Vb"], c["rho"], c["rho0"], c["material"],
                         c["role"], c["free"], c["start"], c["index"], KG, H, alpha, dt, P,
                         inc, err, rs)
    rate = np.einsum("ikd,kd->i", Dm, c["v"][fl])
    rho_star = c["rho"][fl] + dt * rate
    assert np.allclose(rs[fl], rho_star, rtol=1e-13)
    want = np.maximum(0.0, P_in[fl] + DF.OMEGA * (rho_star - RHO0) * c["rho"][fl] * alpha[fl]
                      / dt ** 2)
    assert np.allclose(P[fl], want, rtol=1e-12, atol=1e-9)
    assert np.allclose(inc[fl], want - P_in[fl], rtol=1e-12, atol=1e-9)
    assert np.allclose(err[fl], np.maximum(rho_star - RHO0, 0.0) / RHO0, rtol=1e-12)


def test_constant_density_iteration_reaches_its_tolerance():
    """The Jacobi loop of ``DFSPH.advect`` on a compressed cloud (densities up to 3 % above
    rho0, particles moving): mean compression below 1e-4 and the largest below 1e-3 within the
    iteration limit, and the final velocities' brute-force predicted density agrees."""
    c = cloud(seed=7)
    fl, M, Dm = dense_operators(c)
    n = len(c["x"])
    alpha, _ = run_factors(c)
    dt = 2e-3
    P, dp, err, rs = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    v = c["v"].copy()
    args = (c["x"], v, c["m"], c["Vb"], c["rho"], c["rho0"], c["material"], c["role"],
            c["free"], c["start"], c["index"], KG, H)
    first = None
    for _k in range(500):
        DF.density_increment(*args, alpha, dt, P, dp, err, rs)
        mean, top = DF.mean_error(err, c["role"])
        first = mean if first is None else first
        if mean < 1e-4 and top < 1e-3:
            break
        DF.pressure_kick(c["x"], c["m"], c["Vb"], c["rho"], c["rho0"], c["material"],
                         c["role"], c["free"], c["start"], c["index"], KG, H, DF.WALL_FACTOR,
                         dp, dt, v)
    assert first > 1e-3 and mean < 1e-4 and top < 1e-3, (_k, first, mean, top)
    P -= dp
    rho_star = c["rho"][fl] + dt * np.einsum("ikd,kd->i", Dm, v[fl])
    assert np.maximum(rho_star - RHO0, 0.0).mean() / RHO0 < 1e-4
    # the velocities are the start's plus the kick of the accumulated pressure
    dv = -dt * np.einsum("idk,k->id", M, P[fl])
    assert np.allclose(v[fl], c["v"][fl] + dv, rtol=1e-9, atol=1e-12)
    assert np.all(P >= 0.0)


def test_divergence_increment_matches_brute_force():
    c = cloud(seed=11)
    fl, _, Dm = dense_operators(c)
    n = len(c["x"])
    alpha, nnb = run_factors(c)
    dt = 2e-3
    P0 = np.where(c["role"] == FLUID, 50.0, 0.0)
    Pv, dp, err = np.zeros(n), np.zeros(n), np.zeros(n)
    nmin = 9
    DF.divergence_increment(c["x"], c["v"], c["m"], c["Vb"], c["rho"], c["rho0"],
                            c["material"], c["role"], c["free"], c["start"], c["index"], KG, H,
                            alpha, nnb, nmin, dt, P0, Pv, dp, err)
    D = np.einsum("ikd,kd->i", Dm, c["v"][fl])
    q = DF.OMEGA * D * c["rho"][fl] * alpha[fl] / dt
    held = q < -P0[fl]
    want = np.where(held, -P0[fl], q)
    want[nnb[fl] < nmin] = 0.0
    assert np.allclose(Pv[fl], want, rtol=1e-12, atol=1e-9)
    e = np.where(held, np.maximum(D, 0.0), np.abs(D)) * dt / RHO0
    e[nnb[fl] < nmin] = 0.0
    assert np.allclose(err[fl], e, rtol=1e-12, atol=1e-18)
    assert held.any() and (~held).any()                # both branches exercised


@pytest.mark.parametrize("name", ["factors", "density_increment", "divergence_increment",
                                  "pressure_kick", "add_velocity"])
def test_serial_and_parallel_are_bit_identical(name):
    c = cloud(seed=13, nx=12, ny=10)
    n = len(c["x"])
    alpha, nnb = run_factors(c)
    tw = getattr(DF, name)
    dt = 1.5e-3

    def call(fn):
        v = c["v"].copy()
        out = [np.zeros(n) for _ in range(4)]
        P = np.where(c["role"] == FLUID, 200.0, 0.0)
        if name == "factors":
            al, nb = np.zeros(n), np.zeros(n, np.int64)
            fn(c["x"], c["m"], c["Vb"], c["rho"], c["rho0"], c["material"], c["role"],
               c["start"], c["index"], KG, H, DF.WALL_FACTOR, al, nb)
            return [al, nb]
        if name == "density_increment":
            fn(c["x"], v, c["m"], c["Vb"], c["rho"], c["rho0"], c["material"], c["role"],
               c["free"], c["start"], c["index"], KG, H, alpha, dt, P, out[0], out[1], out[2])
            return [P] + out[:3]
        if name == "divergence_increment":
            fn(c["x"], v, c["m"], c["Vb"], c["rho"], c["rho0"], c["material"], c["role"],
               c["free"], c["start"], c["index"], KG, H, alpha, nnb, 9, dt, P, out[0],
               out[1], out[2])
            return out[:3]
        if name == "pressure_kick":
            fn(c["x"], c["m"], c["Vb"], c["rho"], c["rho0"], c["material"], c["role"],
               c["free"], c["start"], c["index"], KG, H, DF.WALL_FACTOR, P, dt, v)
            return [v]
        a = np.ones_like(v)
        fn(v, a, c["role"], c["free"], dt)
        return [v]

    for s_, p_ in zip(call(tw.serial), call(tw.parallel)):
        assert np.array_equal(s_, p_)


def test_full_neighbourhood_count():
    assert DF.full_neighbourhood(2.6, 1.0, 2) == 20      # |(i, j)| < 2.6, (0, 0) excluded
    assert DF.full_neighbourhood(2.0, 1.0, 2) == 8
    assert DF.full_neighbourhood(1.5, 1.0, 3) == 18
    assert math.isclose(DF.OMEGA, 0.5)
