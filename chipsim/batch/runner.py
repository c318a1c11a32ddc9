"""One run of a sweep: its own process, its own folder, its ``result.json``.

A sweep task (``execute_run``, run by a Dask worker) starts ``python -m chipsim.batch.runner
RUN_DIR`` as a child process with ``NUMBA_NUM_THREADS`` set, waits for it under a wall-clock
limit and returns the run's result. The child (``run_one``) reads ``RUN_DIR/project.json`` (the
resolved project of the run), builds the scene, runs ``Simulation`` to ``maxSimulationTime``
and writes into the folder:

- ``run.log``: every resolved parameter, the solver's notes, progress lines (and a traceback
  if the run failed);
- what ``chipsim run`` writes for the same project (the recorders of
  ``chipsim.recorders.standard``): ``state_<step>.h5`` (every ``saveIntervall`` steps and at
  the end), ``particles_<step>.vtu`` + ``particles.pvd``, ``series.csv`` (energies,
  displacement, the force on every fixed or rigid body every ``seriesIntervall`` steps),
  ``rigid_forces.csv`` (rigid surfaces), ``forces.csv`` (CUTTING scenes),
  ``frames/frame_<step>.png`` when ``screenshotIntervall`` > 0, and ``run.json``;
- ``result.json`` last, atomically: the completion marker and the metrics (see
  ``chipsim.batch.metrics`` and ``chipsim.recorders.series``).

Status of a run (``result.json["status"]``):
``ok`` finished and stable; ``unstable`` finished early because the run blew up (the blow-up
detector of ``chipsim.simulation``: non-finite positions, a particle moving several diameters per
step, energy growth nothing paid for; the reason is its message) or the energy grew past the
sweep's limit (a result: a re-run would blow up the same way, so it is kept);
``timeout`` stopped at the wall-clock limit; ``error`` the run raised (a message and, in
run.log, the traceback); ``crashed`` the run's process died (a signal, out of memory);
``failed`` the task itself was lost (its Dask worker died). Only ``ok`` and ``unstable`` count
as finished; a folder without ``result.json`` (a run killed mid-way) or with any other status is
run again by the next invocation of the sweep.

Running each simulation in a child process keeps a crash, a memory blow-up or a hang inside a
compiled kernel from taking its Dask worker (and the other runs) down: the task kills the child
after ``timeout + KILL_GRACE`` seconds. The child stops itself at ``timeout`` (checked after
every step, a recorder of the run) and when its parent goes away.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import socket
import subprocess
import sys
import time
import traceback
from pathlib import Path

from chipsim.batch import metrics as M

OK, UNSTABLE, TIMEOUT, ERROR, CRASHED, FAILED = ("ok", "unstable", "timeout", "error",
                                                 "crashed", "failed")
FINISHED = (OK, UNSTABLE)
#: sample energies, displacement and the body forces every this many steps (the default of
#: the key seriesIntervall, which decides)
MONITOR_EVERY = 20
#: seconds after the soft limit before the task kills a run's process
KILL_GRACE = 30.0
#: a progress line in run.log at most this often [s]
LOG_EVERY = 5.0

RESULT = "result.json"
RUNNING = "running.json"
PROJECT = "project.json"
LOG = "run.log"
SERIES = "series.csv"
RUN_JSON = "run.json"
_OUTPUT_PATTERNS = ("state_*.h5", "particles_*.vtu", "particles.pvd", "frames/frame_*.png",
                    "frames/frames*.mp4", SERIES, "rigid_forces.csv", "forces.csv", RUN_JSON,
                    RESULT, RUNNING, ".*.tmp-*")


def clean_run_folder(run_dir: Path) -> None:
    """Remove what an earlier attempt wrote (all but project.json and run.log)."""
    for pattern in _OUTPUT_PATTERNS:
        for p in run_dir.glob(pattern):
            if p.is_file():
                p.unlink()


def read_result(run_dir) -> dict | None:
    """The run's result.json, or None when there is none (or it cannot be read)."""
    path = Path(run_dir) / RESULT
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def write_result(run_dir, result: dict) -> None:
    from chipsim.io.atomic import atomic_write_text
    atomic_write_text(Path(run_dir) / RESULT,
                      json.dumps(M.finite_or_none(result), indent=2, allow_nan=False) + "\n")


# ----------------------------------------------------------------------------------------------
# the run itself (in the child process)
# ----------------------------------------------------------------------------------------------

