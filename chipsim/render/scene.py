"""From a Snapshot and the view settings to the arrays a renderer draws: pure numpy.

``build_render_data(snapshot, settings, ranges)`` selects the particles inside the clipping slab,
colours them by the chosen attribute (colour map over a local, global or fixed range, or the
material palette), and builds line lists for the vector field (arrows), the neighbour-grid
cells and the legend, and shaded triangles of the rigid surfaces (tool, anvil, floor) and the
symmetry planes (``surface_geometry``; the particles of a body drawn as a surface are left out
unless ``surface_particles``). Both renderers (GLSL point sprites and GL 1.4 points) and the
offscreen frame writer draw the same ``RenderData``, so a picture does not depend on where it
is made.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from chipsim.render import colormap as cm

#: cells per axis drawn at most by the neighbour-grid view (a 3D grid has 3 (n+1)^2 lines)
MAX_GRID_CELLS = 256
#: longest arrow of the vector field, in particle diameters (auto scale)
ARROW_DIAMETERS = 3.0


@dataclass
class RenderSettings:
    """What the user chose in the visualisation panel (user guide 3.2)."""

    attribute: str = "material"
    colormap: str = cm.DEFAULT_COLORMAP      # or cm.COMPONENTS for vector attributes
    range_mode: str = "local"                # "local" | "global" | "fixed"
    vmin: float | None = None                # fixed ends [unit of the attribute]: a given
    vmax: float | None = None                # end overrides the automatic one in every mode
                                             # (values outside clamp to the ends); None: the
                                             # end of the local/global range ("fixed": local)
    vector_field: bool = False               # arrows instead of spheres
    vector_scale: float | None = None        # arrow length per unit of the vector [m / unit]
    clip: bool = False                       # show one slab between two planes
    clip_axis: int = 2                       # 0 = x, 1 = y, 2 = z
    clip_center: float = 0.5                 # slab centre as a fraction of the bounding box
    clip_thickness: float | None = None      # [m]; None: one particle diameter
    smoothing_spheres: bool = False          # rings of radius h around the particles
    grid_cells: bool = False                 # neighbour-grid cell edges
    gamma: float = 1.0                       # luma correction, c ** (1 / gamma)
    shading: str = "lit"                     # "lit" pseudo-spheres | "flat" discs
    show_fixed: bool = True                  # draw fixed particles (floors, tools)
    cull_hidden: bool = True                 # skip particles buried inside a solid (3D),
                                             # see hidden_inside
    cull_min: int = 20000                    # ... in scenes of at least this many particles
    show_legend: bool = True
    rigid_surfaces: bool = True              # draw rigid surfaces (tool, anvil, floor) and
                                             # symmetry planes as shaded geometry
    surface_particles: bool = False          # ... and also the particles of those bodies
    hidden_materials: frozenset = frozenset()   # material names not drawn (particles and
                                                # rigid surfaces of the material)
    hidden_bodies: frozenset = frozenset()      # state body indices not drawn
    background: tuple = (0.11, 0.12, 0.14)   # RGB in [0, 1]


@dataclass
class Legend:
    """What the colour legend shows."""

    title: str
    unit: str = ""
    kind: str = "scalar"                     # "scalar" | "constant" (one value, vmin ==
                                             # vmax) | "category" | "components"
    vmin: float = 0.0
    vmax: float = 0.0
    colormap: str = cm.DEFAULT_COLORMAP
    categories: list = field(default_factory=list)   # [(name, (r, g, b) uint8)]


@dataclass
class RenderData:
    """Arrays for one frame (float32 positions/radii, uint8 colours), already clipped."""

    positions: np.ndarray            # (k, 3) float32 [m]
    radius: np.ndarray               # (k,) float32 [m]
    colors: np.ndarray               # (k, 3) uint8
    lines: np.ndarray                # (2 l, 3) float32 [m]: arrows and grid, pairs of ends
    line_colors: np.ndarray          # (2 l, 3) uint8
    ring_radius: float               # smoothing-length ring radius [m], 0: none
    legend: Legend
    bounds: tuple                    # (lo, hi) of the whole scene, (3,) each [m]
    total: int                       # particles in the snapshot
    spheres: bool = True             # False in vector-field mode (arrows only)
    #: shaded triangles of the rigid surfaces and symmetry planes: vertices (3 t, 3) float32
    #: [m], normals (3 t, 3) float32, colours (3 t, 4) uint8 RGBA; the first ``mesh_opaque``
    #: vertices are opaque (rigid bodies), the rest translucent (symmetry planes)
    mesh_positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.float32))
    mesh_normals: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.float32))
    mesh_colors: np.ndarray = field(default_factory=lambda: np.zeros((0, 4), np.uint8))
    mesh_opaque: int = 0
    #: (k,) int64: the snapshot index of every drawn particle (for the probe)
    index: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))

    @property
    def count(self) -> int:
        return int(self.positions.shape[0])


#: default view of 3D scenes: from the front right, a little from above (radians)
DEFAULT_YAW_3D = 0.55
DEFAULT_PITCH_3D = 0.40


def default_camera(snapshot, aspect: float = 1.0):
    """An orbit camera fitted to the snapshot's bounding box (2D: straight onto the x-y plane)."""
    from chipsim.render.camera import Camera
    cam = Camera()
    lo, hi = snapshot.bounds()
    if snapshot.dim == 2:
        cam.fit(lo, hi, aspect, yaw=0.0, pitch=0.0)
    else:
        cam.fit(lo, hi, aspect, yaw=DEFAULT_YAW_3D, pitch=DEFAULT_PITCH_3D)
    return cam


