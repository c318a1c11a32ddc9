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
from chipsim.solvers.sph.parallel import twin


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


def pcisph_pressure(solver, state) -> None:
    """Run the prediction-correction loop of the module docstring; adds ``a_p`` to ``state.a``."""
    sv = solver
    n, d = state.n, state.dim
    if not hasattr(sv, "_pci"):
        sv._pci = dict(xs=np.zeros((n, d)), ap=np.zeros((n, d)), rho=np.zeros(n),
                       err=np.zeros(n), visc0=np.zeros_like(sv.visc), iterations=0)
    w = sv._pci
    dt = state.dt if state.dt > 0 else sv.stable_dt(state)
    p = state.extra["sph_pressure"]
    p[:] = 0.0
    ap = w["ap"]
    ap[:] = 0.0
    # the non-pressure fluid forces (artificial viscosity, viscosity) with p = 0
    v = sv.verlet
    FL.fluid_forces(state.x, state.v, state.m, state.rho, p, sv.Vb, state.material, sv.role,
                    sv.free, sv.rho0, sv.c_av, sv.visc, v.start, v.index, sv.kernel_codes[1],
                    sv.kernel_codes[2], sv.lap_mode, sv.av[0], sv.av[1], sv.H, False, w["err"],
                    state.a)
    delta = sv.pci_delta0 / (dt * dt)
    eta = float(sv.spec["pcisphDensityError"])
    kmax = int(sv.spec["pcisphMaxIterations"])
    fluid = sv.role == FLUID
    for k in range(kmax):
        _predict(state.x, state.v, state.a, ap, sv.role, sv.free, dt, w["xs"])
        FL.summation_density(w["xs"], state.m, sv.Vb, sv.rho0, state.material, sv.role,
                             v.start, v.index, sv.kernel_codes[0], sv.H, w["rho"])
        _correct(w["rho"], p, state.material, sv.role, sv.rho0, delta, w["err"])
        ap[:] = 0.0
        FL.fluid_forces(state.x, state.v, state.m, w["rho"], p, sv.Vb, state.material, sv.role,
                        sv.free, sv.rho0, sv.c0, w["visc0"], v.start, v.index,
                        sv.kernel_codes[1], sv.kernel_codes[2], sv.lap_mode, 0.0, 0.0, sv.H,
                        False, w["err"], ap)
        worst = float(w["err"][fluid].max()) if fluid.any() else 0.0
        if k >= 2 and worst < eta:
            break
    w["iterations"] = k + 1
    state.a += ap
    state.rho[fluid] = w["rho"][fluid]
