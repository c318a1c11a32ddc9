"""The kernels every solver shares: leapfrog kick and drift, gravity, the largest displacement.

One step of ``Simulation`` is kick-drift-kick leapfrog (Verlet 1967; velocity Verlet form,
``base.py``):

    kick:   v_i += a_i dt/2                      free particles            [m/s]
    drift:  x_i += v_i dt                        every particle            [m]
            (fixed particles carry their prescribed velocity)
    gravity: a_i = -g(material_i) e_y            free particles; 0 fixed   [m/s^2]

and the Verlet-list check (Verlet 1967; Allen & Tildesley, "Computer Simulation of Liquids",
section 5.3) needs the largest displacement since the last build,
``max_i |x_i - x_ref_i|^2`` [m^2].

Each kernel is a serial/parallel twin (``sph.parallel.twin``: the parallel version from
``SERIAL_BELOW`` working particles on), each thread writing only its own particle, so both
versions give the same numbers. The base solver and SPH use them; MCA has its own kick and
drift (rotations too), and ``chipsim.neighbors.verlet`` its own displacement check (a lower
layer, which also names the first non-finite particle).

Also two pieces of pair geometry as inline helpers (numba inlines them into the caller, which
keeps its own compile options): ``dist2`` (the squared distance of two particles, summed over
the axes in order) and ``sep3`` (the separation as three components, 0 for ``z`` in 2D, and its
square). Measured before use: in the hot pair loops of ``sph/contact.py`` and
``sph/fluid.fluid_forces`` they made the kernels slower (contact several times, fluid forces
5-7 %), so those keep their own loops; the density gradient and the kernel corrections use them.

Shapes: ``x, v, a: (n, d) float64``, ``d`` in {2, 3}; ``fixed: (n,) bool``;
``material: (n,) int``; ``g_by_material: (nmat,) [m/s^2]``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from chipsim.solvers.sph.parallel import twin

@njit(cache=True, nogil=True, inline="always")
def dist2(x, i, j):
    """``|x_i - x_j|^2`` [m^2], summed over the axes in order."""
    r2 = 0.0
    for k in range(x.shape[1]):
        t = x[i, k] - x[j, k]
        r2 += t * t
    return r2


@njit(cache=True, nogil=True, inline="always")
def sep3(x, i, j):
    """``(t0, t1, t2, r2)``: ``t = x_i - x_j`` [m] (``t2 = 0`` in 2D) and ``r2 = t . t``."""
    t0 = x[i, 0] - x[j, 0]
    t1 = x[i, 1] - x[j, 1]
    t2 = x[i, 2] - x[j, 2] if x.shape[1] == 3 else 0.0
    return t0, t1, t2, t0 * t0 + t1 * t1 + t2 * t2


#: number of chunks of the chunked maximum (each chunk a serial loop, then a serial maximum)
NCHUNK = 64


@twin
def kick(v, a, fixed, dt_half):
    """``v_i += a_i dt/2`` for the free particles."""
    n, d = v.shape
    for i in prange(n):
        if not fixed[i]:
            for k in range(d):
                v[i, k] += a[i, k] * dt_half


@twin
def drift(x, v, dt):
    """``x_i += v_i dt`` for every particle (fixed ones carry their prescribed velocity)."""
    n, d = x.shape
    for i in prange(n):
        for k in range(d):
            x[i, k] += v[i, k] * dt


@twin
def gravity(a, material, fixed, g_by_material):
    """``a_i = -g(material_i) e_y`` for the free particles, 0 for the fixed ones."""
    n, d = a.shape
    for i in prange(n):
        for k in range(d):
            a[i, k] = 0.0
        if not fixed[i]:
            a[i, 1] = -g_by_material[material[i]]


@twin
def max_displacement2(x, x_ref):
    """``max_i |x_i - x_ref_i|^2`` [m^2] over ``NCHUNK`` chunks. A non-finite position is not
    reliably seen (a later finite one replaces its NaN): the blow-up detector
    (``Simulation.check_finite``) and ``VerletList.build`` report those."""
    n, d = x.shape
    nchunk = min(NCHUNK, n)
    pm = np.zeros(max(nchunk, 1))
    for c in prange(nchunk):
        lo = c * n // nchunk
        hi = (c + 1) * n // nchunk
        m = 0.0
        for i in range(lo, hi):
            s = 0.0
            for k in range(d):
                t = x[i, k] - x_ref[i, k]
                s += t * t
            if not (s <= m):
                m = s
        pm[c] = m
    best = 0.0
    for c in range(nchunk):
        if not (pm[c] <= best):
            best = pm[c]
    return best