#: camera presets (yaw, pitch) [rad]; "fit all" is ``default_camera``; "cutting zone" is a
#: front view framing the workpiece and the tool's edge (``cutting_zone``); 2D scenes are
#: always seen face-on
PRESETS = {
    "fit all": None,
    "front": (0.0, 0.0),                 # from +z, looking along -z onto the x-y plane
    "side": (0.5 * np.pi, 0.0),          # from +x
    "top": (0.0, np.radians(89.0)),      # from above (+y)
    # 3D: a little from the right and above, so the view does not look straight along the
    # lattice (where the tunnels between buried particles show, see hidden_inside); 2D: face-on
    "cutting zone": (0.15, 0.10),
    # the cutting zone's view, its target moving with the tool from snapshot to snapshot
    # (chipsim.gui.gl_widget: tool_position)
    "follow tool": (0.15, 0.10),
}


def cutting_parts(snapshot):
    """(workpiece mask, tool mask) of a cutting scene, or None.

    A scene with a tool (``snapshot.tool``): the workpiece is the body with the most free
    particles, the tool the body of fixed particles only whose lowest point is nearest the
    workpiece's top (the Snapshot names the tool but does not carry body indices by name)."""
    if not snapshot.tool or snapshot.n == 0:
        return None
    bodies = np.unique(snapshot.body)
    free = {int(b): int((~snapshot.fixed[snapshot.body == b]).sum()) for b in bodies}
    work = max(free, key=free.get)
    if free[work] == 0:
        return None
    wmask = snapshot.body == work
    top = float(snapshot.x[wmask, 1].max())
    fixed_bodies = [b for b in free if free[b] == 0 and b != work]
    if not fixed_bodies:
        return None
    tool = min(fixed_bodies, key=lambda b: abs(float(snapshot.x[snapshot.body == b, 1].min())
                                               - top))
    return wmask, snapshot.body == tool


def cutting_zone(snapshot):
    """(lo, hi) (3,) [m] of the cutting zone: the workpiece and the part of the tool within
    half a workpiece height above its top (the edge and the rake face); None if not a
    cutting scene."""
    parts = cutting_parts(snapshot)
    if parts is None:
        return None
    wmask, tmask = parts
    p, r = snapshot.positions3(), snapshot.radius
    wlo = np.array([p[wmask, k].min() for k in range(3)]) - float(r[wmask].max())
    whi = np.array([p[wmask, k].max() for k in range(3)]) + float(r[wmask].max())
    reach = whi[1] + 0.5 * (whi[1] - wlo[1])
    near = tmask & (p[:, 1] <= reach)
    lo, hi = wlo.copy(), whi.copy()
    if near.any():
        tr = float(r[near].max())
        lo = np.minimum(lo, np.array([p[near, k].min() for k in range(3)]) - tr)
        hi = np.maximum(hi, np.array([p[near, k].max() for k in range(3)]) + tr)
    if snapshot.dim == 2:
        lo[2], hi[2] = snapshot.bounds()[0][2], snapshot.bounds()[1][2]
    return lo, hi


#: the preset that looks along the clipping slab's axis (``RenderSettings.clip_axis``), onto
#: the slab: the side (x), top (y) or front (z) view (``preset_for_clip_axis``)
ALONG_CLIP_AXIS = "along the clip axis"
CLIP_AXIS_PRESETS = ("side", "top", "front")


