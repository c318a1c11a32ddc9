"""Where the tool force of a cut comes from: rake face, edge and flank, and the rake face's
contact profile (chip-formation issue).

Continues a cut from one of its state files for ``--steps`` steps and averages, step by step,
the rigid-surface contacts (``chipsim.analysis.cutting.tool_contact_split``): the cutting and
thrust force of each zone, the rake face's normal force ``N``, friction ``T`` and mean friction
``T / N`` (against the Coulomb ``mu`` that was set), and along the rake face, in bins of
``--bin`` from the edge: contacts, contact pressure and shear stress (the force over one
particle spacing of face per unit depth), the fraction of contacts sliding (friction at
``mu N``), the temperature of the touching particles and their speed along the face relative
to the tool. Prints both tables and writes them as CSV next to the state's run folder or into
``--out``.

    python benchmarks/cutting_tool_contact.py STATE.h5 [--steps 300] [--bin 30e-6] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from chipsim.analysis.cutting import CuttingSetup, tool_contact_split  # noqa: E402
from chipsim.simulation import Simulation  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("state")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--bin", type=float, default=30e-6, help="bin width along the rake [m]")
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    sim = Simulation.load(a.state)
    spec, S = sim.spec, sim.solver.surfaces
    cs = CuttingSetup.from_spec(spec)
    clearance = 90.0 - spec["wedgeAngle"] - spec["cuttingAngle"]
    b = S.names.index("tool")
    wp = sim.state.body == 0
    radius = float(np.median(sim.state.radius[wp]))
    spacing = 2.0 * radius
    r_hat, n_hat = cs.rake_frame()
    nbin = 20
    prof = np.zeros((nbin, 6))        # contacts, N, T, sliding, T_K, v_u
    sums: dict = {}
    temp = sim.state.extra["temperature"]
    for _ in range(a.steps):
        sim.step(1)
        t = sim.time
        split = tool_contact_split(cs, S.pf, S.pc, t, clearance, radius)
        for zone in ("rake", "edge", "flank"):
            for k, val in split[zone].items():
                sums[(zone, k)] = sums.get((zone, k), 0.0) + val
        owner = np.repeat(S.cp, np.diff(S.cstart))
        live = np.where(np.abs(S.pf[:, :2]).sum(axis=1) > 0.0)[0]
        rel = S.pc[live, :2] - cs.edge(t)
        u = rel @ r_hat
        rake = u > radius
        for q, uq in zip(live[rake], u[rake]):
            k = min(int(uq // a.bin), nbin - 1)
            i = owner[q]
            f_tool = -S.pf[q, :2]
            N = -(f_tool @ n_hat)
            T = f_tool @ r_hat
            mu = S.mu[sim.state.material[i], b]
            prof[k] += (1.0, N, T, float(abs(T) >= 0.999 * mu * N), temp[i],
                        (sim.state.v[i, :2] - S.vbody[b, :2]) @ r_hat)
    n = a.steps
    mu_set = float(S.mu[sim.state.material[wp][0], b])
    print(f"{a.state} continued {n} steps to t = {sim.time * 1e6:.1f} us, "
          f"cut {cs.cut_length(sim.time) * 1e3:.3f} mm, Coulomb mu = {mu_set:g}")
    print(f"{'zone':6s} {'Fc':>8s} {'Ft':>8s} {'N':>8s} {'T':>8s} {'contacts':>9s}  [N/mm]")
    rows = []
    for zone in ("rake", "edge", "flank"):
        g = {k: sums.get((zone, k), math.nan) / n for k in ("Fc", "Ft", "N", "T", "contacts")}
        rows.append(dict(zone=zone, **g))
        print(f"{zone:6s} {g['Fc']:8.1f} {g['Ft']:8.1f} {g['N']:8.1f} {g['T']:8.1f} "
              f"{g['contacts']:9.2f}")
    tot_c = sum(r["Fc"] for r in rows)
    tot_t = sum(r["Ft"] for r in rows)
    rake = rows[0]
    print(f"total  {tot_c:8.1f} {tot_t:8.1f}; rake-face friction T/N = "
          f"{rake['T'] / rake['N']:.3f} (mu set {mu_set:g})")
    print(f"\n{'u_um':>5s} {'contacts':>8s} {'p_MPa':>7s} {'tau_MPa':>7s} {'tau/p':>6s} "
          f"{'sliding':>7s} {'T_K':>6s} {'v_u m/s':>7s}")
    prows = []
    for k in range(nbin):
        c = prof[k, 0]
        if c == 0:
            continue
        p = prof[k, 1] / c / spacing / 1e6
        tau = prof[k, 2] / c / spacing / 1e6
        r = dict(u_um=k * a.bin * 1e6, contacts=c / n, p_MPa=p, tau_MPa=tau,
                 tau_over_p=prof[k, 2] / prof[k, 1], sliding=prof[k, 3] / c,
                 T_K=prof[k, 4] / c, v_u=prof[k, 5] / c)
        prows.append(r)
        print(f"{r['u_um']:5.0f} {r['contacts']:8.2f} {p:7.0f} {tau:7.0f} "
              f"{r['tau_over_p']:6.2f} {r['sliding']:7.2f} {r['T_K']:6.0f} {r['v_u']:7.2f}")
    out = Path(a.out) if a.out else Path(a.state).parent
    out.mkdir(parents=True, exist_ok=True)
    for name, data in (("tool_contact_zones.csv", rows), ("tool_contact_rake.csv", prows)):
        with open(out / name, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(data[0]))
            w.writeheader()
            w.writerows(data)
    print(f"\nwrote {out / 'tool_contact_zones.csv'} and {out / 'tool_contact_rake.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
