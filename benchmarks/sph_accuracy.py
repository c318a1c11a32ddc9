"""SPH run time against error: the oscillating plate period and the elastic wave speed.

- Oscillating plate (Gray, Monaghan & Swift 2001; VALIDATION.md 2): plane strain, V_f = 0.01,
  5 to 20 particles through the thickness; error of the first period against Euler-Bernoulli
  (0.2541 s).
- Wave speed (VALIDATION.md 1): a velocity step in a slender 2D strip, arrival of the half
  amplitude at two gauges 0.1 m apart; error against sqrt(E / (rho (1 - nu^2))); sample
  distances 2, 1, 0.5 mm.

Prints a table (particles, steps, wall time, error), writes ``sph_accuracy.csv`` and a log-log
plot of |error| against wall time ``sph_accuracy.png`` into ``--out``.

    OMP_WAIT_POLICY=PASSIVE python benchmarks/sph_accuracy.py [--quick] [--out DIR]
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

import sph_cases as S  # noqa: E402


def plate_runs(spacings):
    th = S.plate_theory()
    rows = []
    for sp in spacings:
        sim = S.plate(spacing=sp, h_factor=1.3, vf=0.01, artificialViscosityAlpha=0.0)
        t0 = time.perf_counter()
        period = S.plate_period(sim)
        wall = time.perf_counter() - t0
        free = int((~sim.state.fixed).sum())
        rows.append(dict(case="plate", resolution=f"{round(0.02 / sp)} layers", spacing=sp,
                         particles=sim.state.n, moving=free, steps=sim.steps, wall_s=wall,
                         value=period, reference=th["period"],
                         error=period / th["period"] - 1.0))
        print_row(rows[-1])
    return rows


def wave_runs(spacings):
    E, nu, rho = 2.0e6, 0.3, 1000.0
    c = S.wave_speeds(E, nu, rho)["plane"]
    rows = []
    for sp in spacings:
        v0 = 0.01
        sim = S.strip(0.2, 4 * sp, sp, E=E, nu=nu, rho=rho, velocity=[v0, 0.0], driver=4)
        t0 = time.perf_counter()
        times = S.arrival_times(sim, [0.05, 0.15], sp, v0, 0.26 / c)
        wall = time.perf_counter() - t0
        speed = 0.1 / (times[1] - times[0])
        free = int((~sim.state.fixed).sum())
        rows.append(dict(case="wave", resolution=f"s = {sp * 1e3:g} mm", spacing=sp,
                         particles=sim.state.n, moving=free, steps=sim.steps, wall_s=wall,
                         value=speed, reference=c, error=speed / c - 1.0))
        print_row(rows[-1])
    return rows


def print_row(r):
    print(f"{r['case']:<6} {r['resolution']:<12} {r['particles']:>8d} {r['steps']:>8d} "
          f"{r['wall_s']:>9.2f} {r['value']:>12.6g} {r['reference']:>12.6g} "
          f"{100 * r['error']:>+8.2f}%", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the two coarsest resolutions only")
    ap.add_argument("--out", default=os.path.join("out", "benchmarks"))
    a = ap.parse_args(argv)
    import numba
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    print(f"numba threads {numba.get_num_threads()}, OMP_WAIT_POLICY="
          f"{os.environ.get('OMP_WAIT_POLICY', '(default)')}, load average {load}")
    print(f"{'case':<6} {'resolution':<12} {'particles':>8} {'steps':>8} {'wall [s]':>9} "
          f"{'value':>12} {'reference':>12} {'error':>9}")
    plates = [0.004, 0.0025, 0.002, 0.001]
    waves = [0.002, 0.001, 0.0005]
    if a.quick:
        plates, waves = plates[:2], waves[:2]
    rows = plate_runs(plates) + wave_runs(waves)
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "sph_accuracy.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {path}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for case, label, mark in (("plate", "oscillating plate period", "o-"),
                              ("wave", "wave speed (strip)", "s-")):
        sel = [r for r in rows if r["case"] == case]
        ax.loglog([r["wall_s"] for r in sel], [abs(r["error"]) for r in sel], mark, label=label)
        for r in sel:
            ax.annotate(r["resolution"], (r["wall_s"], abs(r["error"])), fontsize=7,
                        textcoords="offset points", xytext=(4, 4))
    ax.axhline(0.05, color="grey", lw=0.8, ls="--")
    ax.axhline(0.02, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("|relative error|")
    ax.set_title("ChipSim SPH (corotated solid): error against run time")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    png = os.path.join(a.out, "sph_accuracy.png")
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
