"""Measures of an orthogonal cut: forces on the tool per width, chip thickness, chip ratio, shear
angle, temperatures (the chip-formation issue; VALIDATION.md 7).

Frame (``chipsim.generator.scenes.tool_shape``): y is up, the tool moves along x with
``feedRate``; the uncut surface is the workpiece top ``y_top``; the cutting edge sits
``h = uncutChipThickness`` below it. For a tool moving along -x (``s = -1``; +x mirrors it):

- cutting force ``F'c = -s F_x / b`` and thrust force ``F't = F_y / b`` [N/mm]: the force the
  workpiece exerts on the tool, against the cutting motion and away from the workpiece
  (VALIDATION.md 7 signs, both positive in a normal cut); ``b`` the width: 1 mm of depth in 2D
  (plane strain forces are per unit depth), the workpiece's z extent in 3D;
- cut length: how far the edge has moved past the workpiece's front end [mm];
- the rake face leaves the edge along ``r = (-s sin gamma, cos gamma)`` (``gamma`` the rake
  angle, ``cuttingAngle``), its normal into the chip ``n = (s cos gamma, sin gamma)``; a chip
  particle at ``p`` has the rake coordinates ``u = (p - edge) . r`` (along the face) and
  ``w = (p - edge) . n`` (off the face);
- chip thickness ``h_c``: in the band ``BAND = (2 h, 3 h)`` of ``u`` (the chip sliding on the
  rake face, above the chip root), the largest ``w`` of the chip's particles (98th
  percentile, so a stray particle does not count) plus the particle radius (the particles'
  centres sit half a spacing inside the surface);
- chip ratio ``h_c / h`` (the compression ratio, VALIDATION.md 7's ``h_c/h``) and shear angle
  from it, ``tan phi = r cos gamma / (1 - r sin gamma)``, ``r = h / h_c`` (Merchant 1945);
- kinematic chip ratio, a check of the geometric one: mass conservation in the steady state
  makes the chip slide up the rake face at ``V h / h_c``; ``V / <v_u>`` with ``<v_u>`` the mean
  speed along ``r`` relative to the tool of the chip particles in the band;
- steady state: the window of the force history from half the final cut length to the end
  (``WINDOW_FROM`` of it), the rule of every reported mean;
- Merchant's consistency check from the measured forces: the friction angle
  ``beta = gamma + atan(F't / F'c)`` and the shear angle ``phi = 45 + gamma/2 - beta/2``;
  and the shear angle from the measured chip ratio. Merchant over-predicts phi for steels;
  VALIDATION.md 7 uses it as a consistency check. (Oxley's own AISI 1045 figures, phi 18.8 deg
  at F't/F'c = 0.62, give Merchant's phi = 29 deg: the minimum-energy angle relation is not
  one the reference meets.)
- tool-chip contact length ``l_c`` [m] (``rake_contact_length``): how far up the rake face the
  chip touches it without a break, from the edge; a particle touches where its centre lies
  within ``CONTACT_RADII`` particle radii of the face (the rigid surface pushes a particle
  whose centre comes closer than its radius), a break is a gap of more than ``CONTACT_GAP``
  radii between touching neighbours along ``u``. Oxley's theory gives ``l_c`` from its stress
  distribution (``benchmarks/oxley_model.py``): the friction force is the interface shear
  stress times ``l_c``, so a short contact lowers the thrust.
- depth of cut ``h_cut`` [m] (``cut_depth``): how far below the uncut surface the machined
  surface lies behind the tool, ``y_top - max(y_i + r_i)`` over the workpiece particles
  ``DEPTH_BAND = (1 h, 3 h)`` behind the edge (clear of the flank, which rises away from
  the machined surface). It equals ``h`` where the edge parts chip and workpiece at its own
  height; more where material from below the edge was drawn into the chip (forces grow
  with it, about in proportion).
- Merchant's force circle, the consistency of forces, chip ratio and stress field: the shear
  force on the shear plane ``F_s = F'c cos phi - F't sin phi`` over its length ``h / sin phi``
  is the shear-plane stress ``tau_s = F_s sin phi / h`` (``shear_plane_stress``), which must
  equal the flow stress in shear of the material on that plane, ``k = sigma_vM / sqrt(3)``
  measured from the particles (``shear_plane_flow_stress``: the median over the particles
  within ``width`` of the plane from the edge, at ``phi`` to the cutting direction, up to
  the uncut surface).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: the rake-coordinate band of the chip thickness measure, in uncut chip thicknesses
BAND = (2.0, 3.0)
#: the band behind the edge of the depth-of-cut measure, in uncut chip thicknesses
DEPTH_BAND = (1.0, 3.0)
#: the steady-state window starts at this fraction of the final cut length
WINDOW_FROM = 0.5
#: percentile of the chip particles' distance from the rake face taken as the chip's back
CHIP_PERCENTILE = 98.0
#: a particle touches the rake face within this many of its radii (its contact distance is one)
CONTACT_RADII = 1.1
#: a gap of more than this many radii (eight spacings) along the face ends the tool-chip contact:
#: the touching particles of the sheared contact layer lie 2-8 radii apart along the face, while
#: a chip that has left the face curls away from it by far more
CONTACT_GAP = 16.0


@dataclass(frozen=True)
class CuttingSetup:
    """The geometry of an orthogonal cut, from a CUTTING project (module docstring)."""

    dim: int
    h: float                 # uncut chip thickness [m]
    y_top: float             # the uncut surface [m]
    edge0: np.ndarray        # cutting edge at t = 0, (2,) [m]
    velocity: np.ndarray     # tool velocity (2,) [m/s]
    rake_deg: float          # rake angle gamma [deg]
    front: float             # x of the workpiece end the tool enters [m]
    width: float             # width the forces are divided by [m]
    sign: float              # -1: the tool moves along -x

    @classmethod
    def from_spec(cls, spec) -> "CuttingSetup":
        v = spec.values
        L, H, W = v["workpieceDimensions"]
        cx, cy = v["workpiecePosition"][0], v["workpiecePosition"][1]
        top = cy + 0.5 * H
        edge = np.array(v["cuttingEdgeCenter"][:2], np.float64)
        h = v["uncutChipThickness"] if v["uncutChipThickness"] is not None else top - edge[1]
        feed = np.array(v["feedRate"][:2], np.float64)
        sign = -1.0 if feed[0] <= 0.0 else 1.0
        front = cx + 0.5 * L if sign < 0 else cx - 0.5 * L
        width = 1.0 if spec.dim == 2 else W
        return cls(dim=spec.dim, h=float(h), y_top=float(top), edge0=edge, velocity=feed,
                   rake_deg=float(v["cuttingAngle"]), front=float(front), width=float(width),
                   sign=sign)

    @property
    def speed(self) -> float:
        return float(np.hypot(*self.velocity))

    def edge(self, t: float) -> np.ndarray:
        return self.edge0 + self.velocity * t

    def cut_length(self, t: float) -> float:
        """How far the edge has moved past the workpiece's front end [m] (0 before)."""
        return max(0.0, self.sign * (self.edge(t)[0] - self.front))

    def rake_frame(self) -> tuple[np.ndarray, np.ndarray]:
        g = math.radians(self.rake_deg)
        s = self.sign
        r = np.array([-s * math.sin(g), math.cos(g)])
        n = np.array([s * math.cos(g), math.sin(g)])
        return r, n

    def per_width(self, force) -> tuple[float, float]:
        """``(F'c, F't)`` [N/mm] of the force on the tool ``force`` (N; N/m in 2D)."""
        f = np.asarray(force, np.float64)
        scale = 1e-3 / self.width               # N/m -> N/mm
        return float(-self.sign * f[0] * scale), float(f[1] * scale)


