"""Bonet-Lok kernel-gradient correction and the small linear algebra of corotated SPH:
linear fields reproduced exactly (also at surfaces and corners), equality with a brute-force
weighted least-squares fit, polar decomposition."""

import numpy as np
import pytest

from chipsim.neighbors import neighbor_lists
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.correction import corrected_gradients, field_gradient, plain_gradients
from chipsim.solvers.sph.linalg import polar_rotation


def block(dim, n=7, s=1e-3, jitter=0.1, seed=0):
    g = np.arange(n, dtype=float) * s
    x = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), -1).reshape(-1, dim)
    x += np.random.default_rng(seed).uniform(-jitter, jitter, x.shape) * s
    return x, np.full(x.shape[0], s ** dim)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel", ["cubic", "wendland", "spiky"])
def test_corrected_gradient_reproduces_linear_fields_exactly(dim, kernel):
    x, V = block(dim)
    H = 2.6e-3
    start, index = neighbor_lists(x, H)
    g, c, L, ok = corrected_gradients(x, V, start, index, kernel, H)
    assert ok.all()
    rng = np.random.default_rng(3)
    A = rng.normal(size=(dim, dim))
    b = rng.normal(size=dim)
    f = x @ A.T + b
    grad = field_gradient(f, V, start, index, g)
    np.testing.assert_allclose(grad, np.broadcast_to(A, grad.shape), rtol=0, atol=1e-11)
    # the plain gradient is far off at the surface (incomplete neighbourhoods)
    plain = field_gradient(f, V, start, index, plain_gradients(x, start, index, kernel, H))
    err = np.abs(plain - A).max(axis=(1, 2)) / np.abs(A).max()
    assert err.max() > 0.2


@pytest.mark.parametrize("dim", [2, 3])
def test_corrected_gradient_is_weighted_least_squares(dim):
    """Brute force: for each particle, numpy's least squares with weights V_j (-dW/dr / r)
    gives the same gradient of a nonlinear field as the corrected SPH gradient."""
    x, V = block(dim, n=5, jitter=0.2, seed=4)
    H = 2.2e-3
    start, index = neighbor_lists(x, H)
    g, c, L, ok = corrected_gradients(x, V, start, index, "wendland", H)
    f = np.sin(900 * x[:, 0]) * np.cos(700 * x[:, 1])
    grad = field_gradient(f, V, start, index, g)[:, 0, :]
    for i in range(x.shape[0]):
        js = index[start[i]:start[i + 1]]
        X = x[js] - x[i]
        r = np.linalg.norm(X, axis=1)
        wts = V[js] * -(K.dw_array("wendland", r, H, dim) / r)
        np.testing.assert_allclose(c[start[i]:start[i + 1]], wts / V[js], rtol=1e-12)
        sw = np.sqrt(wts)
        A, *_ = np.linalg.lstsq(X * sw[:, None], (f[js] - f[i]) * sw, rcond=None)
        np.testing.assert_allclose(grad[i], A, rtol=1e-9, atol=1e-9 * np.abs(A).max())


def test_moment_matrix_brute_force():
    x, V = block(2, n=4, jitter=0.2, seed=5)
    H = 2.5e-3
    start, index = neighbor_lists(x, H)
    g, c, L, ok = corrected_gradients(x, V, start, index, "cubic", H)
    for i in range(x.shape[0]):
        M = np.zeros((2, 2))
        for j in index[start[i]:start[i + 1]]:
            d = x[i] - x[j]
            r = np.linalg.norm(d)
            gradW = K.dw_array("cubic", [r], H, 2)[0] * d / r
            M += V[j] * np.outer(x[j] - x[i], gradW)
        np.testing.assert_allclose(L[i], np.linalg.inv(M).T, rtol=1e-10)


def test_singular_neighbourhood_is_flagged():
    x = np.array([[0.0, 0.0], [1e-3, 0.0], [2e-3, 0.0], [0.0, 5e-3]])   # a line and a loner
    V = np.full(4, 1e-6)
    start, index = neighbor_lists(x, 2.5e-3)
    g, c, L, ok = corrected_gradients(x, V, start, index, "cubic", 2.5e-3)
    assert not ok.any()
    np.testing.assert_array_equal(L, np.broadcast_to(np.eye(2), L.shape))


def _rotation3(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    a, b, c, d = q
    return np.array([[a*a+b*b-c*c-d*d, 2*(b*c-a*d), 2*(b*d+a*c)],
                     [2*(b*c+a*d), a*a-b*b+c*c-d*d, 2*(c*d-a*b)],
                     [2*(b*d-a*c), 2*(c*d+a*b), a*a-b*b-c*c+d*d]])


@pytest.mark.parametrize("strain", [1e-9, 1e-3, 0.3])
def test_polar_rotation_3d(strain):
    rng = np.random.default_rng(6)
    for _ in range(50):
        R = _rotation3(rng)
        B = rng.normal(size=(3, 3)) * strain
        S = np.eye(3) + 0.5 * (B + B.T)
        F = R @ S
        out = np.zeros((3, 3))
        its = polar_rotation(F, out, np.zeros((3, 3)))
        assert 0 < its < 40
        np.testing.assert_allclose(out, R, atol=1e-13)
        S2 = out.T @ F
        np.testing.assert_allclose(S2, S2.T, atol=1e-13)


def test_polar_rotation_3d_inverted_uses_svd():
    F = np.diag([1.0, 1.0, -0.5])
    R = np.zeros((3, 3))
    assert polar_rotation(F, R, np.zeros((3, 3))) == -1
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0)


def test_polar_rotation_2d():
    rng = np.random.default_rng(7)
    for _ in range(50):
        t = rng.uniform(-np.pi, np.pi)
        R = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
        B = rng.normal(size=(2, 2)) * 0.2
        F = R @ (np.eye(2) + 0.5 * (B + B.T))
        out = np.zeros((2, 2))
        polar_rotation(F, out, np.zeros((2, 2)))
        np.testing.assert_allclose(out, R, atol=1e-13)
    F = np.diag([1.0, -0.5])            # inverted: R^T F still symmetric
    out = np.zeros((2, 2))
    polar_rotation(F, out, np.zeros((2, 2)))
    S = out.T @ F
    assert abs(S[0, 1] - S[1, 0]) < 1e-15