def preset_for_clip_axis(axis: int) -> str:
    """The preset that looks along axis ``axis`` (0 = x, 1 = y, 2 = z) onto the clip slab."""
    return CLIP_AXIS_PRESETS[int(axis)]


def available_presets(snapshot) -> list[str]:
    """The camera presets that make sense for ``snapshot`` (2D: drawn face-on only)."""
    names = (["fit all", "front"] if snapshot.dim == 2
             else ["fit all", "front", "side", "top", ALONG_CLIP_AXIS])
    if cutting_zone(snapshot) is not None:
        names += ["cutting zone", "follow tool"]
    return names


def tool_position(snapshot):
    """(3,) [m]: where the tool is, for a camera that follows it: the offset of its rigid
    surface, else the mean of its particles; None without a tool."""
    for surf in snapshot.surfaces:
        if surf.role == "tool":
            return np.asarray(surf.offset, np.float64).copy()
    parts = cutting_parts(snapshot)
    if parts is None:
        return None
    p = snapshot.positions3()[parts[1]]
    return np.array([p[:, k].mean() for k in range(3)])


def initial_preset(snapshot) -> str:
    """The view a scene opens with: the cutting zone in cutting scenes, else "fit all"."""
    return "cutting zone" if "cutting zone" in available_presets(snapshot) else "fit all"


def preset_camera(snapshot, preset: str, aspect: float = 1.0):
    """An orbit camera for ``preset`` (a key of ``PRESETS``) fitted to ``snapshot``."""
    from chipsim.render.camera import Camera
    if preset not in PRESETS:
        raise ValueError(f"unknown view {preset!r}; known: {', '.join(PRESETS)}")
    if PRESETS[preset] is None:
        return default_camera(snapshot, aspect)
    yaw, pitch = PRESETS[preset]
    if snapshot.dim == 2:
        yaw, pitch = 0.0, 0.0
    scene = snapshot.bounds()
    box = cutting_zone(snapshot) if preset in ("cutting zone", "follow tool") else None
    lo, hi = box if box is not None else scene
    cam = Camera()
    cam.frame(lo, hi, aspect, yaw, pitch, scene=scene)
    return cam


#: colour of a rigid surface when the view is not coloured by material (RGB uint8)
SURFACE_GREY = (172, 178, 190)
#: symmetry planes: RGBA uint8 (translucent)
PLANE_RGBA = (90, 160, 235, 80)
#: a symmetry plane in 2D: a band this fraction of the scene's size wide on its far side
PLANE_BAND = 0.03


#: the rigid-body arrays (``Snapshot.rigid``) of a tool that conducts heat, surface number b:
#: cell temperatures [K] and cell centres in the body frame [m] (``chipsim.solvers.tool_heat``)
TOOL_TEMPERATURE, TOOL_CELLS = "tool_temperature_{}", "tool_cells_{}"


def tool_vertex_temperatures(snapshot, number: int, surf) -> np.ndarray | None:
    """Temperature [K] at each triangle vertex of rigid surface ``number`` of ``snapshot``
    (``(3 t,)``): that of the tool cell nearest to the vertex in the body's frame; None where
    the surface carries no temperature grid (an adiabatic tool, another solver)."""
    T = snapshot.rigid.get(TOOL_TEMPERATURE.format(number))
    cells = snapshot.rigid.get(TOOL_CELLS.format(number))
    if T is None or cells is None or np.size(T) == 0:
        return None
    nearest = _nearest_cells(surf.triangles, np.asarray(cells, np.float64))
    return np.asarray(T, np.float64)[nearest]


#: vertex -> nearest cell of a surface's triangles (the body frame does not change)
_NEAREST: dict = {}


def _nearest_cells(triangles: np.ndarray, cells: np.ndarray) -> np.ndarray:
    key = (id(triangles), cells.shape, float(cells.sum()))
    hit = _NEAREST.get(key)
    if hit is not None and hit[0] is triangles:
        return hit[1]
    d = cells.shape[1]
    verts = np.asarray(triangles, np.float64).reshape(-1, 3)[:, :d]
    out = np.empty(verts.shape[0], np.int64)
    for a in range(0, verts.shape[0], 1024):            # brute force, once per surface
        v = verts[a:a + 1024]
        out[a:a + 1024] = np.argmin(((v[:, None, :] - cells[None, :, :]) ** 2).sum(axis=2),
                                    axis=1)
    if len(_NEAREST) > 16:
        _NEAREST.clear()
    _NEAREST[key] = (triangles, out)
    return out


