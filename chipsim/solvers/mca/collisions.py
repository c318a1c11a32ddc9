"""Collision velocity correction of the seed's MCA (seed 3.4.3, eqs. 3.68-3.70; 6.6).

For a pair closer than its contacted radius ``r0`` whose automata approach each other, the
velocity components along the line of centres ``d = x_i - x_j`` are replaced by those after a
collision of the two masses. The seed's elastic collision (restitution ``e = 1``):

    v_o,i  = (v_i . d) d / r^2                                             (eq. 3.69)
    v_oc,i = ((m_i - m_j) v_o,i + 2 m_j v_o,j) / (m_i + m_j)               (eq. 3.70)
    v_i   += v_oc,i - v_o,i                                                (eq. 3.68)

and the same for j; in general ``v_i += -(1 + e) m_j / (m_i + m_j) (u . d) d / r^2`` with
``u = v_i - v_j``, which is eq. 3.70 for ``e = 1``. A fixed partner has infinite mass
(``v_oc,i = 2 v_o,j - v_o,i`` for ``e = 1``) and keeps its velocity. Only approaching pairs
(``u . d < 0``) collide: applied to a separating pair the correction would turn it back into an
approaching one. Tangential velocities and momentum are unchanged.

When and how elastic (``mcaCollisions``):

``"always"``, the seed's (6.6): every step of an overlap, ``e = 1``. A pair that has moved into
    the repulsive part of its pair potential is turned back with its full speed and keeps the
    potential energy of the overlap, which the repulsion then adds to the motion a second time:
    the seed's cube at rest (7.1.1) gains twentyfold its energy in 1000 steps
    (tests/physics/test_mca_seed_cases.py).
``"on"`` (default with the seed pair model): a collision is the event of two objects coming
    into contact, so only pairs of automata of different bodies (the block and the floor, the
    tool and the workpiece, the bar and its obstacles) collide, and each pair once, in the step
    in which it enters ``r < r0`` (the ``contact`` flag of the pair table, set by the force kernel
    at the previous positions). The restitution takes back the potential energy
    ``dU = U(r) - U(r0)`` the pair has stored by overshooting ``r0`` within the step,
    ``e = sqrt(max(0, 1 - 2 dU / (mu u_n^2)))`` (``mu`` the reduced mass, ``u_n`` the approach
    speed). Inside a body the pair potential's own repulsion keeps the automata apart: a
    velocity reflection there, even once per contact entry, turns the lattice's thermal motion
    into a hard-core gas whose time-stepping error (of order ``k (u dt)^2`` per event, always
    positive: the pair is reflected after it has overshot, while the repulsion already pushes it
    back) made the cube at rest's energy grow without bound (0.3 % in 5 ms, then faster; its
    automata moved 2.4 % of their radius over the seed's 0.1462 s).

The pairs are treated one after the other in pair-list order (Gauss-Seidel, as the seed's loop
did), so a particle with several contacts sees the corrections of the earlier ones; this is
serial, a few nanoseconds per pair. It is what the seed used against the missing
incompressibility of its LJ law (seed 6.6, fig. 6.10); the calibrated model's linear springs
resist compression themselves, so there it is off unless ``mcaCollisions`` says otherwise.

``x, v: (n, d) float64 [m], [m/s]``; ``m: (n,) [kg]``; pair arrays over the half list.
"""

from __future__ import annotations

import math

from numba import njit

from chipsim.solvers.mca.forces import R0, pair_potential


@njit(cache=True, nogil=True, error_model="numpy")
def collide(x, v, m, fixed, material, body, prow, j, contact, linked, P, calibrated, always,
            impulse):
    """Apply the collision correction to every approaching pair with ``r < r0``: with ``always``
    to every such pair with ``e = 1`` (the seed), else only to pairs of different bodies
    (``body: (n,) int32``) that were not in contact at the last force evaluation
    (``contact[p] == 0``), with the energy-consistent restitution of the module docstring.
    The reaction on a fixed partner, ``-m_i dv_i`` of its free automaton [N s] (momentum is
    conserved), is added to ``impulse[k]`` (``(n, 3)``; the force on fixed bodies,
    :mod:`.reactions`). Returns how many pairs collided."""
    d = x.shape[1]
    count = 0
    for p in range(j.shape[0]):
        if contact[p] and not always:
            continue
        i = prow[p]
        jj = j[p]
        if body[i] == body[jj] and not always:
            continue
        a, b = material[i], material[jj]
        r0 = P[R0, a, b]
        r2 = 0.0
        for k in range(d):
            dk = x[i, k] - x[jj, k]
            r2 += dk * dk
        if r2 >= r0 * r0 or r2 == 0.0:
            continue
        # d = x_i - x_j; approaching when (v_i - v_j) . d < 0
        ud = 0.0
        for k in range(d):
            ud += (v[i, k] - v[jj, k]) * (x[i, k] - x[jj, k])
        if ud >= 0.0:
            continue
        if fixed[i]:
            wi, wj = 0.0, 1.0                  # shares of the velocity change
            mu = m[jj]
        elif fixed[jj]:
            wi, wj = 1.0, 0.0
            mu = m[i]
        else:
            inv = 1.0 / (m[i] + m[jj])
            wi, wj = m[jj] * inv, m[i] * inv
            mu = m[i] * m[jj] * inv
        e = 1.0
        if not always and linked[p]:
            r = math.sqrt(r2)
            du = pair_potential(r, P, a, b, calibrated) - pair_potential(r0, P, a, b, calibrated)
            un2 = ud * ud / r2                  # squared approach speed
            if du > 0.0:
                e = math.sqrt(max(0.0, 1.0 - 2.0 * du / (mu * un2)))
        c = -(1.0 + e) * ud / r2               # velocity change per unit of d, full share
        for k in range(d):
            dk = x[i, k] - x[jj, k]
            v[i, k] += wi * c * dk
            v[jj, k] -= wj * c * dk
            if fixed[i]:                       # reaction of jj's change m_jj (-c d)
                impulse[i, k] += m[jj] * c * dk
            elif fixed[jj]:                    # reaction of i's change m_i c d
                impulse[jj, k] -= m[i] * c * dk
        count += 1
    return count
