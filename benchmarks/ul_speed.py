"""Throughput of the 2D updated-Lagrangian solid (issue 14): particle-steps per second of two
source trees side by side in one run, on three problems:

- ``cut``: the shipped cut ``projects/cutting/aisi1045_oxley.json`` (4,144 particles, rigid
  tool, heat conduction, hourglass viscosity), ``--cut-steps`` steps (2,000) after 200 untimed
  ones; particle-steps count every particle, as ``benchmarks/cutting.py`` does;
- ``rings``: the colliding rubber rings (``benchmarks/sph_ul_rings.py``, its ``default``
  configuration: 17,608 particles, alpha = beta = 1), ``--rings-steps`` steps (300);
- ``taylor``: the 2D Taylor bar of the PySPH peer benchmark
  (``projects/benchmarks/taylor_bar_2d_peer.json``) resampled to 2,000 bar particles (spacing
  and support scaled together), fixed dt 1 ns, ``--taylor-steps`` steps (1,500); the bar's
  particles count (the plate is fixed).

Each measurement is a fresh process (``--tree`` directories on its ``PYTHONPATH``; the JIT
cache of each tree is warmed by an untimed run first), at 1 and 2 threads
(``NUMBA_NUM_THREADS``, ``OMP_WAIT_POLICY=PASSIVE``). The trees alternate, ``--repeat`` times,
and the best of the repeats is reported (the machine is shared: the best is the least
disturbed); the ratio is new over old in the same run. Prints a table and writes
``benchmarks/out/ul_speed.csv``:

    git worktree add /tmp/base 9152ef7
    python benchmarks/ul_speed.py --old /tmp/base --new . --repeat 3
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))

#: bar particles of the resampled Taylor bar
TAYLOR_PARTICLES = 2000


def _case(name: str, steps: int):
    """(simulation, particles counted, untimed steps) of one problem, built in this process
    (with whatever ``chipsim`` is first on the path)."""
    from chipsim import Simulation
    from chipsim.project import parse_project
    root = os.path.dirname(os.path.dirname(os.path.abspath(sys.modules["chipsim"].__file__)))
    if name == "cut":
        sim = Simulation.from_file(os.path.join(root, "projects", "cutting",
                                                "aisi1045_oxley.json"))
        return sim, sim.state.n, 200
    if name == "rings":
        with open(os.path.join(root, "projects", "validation", "rubber_rings_2d.json")) as f:
            d = json.load(f)
        d.update(artificialViscosityAlpha=1.0, artificialViscosityBeta=1.0,
                 kernelCorrection=True, xsphEpsilon=0.0)
        sim = Simulation.from_dict(d)
        return sim, int((~sim.state.fixed).sum()), 20
    if name == "taylor":
        path = os.path.join(root, "projects", "benchmarks", "taylor_bar_2d_peer.json")
        with open(path) as f:
            d = json.load(f)
        scale = (1407.0 / TAYLOR_PARTICLES) ** 0.5
        for row in d["sampleDistanceTable"]:
            row["value"] *= scale
        d["smoothingLength"] *= scale
        sim = Simulation.from_spec(parse_project(d, source=path))
        return sim, int((~sim.state.fixed).sum()), 20
    raise ValueError(name)


def measure(name: str, steps: int) -> dict:
    """Time ``steps`` steps of problem ``name`` in this process."""
    import numba
    sim, counted, warm = _case(name, steps)
    sim.step(warm)
    t0 = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - t0
    return dict(particles=counted, steps=steps, wall=wall, rate=counted * steps / wall,
                threads=numba.get_num_threads())


def run_child(tree: str, name: str, steps: int, threads: int) -> dict:
    env = dict(os.environ, PYTHONPATH=os.path.abspath(tree), NUMBA_NUM_THREADS=str(threads),
               OMP_WAIT_POLICY="PASSIVE")
    out = subprocess.run([sys.executable, os.path.abspath(__file__), "--child", name,
                          "--steps", str(steps)], env=env, capture_output=True, text=True,
                         check=True, cwd=os.path.abspath(tree))
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", required=False, help="source tree of the baseline")
    ap.add_argument("--new", default=os.path.dirname(HERE), help="source tree to measure")
    ap.add_argument("--cases", nargs="+", default=["cut", "rings", "taylor"])
    ap.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--cut-steps", type=int, default=2000)
    ap.add_argument("--rings-steps", type=int, default=300)
    ap.add_argument("--taylor-steps", type=int, default=1500)
    ap.add_argument("--out", default=os.path.join(HERE, "out"))
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--steps", type=int, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        print(json.dumps(measure(a.child, a.steps)))
        return 0
    trees = [("new", a.new)] + ([("old", a.old)] if a.old else [])
    steps = {"cut": a.cut_steps, "rings": a.rings_steps, "taylor": a.taylor_steps}
    for _, tree in trees:                       # JIT caches of both trees, untimed
        for name in a.cases:
            run_child(tree, name, 5, 1)
    rows = []
    for name in a.cases:
        for th in a.threads:
            best = {}
            for _ in range(a.repeat):
                for label, tree in reversed(trees):
                    r = run_child(tree, name, steps[name], th)
                    if label not in best or r["rate"] > best[label]["rate"]:
                        best[label] = r
            row = dict(case=name, threads=th, particles=best["new"]["particles"],
                       steps=steps[name], new_rate=best["new"]["rate"],
                       new_ms_per_step=1e3 * best["new"]["wall"] / steps[name])
            if "old" in best:
                row.update(old_rate=best["old"]["rate"],
                           old_ms_per_step=1e3 * best["old"]["wall"] / steps[name],
                           ratio=best["new"]["rate"] / best["old"]["rate"])
            rows.append(row)
            print(_fmt(row), flush=True)
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "ul_speed.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {path}")
    return 0


def _fmt(r: dict) -> str:
    s = (f"{r['case']:7s} {r['threads']} thr {r['particles']:6d} particles {r['steps']:5d} "
         f"steps   new {r['new_rate'] / 1e6:6.3f} M p-steps/s ({r['new_ms_per_step']:.2f} ms)")
    if "old_rate" in r:
        s += (f"   old {r['old_rate'] / 1e6:6.3f} M ({r['old_ms_per_step']:.2f} ms)"
              f"   x{r['ratio']:.2f}")
    return s


if __name__ == "__main__":
    sys.exit(main())
