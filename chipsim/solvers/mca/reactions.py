"""The force on every fixed body of an MCA run: the reaction of the pair forces on its automata.

A fixed automaton (a tool, a floor, an obstacle) is never integrated, but the pair kernels
write the force on *both* automata of every pair (``fpair[p] = (F_i, F_j, K_i, K_j)``,
:mod:`.forces`), so the force on a fixed automaton ``k`` is the same sum that
:func:`.forces.accumulate` forms for a free one (seed eq. 3.65, without gravity and without
the division by the mass):

    F_k = sum_{p: i(p) = k} F_i[p]  +  sum_{p: j(p) = k} F_j[p]                       [N]

(:func:`.forces.pair_sums`) over the three contributions of a step, in the solver's order:

1. collisions (eqs. 3.68-3.70, :mod:`.collisions`): the velocity correction of a free
   automaton ``i`` against a fixed partner ``k`` changes ``i``'s momentum by ``m_i dv_i``; the
   reaction impulse on ``k`` is ``J_k = -m_i dv_i`` [N s] (momentum is conserved in the
   collision), reported as the mean force over the step, ``J_k / dt``;
2. the pair forces (links: LJ or the calibrated springs, shear, viscous friction; eqs.
   3.57-3.63, 3.60), summed right after the pair pass (the dry friction pass reuses ``fpair``);
3. dry friction (eq. 3.64), equal and opposite on the two automata of a pair.

The force on a body is the sum over its automata, ``F_B = sum_{k in B} F_k`` (2D: per metre of
depth, z = 0). Newton's third law holds pair by pair where the pair tables are symmetric
(``F_j = -F_i`` exactly in floating point for one material pair), so over a run the impulse on
the fixed bodies is minus the momentum change of the free automata: with leapfrog (kick-drift-
kick; Verlet 1967) the momentum changes over a step by ``dt (F_n + F_n+1) / 2``, and a collision
impulse reported as ``J / dt`` in the force of step ``n + 1`` is counted ``J (dt_n + dt_n+1) /
(2 dt_n)`` by that trapezoid sum, exactly ``J`` at a constant step
(tests/physics/test_mca_body_forces.py). With direction-dependent tables (``F_i`` from the
material pair (a, b), ``F_j`` from (b, a)) the force on the fixed automata is what *they*
feel, which differs from minus the free automata's momentum change by the asymmetry of the
tables.

Only automata of fully fixed bodies are summed (a workpiece's clamp is part of the workpiece
body: no body force of its own), and of those only the ones with a pair in the current list
(the others feel nothing); the sums are over each automaton's own pairs in list order, so the
serial and the parallel kernels give bit-identical forces.

Shapes: ``fpair: (nnz, 12)``; ``react: (nr,) int64`` automata summed; ``out: (nr, 3)`` [N];
``impulse: (n, 3)`` [N s] collision reaction per automaton (read and reset for ``react``).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from chipsim.solvers.mca.forces import pair_sums
from chipsim.solvers.parallel import twin


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _react_one(r, i, fpair, start, tstart, tpair, impulse, inv_dt, out, add):
    fx, fy, fz, _, _, _ = pair_sums(i, fpair, start, tstart, tpair)
    if add:
        out[r, 0] += fx
        out[r, 1] += fy
        out[r, 2] += fz
    else:
        out[r, 0] = fx + impulse[i, 0] * inv_dt
        out[r, 1] = fy + impulse[i, 1] * inv_dt
        out[r, 2] = fz + impulse[i, 2] * inv_dt
        impulse[i, 0] = 0.0
        impulse[i, 1] = 0.0
        impulse[i, 2] = 0.0


@twin(error_model="numpy")
def reactions(fpair, start, tstart, tpair, react, impulse, inv_dt, out, add):
    """Force [N] on every automaton ``react[r]`` from the pairs in ``fpair`` (module docstring,
    eq. 3.65 without gravity): ``add`` False sets ``out[r]`` to the pair sum plus the collision
    impulse times ``inv_dt`` [1/s] and resets that impulse; ``add`` True adds the pair sum (the
    dry friction pass). Parallel over ``react``; each writes only its own row."""
    for r in prange(react.shape[0]):
        _react_one(r, react[r], fpair, start, tstart, tpair, impulse, inv_dt, out, add)



@njit(cache=True, nogil=True, error_model="numpy")
def body_sums(out, slot, force):
    """``force[b] = sum_{r: slot[r] = b} out[r]`` [N] (``force: (nb, 3)``, ``slot: (nr,)``), in
    the order of ``out`` (one thread: a handful of bodies)."""
    for b in range(force.shape[0]):
        force[b, 0] = 0.0
        force[b, 1] = 0.0
        force[b, 2] = 0.0
    for r in range(out.shape[0]):
        b = slot[r]
        force[b, 0] += out[r, 0]
        force[b, 1] += out[r, 1]
        force[b, 2] += out[r, 2]


def fixed_bodies(body: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """State body indices whose automata are all fixed, sorted ``(nb,) int64``."""
    if body.size == 0:
        return np.zeros(0, np.int64)
    ids = np.unique(body)
    free_bodies = np.unique(body[~fixed])
    return ids[~np.isin(ids, free_bodies)].astype(np.int64)


def reacting(start: np.ndarray, tstart: np.ndarray, body: np.ndarray, bodies: np.ndarray):
    """``(react, slot)``: the automata of ``bodies`` with at least one pair in the list
    (ascending index) and each one's position in ``bodies``."""
    n = body.shape[0]
    has_pair = (np.diff(start[:n + 1]) + np.diff(tstart[:n + 1])) > 0
    slot_of = np.full(int(body.max()) + 1 if n else 0, -1, np.int64)
    slot_of[bodies] = np.arange(bodies.size)
    slot_all = slot_of[body] if n else np.zeros(0, np.int64)
    react = np.flatnonzero(has_pair & (slot_all >= 0)).astype(np.int64)
    return react, slot_all[react].astype(np.int64)