class _Watch:
    """A sweep run's own recorder: stops it when the process that started it went away
    (status "failed"), and logs a progress line every ``LOG_EVERY`` seconds."""

    def __init__(self, log, until, series):
        self.log, self.until, self.series = log, until, series

    def start(self, sim) -> None:
        self.parent = os.getppid()
        self.t0 = self.last = time.perf_counter()

    def after_step(self, sim):
        from chipsim.recorders import Stop
        if sim.steps % 10:
            return None
        if os.getppid() != self.parent:
            return Stop(FAILED, "the process that started the run went away")
        now = time.perf_counter()
        if now - self.last > LOG_EVERY:
            self.last = now
            self.log(f"progress: step {sim.steps}, t = {sim.time:.6g} of {self.until:g} s, "
                     f"dt {sim.dt:.3g} s, energy growth {self.series.growth:.3g}, "
                     f"{now - self.t0:.1f} s wall")
        return None

    def finish(self, sim) -> dict:
        return {}


def run_one(run_dir, digest: str = "", timeout: float = math.inf,
            energy_limit: float = 10.0, monitor_every: int | None = None, log=print) -> dict:
    """Run ``run_dir/project.json`` to its maxSimulationTime; write the outputs; return result.

    The outputs come from the recorders ``chipsim run`` attaches (``chipsim.recorders.standard``),
    plus the sweep's limits: the energy growth (``energy_limit``, status "unstable") and the
    wall-clock ``timeout`` (status "timeout"). ``monitor_every`` overrides ``seriesIntervall``.
    """
    import numba

    from chipsim import __version__
    from chipsim.errors import ChipSimError, SimulationError
    from chipsim.project import load_project
    from chipsim.recorders import Series, WallClock, run_info, standard
    from chipsim.simulation import Simulation

    run_dir = Path(run_dir)
    start = time.perf_counter()
    result = {"status": ERROR, "stable": None, "reason": "", "hash": digest,
              "run": run_dir.name, "chipsim_version": __version__, "host": socket.gethostname(),
              "numba_threads": numba.get_num_threads(), "energy_growth_limit": energy_limit,
              "wall_timeout": timeout if math.isfinite(timeout) else None}
    try:
        spec = load_project(run_dir / PROJECT)
        sim = Simulation.from_spec(spec)
        st = sim.state
        for line in spec.describe() + [f"note: {n}" for n in sim.notes]:
            log(line)
        until = spec["maxSimulationTime"]
        result.update(solver=sim.solver.name, notes=list(sim.notes), particles=st.n,
                      particles_fixed=int(st.fixed.sum()), until=until)
        recorders = standard(sim, run_dir, energy_limit=energy_limit)
        series = next(r for r in recorders if isinstance(r, Series))
        if monitor_every is not None:
            series.every = max(int(monitor_every), 1)
        if math.isfinite(timeout):
            recorders.add(WallClock(timeout, until, t0=start))
        recorders.add(_Watch(log, until, series))

        status, stable = OK, True
        try:
            sim.run(until=until, recorders=recorders)
        except SimulationError as err:
            sim.stop = None
            status, stable = UNSTABLE, False
            result["reason"] = str(err)
        if sim.stop is not None:
            status = sim.stop.status
            stable = False if status == UNSTABLE else None
            result["reason"] = sim.stop.reason
        summary = dict(sim.summary)
        growth = summary["energy_growth_paid"]
        if status == OK and not growth <= energy_limit:
            status, stable = UNSTABLE, False
            result["reason"] = (f"energy grew by {growth:.3g} times its scale "
                                f"{summary['energy_scale']:.3g} J plus the "
                                f"{summary['energy_put_in']:.3g} J put in (limit "
                                f"{energy_limit:g}) by the end")
        for note in (summary.get("frames_note"),):
            if note:
                log(f"note: {note}")
        wall = time.perf_counter() - start
        info = run_info(sim, run_dir / PROJECT, 0, wall, summary, status=status,
                        reason=result["reason"])
        from chipsim.io.atomic import atomic_write_text
        atomic_write_text(run_dir / RUN_JSON,
                          json.dumps(M.finite_or_none(info), indent=2, allow_nan=False) + "\n")
        result.update(summary)
        result.update(
            status=status, stable=stable, steps=sim.steps, time=sim.time, dt_last=sim.dt,
            wall_seconds=wall, steps_per_second=sim.steps / wall if wall > 0 else None)
        log(f"{status}: {sim.steps} steps to t = {sim.time:.6g} s in {wall:.2f} s wall"
            + (f" ({result['reason']})" if result["reason"] else ""))
    except ChipSimError as err:
        result.update(status=ERROR, reason=str(err))
        log(f"error: {err}")
    except Exception as err:                              # noqa: BLE001 - recorded, not hidden
        result.update(status=ERROR, reason=f"{type(err).__name__}: {err}")
        log(traceback.format_exc())
    result.setdefault("wall_seconds", time.perf_counter() - start)
    write_result(run_dir, result)
    return result


