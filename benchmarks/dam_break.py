"""Dam break with the defaults a user gets (issue 17): time to solution against surge-front error.

Issue 17's 2D column (L = 0.146 m wide, 2L high, tank 4L), fluid sample distance L / n, every
fluid key at its default (sound speed from the scene, delta-SPH, Tait, artificial viscosity
0.1, hydrostatic start, smoothing length 2.6 dx: ``chipsim.project.FLUID_H_FACTOR``); ``--h``
sets other smoothing lengths for comparison (2 dx: the default of solid scenes). Each run goes to T = t sqrt(2 g / L) = 3 and compares the
surge front Z = x / L with Martin & Moyce (1952).

Solvers: ``wcsph`` (the default), ``pcisph``, ``wcsph-shift`` (particleShifting) and ``dfsph``
(pressureSolver "dfsph", ``chipsim.solvers.sph.dfsph``); the ``iter/step`` column is the mean
number of pressure iterations per step (PCISPH; DFSPH constant-density + divergence-free).
After the table: each run's wall time over WCSPH's at the same resolution, the time to
solution at (nearly) equal error, since the solvers' front errors at one resolution are alike.

Prints a table and writes benchmarks/out/dam_break.csv (one row per run),
benchmarks/out/dam_break_front.csv (Z against T of every run) and benchmarks/out/dam_break.png.

    NUMBA_NUM_THREADS=1 python benchmarks/dam_break.py [--per 20 40 60] [--solvers wcsph pcisph
                                                      wcsph-shift dfsph]
                                                      [--h 2.6 2.0] [--pysph PYTHON]
    NUMBA_NUM_THREADS=1 python benchmarks/dam_break.py --tank [--solvers wcsph pcisph] [--eta]

``--tank`` instead measures the pressure noise of each solver in a still tank (water 0.1 m deep
in a 0.2 m tank at 20 particles per depth, every key at its default, 2 s): the interior
pressure's scatter about hydrostatic, std of ``(p - rho g (H - y)) / (rho g H)`` and the 95th
percentile of ``|p - rho g (H - y)| / (rho g (H - y))`` (x in the middle 60 %, y in 0.15-0.85 H,
every 0.05 s over 1-2 s), and the mean offset; ``--eta`` sets pcisphDensityError.

``--pysph`` runs PySPH 1.0b2's own dam_break_2d (WCSPH, hdx 1.3, c0 = 10 sqrt(2 g H), the same
geometry at L = 1 m) at the same resolutions with that interpreter, timed the same way (wall
time of the whole run, one thread), its front measured the same way.

``cpu s``: the process's CPU time over the run (PySPH: its subprocess's), which a loaded
machine changes less than the wall time (both include numba's compilation where a kernel was
not cached yet: run twice).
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
sys.path.insert(0, os.path.join(HERE, "..", "tests", "physics"))

import dam_break_cases as D  # noqa: E402

from chipsim.project import FLUID_H_FACTOR  # noqa: E402

L = 0.146
OUT = os.path.join(HERE, "out")


def run(solver: str, per: int, hfac: float):
    """One dam break to T = 3 at L / ``per`` with the smoothing length ``hfac`` dx (the default
    key is not set when it equals the fluid default)."""
    extra = {} if hfac == FLUID_H_FACTOR else {"smoothingLength": hfac * L / per}
    if solver == "wcsph-shift":
        extra["particleShifting"] = True                 # the opt-in shifting
    elif solver != "wcsph":
        extra["pressureSolver"] = solver
    t0 = time.perf_counter()
    c0 = time.process_time()
    sim, s = D.dam_break(L=L, per_L=per, **extra)
    area0 = D.fluid_area(sim, s)
    steps = [0, 0, 0]             # steps, pressure iterations (PCISPH; DFSPH density, divergence)

    def count(sm):
        steps[0] += 1
        if solver == "pcisph":
            steps[1] += sm.solver._pci["iterations"]
        elif solver == "dfsph":
            steps[1] += sm.solver.dfsph_solver.iterations
            steps[2] += sm.solver.dfsph_solver.div_iterations

    rows = []
    tscale = (L / (2 * D.G)) ** 0.5
    import sph_cases
    for T, Z in sph_cases.MARTIN_MOYCE:
        if T > 3.0:
            break
        sim.run(until=T * tscale, callback=count)
        rows.append((float(T), D.surge_front(sim, s) / L, float(Z)))
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    err = [z / Z - 1 for T, z, Z in rows]
    late = [z / Z - 1 for T, z, Z in rows if T >= 1.8]
    fluid = int((~sim.state.fixed).sum())
    return dict(solver=solver, per_L=per, h_factor=hfac, fluid_particles=fluid,
                steps=steps[0], wall_s=round(wall, 2), cpu_s=round(cpu, 2),
                iterations=f"{steps[1] / max(steps[0], 1):.1f}" + (
                    f" + {steps[2] / max(steps[0], 1):.1f}" if solver == "dfsph" else ""),
                max_err_pct=round(100 * max(err, key=abs), 2),
                max_err_late_pct=round(100 * max(late, key=abs), 2),
                volume_change_pct=round(100 * (D.fluid_area(sim, s) / area0 - 1), 3),
                c0=round(float(sim.solver.c0[sim.state.material_names.index("Water")]), 3)), rows


#: reads a PySPH dam_break_2d output folder and prints the surge front as JSON (run by the PySPH
#: interpreter): the column is 1 m wide, the front as ``surge_front`` (rightmost particle of the
#: two rows above the floor + dx/2, from the column's left face)
_PYSPH_FRONT = r"""
import glob, json, re, sys
import numpy as np
from pysph.solver.utils import load
d, dx = sys.argv[1], float(sys.argv[2])
files = sorted(glob.glob(d + "/dam_break_2d_*.npz"),
               key=lambda f: int(re.findall(r"_(\d+)\.npz", f)[0]))