def chip_measures(setup: CuttingSetup, x, v, radius, chip_mask, t: float) -> dict:
    """Chip thickness [m], chip ratio, shear angle [deg] and the kinematic chip ratio from the
    particles (module docstring). ``x, v: (n, d)``, ``chip_mask``: the free workpiece
    particles. NaN where the band holds no chip yet."""
    nan = dict(chip_thickness=math.nan, chip_ratio=math.nan, shear_angle=math.nan,
               chip_ratio_kinematic=math.nan, chip_particles=0)
    r_hat, n_hat = setup.rake_frame()
    rel = np.asarray(x)[:, :2] - setup.edge(t)
    u = rel @ r_hat
    w = rel @ n_hat
    h = setup.h
    band = chip_mask & (u > BAND[0] * h) & (u < BAND[1] * h) & (w > 0.0) & (w < 8.0 * h)
    band &= np.asarray(x)[:, 1] > setup.y_top
    if band.sum() < 3:
        return nan
    hc = float(np.percentile(w[band], CHIP_PERCENTILE) + np.median(radius[band]))
    ratio = hc / h
    phi = shear_angle(ratio, setup.rake_deg)
    vrel = np.asarray(v)[:, :2] - setup.velocity
    vu = float(np.mean(vrel[band] @ r_hat))
    kin = setup.speed / vu if vu > 0.0 else math.nan
    return dict(chip_thickness=hc, chip_ratio=ratio, shear_angle=phi,
                chip_ratio_kinematic=kin, chip_particles=int(band.sum()))


