"""``forces.csv`` and the ``"cutting"`` summary of a CUTTING run (measures: ``cutting.py``).

Attach one to a run: ``rec = CuttingRecorder.attach(sim, out_dir)`` (None for other scenes),
call ``rec(sim)`` after every step (it costs a few array reads per step; the force on the
tool comes from ``Simulation.tool_force``) and ``rec.finish(sim)``
at the end, which closes the file and returns the summary dict (the keys of the chip-formation
issue): ``cutting_force``, ``thrust_force`` [N/mm, steady-state means], ``window`` [t0, t1] [s],
``cut_length`` [mm], ``chip_thickness`` [mm], ``chip_ratio``, ``shear_angle`` [deg],
``peak_temperature`` [K], ``peak_plastic_strain``, plus context (the hottest tool cell
``tool_peak_temperature`` [K], NaN for an adiabatic tool; the tool-chip contact length
``contact_length`` [mm]; the edge's share of the forces ``edge_cutting_force``,
``edge_thrust_force`` [N/mm]; the depth of cut ``cut_depth`` [mm]; uncut chip thickness, the
kinematic chip ratio, Merchant's angles from the forces, the interface temperature, the rule of
the window, the mass or time scaling used: none).

A row of ``forces.csv`` every ``every`` steps (default ``seriesIntervall``-like 200 steps, a
fraction of a micrometre of tool travel at 200 m/min): ``time`` [s], ``cut_length`` [mm],
``Fx, Fy, Fz`` [N; N/m of depth in 2D] the force the workpiece exerts on the tool, averaged
over the steps since the last row (a single step's penalty force rings with the contact
oscillations), ``Fc, Ft`` [N/mm] the cutting and thrust force per width, ``chip_thickness``
[mm], ``T_max`` [K] and ``eps_p_max`` of the workpiece, ``T_interface`` [K] the mean
temperature of the workpiece particles touching the rake face, ``T_tool_max`` [K] the hottest
cell of a tool that conducts heat (``toolHeatConduction``; NaN for an adiabatic tool),
``contact_length`` [mm] the tool-chip contact length along the rake face
(``cutting.rake_contact_length``), ``Fc_edge, Ft_edge, Fc_flank, Ft_flank`` [N/mm] the parts
of ``Fc, Ft`` that act on the cutting edge and on the flank (``cutting.tool_contact_split``;
the rake face carries the rest), averaged over every ``ZONE_EVERY``-th step of the row (NaN
where the tool is not a rigid surface), ``cut_depth`` [mm] the depth of cut, how far below
the uncut surface the machined surface lies behind the tool (``cutting.cut_depth``; the uncut
chip thickness where the edge parts chip and workpiece at its height).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from chipsim.analysis import cutting as CU

#: steps per row of forces.csv
EVERY = 200
#: the edge/flank split is sampled every this many steps (it costs about 0.15 ms, 4 % of a step
#: of the shipped cut, where the total force is read every step)
ZONE_EVERY = 10
COLUMNS = ["time", "cut_length", "Fx", "Fy", "Fz", "Fc", "Ft", "chip_thickness", "T_max",
           "eps_p_max", "T_interface", "T_tool_max", "contact_length", "Fc_edge", "Ft_edge",
           "Fc_flank", "Ft_flank", "cut_depth"]


class CuttingRecorder:
    """Per-step tool-force accumulation and per-row measures of a cut (module docstring)."""

    def __init__(self, sim, path: Path | None, every: int = EVERY):
        from chipsim.io.csv_series import CSVSeries
        self.setup = CU.CuttingSetup.from_spec(sim.spec)
        self.every = max(1, int(every))
        self.workpiece = 0                     # the CUTTING scenes' first body
        self.csv = CSVSeries(path, COLUMNS) if path is not None else None
        self.rows: list[list[float]] = []
        self._sum = np.zeros(3)
        self._count = 0
        self._zone_sum = np.zeros(4)              # Fc, Ft of the edge and of the flank
        self._zone_count = 0
        self._zones = self._zone_source(sim)
        # the tool force through the one way to read it (Simulation.tool_force, the solver's
        # body_forces); NaN where the solver does not report it
        f = sim.tool_force()
        self.has_force = f is not None and bool(np.isfinite(f).all())
        self._sample(sim, f if f is not None else np.full(3, math.nan), np.full(4, math.nan))

    @classmethod
    def attach(cls, sim, out_dir: Path | None, every: int = EVERY) -> "CuttingRecorder | None":
        if sim.spec.family != "CUTTING":
            return None
        return cls(sim, None if out_dir is None else Path(out_dir) / "forces.csv", every)

    def __call__(self, sim) -> None:
        f = sim.tool_force() if self.has_force else None
        if f is not None:
            self._sum += f
            self._count += 1
            if self._zones is not None and sim.steps % ZONE_EVERY == 0:
                self._zone_sum += self._zone_forces(sim)
                self._zone_count += 1
        if sim.steps % self.every == 0:
            self._flush(sim)

    def _flush(self, sim) -> None:
        n = self._count
        mean = self._sum / n if n else np.full(3, math.nan)
        nz = self._zone_count
        zones = self._zone_sum / nz if nz and self._zones is not None else np.full(4, math.nan)
        self._sum[:] = 0.0
        self._zone_sum[:] = 0.0
        self._zone_count = 0
        self._count = 0
        self._sample(sim, mean, zones)

    def _zone_source(self, sim):
        """``(surfaces, tool index, clearance angle [deg], radius [m])`` when the tool is a
        rigid surface whose contacts can be split into rake face, edge and flank, else None."""
        S = sim.solver.surfaces                 # the contract: RigidSurfaces or None
        if S is None or "tool" not in S.names:
            return None
        v = sim.spec.values
        clearance = 90.0 - v["wedgeAngle"] - v["cuttingAngle"]
        wp = sim.state.body == self.workpiece
        radius = float(np.median(sim.state.radius[wp])) if wp.any() else 0.0
        return S, S.names.index("tool"), clearance, radius

    def _zone_forces(self, sim) -> np.ndarray:
        S, tool, clearance, radius = self._zones
        on_tool = S.cb == tool
        z = CU.tool_contact_split(self.setup, S.pf[on_tool], S.pc[on_tool], S.time, clearance,
                                  radius)
        return np.array([z["edge"]["Fc"], z["edge"]["Ft"], z["flank"]["Fc"], z["flank"]["Ft"]])

    def _masks(self, st):
        return (st.body == self.workpiece) & ~st.fixed

    def _sample(self, sim, force, zones) -> None:
        st = sim.state
        su = self.setup
        free = self._masks(st)
        fc, ft = su.per_width(force)
        chip = CU.chip_measures(su, st.x, st.v, st.radius, free, st.time)
        ex = st.extra
        T = ex.get("temperature")
        ep = ex.get("plastic_strain")
        t_max = float(T[free].max()) if T is not None and free.any() else math.nan
        e_max = float(ep[free].max()) if ep is not None and free.any() else math.nan
        t_int = self._interface_temperature(st, free, T)
        tool = [float(np.max(a)) for k, a in st.rigid.items()
                if k.startswith("tool_temperature_") and np.size(a)]
        row = [st.time, su.cut_length(st.time) * 1e3, *[float(v) for v in force], fc, ft,
               chip["chip_thickness"] * 1e3, t_max, e_max, t_int,
               max(tool) if tool else math.nan,
               CU.rake_contact_length(su, st.x, st.radius, free, st.time) * 1e3,
               *[float(z) for z in zones],
               CU.cut_depth(su, st.x, st.radius, free, st.time) * 1e3]
        self.rows.append(row)
        if self.csv is not None:
            self.csv.append(row)

    def _interface_temperature(self, st, free, T) -> float:
        """Mean temperature of the workpiece particles within 1.5 spacings of the rake face,
        between the edge and 3 h up the face [K]."""
        if T is None:
            return math.nan
        su = self.setup
        r_hat, n_hat = su.rake_frame()
        rel = st.x[:, :2] - su.edge(st.time)
        u, w = rel @ r_hat, rel @ n_hat
        near = free & (u > 0.0) & (u < 3.0 * su.h) & (w > -st.radius) & (w < 3.0 * st.radius)
        return float(T[near].mean()) if near.any() else math.nan

    def finish(self, sim) -> dict:
        """Close ``forces.csv`` and return the ``"cutting"`` summary (module docstring)."""
        if self._count:
            self._flush(sim)
        if self.csv is not None:
            self.csv.close()
        rows = np.array(self.rows, np.float64)
        su = self.setup
        t, cl = rows[:, 0], rows[:, 1]
        t0, t1 = CU.steady_window(t, cl)
        win = (t >= t0) & (t <= t1) & (cl > 0.0)

        def mean(col):
            vals = rows[win, COLUMNS.index(col)]
            vals = vals[np.isfinite(vals)]
            return float(vals.mean()) if vals.size else math.nan

        def peak(col):
            vals = rows[:, COLUMNS.index(col)]
            vals = vals[np.isfinite(vals)]
            return float(vals.max()) if vals.size else math.nan

        fc, ft = mean("Fc"), mean("Ft")
        hc_mm = mean("chip_thickness")
        ratio = hc_mm * 1e-3 / su.h if math.isfinite(hc_mm) else math.nan
        st = sim.state
        final = CU.chip_measures(su, st.x, st.v, st.radius, self._masks(st), st.time)
        out = {
            "cutting_force": fc,
            "thrust_force": ft,
            "window": [t0, t1],
            "cut_length": float(cl[-1]),
            "chip_thickness": hc_mm,
            "chip_ratio": ratio,
            "shear_angle": CU.shear_angle(ratio, su.rake_deg),
            "peak_temperature": peak("T_max"),
            "peak_plastic_strain": peak("eps_p_max"),
            "tool_peak_temperature": peak("T_tool_max"),
            "uncut_chip_thickness": su.h * 1e3,
            "rake_angle": su.rake_deg,
            "cutting_speed": su.speed,
            "interface_temperature": mean("T_interface"),
            "contact_length": mean("contact_length"),
            "edge_cutting_force": mean("Fc_edge"),
            "edge_thrust_force": mean("Ft_edge"),
            "cut_depth": mean("cut_depth"),
            "chip_ratio_kinematic_final": final["chip_ratio_kinematic"],
            "force_per": "mm of depth (2D plane strain)" if su.dim == 2 else
                         f"mm of workpiece width ({su.width * 1e3:g} mm)",
            "window_rule": f"from {CU.WINDOW_FROM:g} x the final cut length to the end",
            "tool_force_reported": bool(self.has_force),
            "scaling": "none (real mass and time)",
        }
        out.update(CU.merchant_from_forces(fc, ft, su.rake_deg))
        return out
