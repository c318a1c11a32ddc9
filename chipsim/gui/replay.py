"""Replay of an output folder: the state files and frames of a run, in step order (issue 16).

A run's folder (``chipsim run --out OUT``, a sweep run's ``runs/<label>-<hash>/``, a GUI
export folder) holds state files ``state_<step:08d>.h5`` (``--save-every``) and frames
``frames/frame_<step:08d>.png`` (``--frames-every``). ``ReplayIndex.scan(folder)`` lists them
as one timeline of ``ReplayEntry`` (step, time, state, frame): a step with a state file is
shown as particles (the GL view, every view option works), a step with a frame only as the
picture. Times come from the state files' headers, for frames from the run's ``series.csv``
(step, time columns; linear between rows) where the step is not a state's.

``load_snapshot(entry, base)`` reads one state file into a Snapshot, with the rigid surfaces of
``base`` (the first state's snapshot, made through ``Simulation.load``) moved to the offsets
saved in that state. This module does not import Qt.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

from chipsim.errors import ChipSimError

_STEP = re.compile(r"(\d+)(?=\.[A-Za-z0-9]+$)")


@dataclass(frozen=True)
class ReplayEntry:
    """One moment of a replay: ``step``, ``time`` [s] (None when unknown), the state file and
    the frame (PNG) of that step, either may be None."""

    step: int
    time: float | None
    state: Path | None
    frame: Path | None

    def describe(self) -> str:
        t = f"t = {self.time:.6g} s" if self.time is not None else "t = ?"
        kind = "state" if self.state is not None else "frame"
        return f"{t}   step {self.step:,} ({kind})"


def _step_of(path: Path) -> int | None:
    m = _STEP.search(path.name)
    return int(m.group(1)) if m else None


def _series_times(folder: Path) -> tuple[list[int], list[float]]:
    path = folder / "series.csv"
    steps, times = [], []
    try:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                steps.append(int(float(row["step"])))
                times.append(float(row["time"]))
    except (OSError, KeyError, ValueError):
        return [], []
    return steps, times


def _interpolate(step: int, steps: list[int], times: list[float]) -> float | None:
    if not steps:
        return None
    import numpy as np
    if step < steps[0] or step > steps[-1]:
        if len(steps) < 2:
            return times[0] if step == steps[0] else None
        # outside the rows: extrapolate with the last dt (a frame after the last row)
        k = 0 if step < steps[0] else -2
        dt = (times[k + 1] - times[k]) / max(steps[k + 1] - steps[k], 1)
        ref = 0 if step < steps[0] else -1
        return float(times[ref] + dt * (step - steps[ref]))
    return float(np.interp(step, steps, times))


class ReplayIndex:
    """The timeline of an output folder (module docstring)."""

    def __init__(self, folder: Path, entries: list[ReplayEntry]):
        self.folder = folder
        self.entries = entries

    def __len__(self) -> int:
        return len(self.entries)

    def __getitem__(self, k: int) -> ReplayEntry:
        return self.entries[k]

    @property
    def states(self) -> list[ReplayEntry]:
        return [e for e in self.entries if e.state is not None]

    @classmethod
    def scan(cls, folder) -> ReplayIndex:
        """Index ``folder``; a ChipSimError names what is missing (and the run folders inside
        a sweep's folder, where it holds runs rather than files)."""
        from chipsim.io.hdf5_state import _has_hdf5_signature, read_state_header
        folder = Path(folder)
        if not folder.is_dir():
            raise ChipSimError(f"{folder}: not a folder")
        states: dict[int, tuple[Path, float | None]] = {}
        for path in sorted(folder.glob("*.h5")):
            try:
                if not _has_hdf5_signature(path):
                    continue
            except OSError:
                continue
            try:
                head = read_state_header(path)
                step, time = int(head["step"]), float(head["time"])
            except Exception:                               # noqa: BLE001 (damaged: skipped)
                continue
            states[step] = (path, time)
        frames: dict[int, Path] = {}
        for sub in (folder / "frames", folder):
            for path in sorted(sub.glob("*.png")):
                step = _step_of(path)
                if step is not None and path.name.startswith("frame"):
                    frames.setdefault(step, path)
        if not states and not frames:
            runs = sorted(p for p in folder.rglob("*.h5") if p.parent != folder)
            names = sorted({str(p.parent.relative_to(folder)) for p in runs})
            hint = (f"; the runs in it: {', '.join(names[:6])}"
                    f"{' ...' if len(names) > 6 else ''} (open one of them)") if names else \
                " (make some with chipsim run PROJECT --out FOLDER --save-every N)"
            raise ChipSimError(f"{folder}: no state files (*.h5) or frames (frames/*.png) to "
                               f"replay{hint}")
        sstep, stime = _series_times(folder)
        entries = []
        for step in sorted(set(states) | set(frames)):
            state, time = states.get(step, (None, None))
            if time is None:
                time = _interpolate(step, sstep, stime)
            entries.append(ReplayEntry(step, time, state, frames.get(step)))
        return cls(folder, entries)


def load_snapshot(entry: ReplayEntry, base=None):
    """The Snapshot of a state entry: the state file's arrays, with the rigid surfaces and
    symmetry planes of ``base`` (a Snapshot of the same run) moved to this state's offsets."""
    from chipsim.io.hdf5_state import load_state
    from chipsim.snapshot import Snapshot
    from chipsim.snapshot_geometry import moved_to
    if entry.state is None:
        raise ChipSimError(f"step {entry.step}: no state file (a frame only)")
    state, spec, _meta = load_state(entry.state)
    surfaces = moved_to(base.surfaces, state.rigid) if base is not None else ()
    return Snapshot.from_state(
        state, search_radius=base.search_radius if base is not None else 0.0,
        solver=base.solver if base is not None else "", source=str(entry.state),
        tool=base.tool if base is not None else "", surfaces=surfaces,
        symmetry_planes=base.symmetry_planes if base is not None else (),
        body_forces=_rigid_forces(state, base))


def _rigid_forces(state, base) -> dict:
    """The force on the rigid-surface bodies saved with the state (``rigid["force"]``), by
    body name where the base snapshot names them."""
    import numpy as np
    force = state.rigid.get("force") if state.rigid else None
    if force is None or base is None:
        return {}
    bodies = np.asarray(state.rigid.get("body", np.arange(len(force))))
    names = {s.body: s.name for s in base.surfaces}
    return {names[int(b)]: np.asarray(force[k], np.float64)
            for k, b in enumerate(bodies) if int(b) in names}