def shear_angle(chip_ratio: float, rake_deg: float) -> float:
    """Shear angle [deg] from the chip ratio ``h_c / h``: ``tan phi = r cos gamma / (1 - r sin
    gamma)`` with ``r = h / h_c`` (Merchant 1945; VALIDATION.md 7)."""
    if not (chip_ratio > 0.0):
        return math.nan
    r = 1.0 / chip_ratio
    g = math.radians(rake_deg)
    return math.degrees(math.atan2(r * math.cos(g), 1.0 - r * math.sin(g)))


def merchant_from_forces(fc: float, ft: float, rake_deg: float) -> dict:
    """Merchant's friction angle ``beta = gamma + atan(F't / F'c)`` and shear angle ``phi = 45
    + gamma/2 - beta/2`` [deg] from the measured forces (Merchant 1945)."""
    if not (fc > 0.0):
        return dict(friction_angle=math.nan, shear_angle_merchant=math.nan)
    beta = rake_deg + math.degrees(math.atan2(ft, fc))
    return dict(friction_angle=beta, shear_angle_merchant=45.0 + 0.5 * rake_deg - 0.5 * beta)


def shear_plane_stress(fc: float, ft: float, phi_deg: float, h: float) -> float:
    """Merchant's shear-plane shear stress ``tau_s = (F'c cos phi - F't sin phi) sin phi / h``
    [Pa] from the forces per width ``fc``, ``ft`` [N/m] (N/mm * 1e3), the shear angle [deg]
    and the uncut chip thickness ``h`` [m] (Merchant 1945, the force circle)."""
    if not (math.isfinite(phi_deg) and h > 0.0):
        return math.nan
    p = math.radians(phi_deg)
    return (fc * math.cos(p) - ft * math.sin(p)) * math.sin(p) / h


def shear_plane_flow_stress(setup: CuttingSetup, x, von_mises, mask, t: float,
                            phi_deg: float, width: float) -> float:
    """The flow stress in shear ``k = median(sigma_vM) / sqrt(3)`` [Pa] of the particles of
    ``mask`` within ``width`` [m] of the shear plane: the segment from the cutting edge at
    ``t``, at ``phi`` above the cutting direction (ahead of the tool), up to the uncut surface
    ``y_top`` (module docstring). NaN where no particle is near it."""
    if not math.isfinite(phi_deg):
        return math.nan
    p = math.radians(phi_deg)
    ahead = setup.velocity / setup.speed
    d = np.array([ahead[0] * math.cos(p), math.sin(p)])
    length = (setup.y_top - setup.edge(t)[1]) / math.sin(p)
    rel = np.asarray(x)[:, :2] - setup.edge(t)
    along = rel @ d
    off = np.abs(rel @ np.array([-d[1], d[0]]))
    near = np.asarray(mask) & (along >= 0.0) & (along <= length) & (off <= width)
    if not near.any():
        return math.nan
    return float(np.median(np.asarray(von_mises)[near]) / math.sqrt(3.0))


def rake_contact_length(setup: CuttingSetup, x, radius, chip_mask, t: float) -> float:
    """Tool-chip contact length ``l_c`` [m] along the rake face (module docstring): the rake
    coordinate ``u`` of the last touching particle reached from the edge without a gap of more
    than ``CONTACT_GAP`` radii, plus its radius; 0 where nothing touches. ``x: (n, d)``,
    ``radius: (n,)`` [m], ``chip_mask``: the free workpiece particles."""
    r_hat, n_hat = setup.rake_frame()
    rel = np.asarray(x)[:, :2] - setup.edge(t)
    u = rel @ r_hat
    w = rel @ n_hat
    radius = np.asarray(radius, np.float64)
    touch = chip_mask & (u > -radius) & (w < CONTACT_RADII * radius)
    if not touch.any():
        return 0.0
    order = np.argsort(u[touch])
    us, rs = u[touch][order], radius[touch][order]
    if us[0] > CONTACT_GAP * rs[0]:
        return 0.0
    gaps = np.diff(us) > CONTACT_GAP * rs[1:]
    last = int(np.argmax(gaps)) if gaps.any() else us.size - 1
    return float(max(0.0, us[last] + rs[last]))


