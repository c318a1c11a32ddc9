"""Longer runs of the seed's SPH scenes shipped in projects/ (seed 7.2.1-7.2.3, 7.4.2).

For each scene: particles, steps, simulated time, wall time, the energy at the start and the
end, the largest speed, bonds broken (seed model) and, for the vessel, the fraction of the water
still inside the vessel. ``--steps`` caps the steps per scene (default: the whole drop for the
wedge and the vessel, 1e5 steps for the resting cube, 2e4 for the cutting scene).

    OMP_WAIT_POLICY=PASSIVE python benchmarks/sph_scenes.py [--scale 1.0] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))

from chipsim import Simulation  # noqa: E402

SCENES = [("sph_cube_rest", dict(steps=100_000)),
          ("sph_cube_wedge", dict(until=0.35)),
          ("sph_liquid_vessel", dict(until=0.3)),
          ("sph_cutting", dict(steps=20_000))]


def run_scene(name, budget, scale):
    sim = Simulation.from_file(os.path.join(HERE, "..", "projects", f"{name}.json"))
    st = sim.state
    free = ~st.fixed
    e0 = sim.energy()["total"]
    x_start = st.x.copy()
    t0 = time.perf_counter()
    if "steps" in budget:
        sim.run(steps=int(budget["steps"] * scale))
    else:
        sim.run(until=budget["until"] * scale)
    wall = time.perf_counter() - t0
    e = sim.energy()
    row = dict(scene=name, particles=st.n, moving=int(free.sum()), steps=sim.steps,
               time_s=sim.time, wall_s=wall, energy_start=e0, energy_end=e["total"],
               vmax=float(np.abs(st.v[free]).max()), finite=bool(np.isfinite(st.x).all()),
               max_displacement=float(np.linalg.norm(st.x[free] - x_start[free], axis=1).max()),
               broken_bonds=getattr(sim.solver.solid_model, "broken", 0)
               if sim.solver.solid_model is not None else 0, inside="")
    if name == "sph_liquid_vessel":
        c, s = sim.spec["vesselPosition"], sim.spec["vesselDimensions"]
        x = st.x[free]
        inside = (np.abs(x[:, 0] - c[0]) < 0.5 * s[0]) & (x[:, 1] > c[1] - 0.5 * s[1]) & \
            (x[:, 1] < c[1] + 0.5 * s[1] + 0.02) & (np.abs(x[:, 2] - c[2]) < 0.5 * s[2])
        row["inside"] = float(inside.mean())
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", type=float, default=1.0, help="multiply every budget")
    ap.add_argument("--only", default="", help="comma-separated scene names")
    ap.add_argument("--out", default=os.path.join("out", "benchmarks"))
    a = ap.parse_args(argv)
    rows = []
    for name, budget in SCENES:
        if a.only and name not in a.only.split(","):
            continue
        r = run_scene(name, budget, a.scale)
        rows.append(r)
        print(" ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
                       for k, v in r.items()), flush=True)
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "sph_scenes.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