def main(argv=None) -> int:
    """Child entry point: ``python -m chipsim.batch.runner RUN_DIR [--hash H] ...``."""
    ap = argparse.ArgumentParser(prog="python -m chipsim.batch.runner")
    ap.add_argument("run_dir")
    ap.add_argument("--hash", default="")
    ap.add_argument("--timeout", type=float, default=math.inf)
    ap.add_argument("--energy-limit", type=float, default=10.0)
    args = ap.parse_args(argv)
    run_dir = Path(args.run_dir)
    clean_run_folder(run_dir)
    from chipsim.io.atomic import atomic_write_text
    atomic_write_text(run_dir / RUNNING, json.dumps(
        {"pid": os.getpid(), "host": socket.gethostname(), "started": time.time()}))

    def log(line):
        print(line, flush=True)

    result = run_one(run_dir, args.hash, args.timeout, args.energy_limit, log=log)
    (run_dir / RUNNING).unlink(missing_ok=True)
    return 0 if result["status"] in FINISHED else 1


# ----------------------------------------------------------------------------------------------
# the task (in a Dask worker)
# ----------------------------------------------------------------------------------------------

def _my_host() -> str | None:
    try:
        from distributed import get_worker
        address = get_worker().address
    except (ImportError, ValueError):
        return None
    return address.split("://", 1)[-1].rsplit(":", 1)[0]


def execute_run(run_dir: str, digest: str, timeout: float, energy_limit: float,
                threads=1) -> dict:
    """Run one sweep run in a child process and return its result (also in result.json).

    ``threads``: numba threads for the run, an int, or a dict worker host -> threads (what
    ``chipsim.batch.sweep`` computes for an existing cluster); 1 for hosts not listed.
    """
    run_dir = Path(run_dir)
    if isinstance(threads, dict):
        threads = threads.get(_my_host(), 1)
    threads = max(1, int(threads))
    (run_dir / RESULT).unlink(missing_ok=True)
    env = dict(os.environ)
    env.update(NUMBA_NUM_THREADS=str(threads), OMP_NUM_THREADS=str(threads),
               OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    cmd = [sys.executable, "-m", "chipsim.batch.runner", str(run_dir), "--hash", digest,
           "--energy-limit", repr(float(energy_limit))]
    if math.isfinite(timeout):
        cmd += ["--timeout", repr(float(timeout))]
    start = time.perf_counter()
    with open(run_dir / LOG, "w", encoding="utf-8") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env,
                                stdin=subprocess.DEVNULL)
        try:
            rc = proc.wait(timeout=timeout + KILL_GRACE if math.isfinite(timeout) else None)
            killed = False
        except subprocess.TimeoutExpired:
            proc.kill()
            rc = proc.wait()
            killed = True
        except BaseException:
            proc.kill()
            proc.wait()
            raise
    result = read_result(run_dir)
    if result is not None and result.get("hash") == digest and not killed:
        return result
    wall = time.perf_counter() - start
    tail = _tail(run_dir / LOG)
    if killed:
        result = {"status": TIMEOUT, "reason": f"killed after {wall:.0f} s: no step finished "
                                               f"within the limit of {timeout:g} s + "
                                               f"{KILL_GRACE:g} s"}
    else:
        how = f"signal {-rc}" if rc < 0 else f"exit code {rc}"
        result = {"status": CRASHED, "reason": f"the run process ended with {how} without a "
                                               f"result" + (f"; last output: {tail}" if tail
                                                            else "")}
    result.update(stable=None, hash=digest, run=run_dir.name, host=socket.gethostname(),
                  numba_threads=threads, wall_seconds=wall)
    write_result(run_dir, result)
    return result


def _tail(path: Path, n: int = 3) -> str:
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").strip().splitlines()
    except OSError:
        return ""
    return " | ".join(lines[-n:])[-400:]


if __name__ == "__main__":
    sys.exit(main())