def tool_cell_quads(snapshot, number: int, surf, legend) -> tuple[np.ndarray, np.ndarray]:
    """2D: the heat cells of rigid surface ``number`` as squares where the body is now, two
    triangles each (``(6 c, 3)`` float32 [m]), in the colour of the cell's temperature on
    ``legend``'s map and range (``(6 c, 4)`` uint8)."""
    T = np.asarray(snapshot.rigid[TOOL_TEMPERATURE.format(number)], np.float64)
    c = np.asarray(snapshot.rigid[TOOL_CELLS.format(number)], np.float64)[:, :2]
    xs = np.unique(np.round(c[:, 0], 12))
    h = 0.5 * (float(np.min(np.diff(xs))) if xs.size > 1 else 1.0)
    corners = np.array([[-h, -h], [h, -h], [h, h], [-h, -h], [h, h], [-h, h]])
    q = np.zeros((c.shape[0], 6, 3))
    q[:, :, :2] = c[:, None, :] + corners[None, :, :]
    q[:, :, :2] += np.asarray(surf.offset[:2], np.float64)
    rgb = _heat_colors(T, legend)
    qcol = np.repeat(np.c_[rgb, np.full(T.size, 255, np.uint8)].astype(np.uint8), 6, axis=0)
    return q.reshape(-1, 3).astype(np.float32), qcol


def _heat_colors(T: np.ndarray, legend) -> np.ndarray:
    if legend.kind == "constant":             # the particles all at one temperature
        return np.tile(cm.constant_color(legend.colormap), (T.size, 1)).astype(np.uint8)
    return cm.map_scalars(T, legend.vmin, legend.vmax, legend.colormap)


def surface_geometry(snapshot, settings: RenderSettings, legend=None):
    """(positions (3 t, 3), normals (3 t, 3), colours (3 t, 4) uint8, opaque vertex count,
    outline lines (2 e, 3), outline colours (2 e, 3) uint8) of the rigid surfaces and
    symmetry planes of ``snapshot`` (empty arrays when there are none or they are off).

    Coloured by temperature (``legend`` the particles' scalar legend of ``temperature``), a
    tool that conducts heat is drawn in the temperatures of its cells on the particles' colour
    map and range (2D: the cells as squares, ``tool_cell_quads``, over the surface; the
    surface's vertices in the colour of their nearest cell, ``tool_vertex_temperatures``), so
    the heat flowing from the chip into the tool shows; every other surface is grey, or its
    material's colour by material."""
    pos, nrm, col = [np.zeros((0, 3))], [np.zeros((0, 3))], [np.zeros((0, 4), np.uint8)]
    lines, lcol = [np.zeros((0, 3))], [np.zeros((0, 3), np.uint8)]
    if not settings.rigid_surfaces:
        return (*_stack_mesh(pos, nrm, col), 0, *_stack_lines(lines, lcol))
    lo, hi = snapshot.bounds()
    size = float((hi - lo).max()) if snapshot.n else 1.0
    lift = np.array([0.0, 0.0, 1e-3 * size]) if snapshot.dim == 2 else np.zeros(3)
    by_material = settings.attribute == "material"
    section = slab_range(snapshot, settings) if snapshot.dim == 3 else None
    by_heat = (legend is not None and settings.attribute == "temperature"
               and legend.kind in ("scalar", "constant"))
    for number, surf in enumerate(snapshot.surfaces):
        if surface_hidden(surf, snapshot, settings):
            continue
        tri3 = surf.world_triangles()
        nrm3 = surf.normals
        heat = tool_vertex_temperatures(snapshot, number, surf) if by_heat else None
        if heat is not None:
            heat = heat.reshape(-1, 3)
        if section is not None and tri3.shape[0]:
            # a clipping slab: only the surface within it (the tool's section, seen through
            # its cut; the faces in front of the slab would hide it)
            axis, a, b = section
            keep = (tri3[:, :, axis].max(axis=1) >= a) & (tri3[:, :, axis].min(axis=1) <= b)
            tri3, nrm3 = tri3[keep], nrm3[keep]
            if heat is not None:
                heat = heat[keep]
        tri = tri3.reshape(-1, 3)
        if tri.shape[0] == 0:
            continue
        if by_material and surf.material >= 0:
            rgb = cm.palette_color(surf.material).astype(np.uint8)
        else:
            rgb = np.array(SURFACE_GREY, np.uint8)
        if heat is not None and snapshot.dim == 2:
            # the heat cells themselves, one flat square each, just in front of the surface
            # (a triangle of the outline's fan spans the whole tool: its vertex colours would
            # smear the field into bands); the surface under them fills the staircase edge
            quads, qcol = tool_cell_quads(snapshot, number, surf, legend)
            pos.append(quads + 0.5 * lift.astype(np.float32))
            nrm.append(np.tile(np.array([0.0, 0.0, 1.0], np.float32), (quads.shape[0], 1)))
            col.append(qcol)
        pos.append(tri)
        nrm.append(nrm3.reshape(-1, 3))
        if heat is not None:
            rgb_v = _heat_colors(heat.ravel(), legend)
            col.append(np.c_[rgb_v, np.full(rgb_v.shape[0], 255, np.uint8)].astype(np.uint8))
        else:
            col.append(np.tile(np.r_[rgb, 255].astype(np.uint8), (tri.shape[0], 1)))
        edge = surf.world_outline()
        if edge.shape[0]:
            lines.append(edge + lift)
            lcol.append(np.tile((0.55 * rgb).astype(np.uint8), (edge.shape[0], 1)))
    opaque = int(sum(p.shape[0] for p in pos))
    if snapshot.symmetry_planes:
        from chipsim.snapshot_geometry import plane_quad
        grow = 0.15 * size
        for plane in snapshot.symmetry_planes:
            if section is not None and abs(plane.normal[section[0]]) > 0.9:
                continue                        # it would cover the slab
            quad = plane_quad(plane, lo - grow, hi + grow, snapshot.dim,
                              band=PLANE_BAND * size).reshape(-1, 3)
            pos.append(quad)
            nrm.append(np.tile(plane.normal if snapshot.dim == 3 else [0.0, 0.0, 1.0],
                               (quad.shape[0], 1)))
            col.append(np.tile(np.array(PLANE_RGBA, np.uint8), (quad.shape[0], 1)))
            if snapshot.dim == 2:               # the plane itself: a line
                lines.append(quad[:2] + lift)
                lcol.append(np.tile(np.array(PLANE_RGBA[:3], np.uint8), (2, 1)))
    return (*_stack_mesh(pos, nrm, col), opaque, *_stack_lines(lines, lcol))


