"""SPH kernels: normalisation, compact support, derivatives against finite differences,
Laplacians, lattice sums (seed 3.9-3.14)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from chipsim.solvers.sph import kernels as K

NAMES = ["cubic", "wendland", "poly6", "spiky"]
H = 0.013


def _integral(name, dim):
    def f(r):
        wr = K.w_array(name, [r], H, dim)[0]
        return (2 * math.pi * r if dim == 2 else 4 * math.pi * r * r) * wr
    pts = [0.5 * H] if name == "cubic" else None
    val, _ = quad(f, 0.0, H, points=pts, epsabs=0, epsrel=1e-13, limit=200)
    return val


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_kernel_integrates_to_one(name, dim):
    assert _integral(name, dim) == pytest.approx(1.0, abs=1e-11)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_compact_support_and_positive(name, dim):
    r = np.linspace(0, 2 * H, 2001)
    wv = K.w_array(name, r, H, dim)
    inside = r < H
    assert np.all(wv[inside] > 0)
    assert np.all(wv[~inside] == 0)
    assert np.all(K.dw_array(name, r, H, dim)[~inside] == 0)
    assert np.all(K.dw_array(name, r[1:], H, dim)[inside[1:]] <= 0)   # monotone decreasing
    # continuous at the support radius and (cubic) at the spline joint
    w_edge, w0 = K.w_array(name, [H * (1 - 1e-6), 0.0], H, dim)
    assert 0 < w_edge < 1e-15 * w0
    if name == "cubic":
        a, b = K.w_array(name, [0.5 * H * (1 - 1e-12), 0.5 * H * (1 + 1e-12)], H, dim)
        assert a == pytest.approx(b, rel=1e-9)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_derivatives_against_finite_differences(name, dim):
    rng = np.random.default_rng(1)
    r = rng.uniform(0.02 * H, 0.98 * H, 200)
    r = r[np.abs(r - 0.5 * H) > 1e-4 * H]          # away from the cubic spline joint
    e = 1e-6 * H
    fd1 = (K.w_array(name, r + e, H, dim) - K.w_array(name, r - e, H, dim)) / (2 * e)
    d1 = K.dw_array(name, r, H, dim)
    scale1 = np.abs(K.dw_array(name, np.linspace(0.01, 0.99, 99) * H, H, dim)).max()
    np.testing.assert_allclose(d1, fd1, rtol=0, atol=1e-7 * scale1)
    fd2 = (K.dw_array(name, r + e, H, dim) - K.dw_array(name, r - e, H, dim)) / (2 * e)
    d2 = K.d2w_array(name, r, H, dim)
    scale2 = np.abs(d2).max()
    np.testing.assert_allclose(d2, fd2, rtol=0, atol=1e-6 * scale2)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_laplacian_against_cartesian_finite_differences(name, dim):
    """Laplacian of W(|x|) by a 2d+1 point stencil in Cartesian coordinates."""
    rng = np.random.default_rng(2)
    pts = rng.normal(size=(50, dim))
    pts *= (rng.uniform(0.1, 0.9, 50) * H / np.linalg.norm(pts, axis=1))[:, None]
    r = np.linalg.norm(pts, axis=1)
    keep = np.abs(r - 0.5 * H) > 0.01 * H
    pts, r = pts[keep], r[keep]
    e = 1e-4 * H
    lap = -2 * dim * K.w_array(name, r, H, dim)
    for k in range(dim):
        for sgn in (1, -1):
            q = pts.copy()
            q[:, k] += sgn * e
            lap += K.w_array(name, np.linalg.norm(q, axis=1), H, dim)
    lap /= e * e
    exact = K.laplacian_array(name, r, H, dim)
    np.testing.assert_allclose(exact, lap, rtol=2e-5, atol=1e-6 * np.abs(exact).max())


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", ["cubic", "wendland", "poly6"])
def test_laplacian_integrates_to_zero(name, dim):
    """Divergence theorem: the integral of the Laplacian over the support is the flux of
    grad W through r = H, which is 0 for kernels with dW/dr(H) = 0."""
    def f(r):
        return (2 * math.pi * r if dim == 2 else 4 * math.pi * r * r) * \
            K.laplacian_array(name, [r], H, dim)[0]
    val, _ = quad(f, 1e-12, H, points=[0.5 * H], epsrel=1e-12, limit=200)
    scale = abs(K.laplacian_array(name, [1e-9 * H], H, dim)[0]) * H ** dim
    assert abs(val) < 1e-9 * scale


def _lattice(dim, n):
    g = np.arange(-n, n + 1, dtype=float)
    return np.stack(np.meshgrid(*([g] * dim), indexing="ij"), -1).reshape(-1, dim)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", ["cubic", "wendland", "poly6"])
def test_lattice_sum_is_close_to_one(name, dim):
    """sum_j s^d W(x_j) over a cubic lattice: the SPH density of a uniform lattice. Close to one
    (not exactly: the lattice sum is a quadrature) for H >= 2.6 s."""
    s = H / 2.6
    x = _lattice(dim, 3) * s
    total = s ** dim * K.w_array(name, np.linalg.norm(x, axis=1), H, dim).sum()
    assert total == pytest.approx(1.0, abs=0.03)


def test_unknown_kernel_is_refused():
    with pytest.raises(ValueError, match="unknown SPH kernel 'cubik'"):
        K.w_array("cubik", [0.0], H, 2)
    with pytest.raises(ValueError, match="dim"):
        K.w_array("cubic", [0.0], H, 4)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_hot_loop_forms_equal_reference(name, dim):
    """w_sig, dw_sig, dwr_sig (normalisation precomputed) equal w, dw, dw/r."""
    from numba import njit

    @njit
    def evaluate(kind, r, H, dim, out):
        s = K.sigma(kind, H, dim)
        for i in range(r.shape[0]):
            out[i, 0] = K.w_sig(kind, r[i], H, s)
            out[i, 1] = K.dw_sig(kind, r[i], H, s)
            out[i, 2] = K.dwr_sig(kind, r[i], H, s)

    r = np.linspace(0.01, 1.2, 300) * H
    out = np.zeros((r.size, 3))
    evaluate(K.code(name), r, H, dim, out)
    np.testing.assert_allclose(out[:, 0], K.w_array(name, r, H, dim), rtol=1e-12, atol=0)
    d1 = K.dw_array(name, r, H, dim)
    np.testing.assert_allclose(out[:, 1], d1, rtol=1e-12, atol=1e-12 * np.abs(d1).max())
    np.testing.assert_allclose(out[:, 2], d1 / r, rtol=1e-12, atol=1e-12 * np.abs(d1 / r).max())
