"""Penalty contact between solid particles that are not bonded to each other.

Bonded particles interact through the solid model; particles of different contact groups (a
group is a body together with the clamps bonded to it) and solid particles near fixed or
boundary particles of other materials touch through a linear spring-dashpot along the line of
centres when closer than the sum of their radii ``d0 = r_i + r_j`` (the sample distances'
mean):

    f_i = [k (d0 - r) - c (v_ij . n)] n,   n = (x_i - x_j) / r,   r < d0            [N]
    k = contactStiffness * min(E_i, E_j) * d0^(d - 2)                              [N/m]
    c = 2 zeta sqrt(k m_ij),  m_ij = m_i m_j / (m_i + m_j)  (m_i for a fixed partner)

``k`` makes a lattice of contacts compressed by ``delta`` carry the stress ``E delta / d0``: the
contact is about as stiff as the material over one particle spacing, so the acoustic time step
also resolves it. Forces are central, so linear and angular momentum are conserved; with
``zeta = 0`` the contact stores the energy ``k (d0 - r)^2 / 2``.

Reaction on fixed bodies: the contact pass also sums, per free particle ``i`` and per tracked
fixed body ``s`` (``slot[j] = s`` for the particles ``j`` of that body, -1 otherwise), the force
the body's particles put on ``i``: ``react[i, s] = sum_j f_ij`` [N]. The force on the body is
``-sum_i react[i, s]`` (Newton's third law: the same ``f_ij`` goes into ``a_i``), the force on
a particle tool or floor that the solver's ``body_forces`` reports.
"""

from __future__ import annotations

import math

from numba import prange

from chipsim.solvers.sph.parallel import twin


@twin
def contact_forces(x, v, m, radius, group, can_touch, free, E, material, start, index,
                   kfac, zeta, slot, react, a):
    """Add the contact accelerations of the free particles with ``can_touch`` to ``a``.

    ``can_touch: (n,) int8``: 1 solid, 2 wall (fixed rigid or boundary), 0 never touches (fluid);
    a pair touches when one side is solid and the groups differ. ``E`` by material [Pa].
    ``slot: (n,) int64`` tracked fixed body of a particle or -1; ``react: (n, nslot, d)``
    [N] is overwritten with the force of each tracked body on each particle (module
    docstring; ``nslot`` may be 0). Returns nothing; each thread writes only its own rows of
    ``a`` and ``react``.
    """
    n, d = x.shape
    nslot = react.shape[1]
    for i in prange(n):
        for s in range(nslot):
            for k in range(d):
                react[i, s, k] = 0.0
        if not free[i] or can_touch[i] == 0:
            continue
        gi = group[i]
        Ei = E[material[i]]
        for p in range(start[i], start[i + 1]):
            j = index[p]
            if can_touch[j] == 0 or group[j] == gi:
                continue
            if can_touch[i] == 2 and can_touch[j] == 2:
                continue
            d0 = radius[i] + radius[j]
            r2 = 0.0
            for k in range(d):
                t = x[i, k] - x[j, k]
                r2 += t * t
            if r2 >= d0 * d0 or r2 == 0.0:
                continue
            r = math.sqrt(r2)
            Ej = E[material[j]]
            Ec = min(Ei, Ej) if Ej > 0.0 else Ei
            if Ec <= 0.0:
                continue
            kc = kfac * Ec * d0 ** (d - 2)
            f = kc * (d0 - r)
            if zeta > 0.0:
                meff = m[i] if not free[j] else m[i] * m[j] / (m[i] + m[j])
                vn = 0.0
                for k in range(d):
                    vn += (v[i, k] - v[j, k]) * (x[i, k] - x[j, k])
                f -= 2.0 * zeta * math.sqrt(kc * meff) * vn / r
            sj = slot[j]
            if sj >= 0:
                for k in range(d):
                    react[i, sj, k] += f / r * (x[i, k] - x[j, k])
            f /= r * m[i]
            for k in range(d):
                a[i, k] += f * (x[i, k] - x[j, k])


@twin
def contact_energy(x, radius, group, can_touch, free, E, material, start, index, kfac, out):
    """Stored contact energy per particle [J], each pair counted half at each side."""
    n, d = x.shape
    for i in prange(n):
        out[i] = 0.0
        if can_touch[i] == 0:
            continue
        gi = group[i]
        Ei = E[material[i]]
        for p in range(start[i], start[i + 1]):
            j = index[p]
            if can_touch[j] == 0 or group[j] == gi:
                continue
            if can_touch[i] == 2 and can_touch[j] == 2:
                continue
            if not free[i] and not free[j]:
                continue
            d0 = radius[i] + radius[j]
            r2 = 0.0
            for k in range(d):
                t = x[i, k] - x[j, k]
                r2 += t * t
            if r2 >= d0 * d0:
                continue
            Ej = E[material[j]]
            Ec = min(Ei, Ej) if Ej > 0.0 else Ei
            if Ec <= 0.0:
                Ec = Ej
            if Ec <= 0.0:
                continue
            kc = kfac * Ec * d0 ** (d - 2)
            o = d0 - math.sqrt(r2)
            out[i] += 0.25 * kc * o * o
