"""Elastic-collision velocity correction of the seed's MCA (seed 3.4.3, eqs. 3.68-3.70; 6.6).

For every pair closer than its contacted radius ``r0`` whose automata approach each other, the
velocity components along the line of centres ``d = x_i - x_j`` are replaced by those after an
elastic collision of the two masses:

    v_o,i  = (v_i . d) d / r^2                                             (eq. 3.69)
    v_oc,i = ((m_i - m_j) v_o,i + 2 m_j v_o,j) / (m_i + m_j)               (eq. 3.70)
    v_i   += v_oc,i - v_o,i                                                (eq. 3.68)

and the same for j. A fixed partner has infinite mass (``v_oc,i = 2 v_o,j - v_o,i``) and keeps
its velocity. Only approaching pairs (``(v_j - v_i) . (x_j - x_i) < 0``) collide: applied to a
separating pair it would turn it back into an approaching one. Tangential velocities, momentum
and kinetic energy of the pair are unchanged.

When: a collision is the event of two automata coming into contact, so by default
(``mcaCollisions: "on"``, and "auto" with the seed pair model) a pair collides in the step in which
it enters ``r < r0`` (``contact`` flag of the pair table, set by the force kernel from the previous
positions). The seed applied the correction in every step of an overlap (``"always"``): then a
pair that has moved into the repulsive part of the potential is turned back with its full speed
while keeping the potential energy of the overlap, which the repulsion then adds to the motion a
second time. For the seed's cube at rest (7.1.1) that made the energy grow twentyfold in 1000
steps (tests/physics/test_mca_seed_cases.py documents the figures); at the entry to contact the
overlap and its energy are still of second order in the step.

The pairs are treated one after the other in pair-list order (Gauss-Seidel, as the seed's loop
did), so a particle with several contacts sees the corrections of the earlier ones; this is
serial, a few nanoseconds per pair. It is what the seed used against the missing
incompressibility of its LJ law (seed 6.6, fig. 6.10); the calibrated model's linear springs
resist compression themselves, so there it is off unless ``mcaCollisions`` is "on".

``x, v: (n, d) float64 [m], [m/s]``; ``m: (n,) [kg]``; pair arrays over the half list.
"""

from __future__ import annotations

from numba import njit

from chipsim.solvers.mca.forces import R0


@njit(cache=True, error_model="numpy")
def collide(x, v, m, fixed, material, prow, j, contact, P, always):
    """Apply eqs. 3.68-3.70 to every approaching pair with ``r < r0`` that was not in contact at
    the last force evaluation (``contact[p] == 0``; every such pair when ``always``); returns
    how many."""
    d = x.shape[1]
    count = 0
    for p in range(j.shape[0]):
        if contact[p] and not always:
            continue
        i = prow[p]
        jj = j[p]
        r0 = P[R0, material[i], material[jj]]
        r2 = 0.0
        for k in range(d):
            dk = x[i, k] - x[jj, k]
            r2 += dk * dk
        if r2 >= r0 * r0 or r2 == 0.0:
            continue
        # d = x_i - x_j; approaching when (v_i - v_j) . d < 0
        vi_d = 0.0
        vj_d = 0.0
        for k in range(d):
            dk = x[i, k] - x[jj, k]
            vi_d += v[i, k] * dk
            vj_d += v[jj, k] * dk
        if vi_d - vj_d >= 0.0:
            continue
        si = vi_d / r2             # v_o,i = si d
        sj = vj_d / r2
        if fixed[i]:
            ci = 0.0
            cj = (2.0 * si - sj) - sj
        elif fixed[jj]:
            ci = (2.0 * sj - si) - si
            cj = 0.0
        else:
            mi, mj = m[i], m[jj]
            inv = 1.0 / (mi + mj)
            ci = ((mi - mj) * si + 2.0 * mj * sj) * inv - si
            cj = ((mj - mi) * sj + 2.0 * mi * si) * inv - sj
        for k in range(d):
            dk = x[i, k] - x[jj, k]
            v[i, k] += ci * dk
            v[jj, k] += cj * dk
        count += 1
    return count
