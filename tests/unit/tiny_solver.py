"""A newcomer's solver in one module (``chipsim.solvers``' docstring): every free particle is
tied to its initial position by a linear spring, a harmonic oscillator of angular frequency
``omega`` (Hooke's law; e.g. Landau and Lifshitz, Mechanics, section 21):

    a_i = -omega^2 (x_i - x0_i) - g e_y                                  [m/s^2]
    E   = sum_i m_i |v_i|^2 / 2 + m_i omega^2 |x_i - x0_i|^2 / 2 + m_i g y_i     [J]

Leapfrog is stable for ``omega dt < 2``; the step is ``courantNumber * 2 / omega``. Nothing
acts on a fixed body: its force is zero, reported for every fixed body of the scene
(``bodies``, which ``Simulation`` sets before ``init``). It declares one field for the viewers
and files, ``tiny_stretch`` = ``|x_i - x0_i|`` [m] (``fields``; kept in ``state.extra``, so a
state file carries it). Registered with one line
(``SOLVERS["TINY"] = TinySolver``; the test does it with ``monkeypatch.setitem``).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from chipsim.solvers.base import Solver

#: the springs' angular frequency [rad/s]
OMEGA = 2.0 * np.pi * 1000.0


@njit(cache=True, parallel=True, nogil=True)
def _springs(x, x0, fixed, material, g_by_material, omega2, a):
    """``a = -omega^2 (x - x0) - g e_y`` for free particles, 0 for fixed ones.
    ``x, x0, a: (n, d)`` [m], [m], [m/s^2]."""
    n, d = x.shape
    for i in prange(n):
        for k in range(d):
            a[i, k] = 0.0 if fixed[i] else -omega2 * (x[i, k] - x0[i, k])
        if not fixed[i]:
            a[i, 1] -= g_by_material[material[i]]


class TinySolver(Solver):
    """Anchored springs (module docstring)."""

    name = "tiny"

    def init(self, state, spec, resume: bool = False) -> None:
        super().init(state, spec, resume)
        self.omega = OMEGA
        if not (resume and "tiny_stretch" in state.extra):
            state.extra["tiny_stretch"] = np.zeros(state.n)
        self.declare_fields(state)                  # fields == ("tiny_stretch",)
        self.notes.append(f"tiny: anchored springs, omega = {self.omega:.4g} rad/s, bodies "
                          + ", ".join(b.name for b in self.bodies))

    def step(self, state) -> None:
        _springs(state.x, state.x0, state.fixed, state.material, self.g, self.omega ** 2,
                 state.a)

    def post_step(self, state) -> None:
        state.extra["tiny_stretch"][:] = np.linalg.norm(state.x - state.x0, axis=1)

    def stable_dt(self, state) -> float:
        return self.spec["courantNumber"] * 2.0 / self.omega

    def energy(self, state) -> dict:
        out = super().energy(state)
        free = ~state.fixed
        u = state.x[free] - state.x0[free]
        out["elastic"] = 0.5 * self.omega ** 2 * float(np.sum(state.m[free] * np.sum(u * u, 1)))
        out["total"] = out["kinetic"] + out["gravitational"] + out["elastic"]
        return out

    def body_forces(self, state) -> dict[int, np.ndarray]:
        return {k: np.zeros(3) for k, b in enumerate(self.bodies) if b.fixed or b.boundary}
