"""``series.csv``: the run in numbers every ``seriesIntervall`` steps, in every front end.

Columns: ``step``, ``time`` [s], ``dt`` [s], ``energy_<component>`` [J] (the solver's
``energy``: kinetic, gravitational, elastic, ..., total), ``energy_growth`` (the total energy's
change over the run's energy scale, ``chipsim.batch.metrics``), ``max_displacement`` [m] (the
largest ``|x - x0|`` of a free particle), and ``force_<body>_x``, ``force_<body>_y``,
``force_<body>_z`` [N; N per metre of depth in 2D] for every fixed or rigid body, named as in
the project's ``bodies`` or by the scene builder (``tool``, ``floor``, ``vessel``, ...):
``Simulation.body_forces``, NaN where the solver does not account for a body.

A row at the start, every ``every`` steps and at the end. With ``path`` None the rows stay in
memory (``rows``; the GUI's plotter reads them). ``energy_limit``: a row whose energy growth
that nothing paid for, ``(E - E0) / (E_s + W + E_in)`` (the blow-up detector's measure,
``Simulation.energy_put_in``: the work of the moving fixed bodies and the model's own input),
exceeds it (or is NaN) stops the run as "unstable" (sweeps). ``finish`` returns the metrics of
the run (``energy_*``, ``*_displacement``, ``tool_force_*``, ``body_forces_*``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from chipsim.batch import metrics as M
from chipsim.recorders.base import Recorder, Stop

#: default steps between rows (the key ``seriesIntervall``)
EVERY = 20


def series_every(spec) -> int:
    """``seriesIntervall`` of a project (default ``EVERY``)."""
    try:
        value = spec["seriesIntervall"]
    except KeyError:
        value = None
    return EVERY if value is None else max(int(value), 1)


def drop_rows_after(path: Path, time_s: float, column: int = 0) -> None:
    """Resuming: keep the rows of a CSV series up to the state's time (a run resumed from an
    earlier state file rewrites the rest); ``column``: the index of the time column."""
    path = Path(path)
    if not path.exists():
        return
    lines = path.read_text().splitlines(keepends=True)
    keep = lines[:1] + [ln for ln in lines[1:] if float(ln.split(",")[column]) <= time_s]
    if len(keep) < len(lines):
        from chipsim.io.atomic import atomic_write_text
        atomic_write_text(path, "".join(keep))


def safe_energy(sim, components=("total",)) -> dict:
    """``sim.energy()``, or NaN for every component when the state blew up (a solver's
    energy may need a neighbour search, which refuses non-finite positions)."""
    from chipsim.errors import SimulationError
    try:
        return sim.energy()
    except SimulationError:
        return {k: math.nan for k in components}


class Series(Recorder):
    """Energies, displacement and the force on every fixed body (module docstring)."""

    def __init__(self, path=None, every: int = EVERY, energy_limit: float | None = None,
                 resume: bool = False, keep_rows: bool | None = None):
        self.path = None if path is None else Path(path)
        self.every = max(int(every), 1)
        self.energy_limit = energy_limit
        self.resume = bool(resume)
        self.keep_rows = self.path is None if keep_rows is None else bool(keep_rows)
        self.rows: list[list[float]] = []
        self.csv = None

    # --- the hooks ----------------------------------------------------------------------------

    def start(self, sim) -> None:
        st = sim.state
        self.energy0 = sim.energy()
        gmax = max((abs(m.gravity) for m in sim.spec.materials.values()), default=0.0)
        self.scale = M.energy_scale(self.energy0, st, gmax)
        self.components = list(self.energy0)
        self.bodies = list(sim.body_forces())
        self.tool = sim.body_names[sim.tool_body] if sim.tool_body is not None else None
        self.columns = (["step", "time", "dt"] + [f"energy_{k}" for k in self.components]
                        + ["energy_growth", "max_displacement"]
                        + [f"force_{b}_{c}" for b in self.bodies for c in "xyz"])
        if self.path is not None:
            from chipsim.io.csv_series import CSVSeries
            if self.resume:
                drop_rows_after(self.path, sim.time, column=1)
            self.csv = CSVSeries(self.path, self.columns, append=self.resume)
        self.peak_u = 0.0
        self.peak_growth = 0.0
        self.put_in = 0.0
        self.paid = 0.0
        self.force_sum = {b: np.zeros(3) for b in self.bodies}
        self.force_count = {b: 0 for b in self.bodies}
        self.force_peak = {b: 0.0 for b in self.bodies}
        self.last_step = None
        self.sample(sim)

    def after_step(self, sim) -> Stop | None:
        if sim.steps % self.every:
            return None
        self.sample(sim)
        paid = self.paid
        if self.energy_limit is not None and not paid <= self.energy_limit:   # NaN too
            return Stop("unstable", f"energy grew by {paid:.3g} times its scale "
                                    f"{self.scale:.3g} J plus the {self.put_in:.3g} J put in "
                                    f"(limit {self.energy_limit:g}) by step {sim.steps}, "
                                    f"t = {sim.time:.6g} s")
        return None

    def finish(self, sim) -> dict:
        if self.last_step != sim.steps:
            self.sample(sim)
        if self.csv is not None:
            self.csv.close()
        return self.metrics()

    # --- rows ---------------------------------------------------------------------------------

    def sample(self, sim) -> float:
        """Append one row; returns the energy growth."""
        e = safe_energy(sim, self.components)
        growth = M.energy_growth(e, self.energy0, self.scale)
        self.put_in = put_in = sim.energy_put_in
        self.paid = M.energy_growth(e, self.energy0, self.scale + put_in)
        u = M.displacement(sim.state)
        forces = sim.body_forces()
        row = [sim.steps, sim.time, sim.dt] + [float(e.get(k, math.nan)) for k in self.components]
        row += [growth, u]
        for b in self.bodies:
            f = forces.get(b, np.full(3, math.nan))
            row += [float(v) for v in f]
            if np.isfinite(f).all():
                self.force_sum[b] += f
                self.force_count[b] += 1
                self.force_peak[b] = max(self.force_peak[b], float(np.linalg.norm(f)))
        self.energy, self.growth, self.u, self.forces = e, growth, u, forces
        self.peak_u = max(self.peak_u, u)
        self.peak_growth = max(self.peak_growth, growth)
        self.last_step = sim.steps
        if self.csv is not None:
            self.csv.append(row)
        if self.keep_rows:
            self.rows.append(row)
        return growth

    def column(self, name: str) -> np.ndarray:
        """One column of the rows kept in memory."""
        k = self.columns.index(name)
        return np.array([r[k] for r in self.rows], np.float64)

    def metrics(self) -> dict:
        """What the run measured (the keys of a sweep's ``result.json``)."""
        def mean(b):
            n = self.force_count[b]
            return (self.force_sum[b] / n).tolist() if n else None

        def final(b):
            f = self.forces.get(b)
            return [float(v) for v in f] if f is not None and np.isfinite(f).all() else None

        out = {
            "energy_initial": self.energy0, "energy_final": self.energy,
            "energy_scale": self.scale, "energy_growth": self.growth,
            "energy_growth_peak": self.peak_growth,
            "energy_put_in": self.put_in, "energy_growth_paid": self.paid,
            "max_displacement": self.u, "peak_displacement": self.peak_u,
            "body_forces_final": {b: final(b) for b in self.bodies},
            "body_forces_mean": {b: mean(b) for b in self.bodies},
            "body_forces_peak": {b: self.force_peak[b] if self.force_count[b] else None
                                 for b in self.bodies},
        }
        t = self.tool
        if t is None:
            source = "no tool in the scene"
        elif self.force_count[t]:
            source = "Simulation.body_forces"
        else:
            source = "not reported by this solver"
        out.update(tool_force_source=source,
                   tool_force_final=final(t) if t is not None else None,
                   tool_force_mean=mean(t) if t is not None else None,
                   tool_force_peak=out["body_forces_peak"][t] if t is not None else None)
        return out
