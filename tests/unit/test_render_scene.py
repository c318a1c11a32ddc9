"""Render data from snapshots: clipping slab, colours, arrows, neighbour-grid lines."""

import numpy as np
import pytest

from chipsim.errors import ChipSimError
from chipsim.render import colormap as cm
from chipsim.render.scene import RenderSettings, arrow_lines, build_render_data, grid_lines, slab
from chipsim.snapshot import Snapshot
from chipsim.state import State


def lattice(n=4, dim=3, spacing=1.0):
    axes = [np.arange(n) * spacing] * dim
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, dim)
    st = State.allocate(len(pts), dim, ["Steel", "Floor"])
    st.x[:] = pts
    st.radius[:] = 0.5 * spacing
    st.m[:] = 1.0
    st.material[pts[:, 1] == 0] = 1
    st.v[:, 0] = pts[:, 0]                                  # speed = x
    return Snapshot.from_state(st, search_radius=2.0)


def test_slab_selects_one_layer():
    snap = lattice(4)
    # bounds z in [-0.5, 3.5]: centre 0.125 of the box is z = 0; thickness one diameter
    s = RenderSettings(clip=True, clip_axis=2, clip_center=0.125)
    mask = slab(snap, s)
    assert mask.sum() == 16 and (snap.x[mask, 2] == 0).all()
    s.clip_center = 0.5                                          # z = 1.5, between two layers
    assert sorted(set(snap.x[slab(snap, s), 2])) == [1.0]
    s.clip_center, s.clip_thickness = 0.5, 2.01                  # centre z = 1.5: layers 1 and 2
    mask = slab(snap, s)
    assert sorted(set(snap.x[mask, 2])) == [1.0, 2.0]
    s.clip, s.show_fixed = False, False
    assert slab(snap, s).sum() == snap.n                          # no fixed particles here


def test_colours_follow_the_attribute():
    snap = lattice(4)
    d = build_render_data(snap, RenderSettings(attribute="material"))
    np.testing.assert_array_equal(d.colors[snap.material == 1], np.tile(cm.palette_color(1),
                                                                         (16, 1)))
    assert d.legend.kind == "category" and d.legend.categories[0][0] == "Steel"
    d = build_render_data(snap, RenderSettings(attribute="speed", colormap="seed"))
    table = cm.lut("seed")
    np.testing.assert_array_equal(d.colors[snap.x[:, 0] == 3], np.tile(table[255], (16, 1)))
    np.testing.assert_array_equal(d.colors[snap.x[:, 0] == 0], np.tile(table[0], (16, 1)))
    assert (d.legend.vmin, d.legend.vmax) == (0.0, 3.0) and d.legend.unit == "m/s"
    d = build_render_data(snap, RenderSettings(attribute="velocity", colormap=cm.COMPONENTS))
    assert d.legend.kind == "components"
    np.testing.assert_array_equal(d.colors[snap.x[:, 0] == 3][0], [255, 128, 128])
    with pytest.raises(ChipSimError, match="'damage' is not computed"):
        build_render_data(snap, RenderSettings(attribute="damage"))


