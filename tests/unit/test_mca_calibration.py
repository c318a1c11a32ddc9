"""Calibrated MCA pair stiffness (chipsim.solvers.mca.calibration): closed forms, the unit cell
against a brute-force bond sum over a lattice from the generator, and the calibration targets."""

import math

import numpy as np
import pytest

from chipsim.generator.geometry import Box
from chipsim.generator.sampling import lattice_volume, sample
from chipsim.solvers.mca import calibration as C

SQ3 = math.sqrt(3.0)


def test_cubic_closed_forms():
    # 3D: C11 = kn / s, C12 = 0, C44 = ks / (2 s)
    kn, ks, s = 7.0, 3.0, 2e-3
    c = C.elasticity_tensor("cubic", 3, kn, ks, s)
    expect = np.zeros((6, 6))
    expect[:3, :3] = np.eye(3) * kn / s
    expect[3:, 3:] = np.eye(3) * ks / (2 * s)
    np.testing.assert_allclose(c, expect, atol=1e-9 * kn / s)
    # 2D (per metre depth): C11 = kn, C66 = ks / 2
    c2 = C.elasticity_tensor("cubic", 2, kn, ks, s)
    np.testing.assert_allclose(c2, np.diag([kn, kn, ks / 2]), atol=1e-9 * kn)


def test_triangular_lattice_is_isotropic_with_closed_form_lame_constants():
    kn, ks = 5.0, 2.0
    c = C.elasticity_tensor("hcp", 2, kn, ks)
    lam = SQ3 / 4 * (kn - ks)
    mu = SQ3 / 4 * (kn + ks)
    np.testing.assert_allclose(c, [[lam + 2 * mu, lam, 0], [lam, lam + 2 * mu, 0], [0, 0, mu]],
                               atol=1e-12)


def test_relaxation_only_lowers_the_energy():
    for lattice, d in (("cubic", 3), ("hcp", 3), ("hcp", 2)):
        relaxed = C.elasticity_tensor(lattice, d, 1.0, 0.4)
        affine = C.elasticity_tensor(lattice, d, 1.0, 0.4, relaxed=False)
        assert np.all(np.linalg.eigvalsh(affine - relaxed) >= -1e-12)


@pytest.mark.parametrize("lattice, d", [("hcp", 3), ("cubic", 3), ("hcp", 2)])
def test_unit_cell_matches_bond_sum_over_sampled_lattice(lattice, d):
    """Affine energy density of a homogeneous strain: the unit cell against every
    nearest-neighbour bond of an interior particle of a lattice the generator samples (each
    particle's bonds count half), with central springs."""
    s = 1e-3
    x = sample(Box(center=[0.0] * d, size=[12e-3] * d), s, lattice=lattice, dim=d)
    centre = np.argsort(np.linalg.norm(x, axis=1))[:2]     # two interior particles (hcp: A and B)
    rng = np.random.default_rng(2)
    eps = rng.normal(0, 1e-3, (d, d))
    eps = 0.5 * (eps + eps.T)
    energy = 0.0
    for i in centre:
        b = x - x[i]
        r = np.linalg.norm(b, axis=1)
        nb = b[(r > 0.5 * s) & (r < 1.05 * s)]
        expected = 2 * d if lattice == "cubic" else (12 if d == 3 else 6)
        assert nb.shape[0] == expected
        stretch = np.einsum("bi,ij,bj->b", nb, eps, nb) / s          # n . eps . n s
        energy += 0.5 * 0.5 * np.sum(stretch ** 2)                    # k_n = 1, half per end
    energy_density = energy / len(centre) / lattice_volume(s, lattice, d)
    c = C.elasticity_tensor(lattice, d, 1.0, 0.0, spacing=s, relaxed=False)
    comps = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)] if d == 3 else [(0, 0), (1, 1), (0, 1)]
    ev = np.array([eps[i, j] * (1 if i == j else 2) for i, j in comps])
    assert 0.5 * ev @ c @ ev == pytest.approx(energy_density, rel=1e-9)


@pytest.mark.parametrize("lattice, d, nu", [("cubic", 3, 0.3), ("cubic", 2, 0.49),
                                             ("hcp", 3, 0.2), ("hcp", 2, 0.2), ("cubic", 3, 0.0)])
def test_calibration_hits_young_and_shear_modulus(lattice, d, nu):
    E = 3.05e6
    G = E / (2 * (1 + nu))
    s = 5e-4
    cal = C.calibrate(E, G, nu, lattice, d, s)
    target = E if d == 3 else E / (1 - nu * nu)
    assert cal.note == ""
    assert cal.E_x == pytest.approx(target, rel=1e-9)
    assert cal.G_xy == pytest.approx(G, rel=1e-6)
    m = C.lattice_moduli(lattice, d, cal.kn, cal.ks, s)
    assert m["E_x"] == pytest.approx(target, rel=1e-9)


def test_cubic_calibration_closed_form():
    E, G, s = 2e8, 7e7, 1e-3
    cal = C.calibrate(E, G, 0.3, "cubic", 3, s)
    assert cal.kn == pytest.approx(E * s, rel=1e-12)
    assert cal.ks == pytest.approx(2 * G * s, rel=1e-6)
    assert cal.nu_xy == pytest.approx(0.0, abs=1e-12)       # the cubic lattice has nu = 0


def test_triangular_calibration_closed_form_and_poisson_ratio():
    E, nu = 1e6, 0.2
    G = E / (2 * (1 + nu))
    cal = C.calibrate(E, G, nu, "hcp", 2, 1e-3)
    assert cal.ks == pytest.approx((1 - 4 * nu) * cal.kn, rel=1e-6)
    assert cal.kn == pytest.approx(2 * G / (SQ3 * (1 - 2 * nu)), rel=1e-6)
    # in-plane Poisson ratio of a plane-strain body: nu / (1 - nu)
    assert cal.nu_xy == pytest.approx(nu / (1 - nu), rel=1e-6)


def test_unreachable_poisson_ratio_is_reported():
    E, nu = 3.05e6, 0.49              # rubber: E / G = 2.98 is beyond the triangular lattice
    cal = C.calibrate(E, E / (2 * (1 + nu)), nu, "hcp", 2, 1e-3)
    assert cal.ks == 0.0 and "cannot represent" in cal.note
    assert cal.E_x == pytest.approx(E / (1 - nu * nu), rel=1e-9)


def test_series_springs():
    assert C.series(2.0, 2.0) == 2.0
    assert C.series(1.0, 3.0) == pytest.approx(1.5)
    assert C.series(0.0, 3.0) == 0.0
