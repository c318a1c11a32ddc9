"""Command line: ``chipsim info|run ...``.

User errors (a bad project file, a foreign state file) print one clear message and exit with
code 2; there is no traceback for them. A run that blows up (``chipsim.simulation``'s blow-up
detector: non-finite positions, a particle moving several diameters per step, energy growth
nothing paid for) stops with one line, ``chipsim: unstable: the run blew up at step ...``, after
writing its files (``run.json`` with status "unstable"), and exits with code 3
(``EXIT_UNSTABLE``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from chipsim import __version__
from chipsim.errors import ChipSimError

#: exit code of ``chipsim run`` when the run blew up
EXIT_UNSTABLE = 3


def _bbox(x):
    return x.min(axis=0).tolist(), x.max(axis=0).tolist()


def cmd_info(args) -> int:
    import numpy as np

    from chipsim.generator.scenes import available_memory, build_scene, check_memory
    from chipsim.neighbors import find_pairs
    from chipsim.project import load_project
    from chipsim.simulation import Simulation

    spec = load_project(args.project)
    est = check_memory(spec, force=args.force)
    scene = build_scene(spec, force=args.force)
    st = scene.state
    print(f"project      {args.project}")
    print(f"scene        {spec.scene_type}, {spec.dim}D, lattice {spec['samplingLattice']}")
    print(f"particles    {st.n:,} ({int(st.fixed.sum()):,} fixed, "
          f"{int(st.boundary.sum()):,} boundary)")
    print("bodies       name         role       material      particles")
    for line in scene.summary():
        print(f"             {line}")
    print("materials    name         particles  sample distance")
    for k, name in enumerate(st.material_names):
        print(f"             {name:<12} {int((st.material == k).sum()):>9,d}  "
              f"{spec.sample_distance(name):g} m")
    lo, hi = _bbox(st.x)
    print(f"bounding box [{', '.join(f'{v:.6g}' for v in lo)}] .. "
          f"[{', '.join(f'{v:.6g}' for v in hi)}] m")
    h = spec["smoothingLength"]
    i, j = find_pairs(st.x, h)
    counts = np.bincount(np.concatenate([i, j]), minlength=st.n) if st.n else np.zeros(0)
    print(f"neighbours   within h = {h:g} m: min {counts.min()}, mean {counts.mean():.1f}, "
          f"max {counts.max()} ({i.size:,} pairs)")
    sim = Simulation(spec, st, bodies=scene.bodies)
    stable = sim.solver.stable_dt(st)
    print(f"time step    {sim.dt:.4g} s ({spec['timeStepMode']}; stable bound {stable:.4g} s, "
          f"signal speed {sim.solver.speed:.5g} m/s)")
    print(f"memory       about {est['bytes'] / 2**20:,.1f} MiB estimated "
          f"({available_memory() / 2**30:.1f} GiB available)")
    for note in sim.notes:
        print(f"note         {note}")
    return 0


def cmd_run(args) -> int:
    """Run a project headless through the one run pipeline (``chipsim.recorders.standard``:
    the same recorders and files as a sweep run), with a progress bar."""
    from tqdm import tqdm

    from chipsim.errors import SimulationError
    from chipsim.recorders import run_info, standard
    from chipsim.simulation import Simulation

    if args.resume:
        sim = Simulation.load(args.resume)
        source = args.resume
    else:
        if not args.project:
            raise ChipSimError("chipsim run: give a PROJECT file or --resume STATE")
        sim = Simulation.from_file(args.project, force=args.force)
        source = args.project
    spec = sim.spec
    out = Path(args.out or Path("out") / Path(source).stem)
    out.mkdir(parents=True, exist_ok=True)
    # --until overrides maxSimulationTime; --steps N stops early at maxSimulationTime too (as
    # the GUI's "run N steps" and sweeps do)
    until = args.until if args.until is not None else spec["maxSimulationTime"]

    log_lines = spec.describe() + [f"note: {n}" for n in sim.notes]
    (out / "run.log").write_text("\n".join(log_lines) + "\n")
    if not args.quiet:
        for line in log_lines:
            print(line)

    from chipsim.render.offscreen import parse_size
    recorders = standard(sim, out, resume=bool(args.resume), save_every=args.save_every,
                         frames_every=args.frames_every, frame_size=parse_size(args.frame_size),
                         renderer=args.renderer, color_by=args.color_by,
                         strict_frames=args.frames_every is not None)
    start_wall = time.perf_counter()
    start_step = sim.steps
    bar = tqdm(total=until, disable=args.quiet, unit="s sim", mininterval=0.5,
               bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} s [{elapsed}<{remaining}]"
                          "{postfix}", desc="run", initial=sim.time)

    def progress(s):
        if s.steps % 50 == 0 or s.reached(until):
            elapsed = time.perf_counter() - start_wall
            rate = (s.steps - start_step) / elapsed if elapsed > 0 else 0.0
            bar.update(min(s.time, until) - bar.n)
            bar.set_postfix_str(f"step {s.steps}, {rate:,.0f} steps/s, dt {s.dt:.3g} s",
                                refresh=False)
        return False

    status, reason, error = "ok", "", None
    try:
        sim.run(until=until, steps=args.steps, callback=progress, recorders=recorders)
    except SimulationError as err:
        status, reason, error = "unstable", str(err), err
    finally:
        bar.close()
    frames = next((r for r in recorders if type(r).__name__ == "Frames"), None)
    if frames is not None:
        for note in frames.notes:
            print(f"chipsim: {note}", file=sys.stderr)
    wall = time.perf_counter() - start_wall
    summary = dict(sim.summary)
    run = run_info(sim, source, start_step, wall, summary, status=status, reason=reason)
    from chipsim.batch.metrics import finite_or_none
    from chipsim.io.atomic import atomic_write_text
    atomic_write_text(out / "run.json", json.dumps(finite_or_none(run), indent=2))
    if error is not None:
        line = " ".join(str(error).split())
        print(f"chipsim: unstable: {line} (files so far in {out})", file=sys.stderr)
        return EXIT_UNSTABLE
    saved = run["state_files"]
    print(f"ran {run['steps']} steps to t = {sim.time:.6g} s in {wall:.2f} s wall "
          f"({sim.state.n:,} particles)")
    extra = [name for name in ("series.csv", "rigid_forces.csv", "forces.csv")
             if (out / name).exists()]
    print(f"outputs in {out.resolve()}: run.json, run.log, {len(saved)} state file(s) "
          f"(latest {saved[-1]}), VTK series particles.pvd"
          + "".join(f", {name}" for name in extra))
    if frames is not None and frames.line:
        print(f"frames: {frames.line}")
    if "cutting" in run:
        c = run["cutting"]
        print(f"cutting: {c['cut_length']:.3g} mm of cut, F'c {c['cutting_force']:.4g} N/mm, "
              f"F't {c['thrust_force']:.4g} N/mm, chip {c['chip_thickness']:.3g} mm "
              f"(ratio {c['chip_ratio']:.3g}, shear angle {c['shear_angle']:.3g} deg), peak "
              f"{c['peak_temperature']:.4g} K (forces.csv; run.json \"cutting\")")
    return 0


def cmd_gui(args) -> int:
    from chipsim.extras import require
    require("gui", "chipsim gui")
    from chipsim.gui.main_window import run_gui  # Qt and OpenGL only here

    return run_gui(project=args.project, steps=args.steps, screenshot=args.screenshot,
                   renderer=args.renderer, color_by=args.color_by, size=args.size,
                   whole_window=args.whole_window, plotter=args.plotter)


def cmd_sweep(args) -> int:
    from chipsim.batch import load_sweep, run_sweep
    from chipsim.extras import require
    if not args.generate_only:
        require("sweep", "chipsim sweep")

    sweep = load_sweep(args.sweep)
    out = Path(args.out or Path("out") / Path(args.sweep).stem)
    outcome = run_sweep(sweep, out, workers=args.workers, scheduler=args.scheduler,
                        generate_only=args.generate_only, timeout=args.timeout,
                        metric=args.metric)
    if outcome.failed:
        print(f"chipsim: {len(outcome.failed)} run(s) did not finish; run the sweep again to "
              f"retry them", file=sys.stderr)
        return 1
    return 0


def cmd_plot(args) -> int:
    from chipsim.extras import require
    require("plot", "chipsim plot")
    from chipsim.analysis.plots import plot_run
    out = Path(args.outdir)
    if not out.is_dir():
        raise ChipSimError(f"chipsim plot: {out}: not a folder (give the --out folder of a run)")
    written = plot_run(out)
    if not written:
        raise ChipSimError(f"chipsim plot: {out}: no forces.csv and no state_*.h5 to draw")
    for p in written:
        print(f"wrote {p}")
    return 0


def cmd_docs(args) -> int:
    from chipsim.docs import write_reference
    path = write_reference(args.output)
    print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="chipsim", description=__doc__.splitlines()[0])
    ap.add_argument("--version", action="version", version=f"chipsim {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("info", help="particle counts, bounding box, neighbours, dt, memory")
    p.add_argument("project")
    p.add_argument("--force", action="store_true", help="build even if memory looks short")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("run", help="run a project headless, writing states, VTK and run.json")
    p.add_argument("project", nargs="?")
    p.add_argument("--until", type=float, help="simulated end time [s] (default maxSimulationTime)")
    p.add_argument("--steps", type=int, help="number of steps")
    p.add_argument("--out", help="output folder (default out/<project name>)")
    p.add_argument("--save-every", type=int, help="state + VTK file every N steps")
    p.add_argument("--resume", metavar="STATE", help="continue from an HDF5 state file")
    p.add_argument("--force", action="store_true", help="run even if memory looks short")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no parameter log")
    p.add_argument("--frames-every", type=int, metavar="N",
                   help="render a PNG frame offscreen every N steps into OUT/frames, plus an "
                        "mp4 if imageio-ffmpeg is installed (default screenshotIntervall)")
    p.add_argument("--frame-size", default="1280x720", metavar="WxH", help="frame size in pixels")
    p.add_argument("--renderer", choices=("auto", "modern", "legacy"), default="auto",
                   help="frame renderer: GLSL sprites or OpenGL 1.4 points")
    p.add_argument("--color-by", metavar="FIELD", help="colour frames by an attribute "
                   "(material, speed, velocity, acceleration, force, density, pressure, ...)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("gui", help="the desktop application (Qt window, OpenGL view)")
    p.add_argument("project", nargs="?", help="project file (JSON), state file (HDF5, "
                   "e.g. out/run/state_00030000.h5) or output folder to replay (its state "
                   "files and frames on a time slider) to open")
    p.add_argument("--steps", type=int, help="scripted: run N steps, then save --screenshot "
                   "and exit")
    p.add_argument("--screenshot", metavar="FILE", help="scripted: save a PNG and exit")
    p.add_argument("--renderer", choices=("auto", "modern", "legacy"), default="auto",
                   help="auto: GLSL sprites when the context has GL 2.1, else GL 1.4 points")
    p.add_argument("--color-by", metavar="FIELD", help="attribute to colour by")
    p.add_argument("--size", metavar="WxH", help="size of the render view in pixels")
    p.add_argument("--whole-window", action="store_true",
                   help="with --screenshot: capture the whole window, not only the view")
    p.add_argument("--plotter", action="store_true", help="show the plotter panel")
    p.set_defaults(func=cmd_gui)

    p = sub.add_parser("sweep", help="run a parameter sweep (local Dask cluster or --scheduler)")
    p.add_argument("sweep", help="sweep file (JSON): base project and the values to try")
    p.add_argument("--out", help="output folder (default out/<sweep name>)")
    p.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="submit to an existing Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--generate-only", action="store_true",
                   help="write the runs' project files without running them")
    p.add_argument("--timeout", type=float, help="wall-clock limit per run [s] "
                   "(default: the sweep file's runTimeout, else 3600)")
    p.add_argument("--metric", help="metric to plot (default: the sweep file's, else "
                   "max_displacement)")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("plot", help="draw a run's force history and field pictures (PNG)")
    p.add_argument("outdir", help="the output folder of a run (chipsim run --out)")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("docs", help="write the project-file reference (docs/project-files.md)")
    p.add_argument("--output", default="docs/project-files.md")
    p.set_defaults(func=cmd_docs)
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ChipSimError as err:
        print(f"chipsim: error: {err}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print("chipsim: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
