"""What the SPH fluid stages (``pcisph.PCISPH``, ``dfsph.DFSPH``) read of their solver's setup,
handed to them explicitly (``chipsim.solvers.sph.solver.SPHSolver._init_fluid``): the stages own
their work arrays and read nothing else of the solver."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from chipsim.solvers.sph import fluid as FL


class FluidSetup(NamedTuple):
    """The fluid's fixed arrays and constants (SI). By particle: ``Vb`` (n,) wall volumes [m^d]
    (``boundary.py``; ``state.extra["sph_boundary_volume"]``), ``role`` (n,) int8
    (``fluid.FLUID``/``SOLID``/``WALL``), ``free`` (n,) bool; by material: ``rho0`` rest density
    [kg/m^3], ``c0`` sound speed [m/s], ``c_av`` the artificial viscosity's speed [m/s],
    ``visc`` dynamic viscosity [Pa s], ``g`` gravity [m/s^2]; ``kernel_codes`` (density,
    gradient, Laplacian kernel; ``kernels.code``), ``lap_mode`` (0 Brookshaw, 1 Monaghan),
    ``av`` (alpha, beta) of the artificial viscosity, ``H`` the smoothing length [m]."""

    Vb: np.ndarray
    role: np.ndarray
    free: np.ndarray
    rho0: np.ndarray
    c0: np.ndarray
    c_av: np.ndarray
    visc: np.ndarray
    g: np.ndarray
    kernel_codes: tuple
    lap_mode: int
    av: tuple
    H: float

    def non_pressure_forces(self, state, verlet, p, drho, out) -> None:
        """The fluid forces of ``fluid.fluid_forces`` with the pressure ``p`` (zero: the
        artificial and physical viscosity only) added into ``out``; ``drho`` takes no rate."""
        FL.fluid_forces(state.x, state.v, state.m, state.rho, p, self.Vb, state.material,
                        self.role, self.free, self.rho0, self.c_av, self.visc, verlet.start,
                        verlet.index, self.kernel_codes[1], self.kernel_codes[2], self.lap_mode,
                        self.av[0], self.av[1], self.H, False, drho, out)
