"""Event gaps of the GUI thread while the main window steps the shipped cutting scenes.

    NUMBA_NUM_THREADS=1 xvfb-run -a -s "-screen 0 1280x1024x24" .venv/bin/python \\
        benchmarks/gui_event_gaps.py [--steps 600 300] [--projects A.json B.json] \\
        [--variants before after hidden] [--profile] [--stalls MS]

For each project (default projects/cutting/aisi1045_oxley.json and projects/mca_cutting.json)
the real main window (1280 x 860, the plotter shown, coloured by speed) opens it and runs a
fixed number of steps (Run N steps: the worker thread's batches and snapshots as a user gets
them), inside the Qt event loop as ``app.exec`` runs it. A 10 ms precise QTimer in the GUI
thread records the time between its ticks: 10 ms when the event loop is free, more while the
GUI thread is busy (snapshot handling, painting the view and the plotter, composing the window
and swapping its buffers: with QOpenGLWidget every repaint of any widget composes the whole
window through OpenGL, on llvmpipe in the processor) or waits for the interpreter lock.
Also measured: snapshots shown per second, the time from a snapshot shown to its frame swapped
("to swap"), the view's paintGL and the plotter's paintEvent, the share of the wall time the
frames took, and the solver's wall time per step in the window and alone (``Simulation.step``
in this process without a window) so a fix cannot hide a slower solver.

Variants, for each project one after the other in this one run: ``before`` the window of
commit ``--before`` (3e94b19, before the event-gap fix: its chipsim/gui and chipsim/render
taken from git into a temporary tree, everything else this checkout's, run by this script in
a subprocess), ``after`` the window as it is now, ``hidden`` the window not shown (nothing
painted: what the worker's stepping alone costs the GUI thread).

Prints a table and writes benchmarks/out/gui_event_gaps.csv; ``--profile`` prints the GUI
thread's cProfile (top 25 by cumulative time) of each run, ``--stalls MS`` where the GUI and
worker threads were when a gap passed MS.
"""

from __future__ import annotations

import argparse
import cProfile
import csv
import io
import os
import pstats
import sys
import threading
import time
import traceback
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
OUT = ROOT / "benchmarks" / "out"
DEFAULT_PROJECTS = ["projects/cutting/aisi1045_oxley.json", "projects/mca_cutting.json"]
DEFAULT_STEPS = [600, 300]
TICK_MS = 10


def _wait(app, cond, limit_s, what):
    """Run the Qt event loop (as app.exec does: the GUI thread takes the interpreter lock only
    for Python handlers) until ``cond()``, checked every 20 ms."""
    from PySide6.QtCore import QEventLoop, QTimer
    if cond():
        return
    loop = QEventLoop()
    t0 = time.perf_counter()
    late = []

    def check():
        if cond():
            loop.quit()
        elif time.perf_counter() - t0 > limit_s:
            late.append(True)
            loop.quit()
    timer = QTimer()
    timer.timeout.connect(check)
    timer.start(20)
    loop.exec()
    timer.stop()
    if late:
        raise RuntimeError(f"timed out waiting for {what}")


#: the GUI before the event-gap fix (its chipsim/gui and chipsim/render; all else is shared)
BEFORE_COMMIT = "3e94b19"


