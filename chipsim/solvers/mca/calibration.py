"""Calibrated MCA pair stiffness: normal and shear spring constants from E, nu and the lattice.

The seed's pair laws (LJ alpha, shear modulus times a guessed contact area) have no link to the
elastic constants of the material they stand for, so its bar never bent like a beam (seed 7.3).
The ``"calibrated"`` pair model replaces them, for linked pairs, by linear springs

    F_n = -k_n (r - r0) n                     (normal, along the line of centres)
    F_t = -k_s |r_ij| gamma_ij                (tangential, gamma_ij the accumulated deformation
                                               angle of seed eq. 3.61, so |r| gamma = the
                                               tangential displacement at the contact)

acting at the contact point, and derives ``k_n``, ``k_s`` [N/m in 3D, N/m per metre depth in 2D]
from the material's Young's modulus E and shear modulus G (shearModulusTable, by default
E / (2 (1 + nu))).

Derivation (homogeneous deformation of the infinite lattice, particle rotations free)
-------------------------------------------------------------------------------------
Give every particle of the periodic cell the displacement ``u = eps X + u_b`` (``eps`` the
symmetric strain, ``u_b`` a shift of basis particle ``b``) and a rotation ``theta_b``. A bond from
``a`` to ``b`` with unit vector ``n`` (length s, contact points ``q = s/2`` from each centre)
deforms at its contact by

    delta = eps (s n) + u_b - u_a - (s/2) (theta_a + theta_b) x n,

and stores ``1/2 k_n (n . delta)^2 + 1/2 k_s |delta - (n . delta) n|^2``. Summing over the bonds of
the cell (each once) and dividing by the cell volume gives the strain energy density
``W = 1/2 z^T H z`` with ``z = (eps, u_b, theta_b)``. Minimising over the internal unknowns
(``u_b, theta_b``: they relax, static condensation) leaves the elasticity tensor

    C = H_ee - H_ei H_ii^+ H_ie           (Voigt notation, engineering shear strains).

``C`` is linear in ``(k_n, k_s)`` and homogeneous, so the ratio ``rho = k_s / k_n`` fixes the
shape of the tensor and ``k_n`` its scale. The model is calibrated for a bar along x bending in
the x-y plane (the seed's beam, 7.3): ``rho`` is chosen so that the lattice's uniaxial-stress
modulus along x, ``E_x = 1 / S_11`` (``S = C^-1``), and its x-y shear modulus ``G_xy = C_66``
have the ratio ``E / G`` of the material, then ``k_n`` scales ``E_x`` to ``E``. In 2D (plane
strain) the in-plane uniaxial modulus of a plane-strain body is ``E / (1 - nu^2)``, which is the
target there. Closed forms:

* cubic, 3D (6 neighbours; one bond per face of the cell ``s^3``): ``C_11 = k_n / s``,
  ``C_12 = 0``, ``C_44 = k_s / (2 s)``, so ``k_n = E s`` and ``k_s = 2 G s``. The lattice has
  ``nu = 0`` (no lateral contraction: nearest-neighbour pair springs cannot couple the axes) and is
  isotropic only for ``G = E / 2``; along its axes E and G are exact.
* square, 2D: ``C_11 = k_n``, ``C_12 = 0``, ``C_66 = k_s / 2`` (per metre depth):
  ``k_n = E / (1 - nu^2)``, ``k_s = 2 G``; ``nu = 0`` in the plane.
* triangular, 2D (hcp in 2D, 6 neighbours, isotropic): ``lambda = sqrt(3)/4 (k_n - k_s)``,
  ``mu = sqrt(3)/4 (k_n + k_s)``, i.e. ``k_s = (1 - 4 nu) k_n`` and
  ``k_n = 2 mu / (sqrt(3) (1 - 2 nu))``: exact for ``0 <= nu <= 1/4``.
* hcp, 3D (12 neighbours, two particles per cell, hexagonal symmetry): numerical, with the
  internal relaxation of the second sublattice and of the rotations; with ``k_s = 0`` it is a
  central-force (Cauchy) solid with ``nu`` near 1/4, so ``E / G`` down to about 2.5 is reachable.

Poisson ratios above what a lattice can represent (cubic: 0; triangular and hcp: about 1/4) cannot
be reached by pair springs; where ``E / G`` is out of reach ``k_s = 0`` and E is matched, and
:func:`calibrate` says so in its ``note``. Between materials the pair is two springs in series,
half a spacing each: ``k_ab = 2 k_a k_b / (k_a + k_b)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = ["Calibration", "calibrate", "lattice_moduli", "elasticity_tensor", "series"]

_SQRT3 = math.sqrt(3.0)


def _cell(lattice: str, dim: int):
    """Unit cell for spacing 1: ``(basis (nb, d), lattice vectors (d, d) rows, volume)``."""
    if lattice == "cubic":
        return np.zeros((1, dim)), np.eye(dim), 1.0
    if lattice != "hcp":
        raise ValueError(f"unknown lattice {lattice!r}")
    if dim == 2:
        vecs = np.array([[1.0, 0.0], [0.5, _SQRT3 / 2.0]])
        return np.zeros((1, 2)), vecs, _SQRT3 / 2.0
    c = math.sqrt(2.0 / 3.0)           # layer spacing; B layers shifted by (1/2, sqrt(3)/6)
    vecs = np.array([[1.0, 0.0, 0.0], [0.5, _SQRT3 / 2.0, 0.0], [0.0, 0.0, 2.0 * c]])
    basis = np.array([[0.0, 0.0, 0.0], [0.5, _SQRT3 / 6.0, c]])
    return basis, vecs, abs(np.linalg.det(vecs))


def _bonds(lattice: str, dim: int):
    """Nearest-neighbour bonds of the unit cell: list of ``(a, b, n)`` with ``|n| = 1``."""
    basis, vecs, _ = _cell(lattice, dim)
    rng = range(-2, 3)
    shifts = np.array(np.meshgrid(*[rng] * dim, indexing="ij")).reshape(dim, -1).T @ vecs
    out = []
    for a, pa in enumerate(basis):
        for b, pb in enumerate(basis):
            for sh in shifts:
                v = pb + sh - pa
                r = float(np.linalg.norm(v))
                if abs(r - 1.0) < 1e-9:
                    out.append((a, b, v / r))
    return out


def _voigt(dim: int):
    """Index pairs of the Voigt strain components and the engineering-shear factors."""
    if dim == 3:
        comps = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    else:
        comps = [(0, 0), (1, 1), (0, 1)]
    return comps


@lru_cache(maxsize=None)
def _stiffness_parts(lattice: str, dim: int):
    """Condensation inputs ``(H_n, H_s)`` for unit k_n and unit k_s (spacing 1): energy density
    Hessians over ``z = (eps_voigt, u_b (b >= 1), theta_b)``; and the number of strain DOFs."""
    basis, _, vol = _cell(lattice, dim)
    nb = basis.shape[0]
    comps = _voigt(dim)
    ne = len(comps)
    nrot = 3 if dim == 3 else 1
    nz = ne + dim * (nb - 1) + nrot * nb
    hn = np.zeros((nz, nz))
    hs = np.zeros((nz, nz))
    for a, b, n in _bonds(lattice, dim):
        A = np.zeros((dim, nz))
        # eps * (s n) with s = 1; engineering shear: eps_ij = eps_ji = gamma_ij / 2
        for c, (i, j) in enumerate(comps):
            if i == j:
                A[i, c] += n[i]
            else:
                A[i, c] += 0.5 * n[j]
                A[j, c] += 0.5 * n[i]
        # basis shifts (particle 0 is the reference)
        for p, sign in ((b, 1.0), (a, -1.0)):
            if p > 0:
                base = ne + dim * (p - 1)
                for k in range(dim):
                    A[k, base + k] += sign
        # -(1/2) (theta_a + theta_b) x n
        for p in (a, b):
            base = ne + dim * (nb - 1) + nrot * p
            if dim == 3:
                # (theta x n)_k = eps_klm theta_l n_m
                cross = np.array([[0.0, n[2], -n[1]], [-n[2], 0.0, n[0]], [n[1], -n[0], 0.0]])
                A[:, base:base + 3] += -0.5 * cross
            else:
                # theta e_z x n = theta (-n_y, n_x)
                A[0, base] += -0.5 * (-n[1])
                A[1, base] += -0.5 * n[0]
        nn = np.outer(n, n)
        # each bond appears from both ends: half the energy each
        hn += 0.5 * A.T @ nn @ A / vol
        hs += 0.5 * A.T @ (np.eye(dim) - nn) @ A / vol
    return hn, hs, ne


def elasticity_tensor(lattice: str, dim: int, kn: float, ks: float, spacing: float = 1.0,
                      relaxed: bool = True):
    """Elasticity tensor ``C`` (Voigt, engineering shear) of the lattice with pair springs
    ``kn``, ``ks`` [N/m; per metre depth in 2D] at nearest-neighbour distance ``spacing`` [m]:
    ``(6, 6)`` in 3D, ``(3, 3)`` in 2D (plane strain), [Pa]. ``relaxed=False``: the affine
    (Voigt) tensor, every particle following the strain and not rotating."""
    hn, hs, ne = _stiffness_parts(lattice, dim)
    h = kn * hn + ks * hs
    hee, hei, hii = h[:ne, :ne], h[:ne, ne:], h[ne:, ne:]
    c = hee - hei @ np.linalg.pinv(hii, rcond=1e-12) @ hei.T if relaxed else hee.copy()
    return c / spacing ** (dim - 2)


def lattice_moduli(lattice: str, dim: int, kn: float, ks: float, spacing: float = 1.0) -> dict:
    """``E_x`` (uniaxial stress along x; plane strain in 2D), ``G_xy``, ``nu_xy`` and, in 3D,
    ``nu_xz`` of the lattice [Pa, -]."""
    c = elasticity_tensor(lattice, dim, kn, ks, spacing)
    s = np.linalg.pinv(c)
    shear = 5 if dim == 3 else 2
    out = {"E_x": 1.0 / s[0, 0] if s[0, 0] > 0 else 0.0, "G_xy": float(c[shear, shear]),
           "nu_xy": float(-s[0, 1] / s[0, 0]) if s[0, 0] > 0 else 0.0}
    if dim == 3:
        out["nu_xz"] = float(-s[0, 2] / s[0, 0]) if s[0, 0] > 0 else 0.0
    return out


@dataclass(frozen=True)
class Calibration:
    """Pair springs of one material: ``kn``, ``ks`` [N/m (3D) or N/m per metre depth (2D)],
    the moduli the lattice then has (``E_x``, ``G_xy``, ``nu_xy``) and a ``note`` when the
    material's E / G could not be represented."""

    kn: float
    ks: float
    E_x: float
    G_xy: float
    nu_xy: float
    note: str = ""


