"""Frame rate of the particle view, and GUI responsiveness while a large scene steps.

    xvfb-run -a -s "-screen 0 1920x1080x24" .venv/bin/python benchmarks/render_fps.py
    ... render_fps.py --sizes 1e5 1e6 --frames 20 --view 1280x720 --no-gui-run

Part 1 (render): a block of N particles (cubic lattice, radius 0.5 mm, coloured by speed)
in the real GLView widget, for each renderer and shading, with the particles buried inside the
block culled (the default, ``RenderSettings.cull_hidden``) and without culling:
  draw fps    - camera moves only: paintGL with the buffers already uploaded
  update ms   - a new snapshot: render data (clip, colours) + VBO upload + draw
Each frame is finished with glFinish, so the times are llvmpipe's real work, not queued calls.

Part 2 (GUI run): the main window steps an MCA block scene of about N particles in its worker
thread for a few seconds; a 10 ms QTimer in the GUI thread records the gaps between its ticks
(event-loop latency), and the time from Stop to the worker's halt is measured.

Prints tables and writes benchmarks/out/render_fps.csv and benchmarks/out/gui_run.csv.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
OUT = ROOT / "benchmarks" / "out"


def block_snapshot(n: int):
    from chipsim.snapshot import Snapshot
    from chipsim.state import State
    k = int(round(n ** (1 / 3)))
    spacing = 1e-3
    axis = np.arange(k) * spacing
    pts = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), -1).reshape(-1, 3)
    st = State.allocate(len(pts), 3, ["Steel"])
    st.x[:] = pts
    st.radius[:] = 0.5 * spacing
    st.m[:] = 1.0
    st.rho[:] = 7850.0
    st.v[:, 1] = -pts[:, 1]                       # a speed gradient to colour
    return Snapshot.from_state(st, search_radius=2 * spacing)


def frame_ms(view) -> float:
    """Render one frame now (into the widget's framebuffer) and return paintGL's time [ms],
    glFinish included."""
    view.grab_image()
    return view.last_frame_ms


def bench_render(app, sizes, frames, wh):
    from chipsim.gui.gl_widget import GLView
    rows = []
    view = GLView("modern")
    view.finish_each_frame = True
    view.setFixedSize(*wh)
    view.show()
    for _ in range(20):
        app.processEvents()
        time.sleep(0.02)
    info = None
    for n in sizes:
        snap = block_snapshot(n)
        for kind, shading, cull in (("modern", "lit", True), ("modern", "lit", False),
                                    ("modern", "flat", True), ("legacy", "lit", True),
                                    ("legacy", "lit", False)):
            view.set_renderer(kind)
            info = view.gl
            view.update_settings(attribute="speed", shading=shading, cull_hidden=cull)
            view.set_snapshot(snap, refit=True)
            # update: rebuild + upload + draw
            updates = []
            for _ in range(3):
                view.set_snapshot(snap)
                updates.append(1e-3 * frame_ms(view))
            draws = []
            for _ in range(frames):
                view.camera.rotate(3.0, 0.0)
                draws.append(1e-3 * frame_ms(view))
                app.processEvents()
            draw = float(np.median(draws))
            row = {"particles": snap.n, "drawn": view.data.count, "renderer": kind,
                   "shading": shading, "cull_hidden": cull,
                   "view": f"{wh[0]}x{wh[1]}", "draw_ms": 1e3 * draw, "draw_fps": 1.0 / draw,
                   "update_ms": 1e3 * float(np.median(updates)),
                   "gl_renderer": info.get("renderer", ""), "gl_version": info.get("version", "")}
            rows.append(row)
            print(f"{snap.n:>9,d}  {kind:<7} {shading:<5} {'culled' if cull else 'all   '} "
                  f"{view.data.count:>9,d} drawn  draw {row['draw_ms']:8.1f} ms "
                  f"({row['draw_fps']:6.2f} fps)   new snapshot {row['update_ms']:8.1f} ms",
                  flush=True)
    view.close()
    return rows


def bench_gui_run(app, n, seconds):
    from PySide6.QtCore import QTimer

    from chipsim.gui.main_window import MainWindow
    side = (n / 1.2) ** (1 / 3) * 1e-3          # block + floor of about n particles at 1 mm
    project = {"sceneType": "MCA_BLOCK", "timeStepMode": "fixed", "stepTime": 1e-6,
               "blockDimensions": [side, side, side], "blockPosition": [0.0, side, 0.0],
               "floorDimensions": [1.1 * side, 0.15 * side, 1.1 * side],
               "sampleDistanceTable": [{"material": "Steel", "value": 0.001},
                                       {"material": "Floor", "value": 0.001}]}
    from PySide6.QtCore import QSettings
    win = MainWindow(settings=QSettings(str(OUT / "bench.ini"), QSettings.Format.IniFormat))
    win.view.setFixedSize(1024, 640)
    win.show()
    loaded = {}
    win.project_loaded.connect(lambda info: loaded.setdefault("info", info))
    win.error_shown.connect(lambda title, msg: loaded.setdefault("error", f"{title}: {msg}"))
    t0 = time.perf_counter()
    win.open_project(project)
    while "info" not in loaded:
        if "error" in loaded:
            win.close()
            raise RuntimeError(loaded["error"])
        app.processEvents()
        time.sleep(0.005)
        if time.perf_counter() - t0 > 600:
            raise RuntimeError("project did not load")
    load_s = time.perf_counter() - t0
    gaps, last = [], [time.perf_counter()]

    def tick():
        now = time.perf_counter()
        gaps.append(now - last[0])
        last[0] = now

    shown = []
    win.snapshot_shown.connect(lambda s: shown.append((time.perf_counter(), s.step)))
    timer = QTimer()
    timer.timeout.connect(tick)
    timer.start(10)
    win.start()
    t_start = time.perf_counter()
    while time.perf_counter() - t_start < seconds:
        app.processEvents()
        time.sleep(0.001)
    steps_before = win.worker.sim.steps
    t_stop = time.perf_counter()
    win.stop()
    while win._running:
        app.processEvents()
        time.sleep(0.001)
    stop_s = time.perf_counter() - t_stop
    timer.stop()
    gaps = np.array(gaps[1:])
    steps = win.worker.sim.steps
    row = {"particles": loaded["info"]["particles"], "load_s": load_s, "seconds": seconds,
           "steps": steps, "step_ms": 1e3 * seconds / max(steps_before, 1),
           "snapshots_shown": len(shown), "shown_per_s": len(shown) / seconds,
           "gap_median_ms": 1e3 * float(np.median(gaps)),
           "gap_p95_ms": 1e3 * float(np.percentile(gaps, 95)),
           "gap_max_ms": 1e3 * float(gaps.max()), "stop_ms": 1e3 * stop_s,
           "steps_after_stop": win.worker.steps_after_stop}
    row["solver"] = loaded["info"]["solver"]
    print(f"{row['particles']:>9,d} particles ({row['solver']}): load {load_s:.1f} s, "
          f"{steps} steps in {seconds:.0f} s ({row['step_ms']:.0f} ms/step), "
          f"{len(shown)} frames shown; "
          f"event-loop gap median {row['gap_median_ms']:.0f} ms, p95 {row['gap_p95_ms']:.0f} "
          f"ms, max {row['gap_max_ms']:.0f} ms; stop took {row['stop_ms']:.0f} ms "
          f"({row['steps_after_stop']} step(s) begun after it)", flush=True)
    win.close()
    return row


def write_csv(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {path}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", type=float, default=[1e5, 1e6])
    ap.add_argument("--frames", type=int, default=15, help="timed camera-move frames per case")
    ap.add_argument("--view", default="1280x720", help="view size WxH")
    ap.add_argument("--gui-seconds", type=float, default=8.0)
    ap.add_argument("--no-gui-run", action="store_true", help="skip part 2")
    args = ap.parse_args(argv)
    if not os.environ.get("DISPLAY"):
        print("needs an X display: run under xvfb-run", file=sys.stderr)
        return 2
    from PySide6.QtWidgets import QApplication
    app = QApplication.instance() or QApplication(["render_fps"])
    wh = tuple(int(v) for v in args.view.split("x"))
    sizes = [int(s) for s in args.sizes]
    print(f"render, view {wh[0]} x {wh[1]}")
    rows = bench_render(app, sizes, args.frames, wh)
    print(f"OpenGL: {rows[0]['gl_renderer']}, {rows[0]['gl_version']}; "
          f"{os.cpu_count()} CPU cores")
    write_csv(OUT / "render_fps.csv", rows)
    if not args.no_gui_run:
        print("GUI run (worker thread stepping the project's solver)")
        grows = [bench_gui_run(app, n, args.gui_seconds) for n in sizes]
        write_csv(OUT / "gui_run.csv", grows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
