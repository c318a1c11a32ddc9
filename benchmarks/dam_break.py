"""Dam break with the defaults a user gets (issue 17): time to solution against surge-front error.

Issue 17's 2D column (L = 0.146 m wide, 2L high, tank 4L), fluid sample distance L / n, every
fluid key at its default (sound speed from the scene, delta-SPH, Tait, artificial viscosity
0.1, hydrostatic start), smoothing length 2.6 dx (``dam_break_cases.FLUID_H``) and, for
comparison, the project default 2 dx. Each run goes to T = t sqrt(2 g / L) = 3 and compares the
surge front Z = x / L with Martin & Moyce (1952).

Prints a table and writes benchmarks/out/dam_break.csv (one row per run),
benchmarks/out/dam_break_front.csv (Z against T of every run) and benchmarks/out/dam_break.png.

    NUMBA_NUM_THREADS=1 python benchmarks/dam_break.py [--per 20 40 60] [--solvers wcsph pcisph]
                                                      [--h 2.6 2.0]
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "physics"))

import dam_break_cases as D  # noqa: E402

L = 0.146
OUT = os.path.join(HERE, "out")


def run(solver: str, per: int, hfac: float):
    extra = {"smoothingLength": hfac * L / per}
    if solver != "wcsph":
        extra["pressureSolver"] = solver
    t0 = time.perf_counter()
    sim, s = D.dam_break(L=L, per_L=per, **extra)
    area0 = D.fluid_area(sim, s)
    steps = [0]
    rows = []
    tscale = (L / (2 * D.G)) ** 0.5
    import sph_cases
    for T, Z in sph_cases.MARTIN_MOYCE:
        if T > 3.0:
            break
        sim.run(until=T * tscale, callback=lambda sm: steps.__setitem__(0, steps[0] + 1))
        rows.append((float(T), D.surge_front(sim, s) / L, float(Z)))
    wall = time.perf_counter() - t0
    err = [z / Z - 1 for T, z, Z in rows]
    late = [z / Z - 1 for T, z, Z in rows if T >= 1.8]
    fluid = int((~sim.state.fixed).sum())
    return dict(solver=solver, per_L=per, h_factor=hfac, fluid_particles=fluid,
                steps=steps[0], wall_s=round(wall, 2),
                max_err_pct=round(100 * max(err, key=abs), 2),
                max_err_late_pct=round(100 * max(late, key=abs), 2),
                volume_change_pct=round(100 * (D.fluid_area(sim, s) / area0 - 1), 3),
                c0=round(float(sim.solver.c0[sim.state.material_names.index("Water")]), 3)), rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--per", type=int, nargs="+", default=[20, 40, 60])
    ap.add_argument("--solvers", nargs="+", default=["wcsph", "pcisph"])
    ap.add_argument("--h", type=float, nargs="+", default=[2.6])
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    results, curves = [], []
    head = (f"{'solver':7} {'L/n':>5} {'H/dx':>5} {'fluid':>6} {'steps':>6} {'wall s':>8} "
            f"{'c0':>6} {'max err T<=3':>12} {'T>=1.8':>7} {'dV %':>6}")
    print(head)
    for solver in a.solvers:
        for hfac in a.h:
            for per in a.per:
                r, rows = run(solver, per, hfac)
                results.append(r)
                curves += [dict(solver=solver, per_L=per, h_factor=hfac, T=T, Z=z, Z_exp=Z)
                           for T, z, Z in rows]
                print(f"{solver:7} {per:>5} {hfac:>5} {r['fluid_particles']:>6} {r['steps']:>6} "
                      f"{r['wall_s']:>8.1f} {r['c0']:>6.2f} {r['max_err_pct']:>+11.1f}% "
                      f"{r['max_err_late_pct']:>+6.1f}% {r['volume_change_pct']:>+6.2f}",
                      flush=True)
    with open(os.path.join(OUT, "dam_break.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(results[0]))
        w.writeheader()
        w.writerows(results)
    with open(os.path.join(OUT, "dam_break_front.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(curves[0]))
        w.writeheader()
        w.writerows(curves)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    import sph_cases
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    mm = sph_cases.MARTIN_MOYCE
    ax.plot(mm[:, 0], mm[:, 1], "ko", label="Martin & Moyce (1952)")
    for r in results:
        pts = [(c["T"], c["Z"]) for c in curves if (c["solver"], c["per_L"], c["h_factor"])
               == (r["solver"], r["per_L"], r["h_factor"])]
        ax.plot(*zip(*pts), "-", label=f"{r['solver']} L/{r['per_L']} H={r['h_factor']}dx "
                f"({r['wall_s']:.0f} s)")
    ax.set_xlabel("T = t sqrt(2g/L)")
    ax.set_ylabel("Z = x / L")
    ax.set_title("Dam break, every fluid key at its default")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "dam_break.png"), dpi=120)


if __name__ == "__main__":
    main()
