"""SPH stability stress sweep: materials from rubber to carbide, time steps 0.25 to 2 x the
automatic one, impact speeds 0 to 50 m/s.

A 2D block (12 x 6 particles, s = 1 mm, corotated solid, default artificial viscosity) flies at
``v`` against a fixed wall (penalty contact) and rebounds; the run lasts for the approach plus
three contact times ``2 L / c_bar``. The time step is either automatic (``auto``, recomputed
every step) or fixed at a multiple of the initial automatic step. A run is *stable* when every
position stays finite and the total energy (kinetic + elastic + contact) never exceeds its
initial value by more than 5 % (plus 1e-9 J for the block at rest; for it the table shows the
largest energy in J); *contained* when no block particle ends up inside or behind the wall (a
soft block at high speed can push through the penalty contact).

Prints the table, writes ``sph_stability.csv`` and ``sph_stability.png`` into ``--out``.

    OMP_WAIT_POLICY=PASSIVE python benchmarks/sph_stability.py [--out DIR]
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

from chipsim import Simulation  # noqa: E402
from chipsim.errors import SimulationError  # noqa: E402
from chipsim.materials import LIBRARY  # noqa: E402

#: (label, library material, Young's modulus override [Pa] or None)
MATERIALS = [("rubber 3 MPa", "Rubber", 3.0e6), ("aluminium 72 GPa", "Aluminium", None),
             ("steel 200 GPa", "Steel", None), ("carbide 620 GPa", "Tool", None)]
DT_MULTS = ["auto", 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0]
SPEEDS = [0.0, 1.0, 10.0, 50.0]
S = 1e-3
L, W = 12 * S, 6 * S


def project(mat, E, v, mode="auto", step=1e-7):
    d = {"sceneType": "SPH_BODIES", "dimension": 2, "smoothingLength": 2.6 * S,
         "timeStepMode": mode, "stepTime": step,
         "materialTable": [{"material": "B", "baseMaterial": mat}],
         "gravityTable": [{"material": "B", "value": 0.0}, {"material": "Floor", "value": 0.0}],
         "viscosityTable": [{"material": "B", "value": 0.0}],
         "sampleDistanceTable": [{"material": "B", "value": S}, {"material": "Floor", "value": S}],
         "bodies": [{"name": "block", "material": "B", "velocity": [-v, 0.0],
                     "geometry": {"box": {"center": [0.5 * L + 0.5 * S, 0.0], "size": [L, W]}}},
                    {"name": "wall", "material": "Floor", "fixed": True,
                     "geometry": {"box": {"center": [-1.5 * S, 0.0], "size": [3 * S, W + 6 * S]}}}]}
    if E is not None:
        d["youngsModulusTable"] = [{"material": "B", "value": E}]
    return d


def one_run(label, mat, E, v, mult):
    base = LIBRARY[mat]
    E_ = E if E is not None else base.youngsModulus
    c_bar = math.sqrt(E_ / base.density)
    duration = (0.5 * S / v if v > 0 else 0.0) + 3 * 2 * L / c_bar
    probe = Simulation.from_dict(project(mat, E, v))
    dt0 = probe.dt
    if mult == "auto":
        sim = probe
    else:
        sim = Simulation.from_dict(project(mat, E, v, mode="fixed", step=mult * dt0))
    e0 = sim.energy()["total"]
    emax = e0
    ok = True
    t0 = time.perf_counter()
    try:
        while sim.time < duration:
            sim.run(steps=50)
            e = sim.energy()["total"]
            if not math.isfinite(e):
                ok = False
                break
            emax = max(emax, e)
            if emax > 1.05 * e0 + 1e-9 and emax > 100 * (e0 + 1e-9):
                break                      # clearly unbounded: stop early
    except SimulationError:
        ok = False
    wall = time.perf_counter() - t0
    finite = ok and bool(np.isfinite(sim.state.x).all())
    bounded = finite and emax <= 1.05 * e0 + 1e-9
    st = sim.state
    vx = float(np.mean(st.v[~st.fixed, 0])) if finite else float("nan")
    # contained: no block particle got into or through the wall (x < 0 is the wall's side)
    contained = finite and bool(st.x[~st.fixed, 0].min() > 0.0)
    return dict(material=label, E=E_, speed=v, dt="auto" if mult == "auto" else mult,
                dt0=dt0, steps=sim.steps, wall_s=wall, finite=finite, bounded=bounded,
                energy_ratio=(emax / e0) if e0 > 1e-12 else emax,
                rebound=(vx / v) if v > 0 else 0.0, stable=bounded, contained=contained)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join("out", "benchmarks"))
    a = ap.parse_args(argv)
    rows = []
    print(f"{'material':<18} {'v [m/s]':>7} {'dt':>6} {'dt0 [s]':>10} {'steps':>7} "
          f"{'wall':>6} {'Emax/E0':>9} {'rebound':>8} {'stable':>7} {'contained':>9}")
    for label, mat, E in MATERIALS:
        for v in SPEEDS:
            for mult in DT_MULTS:
                r = one_run(label, mat, E, v, mult)
                rows.append(r)
                print(f"{label:<18} {v:>7g} {str(r['dt']):>6} {r['dt0']:>10.3g} {r['steps']:>7d} "
                      f"{r['wall_s']:>6.1f} {r['energy_ratio']:>9.3g} {r['rebound']:>8.3f} "
                      f"{'yes' if r['stable'] else 'NO':>7} "
                      f"{'yes' if r['contained'] else 'NO':>9}", flush=True)
    auto = [r for r in rows if r["dt"] == "auto"]
    print(f"automatic time step: {sum(r['stable'] for r in auto)} of {len(auto)} runs stable")
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "sph_stability.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {path}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(MATERIALS), figsize=(13, 3.4), sharey=True)
    cols = [str(m) for m in DT_MULTS]
    for ax, (label, _, _) in zip(axes, MATERIALS):
        grid = np.zeros((len(SPEEDS), len(DT_MULTS)))
        for r in rows:
            if r["material"] == label:
                k = (SPEEDS.index(r["speed"]), cols.index(str(r["dt"])))
                grid[k] = 1.0 if r["stable"] else 0.0
        ax.imshow(grid, cmap="RdYlGn", vmin=0, vmax=1, origin="lower", aspect="auto")
        ax.set_xticks(range(len(cols)), cols)
        ax.set_yticks(range(len(SPEEDS)), [f"{v:g}" for v in SPEEDS])
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("dt (x initial auto dt)")
    axes[0].set_ylabel("impact speed [m/s]")
    fig.suptitle("SPH stability: green = finite and energy-bounded")
    fig.tight_layout()
    png = os.path.join(a.out, "sph_stability.png")
    fig.savefig(png, dpi=110)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
