"""Time-step bounds.

The acoustic CFL condition (Courant, Friedrichs & Lewy 1928; for SPH Monaghan 1992,
Ann. Rev. Astron. Astrophys. 30, eq. 4.12) limits an explicit step to

    dt <= C * h / (c + |v|max)

with ``h`` the smallest particle spacing [m], ``c`` the fastest signal speed [m/s] and ``C`` the
Courant number (about 0.25-0.3). For an elastic solid the fastest wave is the P-wave,

    c_P = sqrt(E (1 - nu) / ((1 + nu) (1 - 2 nu) rho)),

not the bulk sound speed sqrt(K / rho): c_P is 27 % above it for steel (nu = 0.3), so
a step sized with the bulk speed is unsafe
(../shared/reference/VALIDATION.md section 1; the seed exploded above 5e-7 s, its 7.4.1).
A fluid's signal speed comes from its stiffness: c = sqrt(K / rho) with K the
viscosityStiffness (bulk modulus) of the material.
"""

from __future__ import annotations

import math


def p_wave_speed(youngs_modulus: float, poisson_ratio: float, density: float) -> float:
    """c_P = sqrt(E (1 - nu) / ((1 + nu) (1 - 2 nu) rho)) [m/s]; 0 for E = 0."""
    E, nu, rho = youngs_modulus, poisson_ratio, density
    if E <= 0.0:
        return 0.0
    if nu >= 0.5:
        raise ValueError("poissonRatio must be below 0.5 for a finite P-wave speed")
    return math.sqrt(E * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu) * rho))


def signal_speed(material) -> float:
    """Fastest signal speed of a material [m/s]: P-wave for solids, sqrt(K/rho) for fluids."""
    if material.kind == "fluid":
        return math.sqrt(max(material.viscosityStiffness, 0.0) / material.density)
    return p_wave_speed(material.youngsModulus, material.poissonRatio, material.density)


def acoustic_dt(spacing: float, speed: float, vmax: float, courant: float) -> float:
    """C h / (c + |v|max) [s]; infinite when nothing moves and no wave travels."""
    denom = speed + vmax
    return math.inf if denom <= 0.0 else courant * spacing / denom