def test_arrows():
    o = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    v = np.array([[2.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    seg = arrow_lines(o, v, 0.5).reshape(2, 6, 3)
    np.testing.assert_allclose(seg[0, 1], [1.0, 0.0, 0.0])        # tip = o + s v
    np.testing.assert_allclose(seg[1, 1], [1.0, 1.0, 1.5])
    for k in range(2):                                             # head strokes start at the tip
        np.testing.assert_allclose(seg[k, 2], seg[k, 1])
        np.testing.assert_allclose(seg[k, 4], seg[k, 1])
        # the head ends lie 25 % back along the shaft, symmetric about it
        mid = 0.5 * (seg[k, 3] + seg[k, 5])
        np.testing.assert_allclose(mid, seg[k, 1] - 0.25 * (seg[k, 1] - seg[k, 0]), atol=1e-15)
    snap = lattice(3)
    d = build_render_data(snap, RenderSettings(attribute="velocity", vector_field=True))
    assert not d.spheres and d.lines.shape == (6 * snap.n, 3)
    longest = np.linalg.norm(d.lines[1::6] - d.lines[0::6], axis=1).max()
    assert longest == pytest.approx(3.0 * 2 * 0.5)               # three diameters


def test_grid_lines_count_and_extent():
    # 2D: a 3 x 2 cell grid has 4 vertical and 3 horizontal lines
    seg = grid_lines([0.0, 0.0, 0.0], [3.0, 2.0, 0.0], 1.0, dim=2)
    assert seg.shape == (2 * 7, 3)
    assert seg[:, 0].min() == 0 and seg[:, 0].max() == 3 and seg[:, 1].max() == 2
    # 3D: n_x x n_y x n_z cells: (ny+1)(nz+1) + (nx+1)(nz+1) + (nx+1)(ny+1) lines
    seg = grid_lines([0.1, 0.1, 0.1], [2.9, 1.9, 0.9], 1.0, dim=3)
    nx, ny, nz = 3, 2, 1
    assert seg.shape[0] == 2 * ((ny + 1) * (nz + 1) + (nx + 1) * (nz + 1) + (nx + 1) * (ny + 1))
    # anchored at floor(lo / h) h
    seg = grid_lines([-0.5, 0.2, 0.0], [0.5, 0.8, 0.0], 1.0, dim=2)
    assert seg[:, 0].min() == -1.0 and seg[:, 1].min() == 0.0
    snap = lattice(4)
    d = build_render_data(snap, RenderSettings(grid_cells=True, clip=True))
    assert d.lines.shape[0] > 0 and d.count == 16


def test_hidden_inside_keeps_the_outer_layers():
    from chipsim.render.scene import hidden_inside
    k = 10
    axis = np.arange(k) * 2.0
    pts = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), -1).reshape(-1, 3)
    r = np.ones(len(pts))
    for depth in (1, 2, 3):
        hidden = hidden_inside(pts, r, depth=depth)
        assert hidden.sum() == (k - 2 * depth) ** 3
        # the hidden ones are exactly those at least `depth` cells from every face
        inner = np.all((pts >= 2.0 * depth) & (pts <= 2.0 * (k - 1 - depth)), axis=1)
        np.testing.assert_array_equal(hidden, inner)
    # a hole in the middle uncovers its neighbourhood
    centre = np.all(pts == 2.0 * 5, axis=1)
    hidden = hidden_inside(pts[~centre], r[~centre], depth=1)
    assert hidden.sum() == (k - 2) ** 3 - 27
    # small scenes and huge grids are not culled
    assert not hidden_inside(pts[:20], r[:20]).any()
    assert not hidden_inside(pts, r, max_cells=100).any()


def test_a_conducting_tool_is_drawn_in_its_cell_temperatures():
    """Coloured by temperature, the tool of a cut is drawn in the temperatures of its heat
    cells (a known field written into the grid: T = 300 K + 2e6 K/m x y in the body frame), on
    the particles' colour map and range: every vertex in the colour of its nearest cell
    (scipy's cKDTree as the reference); by speed it is grey."""
    from scipy.spatial import cKDTree

    from chipsim import Simulation
    from chipsim.project import parse_project
    from chipsim.render.scene import SURFACE_GREY
    cut = {"sceneType": "SPH_CUTTING", "sphSolidModel": "updated-lagrangian",
           "workpieceDimensions": [0.0006, 0.0003, 0.0001], "uncutChipThickness": 0.0001,
           "cuttingEdgeCenter": [0.00003, 0.0, 0.0], "cuttingAngle": 0.0, "wedgeAngle": 80.0,
           "toolDimensions": [0.0003, 0.0003, 0.0001], "feedRate": [-10.0, 0.0, 0.0],
           "fixedLayerHeight": 1.6e-5, "fixedColumnWidth": 1.6e-5,
           "sampleDistanceTable": [{"material": "Steel", "value": 3e-5},
                                   {"material": "Tool", "value": 3e-5}]}
    sim = Simulation.from_spec(parse_project(cut))
    sim.step(2)
    st = sim.state
    cells = st.rigid["tool_cells_0"]
    st.rigid["tool_temperature_0"][:] = 300.0 + 2e6 * cells[:, 1]
    st.extra["temperature"][:] = np.linspace(290.0, 1200.0, st.n)   # the particles' range
    snap = Snapshot.from_simulation(sim)
    (tool,) = snap.surfaces
    data = build_render_data(snap, RenderSettings(attribute="temperature"))
    assert data.legend.kind == "scalar"
    verts = tool.triangles.reshape(-1, 3)[:, :2].astype(np.float64)
    nearest = cKDTree(cells).query(verts)[1]
    want = cm.map_scalars(300.0 + 2e6 * cells[nearest, 1], data.legend.vmin, data.legend.vmax,
                          data.legend.colormap)
    # first the cells as squares (six vertices each) in the colour of their own temperature,
    # centred on the cells where the tool is now, then the surface's own triangles
    nq = 6 * cells.shape[0]
    assert data.mesh_opaque == nq + verts.shape[0]
    square = cm.map_scalars(300.0 + 2e6 * cells[:, 1], data.legend.vmin, data.legend.vmax,
                            data.legend.colormap)
    assert np.array_equal(data.mesh_colors[:nq, :3], np.repeat(square, 6, axis=0))
    centres = data.mesh_positions[:nq, :2].reshape(-1, 6, 2).mean(axis=1)
    np.testing.assert_allclose(centres, cells + tool.offset[:2], atol=1e-9)
    got = data.mesh_colors[nq:data.mesh_opaque, :3]
    assert got.shape == want.shape
    # (a vertex equally far from two cells may take either)
    assert (np.abs(got.astype(int) - want.astype(int)).max(axis=1) == 0).mean() > 0.97
    assert len({tuple(c) for c in square}) > 5               # a field, not one colour
    grey = build_render_data(snap, RenderSettings(attribute="speed"))
    assert np.all(grey.mesh_colors[:grey.mesh_opaque, :3] == np.array(SURFACE_GREY))