def cut_depth(setup: CuttingSetup, x, radius, mask, t: float) -> float:
    """Depth of cut ``h_cut`` [m] (module docstring): the uncut surface ``y_top`` less the top
    of the machined surface, the highest ``y + r`` of the particles in ``mask`` (the free
    workpiece) between ``DEPTH_BAND`` uncut chip thicknesses behind the edge and below the
    edge's height plus ``h`` (the chip rises ahead of the edge, never behind it). NaN
    before the edge has moved ``DEPTH_BAND[0] h`` into the workpiece."""
    x = np.asarray(x)
    edge = setup.edge(t)
    behind = -setup.sign * (x[:, 0] - edge[0])           # distance behind the edge, along -s
    h = setup.h
    sel = (mask & (behind > DEPTH_BAND[0] * h) & (behind < DEPTH_BAND[1] * h)
           & (x[:, 1] < edge[1] + h))
    if setup.cut_length(t) < DEPTH_BAND[0] * h or not sel.any():
        return math.nan
    return float(setup.y_top - np.max(x[sel, 1] + np.asarray(radius)[sel]))


def steady_window(times, cut_lengths) -> tuple[float, float]:
    """The steady-state window ``[t0, t1]`` [s]: from the first time the cut length reaches
    ``WINDOW_FROM`` of its final value to the last row (module docstring)."""
    times = np.asarray(times, np.float64)
    cl = np.asarray(cut_lengths, np.float64)
    if times.size == 0:
        return (math.nan, math.nan)
    start = np.flatnonzero(cl >= WINDOW_FROM * cl[-1])
    t0 = float(times[start[0]]) if start.size else float(times[0])
    return (t0, float(times[-1]))


#: contact points closer to the edge than this many particle radii belong to the edge
EDGE_RADII = 1.0


def tool_contact_split(setup: CuttingSetup, pf, pc, t: float, clearance_deg: float,
                       radius: float) -> dict:
    """The force on the tool split into rake face, edge and flank, from the rigid-surface
    contacts of one step (``contact.RigidSurfaces``: ``pf`` (npair, 3) the force on each
    touching particle [N; N/m in 2D], ``pc`` (npair, 3) its contact point on the surface [m]).

    A contact belongs to the rake face where its point lies more than ``EDGE_RADII`` particle
    radii ``radius`` [m] up the face from the edge (rake coordinate ``u``), to the flank where
    it lies that far along the flank, which leaves the edge at the clearance angle ``alpha``
    above the cutting direction's opposite, ``f = (-s cos alpha, sin alpha)``; the rest is the
    edge. Per zone: ``Fc``, ``Ft`` [N/mm] (``CuttingSetup.per_width``), for the faces the
    normal force ``N`` (pressing the face) and the friction ``T`` along the face away from the
    edge [N/mm], and the number of contacts. ``rake_friction = T / N`` of the rake face is the
    mean friction the chip puts on it (Oxley's tan lambda). The zones' forces sum to the total.
    """
    pf = np.asarray(pf, np.float64)[:, :2]
    pc = np.asarray(pc, np.float64)[:, :2]
    live = np.abs(pf).sum(axis=1) > 0.0
    f_tool = -pf[live]
    rel = pc[live] - setup.edge(t)
    r_hat, n_rake = setup.rake_frame()
    a = math.radians(clearance_deg)
    s = setup.sign
    f_hat = np.array([-s * math.cos(a), math.sin(a)])
    n_flank = np.array([-s * math.sin(a), -math.cos(a)])     # out of the tool, downwards
    margin = EDGE_RADII * radius
    on_rake = rel @ r_hat > margin
    on_flank = ~on_rake & (rel @ f_hat > margin)
    zones = {"rake": on_rake, "flank": on_flank, "edge": ~on_rake & ~on_flank}
    out = {}
    for name, mask in zones.items():
        F = f_tool[mask].sum(axis=0) if mask.any() else np.zeros(2)
        fc, ft = setup.per_width(F)
        z = dict(Fc=fc, Ft=ft, contacts=int(mask.sum()))
        if name != "edge":
            n_out = n_rake if name == "rake" else n_flank
            t_hat = r_hat if name == "rake" else f_hat
            scale = 1e-3 / setup.width
            z["N"] = float(-(F @ n_out) * scale)
            z["T"] = float((F @ t_hat) * scale)
        out[name] = z
    N = out["rake"]["N"]
    out["rake_friction"] = out["rake"]["T"] / N if N > 0.0 else math.nan
    return out
