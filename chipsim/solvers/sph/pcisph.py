"""Predictive-corrective incompressible SPH (Solenthaler & Pajarola 2009; seed 3.3.3, algorithm 1):
``pressureSolver = "pcisph"``.

Inside ``step``, after the non-pressure forces (gravity, artificial viscosity, seed-3.22
viscosity, solids, contact) are in ``a``:

1. ``p_i = 0``, pressure acceleration ``a_p = 0``;
2. repeat (at least 3 and at most ``pcisphMaxIterations`` times, until the largest density
   error is below ``pcisphDensityError`` rho0):
   predict ``x*_i = x_i + dt v_i + dt^2 (a_i + a_p,i)`` (the position the leapfrog step will
   give; walls move with their velocity), the density ``rho*_i = sum_j m_j W(x*_ij)`` (+ the
   boundary term of ``fluid.py``), the error ``rho*_i - rho0`` and
   ``p_i <- max(0, p_i + delta (rho*_i - rho0))``, then ``a_p`` from eq. 3.25 with ``rho*``;
3. ``a += a_p``.

``delta`` (eq. 3.24): ``delta = 1 / (beta (sum_j gW . sum_j gW + sum_j gW . gW))`` with
``beta = 2 (m dt / rho0)^2``, from a prototype particle with a full neighbourhood on the fluid's
lattice (``gW = grad W``; the seed's printed signs give the same value).

Fluid masses are scaled at the start so that a particle with a full neighbourhood has the rest
density (as for summation density), and the wall volumes are calibrated the same way.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from chipsim.solvers.sph import fluid as FL
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph.fluid import FLUID
from chipsim.solvers.parallel import twin


@twin
def _predict(x, v, a, ap, role, free, dt, xs):
    n, d = x.shape
    for i in prange(n):
        if role[i] == FLUID and free[i]:
            for k in range(d):
                xs[i, k] = x[i, k] + dt * v[i, k] + dt * dt * (a[i, k] + ap[i, k])
        else:
            for k in range(d):
                xs[i, k] = x[i, k] + dt * v[i, k]


@twin
def _correct(rho_star, p, material, role, rho0, delta, err):
    """``p += delta (rho* - rho0)``, clamped at 0; ``err[i] = (rho* - rho0) / rho0``."""
    n = rho_star.shape[0]
    for i in prange(n):
        err[i] = 0.0
        if role[i] != FLUID:
            continue
        r0 = rho0[material[i]]
        e = rho_star[i] - r0
        q = p[i] + delta * e
        p[i] = q if q > 0.0 else 0.0
        err[i] = e / r0


def prototype_delta(kernel: str, H: float, s: float, dim: int, mass: float, rho0: float,
                    dt: float) -> float:
    """``delta`` of eq. 3.24 for a particle inside a cubic lattice of spacing ``s``."""
    reach = int(math.ceil(H / s))
    g = np.arange(-reach, reach + 1) * s
    pts = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), -1).reshape(-1, dim)
    r = np.linalg.norm(pts, axis=1)
    keep = (r > 0) & (r < H)
    pts, r = pts[keep], r[keep]
    grad = (K.dw_array(kernel, r, H, dim) / r)[:, None] * (-pts)   # grad_i W(x_i - x_j), x_i = 0
    sg = grad.sum(axis=0)
    denom = float(sg @ sg + np.sum(grad * grad))
    beta = 2.0 * (mass * dt / rho0) ** 2
    return 1.0 / (beta * denom)


class PCISPH:
    """The PCISPH pressure of one SPH solver (module docstring): its work arrays and the
    last step's statistics, ``iterations`` and ``err`` (the density errors of the last
    iteration, fractions of rho0).

    ``setup``: the fluid's arrays (``fluid_setup.FluidSetup``); ``verlet``: the solver's
    neighbour list (``chipsim.neighbors.VerletList``, kept current by the solver); ``delta0``:
    ``prototype_delta`` at ``dt = 1`` s; ``eta``, ``kmax``: ``pcisphDensityError``,
    ``pcisphMaxIterations``."""

    def __init__(self, setup, verlet, n: int, dim: int, delta0: float, eta: float, kmax: int):
        self.setup = setup
        self.verlet = verlet
        self.delta0 = float(delta0)
        self.eta = float(eta)
        self.kmax = int(kmax)
        self.xs = np.zeros((n, dim))
        self.ap = np.zeros((n, dim))
        self.rho = np.zeros(n)
        self.err = np.zeros(n)
        self.visc0 = np.zeros_like(setup.visc)
        self.fluid = setup.role == FLUID
        self.iterations = 0

    def pressure(self, state, dt: float) -> None:
        """Run the prediction-correction loop of the module docstring for the step ``dt``
        [s]; adds ``a_p`` to ``state.a``, the predicted density into ``state.rho`` and the
        pressure into ``state.extra["sph_pressure"]``."""
        su, v = self.setup, self.verlet
        p = state.extra["sph_pressure"]
        p[:] = 0.0
        ap, xs, rho, err = self.ap, self.xs, self.rho, self.err
        ap[:] = 0.0
        # the non-pressure fluid forces (artificial viscosity, viscosity) with p = 0
        su.non_pressure_forces(state, v, p, err, state.a)
        delta = self.delta0 / (dt * dt)
        fluid = self.fluid
        for k in range(self.kmax):
            _predict(state.x, state.v, state.a, ap, su.role, su.free, dt, xs)
            FL.summation_density(xs, state.m, su.Vb, su.rho0, state.material, su.role,
                                 v.start, v.index, su.kernel_codes[0], su.H, rho)
            _correct(rho, p, state.material, su.role, su.rho0, delta, err)
            ap[:] = 0.0
            FL.fluid_forces(state.x, state.v, state.m, rho, p, su.Vb, state.material, su.role,
                            su.free, su.rho0, su.c0, self.visc0, v.start, v.index,
                            su.kernel_codes[1], su.kernel_codes[2], su.lap_mode, 0.0, 0.0, su.H,
                            False, err, ap)
            worst = float(err[fluid].max()) if fluid.any() else 0.0
            if k >= 2 and worst < self.eta:
                break
        self.iterations = k + 1
        state.a += ap
        state.rho[fluid] = rho[fluid]
