"""Boundary particles and their surface normals (seed section 4.2).

Vessels, floors and walls made of boundary particles are a single layer of lattice points
(``surface_particles``). Each boundary particle needs an outward unit normal, which the seed
estimates by principal component analysis of its neighbourhood: the scatter (covariance) matrix
of the neighbour positions is flat across the surface and thin along it, so its eigenvector of
the smallest eigenvalue is the normal (``estimate_normals``). This runs once at scene set-up,
so it uses the project's pair search and stacked ``numpy.linalg.eigh`` instead of a kernel.
"""

from __future__ import annotations

import numpy as np

from chipsim.generator.sampling import sample
from chipsim.geometry.shapes import Shape, Shell
from chipsim.neighbors import find_pairs

__all__ = ["estimate_normals", "surface_particles"]


def estimate_normals(x, radius: float, inside_hint=None) -> np.ndarray:
    """Unit surface normals ``(n, d)`` of particles ``x: (n, d) float64 [m]`` by neighbour PCA.

    For particle ``i`` with neighbours ``N_i = {j : |x_j - x_i| <= radius}`` (``i`` included)
    the scatter matrix is ``C_i = mean_j (x_j - c_i)(x_j - c_i)^T`` with ``c_i`` the
    neighbourhood centroid; the normal is the eigenvector of the smallest eigenvalue of ``C_i``
    (seed 4.2). ``radius [m]`` should reach 2-3 spacings so that a neighbourhood spans the surface.

    Orientation (the eigenvector's sign is arbitrary):

    - ``inside_hint`` a ``Shape``: the normal points to where the shape's sdf grows, i.e. out of
      the shape (tested at ``x +- radius/2 * n``). A ``Shell`` is replaced by the shape it was
      carved from (a shell's sdf does not grow outward from the middle of its layer), so the
      particles of a vessel wall get normals pointing out of the wall material, into the vessel
      on its inner face;
    - ``inside_hint`` a point ``(d,)``: the normal points away from it (``(x - point) . n >= 0``),
      right for star-shaped bodies such as a sphere about its centre;
    - ``None``: the normal points away from the neighbourhood centroid (``(x - c_i) . n >= 0``).
      On the surface of a filled body the centroid lies inside, so normals point out. On a
      single layer of particles (a shell, ``surface_particles``) the centroid lies in the layer
      and the sign is unreliable (about a third come out inward on a sampled sphere): pass a
      hint there.

    Rows of particles with fewer than ``d`` neighbours (no plane to fit) are zero.
    """
    x = np.ascontiguousarray(np.asarray(x, dtype=np.float64))
    if x.ndim != 2 or x.shape[1] not in (2, 3):
        raise ValueError(f"x must be an (n, 2) or (n, 3) array, got shape {x.shape}")
    radius = float(radius)
    if not np.isfinite(radius) or radius <= 0.0:
        raise ValueError(f"radius must be a finite number > 0 [m], got {radius!r}")
    n, d = x.shape
    if n == 0:
        return np.empty((0, d))

    a, b = find_pairs(x, radius)
    dx = x[b] - x[a]  # offsets relative to the particle: translation-exact sums
    count = 1.0 + np.bincount(a, minlength=n) + np.bincount(b, minlength=n)
    s1 = np.empty((n, d))
    s2 = np.empty((n, d, d))
    for k in range(d):
        s1[:, k] = np.bincount(a, dx[:, k], n) - np.bincount(b, dx[:, k], n)
        for m in range(k, d):
            w = dx[:, k] * dx[:, m]
            s2[:, k, m] = s2[:, m, k] = np.bincount(a, w, n) + np.bincount(b, w, n)
    mean = s1 / count[:, None]
    cov = s2 / count[:, None, None] - mean[:, :, None] * mean[:, None, :]
    _, vectors = np.linalg.eigh(cov)  # eigenvalues ascending
    normals = np.ascontiguousarray(vectors[:, :, 0])

    if inside_hint is None:
        out = -mean  # from the centroid to the particle
        flip = np.einsum("ij,ij->i", normals, out) < 0.0
    elif isinstance(inside_hint, Shape):
        while isinstance(inside_hint, Shell):
            inside_hint = inside_hint.shape
        step = 0.5 * radius * normals
        flip = inside_hint.sdf(x + step) < inside_hint.sdf(x - step)
    else:
        point = np.asarray(inside_hint, dtype=np.float64).reshape(-1)
        if point.size < d or not np.all(np.isfinite(point)):
            raise ValueError(f"inside_hint must be a Shape or a point with {d} components")
        flip = np.einsum("ij,ij->i", normals, x - point[:d]) < 0.0
    normals[flip] *= -1.0
    normals[count < d] = 0.0
    return normals


def surface_particles(
    shape: Shape,
    spacing: float,
    lattice: str = "cubic",
    dim: int = 3,
    origin=None,
    return_normals: bool = False,
):
    """One layer of lattice points on the inside of the shape's surface, for boundary particles.

    ``sample(Shell(shape, spacing), spacing, lattice, dim, origin)``: the lattice points within
    one spacing inside the surface; the same points as the outer layer of
    ``sample(shape, ...)``, since both are anchored on the same bounds. With
    ``return_normals=True`` returns ``(x, normals)``, the normals from ``estimate_normals`` with
    a radius of 2.5 spacings, oriented out of ``shape``.
    """
    x = sample(Shell(shape, spacing), spacing, lattice, dim, origin)
    if not return_normals:
        return x
    return x, estimate_normals(x, 2.5 * float(spacing), inside_hint=shape)
