"""The seed's MCA cube at rest (seed 7.1.1): speed of the MCA step and the projected full run.

The seed simulated ``projects/mca_cube_rest.json`` (1000 steel automata on a fixed floor of 3380,
stepTime 1e-7 s, 0.1462 s of simulated time, 1.462 million steps) in 12 hours on a 2-core
Core2 Duo laptop. This script times the same scene after the JIT warm-up:

* with the seed's fixed stepTime 1e-7 s, for the solver's kernels chosen automatically (serial
  below ``PARALLEL_MIN_PAIRS`` pairs) and forced serial / parallel (numba threads);
* with the automatic time step (``timeStepMode: "auto"``, courantNumber 0.25, and 0.7 for
  comparison): the step is the same work, only more or fewer of them.

For every row it prints the particle-steps per second (4380 automata x steps / wall time), the
projected wall time of the full 0.1462 s run, the speed-up against the seed's 12 hours and the
largest displacement seen (relative to the radius: the rest test's criterion is 1 %). The goal is
under 30 minutes (24x). ``--full`` also runs the whole 0.1462 s with the fixed step. Writes
``mca_seed_cube.csv`` into ``--out`` (default ``benchmarks/out``). The machine is shared: timings
are noisy; the best of ``--repeat`` timed blocks is used.

    python benchmarks/mca_seed_cube.py [--steps 3000] [--repeat 3] [--full] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numba  # noqa: E402

from chipsim import Simulation  # noqa: E402
from chipsim.solvers.mca import solver as mca_solver  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SIM_TIME = 0.1462            # seed 7.1.1
SEED_HOURS = 12.0
GOAL_MINUTES = 30.0


def make(mode: str, courant: float = 0.25) -> Simulation:
    d = json.loads((ROOT / "projects" / "mca_cube_rest.json").read_text())
    d["timeStepMode"] = mode
    d["courantNumber"] = courant
    return Simulation.from_dict(d)


def timed(sim: Simulation, steps: int, repeat: int) -> float:
    """Best wall time per step [s] over ``repeat`` blocks of ``steps`` steps."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        sim.step(steps)
        best = min(best, (time.perf_counter() - t0) / steps)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=3000, help="steps per timed block")
    ap.add_argument("--repeat", type=int, default=3, help="timed blocks per row (best is used)")
    ap.add_argument("--full", action="store_true", help="also run the full 0.1462 s")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "out"))
    args = ap.parse_args(argv)

    rows = []
    configs = [("fixed 1e-7 s", "fixed", 0.25, None),
               ("fixed 1e-7 s, serial kernels", "fixed", 0.25, 1),
               ("fixed 1e-7 s, parallel kernels", "fixed", 0.25, numba.config.NUMBA_NUM_THREADS),
               ("auto, courant 0.25", "auto", 0.25, None),
               ("auto, courant 0.7", "auto", 0.7, None)]
    print(f"MCA seed cube at rest (seed 7.1.1): numba {numba.__version__}, "
          f"{numba.config.NUMBA_NUM_THREADS} threads, {os.cpu_count()} CPUs, "
          f"load average {os.getloadavg()[0]:.1f}")
    for label, mode, courant, threads in configs:
        sim = make(mode, courant)
        if threads is not None:
            sim.solver.set_threads(threads)
        s = sim.state
        x0 = s.x.copy()
        sim.step(200)                                  # JIT warm-up (compiled kernels cached)
        per_step = timed(sim, args.steps, args.repeat)
        moved = float(np.linalg.norm(s.x - x0, axis=1)[~s.fixed].max() / s.radius[~s.fixed].max())
        dt = sim.dt
        n_steps = SIM_TIME / dt
        projected = n_steps * per_step
        kernels = "parallel" if sim.solver._k is mca_solver._PARALLEL else "serial"
        rows.append(dict(case=label, particles=s.n, free=int((~s.fixed).sum()),
                         pairs=s.pairs["mca"].nnz, kernels=kernels, dt_s=dt,
                         steps_full=round(n_steps), us_per_step=per_step * 1e6,
                         particle_steps_per_s=s.n / per_step, projected_min=projected / 60,
                         speedup_vs_seed=SEED_HOURS * 3600 / projected,
                         max_displacement_per_radius=moved))
    head = (f"{'case':<32} {'kernels':>8} {'dt [s]':>9} {'us/step':>8} {'p-steps/s':>10} "
            f"{'full run':>9} {'vs seed':>8} {'max disp':>9}")
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r['case']:<32} {r['kernels']:>8} {r['dt_s']:>9.3g} {r['us_per_step']:>8.1f} "
              f"{r['particle_steps_per_s']:>10.3g} {r['projected_min']:>7.1f} min "
              f"{r['speedup_vs_seed']:>7.1f}x {100 * r['max_displacement_per_radius']:>8.3f}%")
    print(f"goal: the full run under {GOAL_MINUTES:.0f} min ({SEED_HOURS * 60 / GOAL_MINUTES:.0f}x "
          "the seed's 12 h)")

    if args.full:
        sim = make("fixed")
        s = sim.state
        x0 = s.x.copy()
        t0 = time.perf_counter()
        sim.run(until=SIM_TIME)
        wall = time.perf_counter() - t0
        moved = float(np.linalg.norm(s.x - x0, axis=1)[~s.fixed].max() / 0.00075)
        print(f"full run: {sim.steps} steps, {SIM_TIME} s simulated in {wall / 60:.1f} min "
              f"({SEED_HOURS * 3600 / wall:.1f}x the seed), largest displacement "
              f"{100 * moved:.3f} % of the radius")
        rows.append(dict(case="full run, fixed 1e-7 s", particles=s.n, free=int((~s.fixed).sum()),
                         pairs=s.pairs["mca"].nnz, kernels="auto", dt_s=sim.dt,
                         steps_full=sim.steps, us_per_step=wall / sim.steps * 1e6,
                         particle_steps_per_s=s.n * sim.steps / wall, projected_min=wall / 60,
                         speedup_vs_seed=SEED_HOURS * 3600 / wall,
                         max_displacement_per_radius=moved))

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "mca_seed_cube.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {out / 'mca_seed_cube.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
