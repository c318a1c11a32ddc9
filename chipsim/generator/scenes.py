"""Scene builders: a validated ProjectSpec -> the bodies of a scene -> particle arrays (State).

The scene families are the seed's (user guide 2.3, report 4 and 6.3): BLOCK (a block above a
fixed floor, with an optional wedge and two obstacle blocks), CUTTING (a clamped workpiece and a
tool moving with feedRate), BOUNDARY (a bar on two obstacle blocks; a vessel of boundary
particles catching a liquid block) and, new, BODIES (any list of CSG bodies). The generator
knows nothing of solvers: it only places particles and says which are fixed.

Conventions: y is up, gravity acts along -y; 2D scenes live in the x-y plane. Fixed particles
move only with their prescribed velocity (zero for floors and clamps, feedRate for the tool).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from chipsim.errors import ProjectError
from chipsim.generator.boundary import estimate_normals
from chipsim.generator.sampling import (
    estimate_count,
    face_anchored_origin,
    lattice_origin,
    lattice_volume,
    particle_volumes,
    sample,
)
from chipsim.geometry.csg_json import shape_from_json, shape_to_json
from chipsim.geometry.shapes import (
    Box,
    Difference,
    Intersection,
    Ripple,
    Shape,
    Shell,
    Wedge,
)
from chipsim.materials import NO_MATERIAL
from chipsim.state import State


@dataclass
class BodyPlan:
    """A body before sampling: its shape, material and role."""

    name: str
    material: str
    shape: object
    fixed: bool = False
    boundary: bool = False            # surface only, boundary particles with normals
    velocity: tuple = (0.0, 0.0, 0.0)
    role: str = "body"                # body, floor, wedge, obstacle, workpiece, tool, vessel
    size_key: str = ""                # project key the body's size comes from (for messages)


@dataclass
class BodyInfo:
    """A sampled body: which particles (a slice of the state) it owns, and its shape (the CSG
    tree it was sampled from, ``chipsim.geometry.shapes``). The solvers take the rigid
    surfaces from these shapes (``chipsim.solvers.contact.RigidSurfaces.build``); the state
    file keeps them as JSON (``to_json`` / ``from_json``, ``chipsim.io.hdf5_state``)."""

    name: str
    material: str
    role: str
    start: int
    count: int
    fixed: bool
    boundary: bool
    shape: Shape | None = None

    def to_json(self) -> dict:
        """The body as a JSON-ready dict (the shape as its CSG tree, or None)."""
        return {"name": self.name, "material": self.material, "role": self.role,
                "start": int(self.start), "count": int(self.count), "fixed": bool(self.fixed),
                "boundary": bool(self.boundary),
                "geometry": None if self.shape is None else shape_to_json(self.shape)}

    @classmethod
    def from_json(cls, obj: dict, dim: int | None = None) -> BodyInfo:
        """Inverse of ``to_json``."""
        geometry = obj.get("geometry")
        shape = None if geometry is None else shape_from_json(geometry, key="bodies.geometry",
                                                              dim=dim)
        return cls(str(obj["name"]), str(obj["material"]), str(obj["role"]), int(obj["start"]),
                   int(obj["count"]), bool(obj["fixed"]), bool(obj["boundary"]), shape)


@dataclass
class Scene:
    state: State
    bodies: list[BodyInfo] = field(default_factory=list)

    def summary(self) -> list[str]:
        lines = []
        for b in self.bodies:
            flags = ", ".join(f for f, on in (("fixed", b.fixed), ("boundary", b.boundary)) if on)
            lines.append(f"{b.name:<12} {b.role:<10} {b.material:<12} {b.count:>9d}"
                         + (f"  ({flags})" if flags else ""))
        return lines


# ----------------------------------------------------------------------------------------------
# body plans per family
# ----------------------------------------------------------------------------------------------

def _box(center, size, dim):
    return Box(center=list(center)[:dim], size=list(size)[:dim])


def _block_plans(spec) -> list[BodyPlan]:
    v, d = spec.values, spec.dim
    velocity = tuple(v["fixedVelocity"]) if v["useFixedVelocity"] else (0.0, 0.0, 0.0)
    block = _box(v["blockPosition"], v["blockDimensions"], d)
    plans = [BodyPlan("block", v["blockMaterial"], block, velocity=velocity,
                      size_key="blockDimensions")]
    if v["floorMaterial"] != NO_MATERIAL:
        plans.append(BodyPlan("floor", v["floorMaterial"],
                              _box(v["floorPosition"], v["floorDimensions"], d), fixed=True,
                              role="floor", size_key="floorDimensions"))
    if v["wedgeMaterial"] != NO_MATERIAL:
        c, s, angle = v["wedgePosition"], v["wedgeDimensions"], v["wedgeAngle"]
        apex = [c[0], c[1] + 0.5 * s[1], c[2]][:d]
        sector = Wedge(apex=apex, angle1_deg=270.0 - 0.5 * angle, angle2_deg=270.0 + 0.5 * angle)
        plans.append(BodyPlan("wedge", v["wedgeMaterial"], Intersection(_box(c, s, d), sector),
                              fixed=True, role="wedge", size_key="wedgeDimensions"))
    plans += _obstacle_plans(spec, boundary=False)
    return plans


def _obstacle_plans(spec, boundary: bool) -> list[BodyPlan]:
    v, d = spec.values, spec.dim
    if v["obstacleBlocksMaterial"] == NO_MATERIAL:
        return []
    c, half = v["obstacleBlocksCenter"], 0.5 * v["obstacleBlocksDistance"]
    plans = []
    for name, sign in (("obstacle1", -1.0), ("obstacle2", 1.0)):
        center = [c[0] + sign * half, c[1], c[2]]
        shape = _box(center, v["obstacleBlocksDimensions"], d)
        plans.append(BodyPlan(name, v["obstacleBlocksMaterial"], shape, fixed=True,
                              boundary=boundary, role="obstacle",
                              size_key="obstacleBlocksDimensions"))
    return plans


def tool_shape(spec):
    """The tool: a wedge of angle ``wedgeAngle`` at ``cuttingEdgeCenter`` clipped to its box.

    Cutting along -x (feedRate.x <= 0): the rake face rises from the edge at the cutting (rake)
    angle gamma from the vertical, leaning back towards +x for gamma > 0; the flank face leaves
    the edge at the clearance angle alpha = 90 - beta - gamma above the horizontal. The tool is
    the sector between the two faces, angles alpha .. 90 - gamma (counter-clockwise from +x).
    Cutting along +x mirrors this. ``cuttingEdgeRadius`` rounds the edge (``Wedge``
    ``edge_radius``: an arc tangent to both faces; the faces and their intersection
    ``cuttingEdgeCenter`` stay).
    """
    v, d = spec.values, spec.dim
    edge = v["cuttingEdgeCenter"]
    tx, ty, tz = v["toolDimensions"]
    gamma, beta = v["cuttingAngle"], v["wedgeAngle"]
    alpha = 90.0 - beta - gamma
    lean = ty * math.tan(math.radians(max(-gamma, 0.0)))    # a negative rake leans forward
    forward = v["feedRate"][0] <= 0.0
    if forward:
        a1, a2 = alpha, 90.0 - gamma
        x0, x1 = edge[0] - lean, edge[0] + tx
    else:
        a1, a2 = 90.0 + gamma, 180.0 - alpha
        x0, x1 = edge[0] - tx, edge[0] + lean
    box = Box(center=[0.5 * (x0 + x1), edge[1] + 0.5 * ty, edge[2]][:d],
              size=[x1 - x0, ty, tz][:d])
    return Intersection(box, Wedge(apex=list(edge)[:d], angle1_deg=a1, angle2_deg=a2,
                                   edge_radius=v.get("cuttingEdgeRadius", 0.0)))


def _cutting_plans(spec) -> list[BodyPlan]:
    v, d = spec.values, spec.dim
    shape = _box(v["workpiecePosition"], v["workpieceDimensions"], d)
    if v["workpieceRippleAmplitude"] > 0.0 and v["workpieceRippleFrequency"] > 0.0:
        shape = Ripple(shape, amplitude=v["workpieceRippleAmplitude"],
                       frequency=v["workpieceRippleFrequency"])
    plans = [BodyPlan("workpiece", v["workpieceMaterial"], shape, role="workpiece",
                      size_key="workpieceDimensions")]
    tool = tool_shape(spec)
    sph = spec.method == "SPH"
    if sph:      # the seed's SPH tool is hollow: a shell of boundary particles (seed 7.4.2)
        tool = Shell(tool, thickness=spec.sample_distance(v["toolMaterial"]))
    plans.append(BodyPlan("tool", v["toolMaterial"], tool, fixed=True, boundary=sph, role="tool",
                          velocity=tuple(v["feedRate"]), size_key="toolDimensions"))
    return plans


def _vessel_shape(spec):
    v, d = spec.values, spec.dim
    c, s = v["vesselPosition"], v["vesselDimensions"]
    wall = spec.sample_distance(v["vesselMaterial"])
    outer = _box(c, s, d)
    inner_size = [s[0] - 2 * wall, s[1], s[2] - 2 * wall]
    inner_center = [c[0], c[1] + wall, c[2]]          # open at the top: the inner box pokes out
    return Difference(outer, _box(inner_center, inner_size, d))


def _boundary_plans(spec) -> list[BodyPlan]:
    v, d = spec.values, spec.dim
    sph = spec.method == "SPH"
    block = _box(v["blockPosition"], v["blockDimensions"], d)
    plans = [BodyPlan("block", v["blockMaterial"], block, size_key="blockDimensions")]
    plans += _obstacle_plans(spec, boundary=sph)
    if v["vesselMaterial"] != NO_MATERIAL:
        plans.append(BodyPlan("vessel", v["vesselMaterial"], _vessel_shape(spec), fixed=True,
                              boundary=sph, role="vessel", size_key="vesselDimensions"))
    return plans


def _bodies_plans(spec) -> list[BodyPlan]:
    plans = []
    for i, b in enumerate(spec.bodies):
        shape = shape_from_json(b.geometry, key=f"bodies[{i}].geometry", dim=spec.dim)
        if b.boundary:
            shape = Shell(shape, thickness=spec.sample_distance(b.material))
        plans.append(BodyPlan(b.name, b.material, shape, fixed=b.fixed, boundary=b.boundary,
                              velocity=tuple(b.velocity), size_key=f"bodies[{i}].geometry"))
    return plans


SCENES = {"BLOCK": _block_plans, "CUTTING": _cutting_plans, "BOUNDARY": _boundary_plans,
          "BODIES": _bodies_plans}


def plan_scene(spec) -> list[BodyPlan]:
    return SCENES[spec.family](spec)


# ----------------------------------------------------------------------------------------------
# size and memory
# ----------------------------------------------------------------------------------------------

def bodies_from_plan(spec, state: State) -> list[BodyInfo]:
    """The bodies of ``state`` re-planned from ``spec`` (``plan_scene``; body ``k`` of the
    state is plan ``k``): for a state file written before the file kept the bodies. ``start``
    and ``count``: the first particle and the number of particles of body ``k`` now."""
    bodies = []
    for k, p in enumerate(plan_scene(spec)):
        mine = np.flatnonzero(state.body == k)
        bodies.append(BodyInfo(p.name, p.material, p.role, int(mine[0]) if mine.size else 0,
                               int(mine.size), p.fixed or p.boundary, p.boundary, p.shape))
    return bodies


def neighbours_per_particle(spec) -> float:
    """Expected neighbours within the smoothing length h on the lattice: V_h / V_particle."""
    h, d = spec["smoothingLength"], spec.dim
    s = min(m.sampleDistance for m in spec.materials.values())
    vol = (4.0 / 3.0) * math.pi * h ** 3 if d == 3 else math.pi * h ** 2
    return vol / lattice_volume(s, spec["samplingLattice"], d)


def bytes_per_particle(spec) -> float:
    """Memory a particle costs in a run, estimated: arrays of ~40 float64 values (state, solver
    work arrays, snapshot copy) plus full and half neighbour lists with ~4 float64 of pair state
    per pair: 320 + 56 * neighbours bytes."""
    return 320.0 + 56.0 * neighbours_per_particle(spec)


def available_memory() -> int:
    """MemAvailable from /proc/meminfo in bytes (the machine's RAM where that is missing)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def estimate_scene(spec) -> dict:
    """Particle counts per body and the memory a run needs, before sampling anything."""
    counts = {}
    for p in plan_scene(spec):
        counts[p.name] = int(estimate_count(p.shape, spec.sample_distance(p.material),
                                            spec["samplingLattice"], spec.dim))
    n = sum(counts.values())
    return dict(counts=counts, particles=n, bytes=n * bytes_per_particle(spec),
                neighbours=neighbours_per_particle(spec))


def check_memory(spec, force: bool = False) -> dict:
    """Refuse a scene that would need more than 80 % of the available memory (unless forced)."""
    est = estimate_scene(spec)
    avail = available_memory()
    if est["bytes"] > 0.8 * avail and not force:
        raise ProjectError(
            f"the scene would need about {est['bytes'] / 2**30:.1f} GiB for about "
            f"{est['particles']:,} particles, more than the {avail / 2**30:.1f} GiB available; "
            "use a larger sampleDistanceTable value or smaller bodies, or --force",
            "sampleDistanceTable", source=spec.source)
    return est


# ----------------------------------------------------------------------------------------------
# sampling
# ----------------------------------------------------------------------------------------------

def cut_lattice_origin(spec, shape, spacing: float) -> np.ndarray:
    """The workpiece lattice of a cut (without ``latticeOrigin``): its top row half a row
    spacing below the top face and its first column half a spacing inside the end the tool
    enters (``face_anchored_origin``), so the uncut chip thickness h is whole rows when h / dy
    is whole and the cutting edge passes midway between two rows. Centred on the box, the
    rows of the shipped AISI 1045 case sat 5 um above and 10 um below the edge and the hcp
    rows 2.6 um below it; a row that the edge meets off its middle or misses splits unevenly,
    and the machined surface settled 0.5-2 spacings below the edge, more material in the
    chip, the forces 10-15 % apart between the two lattices (benchmarks/cutting.py lattice)."""
    side = 1 if spec.values["feedRate"][0] <= 0.0 else -1
    return face_anchored_origin(shape, spacing, spec["samplingLattice"], spec.dim,
                                faces={0: side, 1: 1})


def build_scene(spec, force: bool = False) -> Scene:
    """Sample every body of the scene into one State (particles grouped body by body)."""
    check_memory(spec, force=force)
    d, lattice = spec.dim, spec["samplingLattice"]
    origin = spec["latticeOrigin"]
    origin = None if origin is None else list(origin[:d])
    names = spec.material_names
    chunks = []
    for p in plan_scene(spec):
        s = spec.sample_distance(p.material)
        o = origin
        if o is None and p.role == "workpiece" and spec.family == "CUTTING":
            o = cut_lattice_origin(spec, p.shape, s)
        x = sample(p.shape, s, lattice=lattice, dim=d, origin=o)
        if x.shape[0] == 0:
            raise ProjectError(f"body '{p.name}' has no particles at sample distance {s:g} m",
                               p.size_key, source=spec.source)
        vol = particle_volumes(x, s, lattice, d, lattice_origin(p.shape, s, lattice, d, o))
        chunks.append((p, x, s, vol))
    n = sum(x.shape[0] for _, x, _, _ in chunks)
    state = State.allocate(n, d, names)
    bodies = []
    start = 0
    for index, (p, x, s, vol) in enumerate(chunks):
        sl = slice(start, start + x.shape[0])
        m = spec.materials[p.material]
        state.x[sl] = x
        state.x0[sl] = x
        state.v[sl] = np.asarray(p.velocity[:d], np.float64)
        state.rho[sl] = m.density
        state.m[sl] = m.density * vol
        state.radius[sl] = 0.5 * s
        state.material[sl] = names.index(p.material)
        state.body[sl] = index
        state.fixed[sl] = p.fixed or p.boundary
        state.boundary[sl] = p.boundary
        if p.boundary and x.shape[0] > d:
            state.normal[sl] = estimate_normals(x, 2.0 * s, inside_hint=p.shape)
        bodies.append(BodyInfo(p.name, p.material, p.role, start, x.shape[0],
                               p.fixed or p.boundary, p.boundary, p.shape))
        start += x.shape[0]
    if spec.family == "CUTTING":
        _clamp_workpiece(spec, state, bodies[0])
    return Scene(state=state, bodies=bodies)


def _clamp_workpiece(spec, state: State, wp: BodyInfo) -> None:
    """Fix the bottom layers and the far end columns of the workpiece (seed 4.5, fig. 4.1)."""
    v = spec.values
    sl = slice(wp.start, wp.start + wp.count)
    x = state.x[sl]
    L, H = v["workpieceDimensions"][0], v["workpieceDimensions"][1]
    cx, cy = v["workpiecePosition"][0], v["workpiecePosition"][1]
    bottom = cy - 0.5 * H
    fixed = x[:, 1] < bottom + v["fixedLayerHeight"]
    if v["feedRate"][0] <= 0.0:          # tool comes from +x: clamp the far (left) end
        column = x[:, 0] < cx - 0.5 * L + v["fixedColumnWidth"]
    else:
        column = x[:, 0] > cx + 0.5 * L - v["fixedColumnWidth"]
    fixed |= column & (x[:, 1] < bottom + v["fixedColumnHeight"])
    state.fixed[sl] = fixed