def _stack_mesh(pos, nrm, col):
    return (np.ascontiguousarray(np.concatenate(pos), np.float32),
            np.ascontiguousarray(np.concatenate(nrm), np.float32),
            np.ascontiguousarray(np.concatenate(col), np.uint8))


def _stack_lines(lines, lcol):
    return np.concatenate(lines), np.concatenate(lcol)


def surface_bodies(snapshot) -> np.ndarray:
    """State body indices drawn as rigid surfaces, (k,) int64."""
    return np.array([s.body for s in snapshot.surfaces], np.int64)


def slab_range(snapshot, settings: RenderSettings):
    """(axis, lo, hi) [m] of the clipping slab, or None when not clipping."""
    if not settings.clip or snapshot.n == 0:
        return None
    axis = int(settings.clip_axis)
    lo, hi = snapshot.bounds()
    centre = lo[axis] + float(settings.clip_center) * (hi[axis] - lo[axis])
    thick = settings.clip_thickness
    if thick is None:
        thick = 2.0 * float(np.median(snapshot.radius))
    return axis, centre - 0.5 * thick, centre + 0.5 * thick


def hidden_material_indices(snapshot, settings: RenderSettings) -> np.ndarray:
    """Indices into ``snapshot.material_names`` of the materials the user hid, (k,) int64."""
    if not settings.hidden_materials:
        return np.zeros(0, np.int64)
    return np.array([k for k, name in enumerate(snapshot.material_names)
                     if name in settings.hidden_materials], np.int64)


def surface_hidden(surf, snapshot, settings: RenderSettings) -> bool:
    """A rigid surface the user hid (its body, or its material)."""
    if surf.body in settings.hidden_bodies:
        return True
    names = snapshot.material_names
    return 0 <= surf.material < len(names) and names[surf.material] in settings.hidden_materials