def _ratio(lattice, dim, rho):
    m = lattice_moduli(lattice, dim, 1.0, rho)
    return m["E_x"] / m["G_xy"] if m["G_xy"] > 0 else math.inf


def calibrate(E: float, G: float, nu: float, lattice: str, dim: int, spacing: float) -> Calibration:
    """``k_n``, ``k_s`` for a material of Young's modulus ``E`` [Pa], shear modulus ``G`` [Pa] and
    Poisson ratio ``nu`` sampled on ``lattice`` at ``spacing`` [m] (see the module docstring).

    Target: ``E_x = E`` (3D) or ``E / (1 - nu^2)`` (2D plane strain) and ``G_xy = G``.
    """
    if E <= 0.0:
        return Calibration(0.0, 0.0, 0.0, 0.0, 0.0, "E = 0: no elastic springs")
    e_target = E if dim == 3 else E / (1.0 - nu * nu)
    target = e_target / G if G > 0 else math.inf
    note = ""
    if _ratio(lattice, dim, 0.0) <= target:
        rho = 0.0                                     # no shear springs reach E / G
        if math.isfinite(target) and _ratio(lattice, dim, 0.0) < target * (1.0 - 1e-9):
            note = (f"the {lattice} lattice cannot represent E/G = {target:.4g} (nu = {nu:g}); "
                    f"k_s = 0 and E is matched, G_xy is too large")
    else:
        lo, hi = 0.0, 1.0
        while _ratio(lattice, dim, hi) > target:
            hi *= 2.0
            if hi > 1e9:
                break
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if _ratio(lattice, dim, mid) > target:
                lo = mid
            else:
                hi = mid
        rho = 0.5 * (lo + hi)
    unit = lattice_moduli(lattice, dim, 1.0, rho, spacing)
    kn = e_target / unit["E_x"]
    got = lattice_moduli(lattice, dim, kn, rho * kn, spacing)
    return Calibration(kn, rho * kn, got["E_x"], got["G_xy"], got["nu_xy"], note)


def series(ka: float, kb: float) -> float:
    """Two half-springs in series: ``2 ka kb / (ka + kb)`` (0 when either is 0)."""
    return 0.0 if ka <= 0.0 or kb <= 0.0 else 2.0 * ka * kb / (ka + kb)
