"""Plotter panel (user guide 3.2: "show plotter"): time series drawn with QPainter.

Three charts over simulated time, one snapshot per point:
  - force on the tool [N] (|F|, F_x, F_y; 2D: per depth in N/mm) when the solver reports it
    (``Simulation.tool_force``, the solver's ``body_forces``): from the worker's ``series.csv``
    rows (every ``seriesIntervall`` steps, ``add_series``) once they come, else from the
    snapshots,
  - kinetic and elastic energy [J] (``Simulation.energy()``),
  - a chosen quantity (``set_quantity``, the window's "plotter chart" box): the maximum speed of
    the free particles [m/s] (default), or the maximum or mean over the free particles of a
    per-particle field of the snapshot (temperature, plastic strain, von Mises stress, pressure,
    density, ...; ``quantity_options``), titled with its name and unit from
    ``chipsim.render.labels`` ("max temperature [K]"). Choosing another one starts that chart
    from the next snapshot on (the points before hold NaN in ``series``); the other charts keep
    their history.
In cutting scenes (sceneType ``*_CUTTING``, ``set_cutting``) the force chart shows the cutting
force F'c and the thrust force F't per width [N/mm] instead of Fx, Fy, |F|
(``chipsim.analysis.cutting.CuttingSetup.per_width`` of the tool force; in 2D the force is per
metre of depth, so per width means per mm of depth); ``series`` and ``force_rows`` keep them as
``cutting_force`` and ``thrust_force``.

A chart whose quantity the solver does not provide says so instead of drawing zeros; a chart
with a single point shows that point and its time (no made-up time axis), one with none says
it waits for the first step.

History: opening a project starts a new one; Load state keeps the history of the same scene
up to the state's time and goes on from there (a state of another scene starts a new one).
Going back in time (an earlier state) drops the points after it, never the ones before.
``to_csv`` writes the series (time first; the chosen quantity's column too).

Replay (``load_run``): the charts show a finished run's own files, ``series.csv`` (energies,
the tool force) or, from older runs, ``rigid_forces.csv``, and a cursor marks the time of the
step shown (``set_cursor``).
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QColor, QFont, QPainter, QPen, QPolygonF
from PySide6.QtWidgets import QSizePolicy, QWidget

#: chart title -> [(series name, colour)]
CHARTS = [
    ("force on the tool [N]", [("force_abs", "#f0f0f0"), ("force_x", "#e0524a"),
                               ("force_y", "#56b05c")]),
    ("energy [J]", [("kinetic", "#e0b03a"), ("elastic", "#5aa0e6")]),
    ("max speed [m/s]", [("max_speed", "#c77de8")]),
]
#: the colour of the chosen quantity's line (third chart)
QUANTITY_COLOUR = "#c77de8"
#: the default quantity of the third chart: (series name, title)
MAX_SPEED = ("max_speed", "max speed [m/s]")
#: statistics over the free particles a field can be plotted with
STATS = {"max": np.nanmax, "mean": np.nanmean}
#: the force chart's title in 2D (plane strain: the force per unit depth, N/m, shown in N/mm)
FORCE_TITLE_2D = "force on the tool per depth [N/mm]"
ENERGY_TITLE_2D = "energy per depth [J/m]"
MAX_POINTS = 20000
LABELS = {"force_abs": "|F|", "force_x": "Fx", "force_y": "Fy", "kinetic": "kinetic",
          "elastic": "elastic", "cutting_force": "F'c", "thrust_force": "F't"}
#: the force chart of a cutting scene: F'c and F't per width (CuttingSetup.per_width)
CUTTING_LINES = [("cutting_force", "#e0524a"), ("thrust_force", "#56b05c")]
#: (short enough for a third of the plotter at 1280 px; the lines are labelled F'c and F't)
CUTTING_TITLE = "cutting, thrust force per width [N/mm]"
CUTTING_TITLE_2D = "cutting, thrust force per depth [N/mm]"


def _fmt(v: float) -> str:
    """Axis numbers: 3 significant digits, exponent form outside [1e-3, 1e4)."""
    return f"{v:.3g}" if v == 0 or 1e-3 <= abs(v) < 1e4 else f"{v:.2e}"


class Plotter(QWidget):
    """Time series of tool force, kinetic and elastic energy, max velocity."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setMinimumHeight(160)
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Preferred)
        #: chart title -> the time axis (t0, t1) [s] drawn last (t0 == t1: one point), None
        #: when the chart drew no data
        self.axes: dict[str, tuple | None] = {}
        #: the third chart: series name ("max_speed" or "<stat>_<field>", e.g.
        #: "max_temperature"), its title, and (stat, field) (None for max speed)
        self.quantity, self.quantity_title = MAX_SPEED
        self._quantity_of: tuple[str, str] | None = None
        self._quantity_waiting = False
        self.clear()

    @staticmethod
    def quantity_options(snapshot) -> list[tuple[str, str]]:
        """The quantities the third chart can show for ``snapshot``: [(series name, title)],
        max speed first, then max and mean of every scalar per-particle field (no category,
        no vector, no position)."""
        from chipsim.render.labels import attribute_label
        out = [MAX_SPEED]
        if snapshot is None:
            return out
        for name in snapshot.attributes():
            if name in ("speed", "height") or snapshot.kind(name) != "scalar":
                continue
            label, unit = attribute_label(snapshot, name)
            for stat in STATS:
                out.append((f"{stat}_{name}",
                            f"{stat} {label} [{unit}]" if unit else f"{stat} {label}"))
        return out

    def set_quantity(self, name: str, title: str | None = None) -> None:
        """Show quantity ``name`` (``quantity_options``: "max_speed", "max_temperature", ...)
        in the third chart, titled ``title``. Another quantity than the shown one starts its
        points from the next snapshot on (the earlier points are NaN); the other charts keep
        theirs."""
        if name == self.quantity:
            if title:
                self.quantity_title = title
            self.update()
            return
        if self.quantity != MAX_SPEED[0]:
            self.series.pop(self.quantity, None)
        if name == MAX_SPEED[0]:
            self.quantity, self.quantity_title, self._quantity_of = MAX_SPEED[0], MAX_SPEED[1], None
        else:
            stat, _sep, field = name.partition("_")
            if stat not in STATS or not field:
                raise ValueError(f"unknown plotter quantity {name!r}")
            self.quantity, self._quantity_of = name, (stat, field)
            self.quantity_title = title or name.replace("_", " ")
            self.series[name] = [float("nan")] * len(self.series["time"])
        self._quantity_waiting = bool(self.series["time"])   # until the next snapshot
        self.update()

    def quantity_value(self, snapshot) -> float:
        """The chosen quantity of ``snapshot``: max speed, or the statistic of the field over
        the free particles (NaN when the snapshot lacks the field or has no free particle)."""
        if self._quantity_of is None:
            return float(snapshot.max_speed)
        stat, field = self._quantity_of
        try:
            values = snapshot.scalar(field)
        except Exception:                               # not in this snapshot
            return float("nan")
        values = values[~np.asarray(snapshot.fixed, bool)]
        values = values[np.isfinite(values)]
        return float(STATS[stat](values)) if values.size else float("nan")

    def clear(self) -> None:
        #: the time of the replayed step [s], drawn as a vertical line; None: no cursor
        self.cursor = None
        self.series: dict[str, list[float]] = {"time": []}
        for _title, lines in CHARTS:
            for name, _c in lines:
                self.series[name] = []
        self.series[self.quantity] = []
        self._quantity_waiting = False
        self.has_force = False
        #: the tool force from the series rows: time, Fx, Fy [s, N]
        self.force_rows: dict[str, list[float]] = {"time": [], "force_x": [], "force_y": []}
        self._scene = None
        #: the scene's dimension: 2D forces are per unit depth, drawn in N/mm
        self.dim = 3
        #: a cutting scene's geometry (CuttingSetup): the force chart shows F'c and F't
        self.cutting = None
        self.update()

    def set_cutting(self, setup) -> None:
        """The cutting geometry of the scene (``CuttingSetup``, None: not a cutting scene):
        the force chart shows F'c and F't per width (``setup.per_width``) of the tool force,
        stored as ``cutting_force`` and ``thrust_force`` [N/mm] in ``series`` and
        ``force_rows`` beside Fx and Fy."""
        self.cutting = setup
        for store, fx, fy in ((self.series, "force_x", "force_y"),
                              (self.force_rows, "force_x", "force_y")):
            if setup is None:
                store.pop("cutting_force", None)
                store.pop("thrust_force", None)
                continue
            pairs = [self._per_width(a, b) for a, b in zip(store[fx], store[fy])]
            store["cutting_force"] = [c for c, _t in pairs]
            store["thrust_force"] = [t for _c, t in pairs]
        self.update()

    def _per_width(self, fx: float, fy: float) -> tuple[float, float]:
        if not (np.isfinite(fx) and np.isfinite(fy)):
            return float("nan"), float("nan")
        return self.cutting.per_width((fx, fy))

    def force_chart(self) -> tuple[str, list, np.ndarray, dict]:
        """What the force chart draws: (title, [(series, colour)], times [s], {series: values
        in the unit of the title}). Cutting scenes: F'c and F't per width [N/mm]; others:
        |F|, Fx, Fy [N], in 2D per depth [N/mm]."""
        series, tt = self.series, np.asarray(self.series["time"])
        if self.force_rows["time"]:                     # the denser rows of series.csv
            series, tt = self.force_rows, np.asarray(self.force_rows["time"])
        if self.cutting is not None:
            title = CUTTING_TITLE_2D if self.dim == 2 else CUTTING_TITLE
            return title, CUTTING_LINES, tt, {
                name: np.asarray(series[name], np.float64) for name, _c in CUTTING_LINES}
        title, lines = CHARTS[0][0], CHARTS[0][1]
        fx = np.asarray(series["force_x"], np.float64)
        fy = np.asarray(series["force_y"], np.float64)
        values = {"force_x": fx, "force_y": fy,
                  "force_abs": (np.asarray(series["force_abs"], np.float64)
                                if series is self.series else np.hypot(fx, fy))}
        if self.dim == 2:                               # plane strain: per depth, in N/mm
            title = FORCE_TITLE_2D
            values = {k: 1e-3 * v for k, v in values.items()}
        return title, lines, tt, values

    @staticmethod
    def _truncate(series: dict, t: float, keep_equal: bool) -> None:
        """Drop the points after time ``t`` (and at ``t`` unless ``keep_equal``)."""
        times = series["time"]
        k = len(times)
        while k and (times[k - 1] > t or (not keep_equal and times[k - 1] == t)):
            k -= 1
        if k < len(times):
            for v in series.values():
                del v[k:]

    def loaded(self, snapshot, keep_history: bool = False, cutting=None) -> None:
        """A project or state was loaded (the window calls this before the first ``add``).

        ``keep_history`` (Load state): keep the points of the same scene (same particle count
        and materials) up to the state's time; otherwise start a new history. ``cutting``:
        the scene's ``CuttingSetup`` in cutting scenes (``set_cutting``), else None."""
        scene = (snapshot.n, tuple(snapshot.material_names), snapshot.dim)
        if keep_history and scene == self._scene and self.series["time"]:
            self._truncate(self.series, snapshot.time, keep_equal=False)
            self._truncate(self.force_rows, snapshot.time, keep_equal=True)
            self.update()
        else:
            self.clear()
        self._scene = scene
        self.dim = int(snapshot.dim)
        self.set_cutting(cutting)

    def add_series(self, columns, rows) -> None:
        """Rows of the worker's ``Series`` recorder (the columns of ``series.csv``): the force
        on the tool, when the scene has one, at every row's step."""
        if "force_tool_x" not in columns:
            return
        t, kx, ky = (columns.index(c) for c in ("time", "force_tool_x", "force_tool_y"))
        fr = self.force_rows
        for r in rows:
            if fr["time"] and r[t] <= fr["time"][-1]:    # an earlier state: drop what follows
                self._truncate(fr, r[t], keep_equal=False)
            if np.isfinite(r[kx]) and np.isfinite(r[ky]):
                fr["time"].append(float(r[t]))
                fr["force_x"].append(float(r[kx]))
                fr["force_y"].append(float(r[ky]))
                if self.cutting is not None:
                    c, th = self._per_width(float(r[kx]), float(r[ky]))
                    fr["cutting_force"].append(c)
                    fr["thrust_force"].append(th)
                self.has_force = True
        if len(fr["time"]) > MAX_POINTS:
            for k in fr:
                fr[k] = fr[k][::2]
        self.update()

    def load_run(self, folder, dim: int = 3, cutting=None) -> bool:
        """The history of a finished run from its folder's files (replay): energies and the
        tool force from ``series.csv``, else the tool force from ``rigid_forces.csv``; ``dim``
        the scene's dimension, ``cutting`` its ``CuttingSetup`` in a cutting scene (F'c and
        F't per width). Returns whether anything was read."""
        import csv
        from pathlib import Path
        self.clear()
        self.dim = int(dim) or 3
        self.set_cutting(cutting)
        folder = Path(folder)

        def read(name):
            try:
                with open(folder / name, newline="") as f:
                    rows = list(csv.reader(f))
            except OSError:
                return None
            if len(rows) < 2:
                return None
            head = rows[0]
            try:
                data = np.array([[float(v) for v in r] for r in rows[1:] if len(r) == len(head)])
            except ValueError:
                return None
            return {c: data[:, k] for k, c in enumerate(head)} if data.size else None

        got = False
        series = read("series.csv")
        if series is not None and "time" in series:
            n = series["time"].size
            nan = np.full(n, np.nan)
            s = self.series
            s["time"] = list(series["time"])
            fx = series.get("force_tool_x", nan)
            fy = series.get("force_tool_y", nan)
            s["force_x"], s["force_y"] = list(fx), list(fy)
            s["force_abs"] = list(np.hypot(fx, fy))
            s["kinetic"] = list(series.get("energy_kinetic", nan))
            s["elastic"] = list(series.get("energy_elastic", nan))
            s["max_speed"] = list(nan)
            s[self.quantity] = list(nan)
            if self.cutting is not None:
                pairs = [self._per_width(a, b) for a, b in zip(fx, fy)]
                s["cutting_force"] = [c for c, _t in pairs]
                s["thrust_force"] = [t for _c, t in pairs]
            if "force_tool_x" in series:
                self.add_series(["time", "force_tool_x", "force_tool_y"],
                                list(zip(series["time"], fx, fy)))
            got = True
        if not self.force_rows["time"]:
            rigid = read("rigid_forces.csv")
            if rigid is not None and "tool_Fx" in rigid and "tool_Fy" in rigid:
                self.add_series(["time", "force_tool_x", "force_tool_y"],
                                list(zip(rigid["time"], rigid["tool_Fx"], rigid["tool_Fy"])))
                got = True
        self.update()
        return got

    def set_cursor(self, t: float | None) -> None:
        """Mark time ``t`` [s] in every chart (replay), None for no mark."""
        self.cursor = None if t is None else float(t)
        self.update()

    def add(self, snapshot) -> None:
        """Append one point from a snapshot (a repeated step replaces the last point)."""
        s = self.series
        if s["time"] and snapshot.time <= s["time"][-1]:  # repeated, or an earlier state
            self._truncate(s, snapshot.time, keep_equal=False)
        if self._scene is None:
            self._scene = (snapshot.n, tuple(snapshot.material_names), snapshot.dim)
            self.dim = int(snapshot.dim)
        s["time"].append(snapshot.time)
        f = snapshot.tool_force
        self.has_force = self.has_force or f is not None
        f = np.zeros(2) if f is None else np.resize(f, max(f.size, 2))
        s["force_abs"].append(float(np.linalg.norm(f)))
        s["force_x"].append(float(f[0]))
        s["force_y"].append(float(f[1]))
        if self.cutting is not None:
            c, th = self._per_width(float(f[0]), float(f[1]))
            s["cutting_force"].append(c)
            s["thrust_force"].append(th)
        s["kinetic"].append(float(snapshot.energy.get("kinetic", np.nan)))
        s["elastic"].append(float(snapshot.energy.get("elastic", np.nan)))
        s["max_speed"].append(snapshot.max_speed)
        self._quantity_waiting = False
        if self.quantity != MAX_SPEED[0]:
            s[self.quantity].append(self.quantity_value(snapshot))
        if len(s["time"]) > MAX_POINTS:                 # keep every other point
            for k in s:
                s[k] = s[k][::2]
        self.update()

    def to_csv(self, path) -> None:
        from chipsim.io.atomic import atomic_write_text
        names = list(self.series)
        rows = [",".join(names)]
        for k in range(len(self.series["time"])):
            rows.append(",".join(f"{self.series[n][k]:.10g}" for n in names))
        atomic_write_text(path, "\n".join(rows) + "\n")

    # --- painting -----------------------------------------------------------------------------

    def paintEvent(self, event) -> None:
        p = QPainter(self)
        p.setRenderHint(QPainter.RenderHint.Antialiasing)
        p.fillRect(self.rect(), QColor(30, 32, 36))
        font = QFont()
        font.setPixelSize(11)
        p.setFont(font)
        n = len(CHARTS)
        w = self.width() / n
        t = np.asarray(self.series["time"])
        for k, (title, lines) in enumerate(CHARTS):
            rect = QRectF(k * w + 60, 18, w - 72, self.height() - 38)
            series, tt = self.series, t
            if k == 0:                                   # tool force: cutting or Fx, Fy
                title, lines, tt, series = self.force_chart()
            elif k == 1 and self.dim == 2:
                title = ENERGY_TITLE_2D
            elif k == 2:                                 # the chosen quantity, from its start
                title, lines = self.quantity_title, [(self.quantity, QUANTITY_COLOUR)]
                y = np.asarray(self.series[self.quantity], np.float64)
                ok = np.flatnonzero(np.isfinite(y))
                start = int(ok[0]) if ok.size else (t.size if self._quantity_waiting else 0)
                tt = t[start:]
                series = {self.quantity: y[start:]}
            self._chart(p, rect, title, tt, lines, available=(k != 0 or self.has_force),
                        series=series)
        p.end()

    def _chart(self, p, rect, title, t, lines, available=True, series=None) -> None:
        series = self.series if series is None else series
        p.setPen(QColor(200, 200, 200))
        left = rect.left()
        if p.fontMetrics().horizontalAdvance(title) > rect.width():   # over the axis numbers
            left = max(rect.left() - 56, 0.0)
        p.drawText(QRectF(left, 2, rect.right() - left, 14), int(Qt.AlignmentFlag.AlignLeft),
                   title)
        p.setPen(QPen(QColor(90, 90, 96), 1))
        p.drawRect(rect)
        self.axes[title] = None
        if not available:
            p.setPen(QColor(150, 150, 150))
            p.drawText(rect, int(Qt.AlignmentFlag.AlignCenter | Qt.TextFlag.TextWordWrap),
                       "not reported by this solver")
            return
        if t.size < 1:
            p.setPen(QColor(150, 150, 150))
            p.drawText(rect, int(Qt.AlignmentFlag.AlignCenter | Qt.TextFlag.TextWordWrap),
                       "waiting for the first step")
            return
        ys = [np.asarray(series[name], np.float64) for name, _c in lines]
        finite = np.concatenate([y[np.isfinite(y)] for y in ys] or [np.zeros(1)])
        if finite.size == 0:                            # e.g. a replayed run's files lack it
            p.setPen(QColor(150, 150, 150))
            p.drawText(rect, int(Qt.AlignmentFlag.AlignCenter | Qt.TextFlag.TextWordWrap),
                       "not recorded")
            return
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        if hi <= lo:
            lo, hi = lo - 0.5 * (abs(lo) or 1.0), hi + 0.5 * (abs(hi) or 1.0)
        single = not float(t[-1]) > float(t[0])     # one moment: a point, no time axis
        t0, t1 = float(t[0]), float(t[-1])
        self.axes[title] = (t0, t0) if single else (t0, t1)
        p.setPen(QColor(170, 170, 170))
        p.drawText(QRectF(rect.left() - 58, rect.top() - 6, 54, 12),
                   int(Qt.AlignmentFlag.AlignRight), _fmt(hi))
        p.drawText(QRectF(rect.left() - 58, rect.bottom() - 6, 54, 12),
                   int(Qt.AlignmentFlag.AlignRight), _fmt(lo))
        if len(lines) > 1:                              # which line is which
            x = rect.right()
            for name, colour in reversed(lines):
                label = LABELS.get(name, name)
                w = p.fontMetrics().horizontalAdvance(label)
                x -= w + 10
                p.setPen(QColor(colour))           # inside the chart, clear of the title
                p.drawText(QRectF(x, rect.top() + 2, w + 4, 14),
                           int(Qt.AlignmentFlag.AlignLeft), label)
        p.setPen(QColor(170, 170, 170))
        if single:
            p.drawText(QRectF(rect.left(), rect.bottom() + 2, rect.width(), 12),
                       int(Qt.AlignmentFlag.AlignHCenter), f"t = {t0:.4g} s")
        else:
            p.drawText(QRectF(rect.left(), rect.bottom() + 2, rect.width(), 12),
                       int(Qt.AlignmentFlag.AlignLeft), f"{t0:.4g} s")
            p.drawText(QRectF(rect.left(), rect.bottom() + 2, rect.width(), 12),
                       int(Qt.AlignmentFlag.AlignRight), f"{t1:.4g} s")
        for (_name, colour), y in zip(lines, ys):
            ok = np.isfinite(y)
            if not ok.any():
                continue
            py = rect.bottom() - (y[ok] - lo) / (hi - lo) * rect.height()
            if single:                              # a dot per line at the middle
                p.setPen(Qt.PenStyle.NoPen)
                p.setBrush(QColor(colour))
                for b in py[-1:]:
                    p.drawEllipse(QPointF(rect.center().x(), float(b)), 3.0, 3.0)
                p.setBrush(Qt.BrushStyle.NoBrush)
                continue
            px = rect.left() + (t[ok] - t0) / (t1 - t0) * rect.width()
            poly = QPolygonF([QPointF(float(a), float(b)) for a, b in zip(px, py)])
            p.setPen(QPen(QColor(colour), 1.5))
            p.drawPolyline(poly)
        if self.cursor is not None and not single and t0 <= self.cursor <= t1:
            x = rect.left() + (self.cursor - t0) / (t1 - t0) * rect.width()
            p.setPen(QPen(QColor(255, 210, 90), 1.0, Qt.PenStyle.DashLine))
            p.drawLine(QPointF(x, rect.top()), QPointF(x, rect.bottom()))
