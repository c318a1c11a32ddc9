"""SPH throughput in particle-steps per second (moving particles x steps / wall seconds), on the
problems of the PySPH peer benchmark (../shared/peer/run_pysph_peer.sh):

- ``plate``: the 2D oscillating plate (Gray, Monaghan & Swift 2001) at dx = 2 mm, h = 1.3 dx
  (PySPH: 1386 plate particles, 11 across the thickness, clamp sandwiched by walls; ours: 10
  across, 1000 moving + 250 clamp), 5000 steps (``--plate-steps``);
- ``dambreak``: the 2D dam break of PySPH's ``dam_break_2d`` (column 1 x 2 m, tank 4 x 4 m,
  dx = 0.03 m, h = 1.3 dx, c0 = 10 sqrt(2 g 2 m), alpha 0.1): ours 34 x 68 = 2312 fluid
  particles (PySPH 2278) with one layer of boundary particles, up to t = 0.8 s as PySPH;
- ``cube3d``: a free 3D elastic cube (corotated, ~100k particles) with a twisting velocity field,
  200 steps (no peer run).

Each problem runs once untimed for the JIT cache, then timed. Prints the table and writes
``sph_throughput.csv``. Compare with the peer in the same session (the machine is shared):

    OMP_WAIT_POLICY=PASSIVE NUMBA_NUM_THREADS=2 python benchmarks/sph_throughput.py
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "physics"))

import sph_cases as S  # noqa: E402


def plate(steps, vf=0.05, alpha=0.1):
    return S.plate(spacing=0.002, h_factor=1.3, vf=vf, artificialViscosityAlpha=alpha), \
        dict(steps=steps)


def dambreak():
    s = 0.03
    a = 34 * s
    vref = math.sqrt(2 * 9.81 * 2 * a)
    sim = S.tank(134 * s, 134 * s, a, 2 * a, s, 10.0 * vref)
    return sim, dict(until=0.8)


def cube3d(n_side=46, steps=200):
    s = 1e-3
    L = n_side * s
    d = {"sceneType": "SPH_BODIES", "dimension": 3, "smoothingLength": 2.6 * s,
         "bodies": [{"name": "cube", "material": "M",
                     "geometry": {"box": {"center": [0.0, 0.0, 0.0], "size": [L, L, L]}}}]}
    d.update(S.material("M", "Steel", 7850.0, 200e9, 0.29, s))

    def twist(x, st):
        w = 0.5 * (x[:, 1] / L)                  # twist rate grows along y [1/s * m]
        return np.stack([-w * x[:, 2] * 100, 0 * w, w * x[:, 0] * 100], 1)

    return S.sim_with_velocity(d, twist), dict(steps=steps)


def timed(sim, budget):
    free = int((~sim.state.fixed).sum())
    t0 = time.perf_counter()
    if "steps" in budget:
        sim.run(steps=budget["steps"])
    else:
        sim.run(until=budget["until"])
    wall = time.perf_counter() - t0
    return free, sim.steps, wall


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="plate,dambreak,cube3d")
    ap.add_argument("--plate-steps", type=int, default=5000)
    ap.add_argument("--cube-side", type=int, default=46)
    ap.add_argument("--out", default=os.path.join("out", "benchmarks"))
    a = ap.parse_args(argv)
    import numba
    print(f"numba threads {numba.get_num_threads()}, OMP_WAIT_POLICY="
          f"{os.environ.get('OMP_WAIT_POLICY', '(default)')}, load average "
          + ", ".join(f"{v:.1f}" for v in os.getloadavg()))
    makers = {"plate": lambda: plate(a.plate_steps), "dambreak": dambreak,
              "cube3d": lambda: cube3d(a.cube_side)}
    rows = []
    for name in a.only.split(","):
        warm, _ = makers[name]()
        warm.run(steps=20)                          # JIT cache load
        sim, budget = makers[name]()
        free, steps, wall = timed(sim, budget)
        rows.append(dict(problem=name, moving=free, total=sim.state.n, steps=steps, wall_s=wall,
                         particle_steps_per_s=free * steps / wall,
                         threads=numba.get_num_threads()))
        r = rows[-1]
        print(f"{name:<9} moving {free:>7d} total {sim.state.n:>7d} steps {steps:>6d} "
              f"wall {wall:>8.2f} s  {r['particle_steps_per_s']:>11.0f} particle-steps/s",
              flush=True)
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "sph_throughput.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
