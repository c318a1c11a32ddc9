"""What the MCA model does in a cut: separation at the edge, chip rise, broken links, tool force.

The scene is the seed's MCA_CUTTING case (seed 7.4.1, ``projects/cutting/seed_mca_cutting.json``:
a tool at 1 m/s through a clamped steel block 100 x 25 mm, sample distance 1.5 mm, depth of cut
7.5 mm = five layers, rake 5 deg, wedge 75 deg, stepTime 5e-8 s) cut to a thin 3D slice one
automaton thick (z extent 1.5 mm: 1139 workpiece + 349 tool automata; the seed's 20 mm deep block
has 15k). The pair laws stay 3D (forces in N, areas (2 r)^2), so the slice is the seed's model
with its z neighbours removed. Each variant changes only the keys it names (``VARIANTS``).

Measured at the end of ``--cut`` mm of tool travel (default 15 mm = two depths of cut), for the
material the edge has passed (initial x more than 2 spacings behind the edge and 1 spacing inside
the entry face):

* ``cut_links_broken``: fraction of the initial links that cross the cut plane (one automaton
  above the edge height y_e = 17.5 mm, one below) that are not linked now; 1 = the material
  separated at the edge along the whole passed length.
* ``above_ploughed``: fraction of the passed automata that started above y_e and are now more
  than half a spacing below it (pushed under the edge instead of separated).
* ``pushed_ahead``: fraction of the passed automata now ahead of the edge (x below the edge's)
  and not above the uncut surface: the tool pushes the material in front of it.
* ``chip_n``, ``chip_rise_mm``: passed automata that started above y_e and are now more than
  half a spacing above the uncut top row (y0 = 24.5 mm), between 10 spacings ahead of the edge
  and the tool's back and below the tool's top (on the rake face), and their largest rise above
  y0 [mm]; ``chip_area_ratio`` = chip_n s^2 / (h x cut), their section against the removed one.
* ``thrown``: workpiece automata outside the scene (above the tool's top, beyond the tool's back
  or the block's end); ``v_max``: the fastest workpiece automaton [m/s] (the tool: 1 m/s).
* ``far_shift_mm``: median displacement of the automata more than 10 spacings ahead of the edge
  (the block pushed or sheared as a whole).
* ``broken_plane`` / ``broken_chip`` / ``broken_below``: initial workpiece links broken, by where
  they are (crossing the plane, both ends above, both below); ``new_links``: workpiece links that
  exist now and did not at the start (re-linking after rearrangement).
* ``Fc``, ``Ft`` [N/mm]: mean force of the workpiece on the tool along +x (against the feed) and
  +y over the second half of the cut, per mm of slice (1.5 mm), from every pair force, the dry
  friction and the collision impulses on tool automata (``Simulation.tool_force``, integrated
  over each step by ``ToolImpulse``).
* ``steps``, ``wall_s``, and ``us_per_step``.

Writes ``mca_cutting.csv`` (one row per variant) and ``mca_cutting_<variant>.csv`` (history:
time, cut length, Fx, Fy per mm, broken initial links) into ``--out`` (default benchmarks/out),
and with ``--png`` a picture of each final state (particles coloured by their initial height).
Run one process at a time (the machine is shared); each variant takes about 2-4 minutes.

    NUMBA_NUM_THREADS=1 python benchmarks/mca_cutting.py [--cut 15] [--variants A,B,...]
        [--png] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from chipsim import Simulation  # noqa: E402
from chipsim.recorders import Recorder  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "projects" / "cutting" / "seed_mca_cutting.json"
S = 0.0015                   # workpiece sample distance [m]
THICK = 0.0015               # slice thickness [m] (one automaton)

# AISI 1045 ("Steel" of the library): Johnson-Cook A [Pa] (Jaspers & Dautzenberg 2002) and the
# project's shear modulus; the shear yield of a pair from von Mises tau_Y = A / sqrt(3). For the
# calibrated cubic lattice (k_s = 2 G s, contact slip = half the engineering shear strain, see
# chipsim/solvers/mca/calibration.py) the pair's yield angle is gamma_Y = tau_Y / (2 G); for the
# seed's law (tau = G gamma, eq. 3.63) it is tau_Y / G.
JC_A = 553.1e6
G_STEEL = 79.3e9
TAU_Y = JC_A / math.sqrt(3.0)
YIELD_CAL = TAU_Y / (2.0 * G_STEEL)
YIELD_SEED = TAU_Y / G_STEEL


def _yield(value):
    return [{"material1": "Steel", "material2": "Steel", "value": value}]


#: name -> (description, project keys changed)
VARIANTS = {
    "A": ("seed pair model as shipped (LJ alpha 2e-3 J, yield angle 1.76e-4, break r > 1.2 r0)",
          {}),
    "B": ("calibrated springs from E, G (k_n = E s, k_s = 2 G s), break r > 1.2 r0",
          {"mcaPairModel": "calibrated"}),
    "C": (f"calibrated, yield angle from JC A ({YIELD_CAL:.3g}), break r > 1.2 r0",
          {"mcaPairModel": "calibrated", "yieldAngleTable": _yield(YIELD_CAL)}),
    "D": (f"seed LJ, yield angle from JC A ({YIELD_SEED:.3g}), break r > 1.2 r0",
          {"yieldAngleTable": _yield(YIELD_SEED)}),
    "E": ("calibrated, links break at the critical strain sigma_f / E = 6.19e-3 (irreversible, "
          "mcaLinkBreaking strain), seed yield angle",
          {"mcaPairModel": "calibrated", "mcaLinkBreaking": "strain"}),
    "F": (f"calibrated, strain criterion, yield angle from JC A ({YIELD_CAL:.3g})",
          {"mcaPairModel": "calibrated", "mcaLinkBreaking": "strain",
           "yieldAngleTable": _yield(YIELD_CAL)}),
    "G": ("F with the automatic time step (courantNumber 0.25) instead of the seed's 5e-8 s",
          {"mcaPairModel": "calibrated", "mcaLinkBreaking": "strain",
           "yieldAngleTable": _yield(YIELD_CAL), "timeStepMode": "auto"}),
}


class ToolImpulse(Recorder):
    """``impulse`` [N s]: the time integral of the force on the tool (``Simulation.tool_force``:
    the reaction of every pair force, the dry friction and the collision impulses on its
    automata, ``chipsim.solvers.mca.reactions``), by the leapfrog trapezoid
    ``dt (F_n + F_n+1) / 2`` of each step (tests/physics/test_mca_body_forces.py)."""

    def __init__(self):
        self.impulse = np.zeros(3)

    def start(self, sim):
        self.f, self.t = sim.tool_force(), sim.time

    def after_step(self, sim):
        f = sim.tool_force()
        self.impulse += 0.5 * (sim.time - self.t) * (self.f + f)
        self.f, self.t = f, sim.time
        return None


def project(overrides: dict) -> dict:
    d = json.loads(SEED.read_text())
    d["workpieceDimensions"] = [0.1, 0.025, THICK]
    d["toolDimensions"] = [0.02, 0.02, THICK]
    d.update(overrides)
    return d


def links_of(sim, wp):
    """Set of linked workpiece pairs (i, j), i < j, as an int64 key i * n + j."""
    s = sim.state
    t = s.pairs["mca"]
    rows = t.rows()
    ok = (t.fields["linked"] == 1) & wp[rows] & wp[t.j]
    lo = np.minimum(rows[ok], t.j[ok])
    hi = np.maximum(rows[ok], t.j[ok])
    return lo * s.n + hi


def measure(sim, wp_mask, x0, keys0, edge0, y_e, y_top, feed):
    s = sim.state
    n = s.n
    edge = edge0 + feed * s.time                          # edge x now (tool moves -x)
    cut = edge0 - edge
    passed = wp_mask & (x0[:, 0] > edge + 2 * S) & (x0[:, 0] < -S)
    keys = links_of(sim, wp_mask)
    lo, hi = keys0 // n, keys0 % n
    still = np.isin(keys0, keys)
    above_lo, above_hi = x0[lo, 1] > y_e, x0[hi, 1] > y_e
    plane = above_lo != above_hi
    both_passed = passed[lo] & passed[hi]
    cross = plane & both_passed
    out = {"cut_mm": 1e3 * cut}
    out["cut_links_broken"] = float(np.mean(~still[cross])) if cross.any() else math.nan
    up = passed & (x0[:, 1] > y_e)
    out["above_ploughed"] = float(np.mean(s.x[up, 1] < y_e - 0.5 * S)) if up.any() else math.nan
    ahead = s.x[:, 0] < edge
    out["pushed_ahead"] = float(np.mean(ahead[passed] & (s.x[passed, 1] < y_top + 0.5 * S))) \
        if passed.any() else math.nan
    tool_top = y_e + 0.02
    box = (s.x[:, 0] > edge - 10 * S) & (s.x[:, 0] < edge + 0.02) & (s.x[:, 1] < tool_top)
    chip = up & box & (s.x[:, 1] > y_top + 0.5 * S)
    out["chip_n"] = int(chip.sum())
    out["chip_rise_mm"] = float(1e3 * (s.x[chip, 1].max() - y_top)) if chip.any() else 0.0
    h = 0.025 - y_e
    out["chip_area_ratio"] = float(chip.sum() * S * S / (h * cut)) if cut > 0 else math.nan
    # thrown: workpiece automata outside the scene's box (beyond the tool's height or the block)
    inside = (s.x[:, 0] > -0.1) & (s.x[:, 0] < edge + 0.02) & (s.x[:, 1] > 0.0) & \
        (s.x[:, 1] < tool_top)
    out["thrown"] = int((wp_mask & ~inside).sum())
    out["v_max"] = float(np.linalg.norm(s.v[wp_mask], axis=1).max())
    far = wp_mask & ~s.fixed & (x0[:, 0] < edge - 10 * S)
    out["far_shift_mm"] = float(1e3 * np.median(np.linalg.norm(s.x[far] - x0[far], axis=1)))
    broken = ~still
    out["broken_plane"] = int((broken & plane).sum())
    out["broken_chip"] = int((broken & above_lo & above_hi).sum())
    out["broken_below"] = int((broken & ~above_lo & ~above_hi).sum())
    out["links0"] = int(keys0.size)
    out["new_links"] = int((~np.isin(keys, keys0)).sum())
    return out


def picture(sim, wp_mask, x0, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    s = sim.state
    fig, ax = plt.subplots(figsize=(9, 3.6))
    tool = ~wp_mask
    ax.scatter(1e3 * s.x[tool, 0], 1e3 * s.x[tool, 1], s=6, c="0.6", marker="s")
    sc = ax.scatter(1e3 * s.x[wp_mask, 0], 1e3 * s.x[wp_mask, 1], s=8,
                    c=1e3 * x0[wp_mask, 1], cmap="viridis")
    fig.colorbar(sc, ax=ax, label="initial y [mm]")
    ax.set_xlim(-45, 15)
    ax.set_ylim(0, 40)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(title, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run_variant(name, overrides, cut_mm, out_dir, png):
    d = project(overrides)
    sim = Simulation.from_dict(d)
    probe = ToolImpulse()
    s = sim.state
    wp = next(b for b in sim.bodies if b.role == "workpiece")
    wp_mask = np.zeros(s.n, bool)
    wp_mask[wp.start:wp.start + wp.count] = True
    x0 = s.x.copy()
    keys0 = links_of(sim, wp_mask)
    edge0 = float(d["cuttingEdgeCenter"][0])
    y_e = float(d["cuttingEdgeCenter"][1])
    y_top = float(x0[wp_mask, 1].max())
    feed = float(d["feedRate"][0])
    t_end = cut_mm * 1e-3 / abs(feed)
    n_rec = 200
    history = []
    wall = time.perf_counter()
    steps0 = sim.steps
    status = "ok"
    for k in range(1, n_rec + 1):
        imp0, t0 = probe.impulse.copy(), sim.time
        try:
            sim.run(until=t_end * k / n_rec, recorders=[probe])
        except Exception as exc:              # a blow-up is a result too
            status = f"stopped: {type(exc).__name__}"
            break
        dtk = sim.time - t0
        fx, fy, _ = (probe.impulse - imp0) / dtk / (1e3 * THICK)
        keys = links_of(sim, wp_mask)
        history.append((sim.time, 1e3 * abs(feed) * sim.time, fx, fy,
                        int((~np.isin(keys0, keys)).sum())))
    wall = time.perf_counter() - wall
    m = measure(sim, wp_mask, x0, keys0, edge0, y_e, y_top, feed)
    hist = np.array(history)
    half = hist[:, 1] >= 0.5 * cut_mm
    m["Fc"] = float(hist[half, 2].mean()) if half.any() else math.nan
    m["Ft"] = float(hist[half, 3].mean()) if half.any() else math.nan
    m["steps"] = sim.steps - steps0
    m["wall_s"] = wall
    m["us_per_step"] = 1e6 * wall / max(m["steps"], 1)
    m["status"] = status
    with open(out_dir / f"mca_cutting_{name}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", "cut_mm", "Fx_N_per_mm", "Fy_N_per_mm", "broken_initial_links"])
        w.writerows(history)
    if png:
        picture(sim, wp_mask, x0, out_dir / f"mca_cutting_{name}.png",
                f"{name}: {VARIANTS[name][0]}; cut {m['cut_mm']:.1f} mm")
    return m


COLUMNS = ["variant", "cut_mm", "cut_links_broken", "above_ploughed", "pushed_ahead", "chip_n", "chip_rise_mm",
           "chip_area_ratio", "thrown", "v_max", "far_shift_mm", "broken_plane", "broken_chip", "broken_below",
           "links0", "new_links", "Fc", "Ft", "steps", "wall_s", "us_per_step", "status"]


def fmt(v):
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cut", type=float, default=15.0, help="tool travel [mm]")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--png", action="store_true")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "out"))
    a = ap.parse_args(argv)
    out_dir = Path(a.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    names = [v.strip() for v in a.variants.split(",") if v.strip()]
    for name in names:
        m = run_variant(name, VARIANTS[name][1], a.cut, out_dir, a.png)
        m["variant"] = name
        rows.append(m)
        print(f"{name}: {VARIANTS[name][0]}", flush=True)
        print("  " + ", ".join(f"{c}={fmt(m[c])}" for c in COLUMNS[1:]), flush=True)
    print()
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for m in rows:
        print("| " + " | ".join(fmt(m[c]) for c in COLUMNS) + " |")
    path = out_dir / "mca_cutting.csv"
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for m in rows:
            w.writerow({c: m[c] for c in COLUMNS})
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
