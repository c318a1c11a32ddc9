"""Neighbour search benchmark: chipsim.neighbors.find_pairs against scipy.spatial.cKDTree.

For 3D clouds of 1e4, 1e5 and 1e6 particles, a cubic lattice and a uniform random cloud, each with
a radius giving about 30 neighbours per particle, times

- ``find_pairs(x, r)`` (grid build, cell sort, half list sorted by (i, j)), and
- ``cKDTree(x).query_pairs(r, output_type="ndarray")`` (tree build included),

best of ``--repeat`` runs after a JIT warm-up, checks that both find the same number of pairs, and
prints a table with the speed-up. Writes ``neighbors.csv`` and (if matplotlib is installed)
``neighbors.png`` into ``--out`` (default ``out/benchmarks``).

    python benchmarks/neighbors.py [--sizes 1e4,1e5,1e6] [--repeat 3] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from chipsim.neighbors import find_pairs  # noqa: E402

TARGET_NEIGHBOURS = 30


def lattice_neighbours(ratio: float) -> int:
    """Neighbours of an interior point of a cubic lattice within ``ratio`` spacings."""
    m = int(math.floor(ratio))
    k = np.arange(-m, m + 1)
    kx, ky, kz = np.meshgrid(k, k, k, indexing="ij")
    return int(np.count_nonzero(kx * kx + ky * ky + kz * kz <= ratio * ratio)) - 1


def lattice_cloud(n: int):
    """Cubic lattice of about n points, spacing 1 mm, and a radius for ~30 neighbours."""
    m = max(2, int(round(n ** (1.0 / 3.0))))
    s = 1e-3
    g = np.arange(m) * s
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    # interior counts: 1.95 s -> 26 (up to sqrt 3), 2.05 s -> 32 (adds the 6 at 2 s);
    # 2.05 s is closest to 30 and keeps every lattice distance clear of the radius
    ratio = 2.05
    return np.ascontiguousarray(x), ratio * s, lattice_neighbours(ratio)


def random_cloud(n: int, seed: int = 1):
    """Uniform random points in a 1 m cube, radius for a mean of 30 neighbours (bulk density)."""
    x = np.random.default_rng(seed).random((n, 3))
    r = (TARGET_NEIGHBOURS / (n * 4.0 / 3.0 * math.pi)) ** (1.0 / 3.0)
    return x, r, TARGET_NEIGHBOURS


def best_of(fn, repeat):
    best = math.inf
    out = None
    for _ in range(repeat):
        out = None
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def run(sizes, repeat, outdir):
    from scipy.spatial import cKDTree

    # JIT warm-up (loads the on-disk cache after the first run)
    t0 = time.perf_counter()
    find_pairs(np.random.default_rng(0).random((2000, 3)), 0.1)
    warm = time.perf_counter() - t0
    print(f"JIT warm-up: {warm:.2f} s")

    print(f"cubic lattice, interior neighbours within r: r = 1.95 s -> {lattice_neighbours(1.95)}, "
          f"r = 2.05 s -> {lattice_neighbours(2.05)} (used); uniform random: "
          f"r = (30 / (4/3 pi n))^(1/3) in a unit cube")
    rows = []
    header = (f"{'cloud':<8} {'n':>9} {'r/spacing':>9} {'nbrs':>6} {'pairs':>10} "
              f"{'find_pairs [s]':>14} {'cKDTree [s]':>12} {'speed-up':>9}")
    print(header)
    print("-" * len(header))
    for kind, maker in (("lattice", lattice_cloud), ("random", random_cloud)):
        for n in sizes:
            x, r, expected = maker(n)
            npart = x.shape[0]
            t_fp, (i, j) = best_of(lambda: find_pairs(x, r), repeat)
            npairs = i.shape[0]
            del i, j
            t_kd, p = best_of(lambda: cKDTree(x).query_pairs(r, output_type="ndarray"), repeat)
            if p.shape[0] != npairs:
                raise SystemExit(f"pair count mismatch: find_pairs {npairs}, cKDTree {p.shape[0]}")
            del p
            mean_nbrs = 2.0 * npairs / npart
            spacing = (1e-3 if kind == "lattice" else npart ** (-1.0 / 3.0))
            row = dict(cloud=kind, n=npart, radius=r, r_over_spacing=r / spacing,
                       interior_neighbours=expected, mean_neighbours=mean_nbrs, pairs=npairs,
                       find_pairs_s=t_fp, ckdtree_s=t_kd, speedup=t_kd / t_fp)
            rows.append(row)
            print(f"{kind:<8} {npart:>9d} {r / spacing:>9.3f} {mean_nbrs:>6.1f} {npairs:>10d} "
                  f"{t_fp:>14.4f} {t_kd:>12.4f} {t_kd / t_fp:>8.1f}x", flush=True)

    os.makedirs(outdir, exist_ok=True)
    csv_path = os.path.join(outdir, "neighbors.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {csv_path}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plot")
        return rows
    fig, ax = plt.subplots(figsize=(6, 4))
    for kind, style in (("lattice", "-"), ("random", "--")):
        sel = [r for r in rows if r["cloud"] == kind]
        ns = [r["n"] for r in sel]
        ax.loglog(ns, [r["find_pairs_s"] for r in sel], "o" + style, label=f"find_pairs, {kind}")
        ax.loglog(ns, [r["ckdtree_s"] for r in sel], "s" + style, label=f"cKDTree, {kind}")
    ax.set_xlabel("particles")
    ax.set_ylabel("build + query time [s] (best of %d)" % repeat)
    ax.set_title("neighbour pairs, 3D, ~30 neighbours")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    png_path = os.path.join(outdir, "neighbors.png")
    fig.savefig(png_path, dpi=120)
    print(f"wrote {png_path}")
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1e4,1e5,1e6", help="comma-separated particle counts")
    ap.add_argument("--repeat", type=int, default=3, help="runs per measurement (best is kept)")
    ap.add_argument("--out", default=os.path.join("out", "benchmarks"), help="output folder")
    a = ap.parse_args(argv)
    sizes = [int(float(s)) for s in a.sizes.split(",") if s]
    import numba

    load = ", ".join(f"{v:.1f}" for v in os.getloadavg()) if hasattr(os, "getloadavg") else "?"
    print(f"numba threads: {numba.get_num_threads()}, cpu count: {os.cpu_count()}, "
          f"load average before: {load} (timings need an otherwise idle machine)")
    run(sizes, a.repeat, a.out)


if __name__ == "__main__":
    main()
