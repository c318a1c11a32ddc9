"""Boundary particles for fluids (seed 4.2; Ihmsen, Akinci, Gissler & Teschner 2010, "Boundary
handling and adaptive time-stepping for PCISPH", VRIPHYS).

Two parts:

1. Pressure and density contributions of every non-fluid particle ``b`` near a fluid particle,
   weighted with the boundary volume (Akinci et al. 2012, eq. 4)

       V_b = 1 / sum_k W(x_b - x_k)       [m^d]   (k: the non-fluid particles near b, b included)

   so a single layer of boundary particles represents the wall and an unevenly sampled wall does
   not over-push (``fluid.py`` uses ``Psi_b = rho0 V_b``). Volumes are computed once at the start
   (walls and tools move rigidly) and saved with the state.

2. The collision response of seed eqs. 4.1-4.4, after the drift: a fluid particle ``i`` closer
   than ``r_c`` to boundary particles ``b`` (normals ``n_b`` turned towards ``i``) is moved out
   along the averaged normal and loses the part of its velocity that points into the wall:

       w_ib = (r_c - |x_ib|) / r_c,   n_i = sum_b w_ib n_b / |sum_b w_ib n_b|
       x_i += sum_b w_ib (r_c - |x_ib|) / sum_b w_ib  n_i
       v_i -= min(0, (v_i - v_b) . n_i) n_i

   (the seed's eq. 4.3 as printed lost the ``r_c -``; eq. 4.4 removed the normal velocity also
   when the particle moves away, which makes walls sticky). ``r_c`` is half the smoothing length
   (seed 4.2) but at most the mean sample distance of the two particles, so a fluid resting on
   the wall at one sample distance is not pushed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.fluid import FLUID
from chipsim.solvers.sph.parallel import twin


@njit(cache=True, parallel=True)
def boundary_volumes(x, role, start, index, kw, H, Vb):
    """``Vb[b] = 1 / sum_k W_bk`` over the non-fluid neighbours of every non-fluid particle."""
    n, d = x.shape
    for b in prange(n):
        if role[b] == FLUID:
            continue
        acc = K.w(kw, 0.0, H, d)
        for p in range(start[b], start[b + 1]):
            k = index[p]
            if role[k] == FLUID:
                continue
            r2 = 0.0
            for c in range(d):
                t = x[b, c] - x[k, c]
                r2 += t * t
            acc += K.w(kw, math.sqrt(r2), H, d)
        Vb[b] = 1.0 / acc


@twin
def collide(x, v, normal, radius, role, is_boundary, free, start, index, H, moved):
    """Seed 4.2 collision response for the free fluid particles (module docstring).

    ``moved[i]`` gets the distance particle ``i`` was moved [m] (0 if none)."""
    n, d = x.shape
    for i in prange(n):
        moved[i] = 0.0
        if role[i] != FLUID or not free[i]:
            continue
        wsum = 0.0
        dsum = 0.0
        nx0 = 0.0
        nx1 = 0.0
        nx2 = 0.0
        vb0 = 0.0
        vb1 = 0.0
        vb2 = 0.0
        for p in range(start[i], start[i + 1]):
            b = index[p]
            if not is_boundary[b]:
                continue
            rc = min(0.5 * H, radius[i] + radius[b])
            r2 = 0.0
            dn = 0.0
            for c in range(d):
                t = x[i, c] - x[b, c]
                r2 += t * t
                dn += t * normal[b, c]
            if r2 >= rc * rc:
                continue
            r = math.sqrt(r2)
            wib = (rc - r) / rc
            sgn = 1.0 if dn >= 0.0 else -1.0           # face-forward towards i
            wsum += wib
            dsum += wib * (rc - r)
            nx0 += wib * sgn * normal[b, 0]
            nx1 += wib * sgn * normal[b, 1]
            vb0 += wib * v[b, 0]
            vb1 += wib * v[b, 1]
            if d == 3:
                nx2 += wib * sgn * normal[b, 2]
                vb2 += wib * v[b, 2]
        if wsum <= 0.0:
            continue
        nn = math.sqrt(nx0 * nx0 + nx1 * nx1 + nx2 * nx2)
        if nn == 0.0:
            continue
        nx0 /= nn
        nx1 /= nn
        nx2 /= nn
        shift = dsum / wsum
        x[i, 0] += shift * nx0
        x[i, 1] += shift * nx1
        vn = (v[i, 0] - vb0 / wsum) * nx0 + (v[i, 1] - vb1 / wsum) * nx1
        if d == 3:
            x[i, 2] += shift * nx2
            vn += (v[i, 2] - vb2 / wsum) * nx2
        moved[i] = shift
        if vn < 0.0:
            v[i, 0] -= vn * nx0
            v[i, 1] -= vn * nx1
            if d == 3:
                v[i, 2] -= vn * nx2


def wall_calibration(kernel: str, H: float, s_fluid: float, s_wall: float, dim: int) -> float:
    """Factor ``gamma`` on the boundary volumes so that a fluid at rest on a flat wall made of one
    layer of boundary particles has its rest density in the first row.

    A synthetic flat wall: a cubic lattice of fluid (sample distance ``s_fluid``) filling
    ``y > 0`` and one layer of boundary particles (``s_wall``) at ``y = -s_wall / 2``, the first
    fluid row at ``y = s_fluid / 2``. With the Akinci volumes ``V_b`` of the layer, the first row
    has ``rho = rho_fluid + rho0 sum_b V_b W_ib`` against ``rho0`` deep in the fluid; ``gamma``
    makes the two equal: ``gamma = (rho_deep - rho_fluid) / (rho0 sum_b V_b W_ib)``. The single
    layer then stands in for the fluid missing beyond the wall, for densities (seed eq. 3.16) and
    for the mirrored pressure force. Returns 1 when the wall term vanishes.
    """
    from chipsim.solvers.sph.kernels import w_array
    reach = int(np.ceil(H / min(s_fluid, s_wall))) + 2
    # fluid lattice: rows y = s/2 + k s, columns x = i s (|i| <= reach); unit rest density
    i = np.arange(-reach, reach + 1)
    k = np.arange(0, 2 * reach + 2)
    grids = [i * s_fluid] * (dim - 1)
    lateral = np.stack(np.meshgrid(*grids, indexing="ij"), -1).reshape(-1, dim - 1)
    fluid = np.concatenate([np.column_stack([lateral[:, :1], np.full(len(lateral), y),
                                             lateral[:, 1:]])
                            for y in 0.5 * s_fluid + k * s_fluid])
    m = s_fluid ** dim                              # rho0 = 1
    iw = np.arange(-2 * reach, 2 * reach + 1)
    wgrids = [iw * s_wall] * (dim - 1)
    wl = np.stack(np.meshgrid(*wgrids, indexing="ij"), -1).reshape(-1, dim - 1)
    wall = np.column_stack([wl[:, :1], np.full(len(wl), -0.5 * s_wall), wl[:, 1:]])

    def density(p, pts, weight):
        r = np.linalg.norm(pts - p, axis=1)
        return weight * w_array(kernel, r, H, dim).sum()

    deep = np.zeros(dim)
    deep[1] = 0.5 * s_fluid + (reach + 1) * s_fluid
    first = np.zeros(dim)
    first[1] = 0.5 * s_fluid
    rho_deep = density(deep, fluid, m)
    rho_first = density(first, fluid, m)
    # Akinci volume of the central wall particle (its wall neighbours only)
    V_b = 1.0 / density(wall[len(wall) // 2], wall, 1.0)
    wall_term = V_b * w_array(kernel, np.linalg.norm(wall - first, axis=1), H, dim).sum()
    if wall_term <= 0.0:
        return 1.0
    return float((rho_deep - rho_first) / wall_term)
