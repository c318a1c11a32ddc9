"""What a sweep run measures, and when it counts as unstable.

Displacement: ``u_i = |x_i - x0_i|`` [m] for the free (not fixed) particles; a run reports the
largest at the end (``max_displacement``) and the largest seen at any sample (``peak``).

Force on the tool [N]: ``Simulation.tool_force`` (the solver's ``body_forces``: the rigid
surface's contact force, or the summed contact reaction on a tool made of particles), sampled
with the rest of ``series.csv`` (``chipsim.recorders.series``); ``tool_force_source`` says
"not reported by this solver" where the solver does not account for the tool (then the values
are None, never a made-up zero). Scenes without a tool report none.

Stability. A run is unstable when the blow-up detector of ``chipsim.simulation`` stops it
(``BlowUpError``: a non-finite position, a particle moving several diameters per step, or
energy growth nothing paid for beyond 10 times the scale) or when its total energy grows beyond
the sweep's ``limit`` (``energyGrowthLimit``) times its energy scale plus the energy put in:

    (E(t) - E(0)) / (E_s + W(t) + E_in(t)) > limit,   E_s = sum_c |E_c(0)| + M (g H + v_ref^2 / 2)

with ``E_c(0)`` the initial energy components (kinetic, gravitational, elastic, ...; the
solver's ``energy``), ``M`` the free mass [kg], ``g`` the largest gravity of a material
[m/s^2], ``H`` the height (y extent) of the scene [m] and ``v_ref`` the largest initial speed of
any particle, a moving tool included [m/s]; ``W + E_in`` is ``Simulation.energy_put_in`` (the
work of the moving fixed bodies, ``sum |F_b . v_b| dt``, and the energy the model itself puts
in, such as MCA links forming above their potential's minimum; ``energy_put_in`` in the
results, the quotient ``energy_growth_paid``). ``E_s`` is the energy the scene can release or be
given by its prescribed motions at that scale; it is at least ``M (1 mm/s)^2 / 2`` so that a
scene at rest without gravity still has a finite scale. A conservative scheme keeps
``E(t) - E(0)`` near ``W + E_in`` (leapfrog; Verlet 1967), dissipation makes it smaller; a
numerical blow-up grows it by orders of magnitude within a few hundred steps, so the default
``limit = 10`` separates the two with a wide margin. ``energy_growth`` and
``energy_growth_peak`` (the metrics, in ``series.csv`` too) stay ``(E(t) - E(0)) / E_s``.
"""

from __future__ import annotations

import math

import numpy as np

#: the smallest energy scale: free mass moving at this speed [m/s]
MIN_SPEED_SCALE = 1e-3


def displacement(state) -> float:
    """max_i |x_i - x0_i| over free particles [m]; inf if any position is not finite."""
    free = ~state.fixed
    if not free.any():
        return 0.0
    u = state.x[free] - state.x0[free]
    if not np.isfinite(u).all():
        return math.inf
    return float(np.sqrt(np.max(np.sum(u * u, axis=1))))


def energy_scale(energy0: dict, state, gravity_max: float) -> float:
    """E_s [J] of the module docstring."""
    comps = sum(abs(float(v)) for k, v in energy0.items() if k != "total" and math.isfinite(v))
    free = ~state.fixed
    mass = float(state.m[free].sum())
    if state.n:
        height = float(np.ptp(state.x[:, 1]))
        v_ref = float(np.sqrt(np.max(np.sum(state.v * state.v, axis=1))))
    else:
        height = v_ref = 0.0
    scale = comps + mass * (abs(gravity_max) * height + 0.5 * v_ref * v_ref)
    return max(scale, 0.5 * mass * MIN_SPEED_SCALE ** 2, np.finfo(float).tiny)


def energy_growth(energy: dict, energy0: dict, scale: float) -> float:
    """(E(t) - E(0)) / E_s; inf when the energy is not finite."""
    e, e0 = float(energy["total"]), float(energy0["total"])
    if not (math.isfinite(e) and math.isfinite(e0)):
        return math.inf
    return (e - e0) / scale


def finite_or_none(value):
    """JSON-safe: non-finite floats become None (result.json stays strict JSON), recursively."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    if isinstance(value, np.generic):
        return finite_or_none(value.item())
    return value
