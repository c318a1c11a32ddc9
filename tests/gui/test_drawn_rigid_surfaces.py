"""Rigid surfaces drawn as shaded geometry (issue 16): the cutting tool of the AISI 1045 cut is
an implicit surface in the solver; the window draws its outline polygon, in both renderers,
where the tool is, and it moves with the tool."""

from __future__ import annotations

import numpy as np
import pytest
from gui_helpers import ROOT, background_rgb, image_array, project, run_steps, wait_loaded

from chipsim.render import colormap as cm

OXLEY = ROOT / "projects" / "cutting" / "aisi1045_oxley.json"


def tool_mask(camera, surface, width: int, height: int, erode: int = 2) -> np.ndarray:
    """(h, w) bool: pixels inside the tool's triangles, ``erode`` px away from its outline;
    a CPU reference drawn with QPainter, independent of the GL code."""
    from PySide6.QtCore import QPointF
    from PySide6.QtGui import QColor, QImage, QPainter, QPolygonF
    img = QImage(width, height, QImage.Format.Format_RGB32)
    img.fill(QColor(0, 0, 0))
    painter = QPainter(img)
    painter.setPen(QColor(255, 255, 255))
    painter.setBrush(QColor(255, 255, 255))
    tri = surface.world_triangles().astype(np.float64)
    pix = project(camera, tri.reshape(-1, 3), width, height).reshape(-1, 3, 2)
    for t in pix:
        painter.drawPolygon(QPolygonF([QPointF(float(c), float(r)) for c, r in t]))
    painter.end()
    mask = image_array(img)[:, :, 0] > 127
    for _ in range(erode):
        m = mask.copy()
        m[1:, :] &= mask[:-1, :]
        m[:-1, :] &= mask[1:, :]
        m[:, 1:] &= mask[:, :-1]
        m[:, :-1] &= mask[:, 1:]
        mask = m
    return mask


@pytest.mark.parametrize("renderer", ["modern", "legacy"])
def test_the_tool_is_drawn_where_it_is(qtbot, window, renderer, tmp_path):
    wait_loaded(qtbot, window, OXLEY)
    window.set_renderer(renderer)
    assert window.view.renderer_name == renderer
    snap = run_steps(qtbot, window, 20)
    (tool,) = snap.surfaces
    assert tool.role == "tool" and snap.material_names[tool.material] == "Tool"
    # the surface moves with the tool's prescribed velocity (feedRate -3.33 m/s)
    assert tool.offset[0] == pytest.approx(-3.3333333 * snap.time, rel=1e-6)
    lo, hi = tool.bounds()
    x_tool = snap.x[snap.body == tool.body]
    assert lo[0] < x_tool[:, 0].min() and hi[0] > x_tool[:, 0].max()
    # 2D cut: the plotter gives F'c and F't per mm of depth and the energy per depth
    from chipsim.gui.plotter import CUTTING_TITLE_2D, ENERGY_TITLE_2D
    window.plotter.grab()
    assert CUTTING_TITLE_2D in window.plotter.axes and ENERGY_TITLE_2D in window.plotter.axes

    window.flat.setChecked(True)                      # exact colours
    window.view.update_settings(show_legend=False)
    path = window.save_screenshot(tmp_path / f"tool_{renderer}.png")
    from gui_helpers import read_png
    img = read_png(path)
    h, w = img.shape[:2]
    inside = tool_mask(window.view.camera, tool, w, h)
    assert inside.sum() > 0.05 * w * h                # the tool is a large part of the view
    green = cm.palette_color(tool.material).astype(int)
    hit = np.abs(img.astype(int) - green).max(axis=2) <= 2
    assert hit[inside].mean() > 0.98                  # filled where the tool is...
    outside = ~tool_mask(window.view.camera, tool, w, h, erode=0)
    assert hit[outside].mean() < 0.002                # ...and nowhere else
    # lit shading: the same place, shaded (darker than the flat colour, not background)
    window.flat.setChecked(False)
    lit = image_array(window.view.grab_image())
    shade = lit[inside].astype(int)
    assert np.abs(shade - background_rgb(window.view.settings)).max(axis=1).min() > 30
    # switched off (and the tool particles hidden), the view is background there
    window.view.update_settings(rigid_surfaces=False, show_fixed=False)
    off = image_array(window.view.grab_image())
    bg = np.abs(off.astype(int) - background_rgb(window.view.settings)).max(axis=2) <= 3
    assert bg[inside].mean() > 0.99
    # the tool's particles instead (boundary particles: only a layer along its outline)
    window.view.update_settings(rigid_surfaces=False, show_fixed=True)
    parts = image_array(window.view.grab_image())
    drawn = np.abs(parts.astype(int) - background_rgb(window.view.settings)).max(axis=2) > 3
    assert 0.01 < drawn[inside].mean() < 0.5