def slab(snapshot, settings: RenderSettings) -> np.ndarray:
    """Boolean mask of the particles in the clipping slab [c - t/2, c + t/2) on one axis.

    Half open, so that a slab of one diameter centred between two lattice layers shows one.
    """
    n = snapshot.n
    mask = np.ones(n, bool)
    if not settings.show_fixed:
        mask &= ~snapshot.fixed
    hidden = hidden_material_indices(snapshot, settings)
    if hidden.size:
        mask &= ~np.isin(snapshot.material, hidden)
    if settings.hidden_bodies:
        mask &= ~np.isin(snapshot.body, np.fromiter(settings.hidden_bodies, np.int64))
    if settings.rigid_surfaces and not settings.surface_particles and snapshot.surfaces:
        mask &= ~np.isin(snapshot.body, surface_bodies(snapshot))   # drawn as surfaces
    if not settings.clip or n == 0:
        return mask
    axis = int(settings.clip_axis)
    p = snapshot.positions3()[:, axis]
    lo, hi = snapshot.bounds()
    centre = lo[axis] + float(settings.clip_center) * (hi[axis] - lo[axis])
    thick = settings.clip_thickness
    if thick is None:
        thick = 2.0 * float(np.median(snapshot.radius)) if n else 0.0
    eps = 1e-9 * max(thick, 1e-300)
    return mask & (p >= centre - 0.5 * thick - eps) & (p < centre + 0.5 * thick - eps)


def hidden_inside(pos: np.ndarray, radius: np.ndarray, depth: int = 3,
                  max_cells: int = 1 << 26) -> np.ndarray:
    """Particles buried in a solid: every lattice cell within ``depth`` cells is occupied.

    The particles are binned into cubic cells of one diameter ``d = 2 median(r)``
    (``floor((x - min x) / d + 1/2)``, so lattice points land one per cell); a particle whose
    (2 depth + 1)^3 neighbourhood of cells is completely occupied is the inside of a solid.
    Touching spheres on a lattice leave holes (a square layer covers pi / 4 of its plane), so
    the second layer shows through the first; the outer ``depth`` layers are kept. Seen from
    an oblique angle the picture is the same as without culling (GUI test); looking almost
    along a lattice axis, the holes line up into tunnels, and where they reach deeper than
    ``depth`` layers the background shows instead of a deep particle's rim (about 1 % of the
    pixels of a 30^3 block seen along z with depth 3). Conservative where the lattice is broken
    (a gap keeps the particles near it). Returns (k,) bool; all False if the cell grid would
    exceed ``max_cells``. ``pos: (k, 3)`` [m], ``radius: (k,)`` [m].
    """
    k = pos.shape[0]
    hidden = np.zeros(k, bool)
    if k < (2 * depth + 1) ** 3:
        return hidden
    d = 2.0 * float(np.median(radius))
    if not d > 0:
        return hidden
    lo = np.array([pos[:, c].min() for c in range(3)])
    idx = np.floor((pos - lo) / d + 0.5).astype(np.int64) + depth    # empty margin around
    shape = np.array([idx[:, c].max() for c in range(3)]) + 1 + depth
    if int(np.prod(shape)) > max_cells:
        return hidden
    grid = np.zeros(tuple(shape), bool)
    grid[idx[:, 0], idx[:, 1], idx[:, 2]] = True
    # erosion by a box of half width `depth`: one axis after the other (the box separates)
    for axis in range(3):
        eroded = grid.copy()
        n = grid.shape[axis]
        for shift in range(1, depth + 1):
            for sign in (1, -1):
                src = [slice(None)] * 3
                dst = [slice(None)] * 3
                if sign > 0:
                    src[axis], dst[axis] = slice(shift, n), slice(0, n - shift)
                else:
                    src[axis], dst[axis] = slice(0, n - shift), slice(shift, n)
                eroded[tuple(dst)] &= grid[tuple(src)]
                edge = [slice(None)] * 3
                edge[axis] = slice(n - shift, n) if sign > 0 else slice(0, shift)
                eroded[tuple(edge)] = False
        grid = eroded
    return grid[idx[:, 0], idx[:, 1], idx[:, 2]]


def fixed_range(ranges: cm.RangeTracker, name: str, values: np.ndarray,
                settings: RenderSettings) -> tuple[float, float]:
    """The colour range of attribute ``name``: the automatic range of ``settings.range_mode``
    (local or global; "fixed" tracks the local one) with each end the user typed
    (``settings.vmin``, ``settings.vmax``, not None) in place of the automatic one."""
    lo, hi = ranges.update(name, values, settings.range_mode, settings.vmin, settings.vmax)
    if settings.range_mode != "fixed":
        lo = lo if settings.vmin is None else float(settings.vmin)
        hi = hi if settings.vmax is None else float(settings.vmax)
    return lo, hi