out, x0 = [], None
for f in files:
    data = load(f)
    fl = data["arrays"]["fluid"]
    x, y = fl.get("x"), fl.get("y")
    if x0 is None:
        x0, y0, n = x.min() - 0.5 * dx, y.min() - 0.5 * dx, len(x)
    low = y < y0 + 2 * dx
    out.append((float(data["solver_data"]["t"]) * (2 * 9.81) ** 0.5,
                float(x[low].max() + 0.5 * dx - x0)))
print(json.dumps({"n": n, "front": out}))
"""


def run_pysph(python: str, per: int):
    """PySPH 1.0b2's examples/dam_break_2d.py (WCSPH, column 1 x 2 m in a 4 m tank, dx = 1/per,
    hdx 1.3, c0 = 10 sqrt(2 g H)) to T = 3 with the interpreter ``python`` (a PySPH virtual
    environment, e.g. from ../shared/peer/run_pysph_peer.sh); None if it cannot run."""
    import json
    import subprocess
    import tempfile

    import numpy as np
    import sph_cases
    ex = subprocess.run([python, "-c", "import pysph.examples, os; "
                         "print(os.path.dirname(pysph.examples.__file__))"],
                        capture_output=True, text=True)
    if ex.returncode:
        print(f"PySPH not usable with {python}: {ex.stderr.strip()[-200:]}")
        return None
    import resource

    def child_cpu():
        ru = resource.getrusage(resource.RUSAGE_CHILDREN)
        return ru.ru_utime + ru.ru_stime

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        c0 = child_cpu()
        proc = subprocess.run([python, os.path.join(ex.stdout.strip(), "dam_break_2d.py"),
                               "--dx", repr(1.0 / per), "--tf", "0.7", "-d", tmp,
                               "--pfreq", "10"], capture_output=True, text=True, cwd=tmp)
        wall = time.perf_counter() - t0
        cpu = child_cpu() - c0
        log = open(os.path.join(tmp, "dam_break_2d.log")).read() \
            if os.path.exists(os.path.join(tmp, "dam_break_2d.log")) else ""
        res = subprocess.run([python, "-c", _PYSPH_FRONT, tmp, repr(1.0 / per)],
                             capture_output=True, text=True)
    data = json.loads(res.stdout) if res.returncode == 0 else {"front": []}
    if len(data["front"]) < 2 or data["front"][-1][0] < sph_cases.MARTIN_MOYCE[0][0]:
        print(f"PySPH L/{per}: stopped before the first measured time (rc {proc.returncode})")
        return None
    T, Z = np.array(data["front"]).T
    steps = [int(k) for k in __import__("re").findall(r"iteration (\d+)", log)]
    rows = [(float(t), float(np.interp(t, T, Z)), float(z)) for t, z in sph_cases.MARTIN_MOYCE
            if t <= min(3.0, T.max())]
    err = [z / e - 1 for t, z, e in rows]
    late = [z / e - 1 for t, z, e in rows if t >= 1.8]
    ended = "" if T.max() >= 2.99 else f" (stopped at T = {T.max():.2f}: rc {proc.returncode})"
    return dict(solver="pysph", per_L=per, h_factor=2.6, fluid_particles=data["n"],
                steps=max(steps, default=0), wall_s=round(wall, 2), cpu_s=round(cpu, 2),
                iterations="",
                max_err_pct=round(100 * max(err, key=abs), 2),
                max_err_late_pct=round(100 * max(late, key=abs), 2) if late else float("nan"),
                volume_change_pct=float("nan"), c0=round(10 * (2 * 9.81 * 2.0) ** 0.5, 3),
                note=ended), rows


def tank_noise(solver: str, eta: float | None = None) -> dict:
    """The still tank's pressure scatter with ``solver`` (module docstring, ``--tank``)."""
    W, depth = 0.2, 0.1
    extra = {} if solver == "wcsph" else {"pressureSolver": solver}
    if eta is not None:
        extra["pcisphDensityError"] = eta
    t0 = time.perf_counter()
    sim, s = D.still_tank(width=W, depth=depth, per_depth=20, **extra)
    st = sim.state
    f = ~st.fixed
    rhogH = D.RHO * D.G * depth
    std, p95, bias, p0s = [], [], [], []
    t = 1.0
    while t <= 2.0 + 1e-9:
        sim.run(until=t)
        x, y = st.x[f, 0], st.x[f, 1]
        p = st.extra["sph_pressure"][f]
        inner = (x > 0.2 * W) & (x < 0.8 * W) & (y > 0.15 * depth) & (y < 0.85 * depth)
        ph = D.RHO * D.G * (depth - y[inner])
        dev = p[inner] - ph
        std.append(dev.std() / rhogH)
        p95.append(float(np.percentile(np.abs(dev) / ph, 95)))
        bias.append(dev.mean() / rhogH)
        p0s.append(np.polyval(np.polyfit(y[inner], p[inner], 1), 0.0) / rhogH)
        t += 0.05
    return dict(solver=solver, eta=eta, scatter=float(np.mean(std)), p95=float(np.mean(p95)),
                offset=float(np.mean(bias)), bottom_fit_min=float(min(p0s)),
                bottom_fit_max=float(max(p0s)), steps=int(sim.steps),
                wall_s=round(time.perf_counter() - t0, 1))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--per", type=int, nargs="+", default=[20, 40, 60])
    ap.add_argument("--solvers", nargs="+", default=["wcsph", "pcisph"],
                    choices=["wcsph", "pcisph", "wcsph-shift", "dfsph"])
    ap.add_argument("--h", type=float, nargs="+", default=[FLUID_H_FACTOR])
    ap.add_argument("--name", default="dam_break",
                    help="stem of the files written to benchmarks/out/")
    ap.add_argument("--pysph", metavar="PYTHON", default=None,
                    help="also run PySPH's dam_break_2d with this interpreter (the peer)")
    ap.add_argument("--tank", action="store_true",
                    help="the still tank's pressure noise per solver instead (docstring)")
    ap.add_argument("--eta", type=float, default=None, help="--tank: pcisphDensityError")
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    if a.tank:
        print(f"{'solver':8} {'eta':>6} {'scatter':>8} {'p95':>6} {'offset':>7} "
              f"{'bottom fit':>12} {'steps':>6} {'wall s':>7}")
        for solver in a.solvers:
            r = tank_noise(solver, a.eta if solver == "pcisph" else None)
            print(f"{solver:8} {str(r['eta']):>6} {100 * r['scatter']:>7.2f}% "
                  f"{100 * r['p95']:>5.1f}% {100 * r['offset']:>+6.2f}% "
                  f"{r['bottom_fit_min']:>5.2f}-{r['bottom_fit_max']:<5.2f} {r['steps']:>6} "
                  f"{r['wall_s']:>7.0f}", flush=True)
        return
    results, curves = [], []
    head = (f"{'solver':11} {'L/n':>5} {'H/dx':>5} {'fluid':>6} {'steps':>6} {'iter/step':>11} "
            f"{'wall s':>8} {'cpu s':>7} {'c0':>6} {'max err T<=3':>12} {'T>=1.8':>7} {'dV %':>6}")
    print(head)
    for solver in a.solvers:
        for hfac in a.h:
            for per in a.per:
                r, rows = run(solver, per, hfac)
                results.append(r)
                curves += [dict(solver=solver, per_L=per, h_factor=hfac, T=T, Z=z, Z_exp=Z)
                           for T, z, Z in rows]
                print(f"{solver:11} {per:>5} {hfac:>5} {r['fluid_particles']:>6} {r['steps']:>6} "
                      f"{r['iterations']:>11} {r['wall_s']:>8.1f} {r['cpu_s']:>7.1f} {r['c0']:>6.2f} {r['max_err_pct']:>+11.1f}% "
                      f"{r['max_err_late_pct']:>+6.1f}% {r['volume_change_pct']:>+6.2f}",
                      flush=True)
    if a.pysph:
        for per in a.per:
            got = run_pysph(a.pysph, per)
            if got is None:
                continue
            r, rows = got
            results.append(r)
            curves += [dict(solver="pysph", per_L=per, h_factor=2.6, T=T, Z=z, Z_exp=Z)
                       for T, z, Z in rows]
            print(f"{'pysph':11} {per:>5} {2.6:>5} {r['fluid_particles']:>6} {r['steps']:>6} "
                  f"{'':>11} {r['wall_s']:>8.1f} {r['cpu_s']:>7.1f} {r['c0']:>6.2f} {r['max_err_pct']:>+11.1f}% "
                  f"{r['max_err_late_pct']:>+6.1f}%     -- {r['note']}", flush=True)
    # time to solution: the wall time of each run against WCSPH's at the same resolution (the
    # front errors of the solvers at one resolution are alike, so this is the time at equal
    # error; compare the error columns)
    base = {r["per_L"]: r for r in results if r["solver"] == "wcsph"}
    if base:
        print("\nwall (cpu) time / WCSPH's at the same L/n (front error in brackets):")
        for r in results:
            b = base.get(r["per_L"])
            if b is not None and r["solver"] != "wcsph":
                print(f"  {r['solver']:11} L/{r['per_L']}: {r['wall_s'] / b['wall_s']:.2f} "
                      f"({r['cpu_s'] / b['cpu_s']:.2f}) ({r['max_err_pct']:+.1f} %)")
    for r in results:
        r.setdefault("note", "")
    with open(os.path.join(OUT, f"{a.name}.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(results[0]))
        w.writeheader()
        w.writerows(results)
    with open(os.path.join(OUT, f"{a.name}_front.csv"), "w", newline="") as fh:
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
    fig.savefig(os.path.join(OUT, f"{a.name}.png"), dpi=120)


if __name__ == "__main__":
    main()
