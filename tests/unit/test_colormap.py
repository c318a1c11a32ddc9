"""Colour maps, palette, ranges and gamma (chipsim.render.colormap)."""

import numpy as np
import pytest

from chipsim.render import colormap as cm


@pytest.mark.parametrize("name", list(cm.COLORMAPS))
def test_lut_runs_through_the_stops(name):
    stops = cm.COLORMAPS[name]
    table = cm.lut(name)
    assert table.shape == (256, 3) and table.dtype == np.uint8
    np.testing.assert_array_equal(table[0], np.round(stops[0] * 255))
    np.testing.assert_array_equal(table[-1], np.round(stops[-1] * 255))
    # an interior stop k sits at t = k / (m - 1); the LUT entry nearest to it is within the
    # interpolation error of one LUT step
    m = stops.shape[0]
    for k in range(1, m - 1):
        i = round(k / (m - 1) * 255)
        step = np.abs(np.diff(stops, axis=0)).max() * 255 * (m - 1) / 255
        assert np.abs(table[i] - stops[k] * 255).max() <= step + 1


def test_seed_scale_is_green_blue_red():
    t = cm.lut("seed")
    assert tuple(t[0]) == (0, 204, 0) and tuple(t[-1]) == (255, 0, 0)
    assert t[128][2] > 240 and t[128][0] < 5 and t[128][1] < 5      # blue in the middle


def test_map_scalars():
    table = cm.lut("viridis")
    c = cm.map_scalars(np.array([0.0, 10.0, 5.0, -3.0, 99.0, np.nan]), 0.0, 10.0)
    np.testing.assert_array_equal(c[0], table[0])
    np.testing.assert_array_equal(c[1], table[255])
    np.testing.assert_array_equal(c[2], table[128])        # round(0.5 * 255) = 128
    np.testing.assert_array_equal(c[3], table[0])          # clipped
    np.testing.assert_array_equal(c[4], table[255])
    np.testing.assert_array_equal(c[5], cm.NAN_COLOR)
    # a degenerate range maps to the bottom colour
    np.testing.assert_array_equal(cm.map_scalars(np.ones(3), 1.0, 1.0), np.tile(table[0], (3, 1)))
    with pytest.raises(ValueError, match="unknown colour map 'viridiss'"):
        cm.lut("viridiss")


def test_components_gamma_palette():
    v = np.array([[2.0, 0.0, 0.0], [0.0, -2.0, 0.0], [0.0, 0.0, 0.0]])
    np.testing.assert_array_equal(cm.component_colors(v, 2.0),
                                  [[255, 128, 128], [128, 0, 128], [128, 128, 128]])
    c = np.array([[0, 64, 255]], np.uint8)
    np.testing.assert_array_equal(cm.gamma_correct(c, 1.0), c)
    g = cm.gamma_correct(c, 2.0)
    np.testing.assert_array_equal(g, np.round(255 * (c / 255.0) ** 0.5))
    assert (cm.category_colors(np.array([0, 8])) == cm.palette_color(0)).all()   # cycles


def test_ranges_local_global_fixed():
    r = cm.RangeTracker()
    assert r.update("p", np.array([1.0, 2.0])) == (1.0, 2.0)
    assert r.update("p", np.array([0.5, 1.5]), "local") == (0.5, 1.5)
    assert r.update("p", np.array([1.2, 1.3]), "global") == (0.5, 2.0)
    assert r.update("p", np.array([1.2, np.nan]), "fixed", vmin=0.0) == (0.0, 1.2)
    assert r.update("q", np.array([7.0]), "global") == (7.0, 7.0)    # per attribute
    r.reset()
    assert r.update("p", np.array([3.0]), "global") == (3.0, 3.0)
    with pytest.raises(ValueError):
        r.update("p", np.zeros(1), "max")