def attribute_colors(snapshot, settings: RenderSettings, ranges: cm.RangeTracker,
                     mask: np.ndarray) -> tuple[np.ndarray, Legend, np.ndarray]:
    """(colours (k, 3) uint8 of the masked particles, legend, scalar values (k,))."""
    name = settings.attribute
    kind = snapshot.kind(name)
    from chipsim.render.labels import attribute_label
    label, unit = attribute_label(snapshot, name)
    if kind == "category":
        idx = snapshot.material[mask]
        cats = [(m, tuple(int(c) for c in cm.palette_color(k)))
                for k, m in enumerate(snapshot.material_names)]
        return cm.category_colors(idx), Legend(label, kind="category", categories=cats), \
            idx.astype(np.float64)
    if kind == "vector" and settings.colormap == cm.COMPONENTS:
        vec = snapshot.vector(name)[mask]
        mag = np.sqrt(np.sum(vec ** 2, axis=1))
        lo, hi = fixed_range(ranges, name, mag, settings)
        scale = max(abs(lo), abs(hi))
        return cm.component_colors(vec, scale), Legend(label, unit, "components", -scale, scale), \
            mag
    values = snapshot.scalar(name)[mask]
    lo, hi = fixed_range(ranges, name, values, settings)
    cmap = settings.colormap if settings.colormap in cm.COLORMAPS else cm.DEFAULT_COLORMAP
    fixed = settings.range_mode == "fixed" or settings.vmin is not None \
        or settings.vmax is not None
    if not fixed and cm.is_constant(lo, hi):
        # one value (up to round-off): one colour and one legend value, not a range whose
        # ends flip with the round-off
        value = 0.5 * (lo + hi) if np.isfinite(lo) and np.isfinite(hi) else float("nan")
        colors = np.tile(cm.constant_color(cmap), (values.shape[0], 1))
        colors[~np.isfinite(values)] = cm.NAN_COLOR
        return colors, Legend(label, unit, "constant", value, value, cmap), values
    return cm.map_scalars(values, lo, hi, cmap), Legend(label, unit, "scalar", lo, hi, cmap), \
        values


def arrow_lines(origins: np.ndarray, vectors: np.ndarray, scale: float) -> np.ndarray:
    """Line segments of arrows: shaft o -> o + s v and a two-stroke head at the tip.

    Returns (6 k, 3) float64: for every arrow the ends of its shaft and two head strokes
    (back 25 % of the length and 10 % aside, in the plane of v and a perpendicular axis).
    Zero vectors give degenerate (zero-length) lines.
    """
    o = np.asarray(origins, np.float64)
    v = np.asarray(vectors, np.float64) * scale
    tip = o + v
    length = np.sqrt(np.sum(v ** 2, axis=1))
    safe = np.where(length > 0, length, 1.0)
    u = v / safe[:, None]
    # a perpendicular: u x e_z, or u x e_x where u is along z
    side = np.cross(u, np.array([0.0, 0.0, 1.0]))
    weak = np.sum(side ** 2, axis=1) < 1e-12
    side[weak] = np.cross(u[weak], np.array([1.0, 0.0, 0.0]))
    side /= np.maximum(np.sqrt(np.sum(side ** 2, axis=1)), 1e-300)[:, None]
    back = tip - 0.25 * v
    aside = 0.10 * length[:, None] * side
    out = np.empty((o.shape[0], 6, 3))
    out[:, 0], out[:, 1] = o, tip
    out[:, 2], out[:, 3] = tip, back + aside
    out[:, 4], out[:, 5] = tip, back - aside
    return out.reshape(-1, 3)


def grid_lines(lo, hi, cell: float, dim: int, clip_axis: int | None = None,
               clip_range: tuple | None = None) -> np.ndarray:
    """Edges of the uniform neighbour grid with cell size ``cell`` [m] covering [lo, hi].

    The grid is anchored at ``floor(lo / cell) cell`` (as a cell index grid is). In 2D only the
    z = 0 plane is drawn. With a clipping slab, the grid is limited to the slab's cells on that
    axis. Returns (2 l, 3) float64 line ends; at most ``MAX_GRID_CELLS`` cells per axis.
    """
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    if cell <= 0:
        return np.zeros((0, 3))
    origin = np.floor(lo / cell) * cell
    counts = np.maximum(np.ceil((hi - origin) / cell - 1e-9).astype(int), 1)
    if dim == 2:
        origin[2], counts[2] = 0.0, 0
    if clip_axis is not None and clip_range is not None and dim == 3:
        a = int(clip_axis)
        first = np.floor((clip_range[0] - origin[a]) / cell)
        last = np.ceil((clip_range[1] - origin[a]) / cell - 1e-9)
        origin[a] += first * cell
        counts[a] = max(int(last - first), 1)
    counts = np.minimum(counts, MAX_GRID_CELLS)
    segments = []
    for c in range(3):
        a, b = [k for k in range(3) if k != c]
        if dim == 2 and c == 2:
            continue
        ia = np.arange(counts[a] + 1) * cell + origin[a]
        ib = np.arange(counts[b] + 1) * cell + origin[b]
        if dim == 2:
            ib = np.array([0.0])                 # b is z for c in (0, 1)
        A, B = np.meshgrid(ia, ib, indexing="ij")
        m = A.size
        seg = np.empty((m, 2, 3))
        seg[:, :, a] = A.reshape(-1, 1)
        seg[:, :, b] = B.reshape(-1, 1)
        seg[:, 0, c] = origin[c]
        seg[:, 1, c] = origin[c] + counts[c] * cell
        segments.append(seg.reshape(-1, 3))
    return np.concatenate(segments) if segments else np.zeros((0, 3))


