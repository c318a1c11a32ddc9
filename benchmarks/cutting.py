"""Orthogonal cutting benchmark (chip-formation issue; VALIDATION.md 7): forces, chip ratio,
shear angle and peak temperature against Oxley's AISI 1045 case, with run time.

Every case is the shipped ``projects/cutting/aisi1045_oxley.json`` (rake -7 deg, clearance
7 deg, h = 0.15 mm, 200 m/min, 2D, all other keys as shipped) with a few keys changed:

    oxley       the shipped case as it is (1 mm of cut, h / 10 = 15 um)
    rake        rake angles -7, 0, +10, +20 deg (clearance kept at 7 deg)
    seedrake    the seed's rake angles -5, 0, 5, 30 deg
    thickness   h = 0.1, 0.15, 0.2 mm at the same spacing
    resolution  h / 10 and h / 20
    lattice     cubic and hcp (triangular) sampling of the workpiece (the hcp spacing the one
                nearest the case's that fills h with whole rows: 14.43 um, 12 rows of 12.5 um,
                at h / 10; the cubic lattice has 10 rows of 15 um)
    slice       2D plane strain against a 3D slice four particles thick between two mirror
                planes (``symmetryPlanes`` on both faces: plane strain through the slice)

``--cut MM`` shortens the cut (default: the shipped 1 mm), ``--dx-over-h`` coarsens every case
(default 1/10 = the shipped spacing; 'resolution' scales it), ``--set KEY=JSON`` changes a key
in every case, ``--jobs N`` runs N cases at once (each in its own process with
``--threads`` numba threads). The steady-state values are the run's ``"cutting"`` summary
(``chipsim.analysis.cutting``: the second half of the cut). Columns: Oxley's reference values
(VALIDATION.md 7) where the case is his, the relative errors, Merchant's shear angle from the
measured forces beside the one from the measured chip ratio, and the shear-plane shear stress
``tau_s = (F'c cos phi - F't sin phi) sin phi / h`` from the forces and the measured shear
angle (Merchant 1945) beside the flow stress in shear ``k_sz`` that the last state's particles
carry on that plane (``err_circle = tau_s / k_sz - 1``: forces, chip ratio and stress field
consistent through Merchant's force circle), and the tool-chip contact length ``lc_mm``
along the rake face (``chipsim.analysis.cutting.rake_contact_length``) against Oxley's theory's
0.442 mm (``err_lc``), the depth of cut ``h_cut_mm`` (how far below the uncut surface the
machined surface lies behind the tool: ``h`` where the edge parts chip and workpiece at its own
height) and the cutting force on the edge itself ``Fc_edge`` (within a particle radius of it).

Prints a table, writes ``cutting.csv`` and ``cutting.png`` (forces and chip ratio against the
rake angle where rake cases ran) into ``--out``; each case's run folder (``forces.csv``,
``run.json``, the last state) under ``--out/runs``.

    python benchmarks/cutting.py [--cases oxley rake ...] [--only CASE ...] [--cut MM]
                                 [--dx-over-h F] [--set KEY=JSON ...] [--jobs N]
                                 [--threads T] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from chipsim.analysis import cutting as CU

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PROJECT = ROOT / "projects" / "cutting" / "aisi1045_oxley.json"
#: Oxley's model, AISI 1045, 200 m/min, h = 0.15 mm, rake -7 deg (VALIDATION.md 7)
OXLEY = dict(cutting_force=357.0, thrust_force=220.0, chip_thickness=0.42, shear_angle=18.8)
#: tool-chip contact length of Oxley's theory for that case [mm] (``benchmarks/oxley_model.py``,
#: Lalwani et al. 2009 with the library's Johnson-Cook set; not part of the issue's reference)
OXLEY_CONTACT_LENGTH = 0.442

FIELDS = ["case", "rake_deg", "h_mm", "dx_um", "h_over_dx", "lattice", "particles", "steps",
          "wall_s", "particle_steps_per_s", "cut_mm", "Fc", "Ft", "chip_mm", "chip_ratio",
          "chip_ratio_kin", "phi_chip", "phi_merchant", "tau_s_MPa", "k_sz_MPa", "err_circle",
          "T_peak_K", "T_interface_K", "T_tool_K", "eps_p_peak", "lc_mm", "h_cut_mm", "Fc_edge",
          "err_Fc", "err_Ft",
          "err_chip", "err_lc", "status"]


def cases(names, dx_over_h):
    out = []
    for name in names:
        if name == "oxley":
            out.append(("oxley", {}))
        elif name in ("rake", "seedrake"):
            angles = (-7.0, 0.0, 10.0, 20.0) if name == "rake" else (-5.0, 0.0, 5.0, 30.0)
            for a in angles:
                out.append((f"rake{a:+g}", {"cuttingAngle": a, "wedgeAngle": 90.0 - 7.0 - a}))
        elif name == "thickness":
            for h in (0.1e-3, 0.15e-3, 0.2e-3):
                out.append((f"h{h * 1e3:g}", {"uncutChipThickness": h}))
        elif name == "resolution":
            for f in (1.0, 0.5):
                out.append((f"dx{f:g}", {"_dx_factor": f}))
        elif name == "slice":
            out.append(("slice_2d", {}))
            out.append(("slice_3d", {"_slice3d": True}))
        elif name == "lattice":
            for lat in ("cubic", "hcp"):
                # (cubic is the default: the same project as the shipped case)
                out.append((f"lattice_{lat}", {} if lat == "cubic" else {"samplingLattice": lat}))
        else:
            raise SystemExit(f"unknown case '{name}'")
    return out


def project_for(overrides: dict, cut_mm: float | None, dx_over_h: float, extra: dict) -> dict:
    d = json.loads(PROJECT.read_text())
    d.update(extra)
    f = overrides.pop("_dx_factor", 1.0)
    slice3d = overrides.pop("_slice3d", False)
    d.update(overrides)
    h = d["uncutChipThickness"]
    dx = h * dx_over_h * f
    if d.get("samplingLattice") == "hcp" and not slice3d:
        # the triangular lattice's rows are dx sqrt(3)/2 apart: take the spacing nearest dx
        # that fills h with whole rows, as the cubic lattice does, so the edge passes midway
        # between two rows in both (the scene anchors the top row half a row below the top)
        rows = max(1, round(h / (dx * math.sqrt(3.0) / 2.0)))
        dx = h / rows * 2.0 / math.sqrt(3.0)
    d["sampleDistanceTable"] = [{"material": "Steel", "value": dx},
                                {"material": "Tool", "value": dx}]
    if "smoothingLength" in d:
        d.pop("smoothingLength")
    # clamps three particle rows thick (the kernel support, H = 3 dx) whatever the spacing:
    # with one row the free particles above it lack neighbours and the clamp gives way
    # (thrust -58 % at 0.02 mm of cut)
    d["fixedLayerHeight"] = d["fixedColumnWidth"] = 3.0 * dx
    L, H, W = d["workpieceDimensions"]
    edge_x = d["cuttingEdgeCenter"][0]
    speed = abs(d["feedRate"][0])
    if cut_mm is not None:
        # the workpiece 0.8 mm longer than the cut: closer to the clamped far end the chip
        # changes (at h / 5 the volume rate above the surface fell from 0.96 h to 0.85 h once
        # less than 0.8 mm was left)
        cut = cut_mm * 1e-3
        L = cut + 0.8e-3
        d["workpieceDimensions"] = [L, H, W]
        d["maxSimulationTime"] = (cut + edge_x) / speed
    d["dimension"] = 2
    if slice3d:
        # four layers (W = 4 dx >= H = 3 dx) between mirror planes on both faces, the tool
        # wider than the slice
        W = 4.0 * dx
        d["dimension"] = 3
        d["workpieceDimensions"] = [L, H, W]
        d["toolDimensions"] = d["toolDimensions"][:2] + [W + 6.0 * dx]
        d["symmetryPlanes"] = [{"point": [0.0, 0.0, -0.5 * W], "normal": [0.0, 0.0, 1.0]},
                               {"point": [0.0, 0.0, 0.5 * W], "normal": [0.0, 0.0, -1.0]}]
    return d


def run_case(name, d: dict, args, out: Path) -> dict:
    run_dir = out / "runs" / name
    run_dir.mkdir(parents=True, exist_ok=True)
    pfile = run_dir / "project.json"
    pfile.write_text(json.dumps(d, indent=1))
    env = dict(os.environ, NUMBA_NUM_THREADS=str(args.threads))
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "chipsim", "run", str(pfile), "--out",
                           str(run_dir), "--quiet"], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    (run_dir / "stdout.txt").write_text(proc.stdout + proc.stderr)
    row = dict(case=name, rake_deg=d["cuttingAngle"], h_mm=d["uncutChipThickness"] * 1e3,
               dx_um=d["sampleDistanceTable"][0]["value"] * 1e6,
               h_over_dx=d["uncutChipThickness"] / d["sampleDistanceTable"][0]["value"],
               lattice=d.get("samplingLattice", "cubic"), status="ok" if proc.returncode == 0
               else f"exit {proc.returncode}")
    info_path = run_dir / "run.json"
    if proc.returncode != 0 or not info_path.exists():
        row["wall_s"] = wall
        return row
    info = json.loads(info_path.read_text())
    c = info.get("cutting", {})
    fc, ft = c.get("cutting_force", math.nan), c.get("thrust_force", math.nan)
    phi = c.get("shear_angle", math.nan)
    h = d["uncutChipThickness"]
    tau = CU.shear_plane_stress(fc * 1e3, ft * 1e3, phi, h) * 1e-6           # MPa
    k_sz = shear_zone_flow_stress(pfile, run_dir / info["state_files"][-1], phi) * 1e-6
    row.update(particles=info["particles"], steps=info["steps"], wall_s=info["wall_seconds"],
               particle_steps_per_s=info["particles"] * info["steps"] / info["wall_seconds"],
               cut_mm=c.get("cut_length"), Fc=fc, Ft=ft, chip_mm=c.get("chip_thickness"),
               chip_ratio=c.get("chip_ratio"), chip_ratio_kin=c.get("chip_ratio_kinematic_final"),
               phi_chip=phi, phi_merchant=c.get("shear_angle_merchant"), tau_s_MPa=tau,
               k_sz_MPa=k_sz, err_circle=tau / k_sz - 1.0,
               T_peak_K=c.get("peak_temperature"), T_interface_K=c.get("interface_temperature"),
               T_tool_K=c.get("tool_peak_temperature"), eps_p_peak=c.get("peak_plastic_strain"),
               lc_mm=c.get("contact_length"), h_cut_mm=c.get("cut_depth"),
               Fc_edge=c.get("edge_cutting_force"))
    if d["cuttingAngle"] == -7.0 and abs(h - 0.15e-3) < 1e-9:
        row.update(err_Fc=fc / OXLEY["cutting_force"] - 1, err_Ft=ft / OXLEY["thrust_force"] - 1,
                   err_chip=(row["chip_mm"] or math.nan) / OXLEY["chip_thickness"] - 1,
                   err_lc=(row["lc_mm"] or math.nan) / OXLEY_CONTACT_LENGTH - 1)
    return row


def shear_zone_flow_stress(project: Path, state_file: Path, phi: float) -> float:
    """The flow stress in shear on the shear plane of the last state [Pa]
    (``chipsim.analysis.cutting.shear_plane_flow_stress``, within half a kernel support,
    1.5 spacings, of the plane at the measured shear angle)."""
    from chipsim.io.hdf5_state import load_state
    from chipsim.project import load_project
    spec = load_project(project)
    state = load_state(state_file)[0]
    setup = CU.CuttingSetup.from_spec(spec)
    dx = spec.materials["Steel"].sampleDistance
    mask = (state.body == 0) & ~state.fixed
    return CU.shear_plane_flow_stress(setup, state.x, state.extra["von_mises"], mask,
                                      state.time, phi, 1.5 * dx)


def fmt(v):
    if isinstance(v, float):
        if not math.isfinite(v):
            return "nan"
        return f"{v:.4g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.3e}"
    return "" if v is None else str(v)


def plot(rows, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rk = sorted((r for r in rows if r["case"].startswith("rake") and r.get("Fc") is not None),
                key=lambda r: r["rake_deg"])
    if not rk:
        return None
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), dpi=110)
    a = [r["rake_deg"] for r in rk]
    a1.plot(a, [r["Fc"] for r in rk], "o-", label="F'c")
    a1.plot(a, [r["Ft"] for r in rk], "s-", label="F't")
    a1.plot([-7], [OXLEY["cutting_force"]], "k*", label="Oxley F'c")
    a1.plot([-7], [OXLEY["thrust_force"]], "kx", label="Oxley F't")
    a1.set_xlabel("rake angle [deg]")
    a1.set_ylabel("force per width [N/mm]")
    a1.legend()
    a1.grid(alpha=0.3)
    a2.plot(a, [r["chip_ratio"] for r in rk], "o-", label="chip ratio h_c/h")
    a2.set_xlabel("rake angle [deg]")
    a2.set_ylabel("h_c / h")
    a2b = a2.twinx()
    a2b.plot(a, [r["phi_chip"] for r in rk], "s--", color="C3", label="shear angle")
    a2b.set_ylabel("shear angle [deg]")
    a2.grid(alpha=0.3)
    fig.tight_layout()
    path = out / "cutting.png"
    fig.savefig(path)
    plt.close(fig)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=["oxley"])
    ap.add_argument("--cut", type=float, help="cut length [mm] (default: the shipped 1 mm)")
    ap.add_argument("--dx-over-h", type=float, default=0.1)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=JSON")
    ap.add_argument("--only", nargs="+", metavar="CASE",
                    help="run only these cases of the series (e.g. rake+0 h0.2)")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=str(HERE / "out" / "cutting"))
    args = ap.parse_args(argv)
    args.extra = {}
    for item in args.set:
        k, _, v = item.partition("=")
        args.extra[k] = json.loads(v)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    todo = [(name, project_for(dict(o), args.cut, args.dx_over_h, args.extra))
            for name, o in cases(args.cases, args.dx_over_h)
            if not args.only or name in args.only]
    # cases of one series that are another's (lattice_cubic, dx1 and h0.15 are the shipped
    # case) run once
    first = {}
    for name, d in todo:
        first.setdefault(json.dumps(d, sort_keys=True), name)
    unique = [(name, d) for name, d in todo if first[json.dumps(d, sort_keys=True)] == name]
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as ex:
        done = dict(zip([n for n, _ in unique],
                        ex.map(lambda c: run_case(c[0], c[1], args, out), unique)))
    rows = []
    for name, d in todo:
        same = first[json.dumps(d, sort_keys=True)]
        rows.append(dict(done[same], case=name) if same != name else done[name])
    with open(out / "cutting.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k) for k in FIELDS})
    cmd = "python benchmarks/cutting.py " + " ".join(sys.argv[1:] if argv is None else argv)
    print(f"# {cmd}")
    print(f"# Oxley (VALIDATION.md 7): F'c {OXLEY['cutting_force']:g} N/mm, F't "
          f"{OXLEY['thrust_force']:g} N/mm, chip {OXLEY['chip_thickness']:g} mm, shear angle "
          f"{OXLEY['shear_angle']:g} deg; Oxley's theory (benchmarks/oxley_model.py): tool-chip "
          f"contact {OXLEY_CONTACT_LENGTH:g} mm")
    cols = ["case", "rake_deg", "h_mm", "h_over_dx", "particles", "steps", "wall_s",
            "particle_steps_per_s", "cut_mm", "Fc", "Ft", "chip_mm", "chip_ratio",
            "chip_ratio_kin", "phi_chip", "phi_merchant", "tau_s_MPa", "k_sz_MPa",
            "err_circle", "T_peak_K", "T_interface_K", "lc_mm", "err_Fc", "err_Ft", "err_chip",
            "status"]
    print(" | ".join(cols))
    for r in rows:
        print(" | ".join(fmt(r.get(k)) for k in cols))
    p = plot(rows, out)
    print(f"wrote {out / 'cutting.csv'}" + (f", {p}" if p else ""))


if __name__ == "__main__":
    main()