def coarse_taylor_bar() -> dict:
    """The Taylor bar (its anvil is the symmetry plane y = 0) at twice the sample distance."""
    import json
    data = json.loads((ROOT / "projects" / "validation" / "taylor_bar_3d.json").read_text())
    data["sampleDistanceTable"][0]["value"] = 0.0008
    data["smoothingLength"] = 0.0024
    return data


@pytest.mark.parametrize("renderer", ["modern", "legacy"])
def test_the_symmetry_plane_is_drawn_under_the_bar(qtbot, window, renderer):
    wait_loaded(qtbot, window, coarse_taylor_bar())
    window.set_renderer(renderer)
    snap = window.snapshot
    (plane,) = snap.symmetry_planes
    assert np.allclose(plane.normal, [0, 1, 0]) and np.allclose(plane.point, 0)
    window.flat.setChecked(True)
    window.view.update_settings(show_legend=False)
    view = window.view
    on = image_array(view.grab_image())
    view.update_settings(rigid_surfaces=False)
    off = image_array(view.grab_image())
    view.update_settings(rigid_surfaces=True)
    bg = background_rgb(view.settings)
    h, w = on.shape[:2]
    # where the plane is (CPU reference of the drawn quad), outside the bar
    from chipsim.render.scene import PLANE_RGBA
    from chipsim.snapshot_geometry import plane_quad
    lo, hi = snap.bounds()
    size = float((hi - lo).max())
    quad = plane_quad(plane, lo - 0.15 * size, hi + 0.15 * size, 3)

    class Quad:                                     # what tool_mask reads
        @staticmethod
        def world_triangles():
            return quad.astype(np.float32)

    inside = tool_mask(view.camera, Quad, w, h) & \
        (np.abs(off.astype(int) - bg).max(axis=2) <= 3)
    assert inside.sum() > 0.02 * w * h
    a = PLANE_RGBA[3] / 255.0
    blend = np.round(bg * (1 - a) + np.array(PLANE_RGBA[:3]) * a).astype(int)
    assert (np.abs(on.astype(int) - blend).max(axis=2) <= 3)[inside].mean() > 0.97
    outside = ~tool_mask(view.camera, Quad, w, h, erode=0) & \
        (np.abs(off.astype(int) - bg).max(axis=2) <= 3)
    assert (np.abs(on.astype(int) - bg).max(axis=2) <= 3)[outside].mean() > 0.99


@pytest.mark.parametrize("renderer", ["modern", "legacy"])
def test_the_tool_shows_its_temperature(qtbot, window, renderer, tmp_path):
    """A saved cut whose conducting tool holds a known temperature field (from 500 K at its
    lowest cell to 1,000 K at its highest, linear in y; the particles spread over 290-1,200 K),
    opened in the window and coloured
    by temperature (flat shading: exact colours): inside the tool each pixel has the colour of
    the heat cell under it on the particles' colour map and range, and the tool shows more
    than one colour."""
    import json

    from chipsim import Simulation
    from chipsim.project import parse_project
    cut = json.loads(OXLEY.read_text())
    cut.update(sampleDistanceTable=[{"material": "Steel", "value": 3e-5},
                                    {"material": "Tool", "value": 3e-5}],
               workpieceDimensions=[0.0008, 0.0004, 0.0001], fixedLayerHeight=9e-5,
               fixedColumnWidth=9e-5)
    sim = Simulation.from_spec(parse_project(cut))
    sim.step(2)
    st = sim.state
    cells = st.rigid["tool_cells_0"]
    y = cells[:, 1]
    field = 500.0 + 500.0 * (y - y.min()) / (y.max() - y.min())
    st.rigid["tool_temperature_0"][:] = field
    st.extra["temperature"][:] = np.linspace(290.0, 1200.0, st.n)
    path = sim.save(tmp_path / "state.h5")
    wait_loaded(qtbot, window, str(path))
    window.set_renderer(renderer)
    window.set_attribute("temperature")
    window.flat.setChecked(True)
    window.view.update_settings(show_legend=False, show_fixed=False)
    snap = window.snapshot
    (tool,) = snap.surfaces
    img = image_array(window.view.grab_image())
    h, w = img.shape[:2]
    legend = window.view.data.legend
    assert legend.kind == "scalar" and legend.vmax > legend.vmin + 100.0
    inside = tool_mask(window.view.camera, tool, w, h, erode=3)
    centres = np.c_[cells + tool.offset[:2], np.zeros(len(cells))]
    pix = np.rint(project(window.view.camera, centres, w, h) - 0.5).astype(int)
    ok = (pix[:, 0] >= 0) & (pix[:, 0] < w) & (pix[:, 1] >= 0) & (pix[:, 1] < h)
    ok[ok] &= inside[pix[ok, 1], pix[ok, 0]]
    assert ok.sum() > 100
    want = cm.map_scalars(field[ok], legend.vmin, legend.vmax, legend.colormap).astype(int)
    got = img[pix[ok, 1], pix[ok, 0]].astype(int)
    assert (np.abs(got - want).max(axis=1) <= 3).mean() > 0.95
    assert len({tuple(c) for c in got // 8}) > 5