def before_tree(commit: str) -> Path:
    """A package tree whose chipsim/gui and chipsim/render are those of ``commit`` (from git)
    and whose other modules are this checkout's (symbolic links: same solver, same numba
    cache)."""
    import subprocess
    import tempfile
    tree = Path(tempfile.mkdtemp(prefix="chipsim_before_"))
    pkg = tree / "chipsim"
    pkg.mkdir()
    for entry in (ROOT / "chipsim").iterdir():
        if entry.name not in ("gui", "render", "__pycache__"):
            (pkg / entry.name).symlink_to(entry)
    files = subprocess.run(["git", "ls-tree", "-r", "--name-only", commit, "chipsim/gui",
                            "chipsim/render"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    for name in files:
        data = subprocess.run(["git", "show", f"{commit}:{name}"], cwd=ROOT,
                              capture_output=True, check=True).stdout
        (tree / name).parent.mkdir(parents=True, exist_ok=True)
        (tree / name).write_bytes(data)
    return tree


def run_before(tree: Path, project: str, steps: int, args) -> dict:
    """The ``after`` measurement of this script run with ``tree``'s chipsim (a subprocess)."""
    import subprocess
    out = tree / "row.csv"
    cmd = [sys.executable, str(Path(__file__).resolve()), "--tree", str(tree), "--projects",
           project, "--steps", str(steps), "--variants", "after", "--no-alone", "--csv",
           str(out)]
    if args.stalls:
        cmd += ["--stalls", str(args.stalls)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0 or not out.exists():
        raise RuntimeError(f"the before run failed:\n{r.stdout}\n{r.stderr}")
    if args.stalls or args.profile:
        print(r.stdout, flush=True)
    with open(out) as fh:
        row = next(csv.DictReader(fh))
    for k, v in row.items():
        try:
            row[k] = int(v) if k in ("particles", "steps", "ticks", "snapshots_shown") \
                else float(v)
        except ValueError:
            pass
    row["variant"] = f"before ({args.before})"
    return row


def solver_alone(project: str, steps: int) -> float:
    """Wall ms per step of Simulation.step in this process, no window (after 5 warm-up
    steps)."""
    from chipsim.simulation import Simulation
    sim = Simulation.from_file(ROOT / project)
    sim.step(5)
    t0 = time.perf_counter()
    sim.step(steps)
    return 1e3 * (time.perf_counter() - t0) / steps


def run_window(app, project: str, steps: int, variant: str, profile: bool,
               stall_ms: float = 0.0) -> dict:
    import tempfile

    from PySide6.QtCore import QSettings, Qt, QTimer

    from chipsim.gui.main_window import MainWindow
    ini = Path(tempfile.gettempdir()) / "chipsim_gui_event_gaps.ini"   # not the user's
    win = MainWindow(settings=QSettings(str(ini), QSettings.Format.IniFormat))
    win.resize(1280, 860)
    if variant != "hidden":
        win.show()
    win.show_plotter.setChecked(True)
    loaded, errors = {}, []
    win.project_loaded.connect(lambda info: loaded.setdefault("info", info))
    win.error_shown.connect(lambda title, msg: errors.append(f"{title}: {msg}"))
    win.open_project(str(ROOT / project))
    _wait(app, lambda: "info" in loaded or errors, 600, "the project")
    if errors:
        win.close()
        raise RuntimeError(errors[0])
    if "speed" in win._attribute_items():
        win.set_attribute("speed")
    # warm up: the first steps compile nothing (numba cache) but fill the buffers
    done = []
    win.steps_finished.connect(done.append)
    win.run_steps(3)
    _wait(app, lambda: done and not win._running, 600, "warm-up steps")

    paint_s, plot_s, frame_s = [], [], []
    pending = []          # perf_counter of the last snapshot shown, until its frame is swapped

    swaps = []

    def swapped():
        swaps.append(1)
        if pending:
            frame_s.append(time.perf_counter() - pending.pop())
    win.view.frameSwapped.connect(swapped)
    win.view.frame_drawn.connect(lambda ms: paint_s.append(ms / 1e3))
    orig_plot_paint = win.plotter.paintEvent

    def plot_paint(event):
        t0 = time.perf_counter()
        orig_plot_paint(event)
        plot_s.append(time.perf_counter() - t0)
    win.plotter.paintEvent = plot_paint

    gaps, last = [], [0.0]

    def tick():
        now = time.perf_counter()
        if last[0]:
            gaps.append(now - last[0])
        last[0] = now
    timer = QTimer()
    timer.setTimerType(Qt.TimerType.PreciseTimer)
    timer.timeout.connect(tick)
    shown = []
    win.snapshot_shown.connect(lambda s: (shown.append(s.step), pending.clear(),
                                          pending.append(time.perf_counter())))
    prof = cProfile.Profile() if profile else None
    stalls = Counter()
    watching = threading.Event()
    if stall_ms:
        main_id = threading.main_thread().ident

        def watch():
            seen = 0.0
            while watching.is_set():
                time.sleep(0.005)
                t_last = last[0]
                if t_last and t_last != seen and time.perf_counter() - t_last > stall_ms / 1e3:
                    seen = t_last
                    frames = sys._current_frames()
                    where = []
                    me = threading.get_ident()
                    others = [i for i in frames if i not in (main_id, me)]
                    for ident, label in [(main_id, "GUI")] + [(i, "worker") for i in others]:
                        f = frames.get(ident)
                        stack = traceback.extract_stack(f)[-4:] if f is not None else []
                        where.append(label + ": " + " < ".join(
                            f"{Path(fr.filename).name}:{fr.lineno} {fr.name}"
                            for fr in reversed(stack)))
                    stalls["\n    ".join(where)] += 1
        watching.set()
        threading.Thread(target=watch, daemon=True).start()
    done.clear()
    timer.start(TICK_MS)
    t0 = time.perf_counter()
    if prof:
        prof.enable()
    win.run_steps(steps)
    _wait(app, lambda: done and not win._running, 1800, f"{steps} steps")
    wall = time.perf_counter() - t0
    if prof:
        prof.disable()
    timer.stop()
    watching.clear()
    if stalls:
        print(f"--- where the threads were {stall_ms:.0f} ms into a gap: {project} ({variant})")
        for where, count in stalls.most_common(12):
            print(f"{count:4d}x {where}")
    info = loaded["info"]
    g = 1e3 * np.array(gaps) if gaps else np.array([np.nan])
    row = {"project": project, "variant": variant, "particles": info["particles"],
           "solver": info["solver"], "steps": steps, "wall_s": wall,
           "window_step_ms": 1e3 * wall / steps,
           "snapshots_shown": len(shown), "shown_per_s": len(shown) / wall,
           "swaps_per_s": len(swaps) / wall,
           "gap_median_ms": float(np.median(g)), "gap_p95_ms": float(np.percentile(g, 95)),
           "gap_max_ms": float(np.max(g)), "ticks": len(gaps),
           "shown_to_swap_ms": 1e3 * float(np.median(frame_s)) if frame_s else 0.0,
           "paint_ms": 1e3 * float(np.median(paint_s)) if paint_s else 0.0,
           "plotter_paint_ms": 1e3 * float(np.median(plot_s)) if plot_s else 0.0,
           "gui_busy_fraction": (sum(frame_s) + sum(plot_s)) / wall}
    if prof:
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("cumulative").print_stats(25)
        print(f"--- GUI thread profile: {project} ({variant})\n{s.getvalue()}", flush=True)
    win.close()
    app.processEvents()
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--projects", nargs="+", default=DEFAULT_PROJECTS)
    ap.add_argument("--steps", nargs="+", type=int, default=DEFAULT_STEPS,
                    help="steps per project (one number for all, or one per project)")
    ap.add_argument("--variants", nargs="+", default=["before", "after"],
                    choices=["before", "after", "hidden"],
                    help="hidden: the window not shown (no painting): what the worker's "
                         "stepping alone costs the GUI thread")
    ap.add_argument("--no-alone", action="store_true",
                    help="skip the solver-alone timing")
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--stalls", type=float, default=0.0, metavar="MS",
                    help="print where the GUI and worker threads are when a gap passes MS")
    ap.add_argument("--paint-rest", nargs="+", type=float, default=None, metavar="R",
                    help="the 'after' window once per value of main_window.PAINT_REST (the rest "
                         "after a frame, in frames), one after the other")
    ap.add_argument("--switch-interval", type=float, default=None, metavar="S",
                    help="sys.setswitchinterval for the whole run (experiments)")
    ap.add_argument("--before", default=BEFORE_COMMIT, metavar="COMMIT",
                    help="the commit whose GUI is 'before' (default %(default)s)")
    ap.add_argument("--tree", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--csv", default=str(OUT / "gui_event_gaps.csv"))
    args = ap.parse_args(argv)
    steps = args.steps * len(args.projects) if len(args.steps) == 1 else args.steps
    if len(steps) != len(args.projects):
        ap.error("--steps: one number, or one per project")
    if args.tree:                              # a before run: that tree's chipsim
        sys.path.insert(0, args.tree)
        for name in [m for m in sys.modules if m == "chipsim" or m.startswith("chipsim.")]:
            del sys.modules[name]
    OUT.mkdir(parents=True, exist_ok=True)
    if args.switch_interval:
        sys.setswitchinterval(args.switch_interval)
    from PySide6.QtWidgets import QApplication
    app = QApplication.instance() or QApplication([])
    print(f"NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', '(all)')}, "
          f"{os.cpu_count()} CPUs, platform {app.platformName()}", flush=True)
    rows = []
    before = None
    for project, n in zip(args.projects, steps):
        alone = None if args.no_alone else solver_alone(project, n)
        for variant in args.variants:
            if variant == "before":
                if before is None:
                    before = before_tree(args.before)
                row = run_before(before, project, n, args)
            else:
                row = None
            rests = args.paint_rest if variant == "after" and args.paint_rest else [None]
            for rest in rests:
                if variant != "before":
                    if rest is not None:
                        import chipsim.gui.main_window as MW
                        MW.PAINT_REST = rest
                    row = run_window(app, project, n, variant, args.profile, args.stalls)
                    if rest is not None:
                        row["variant"] = f"after(rest {rest:g})"
                row["alone_step_ms"] = alone if alone is not None else float("nan")
                rows.append(row)
                print(f"{project} [{row['variant']}]: {row['particles']:,} particles, {n} steps "
                      f"in {row['wall_s']:.1f} s; gaps median {row['gap_median_ms']:.1f} ms, p95 "
                      f"{row['gap_p95_ms']:.1f} ms, max {row['gap_max_ms']:.0f} ms; "
                      f"{row['window_step_ms'] / row['alone_step_ms'] - 1:+.0%} against the "
                      "solver alone", flush=True)
    if before is not None:
        import shutil
        shutil.rmtree(before, ignore_errors=True)
    cols = ["project", "variant", "particles", "steps", "gap_median_ms", "gap_p95_ms",
            "gap_max_ms", "shown_per_s", "swaps_per_s", "shown_to_swap_ms", "paint_ms", "plotter_paint_ms",
            "gui_busy_fraction", "window_step_ms", "alone_step_ms"]
    head = ("project", "variant", "particles", "steps", "gap med ms", "gap p95 ms",
            "gap max ms", "shown/s", "swaps/s", "to swap ms", "paintGL ms", "plot ms", "frames busy",
            "ms/step win", "ms/step alone")
    print()
    print(" | ".join(head))
    for r in rows:
        print(" | ".join([Path(r["project"]).name, r["variant"], f"{r['particles']:,}",
                          str(r["steps"])] + [f"{r[c]:.1f}" for c in cols[4:9]]
                         + [f"{r[c]:.2f}" for c in cols[9:12]]
                         + [f"{r['gui_busy_fraction']:.0%}"]
                         + [f"{r[c]:.2f}" for c in cols[13:]]))
    with open(args.csv, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"\nwrote {args.csv}")
    bad = [r for r in rows if r["variant"].startswith("after") and not args.tree
           and (r["gap_median_ms"] > 20 or r["gap_p95_ms"] > 100)]
    for r in bad:
        print(f"over the bar (median 20 ms, p95 100 ms): {r['project']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