def build_render_data(snapshot, settings: RenderSettings,
                      ranges: cm.RangeTracker | None = None) -> RenderData:
    """Everything one frame draws, from a snapshot and the view settings."""
    ranges = ranges if ranges is not None else cm.RangeTracker()
    if settings.attribute not in snapshot.attributes():
        from chipsim.errors import ChipSimError
        raise ChipSimError(snapshot.unknown_message(settings.attribute))
    mask = slab(snapshot, settings)
    if (settings.cull_hidden and snapshot.dim == 3 and not settings.vector_field
            and not settings.smoothing_spheres and int(mask.sum()) >= settings.cull_min):
        shown = np.flatnonzero(mask)
        hidden = hidden_inside(snapshot.positions3()[shown], snapshot.radius[shown])
        mask[shown[hidden]] = False
    pos = snapshot.positions3()[mask]
    radius = snapshot.radius[mask]
    colors, legend, _values = attribute_colors(snapshot, settings, ranges, mask)
    if legend.kind == "category" and settings.hidden_materials:     # what is drawn only
        legend.categories = [(name, rgb) for name, rgb in legend.categories
                             if name not in settings.hidden_materials]
    lines, line_colors = [np.zeros((0, 3))], [np.zeros((0, 3), np.uint8)]

    if settings.vector_field and pos.shape[0]:
        name = settings.attribute if snapshot.kind(settings.attribute) == "vector" else "velocity"
        vec = snapshot.vector(name)[mask]
        mag = np.sqrt(np.sum(vec ** 2, axis=1))
        scale = settings.vector_scale
        if scale is None:
            top = float(mag.max()) if mag.size else 0.0
            scale = ARROW_DIAMETERS * 2.0 * float(np.median(radius)) / top if top > 0 else 0.0
        seg = arrow_lines(pos, vec, scale)
        lines.append(seg)
        line_colors.append(np.repeat(colors, 6, axis=0))

    lo, hi = snapshot.bounds()
    if settings.grid_cells:
        cell = snapshot.search_radius if snapshot.search_radius > 0 else \
            (4.0 * float(snapshot.radius.max()) if snapshot.n else 0.0)
        clip_range = None
        if settings.clip and pos.shape[0]:
            a = settings.clip_axis
            clip_range = (float(pos[:, a].min()), float(pos[:, a].max()))
        seg = grid_lines(lo, hi, cell, snapshot.dim,
                         settings.clip_axis if settings.clip else None, clip_range)
        lines.append(seg)
        line_colors.append(np.full((seg.shape[0], 3), 150, np.uint8))

    mpos, mnrm, mcol, opaque, slines, slcol = surface_geometry(snapshot, settings, legend)
    lines.append(slines)
    line_colors.append(slcol)

    ring = float(snapshot.search_radius) if settings.smoothing_spheres else 0.0
    return RenderData(
        positions=np.ascontiguousarray(pos, np.float32),
        radius=np.ascontiguousarray(radius, np.float32),
        colors=np.ascontiguousarray(colors, np.uint8),
        lines=np.ascontiguousarray(np.concatenate(lines), np.float32),
        line_colors=np.ascontiguousarray(np.concatenate(line_colors), np.uint8),
        ring_radius=ring, legend=legend, bounds=(lo, hi), total=snapshot.n,
        spheres=not settings.vector_field, mesh_positions=mpos, mesh_normals=mnrm,
        mesh_colors=mcol, mesh_opaque=opaque, index=np.flatnonzero(mask))
