"""Cutting measures (chipsim.analysis.cutting) against closed forms: Merchant's relations of
VALIDATION.md 7, the force signs, the cut length, and a synthetic chip of known thickness."""

import math

import numpy as np
import pytest

from chipsim.analysis import cutting as CU
from chipsim.analysis.cutting import CuttingSetup, shear_plane_flow_stress, shear_plane_stress
from chipsim.project import parse_project


def _spec(**kw):
    base = {"sceneType": "SPH_CUTTING", "sphSolidModel": "updated-lagrangian",
            "workpieceDimensions": [0.0016, 0.0005, 0.0001], "uncutChipThickness": 0.00015,
            "cuttingEdgeCenter": [0.00004, 0.0, 0.0], "cuttingAngle": -7.0, "wedgeAngle": 90.0,
            "toolDimensions": [0.0006, 0.0008, 0.0001], "feedRate": [-3.0, 0.0, 0.0],
            "sampleDistanceTable": [{"material": "Steel", "value": 0.000015},
                                    {"material": "Tool", "value": 0.000015}]}
    base.update(kw)
    return parse_project(base)


@pytest.mark.parametrize("rake, ratio, phi", [(-5, 1.83, 27.5), (0, 1.73, 30.0), (5, 1.65, 32.5),
                                              (20, 1.46, 40.0), (30, 1.37, 45.0)])
def test_shear_angle_from_chip_ratio_matches_the_merchant_table(rake, ratio, phi):
    # the table gives h_c/h to two decimals: 0.3 deg is its rounding
    assert CU.shear_angle(ratio, rake) == pytest.approx(phi, abs=0.3)


@pytest.mark.parametrize("rake, fc, ft, phi", [(-5, 192, 135, 27.5), (0, 173, 100, 30.0),
                                               (5, 157, 73, 32.5), (20, 119, 21, 40.0)])
def test_merchant_angles_from_forces_match_the_table(rake, fc, ft, phi):
    m = CU.merchant_from_forces(fc, ft, rake)
    assert m["friction_angle"] == pytest.approx(30.0, abs=0.5)       # beta of the table
    assert m["shear_angle_merchant"] == pytest.approx(phi, abs=0.3)


def test_defaults_and_uncut_chip_thickness_place_the_edge():
    spec = _spec()
    assert spec.dim == 2                                   # orthogonal cutting: plane strain
    assert spec["cuttingEdgeCenter"][1] == pytest.approx(0.0005 - 0.00015)
    assert spec["smoothingLength"] == pytest.approx(3 * 0.000015)   # UL solid: 3 spacings
    su = CU.CuttingSetup.from_spec(spec)
    assert su.h == pytest.approx(0.00015) and su.y_top == pytest.approx(0.0005)
    assert su.cut_length(0.0) == 0.0
    assert su.cut_length(1e-4) == pytest.approx(3e-4 - 4e-5)
    # the workpiece pushes the tool back (+x) and up (+y): both forces positive, N/m -> N/mm
    fc, ft = su.per_width([300e3, 200e3, 0.0])
    assert (fc, ft) == pytest.approx((300.0, 200.0))
    # cutting along +x mirrors the frame
    m = CU.CuttingSetup.from_spec(_spec(feedRate=[3.0, 0.0, 0.0],
                                        cuttingEdgeCenter=[-0.00164, 0.0, 0.0]))
    assert m.per_width([-300e3, 200e3, 0.0]) == pytest.approx((300.0, 200.0))
    assert m.cut_length(1e-4) == pytest.approx(3e-4 - 4e-5)
    with pytest.raises(Exception, match="uncutChipThickness"):
        _spec(uncutChipThickness=0.001)


@pytest.mark.parametrize("rake", [-7.0, 10.0])
def test_synthetic_chip_gives_its_thickness_and_ratio(rake):
    """A strip of particles of thickness h_c on the rake face, sliding up it at V h / h_c
    relative to the tool: the measure returns h_c within half a spacing and the kinematic
    ratio exactly."""
    spec = _spec(cuttingAngle=rake, wedgeAngle=80.0 - rake if rake > 0 else 90.0)
    su = CU.CuttingSetup.from_spec(spec)
    t = 2e-5
    h, hc, s = su.h, 0.42e-3, 15e-6
    r_hat, n_hat = su.rake_frame()
    u, w = np.meshgrid(np.arange(0.5 * s, 6 * h, s), np.arange(0.5 * s, hc, s))
    x = su.edge(t) + np.outer(u.ravel(), r_hat) + np.outer(w.ravel(), n_hat)
    keep = x[:, 1] > su.y_top + s                          # only the part above the surface
    x = x[keep]
    v = su.velocity + (su.speed * h / hc) * r_hat
    v = np.tile(v, (x.shape[0], 1))
    radius = np.full(x.shape[0], 0.5 * s)
    m = CU.chip_measures(su, x, v, radius, np.ones(x.shape[0], bool), t)
    assert m["chip_thickness"] == pytest.approx(hc, abs=0.5 * s)
    assert m["chip_ratio_kinematic"] == pytest.approx(hc / h, rel=1e-12)
    assert m["shear_angle"] == pytest.approx(CU.shear_angle(hc / h, rake), rel=1e-12)


@pytest.mark.parametrize("rake", [-7.0, 10.0])
def test_contact_length_of_a_chip_that_leaves_the_rake_face(rake):
    """A chip strip whose first layer touches the rake face (centres one radius off it) up to
    l_c and then turns away from it by two spacings: the measure returns l_c to round-off;
    disorder that leaves gaps of seven spacings in the touching layer does not end the
    contact, a chip that leaves the face does, and nothing touching gives 0."""
    spec = _spec(cuttingAngle=rake, wedgeAngle=80.0 - rake if rake > 0 else 90.0)
    su = CU.CuttingSetup.from_spec(spec)
    t = 2e-5
    s, lc = 15e-6, 0.36e-3
    r_hat, n_hat = su.rake_frame()
    u, w = np.meshgrid(np.arange(0.5 * s, 6 * su.h, s), np.arange(0.5 * s, 0.4e-3, s))
    u, w = u.ravel(), w.ravel()
    w = w + np.where(u > lc, 2.0 * s, 0.0)                 # beyond l_c the chip is off the face
    x = su.edge(t) + np.outer(u, r_hat) + np.outer(w, n_hat)
    radius = np.full(x.shape[0], 0.5 * s)
    mask = np.ones(x.shape[0], bool)
    last = u[(u <= lc)].max()
    assert CU.rake_contact_length(su, x, radius, mask, t) == pytest.approx(last + 0.5 * s,
                                                                            rel=1e-12)
    # a gap of seven spacings in the touching layer (a disordered contact) keeps the contact
    first = np.isclose(w, 0.5 * s)
    hole = first & (u > 0.1e-3) & (u < 0.1e-3 + 6 * s)
    assert CU.rake_contact_length(su, x, radius, mask & ~hole, t) == pytest.approx(
        last + 0.5 * s, rel=1e-12)
    # a gap of eleven spacings ends it
    hole = first & (u > 0.1e-3) & (u < 0.1e-3 + 10 * s)
    before = u[first & (u <= 0.1e-3)].max()
    assert CU.rake_contact_length(su, x, radius, mask & ~hole, t) == pytest.approx(
        before + 0.5 * s, rel=1e-12)
    assert CU.rake_contact_length(su, x + 3 * s * n_hat, radius, mask, t) == 0.0


def test_steady_window_is_the_second_half_of_the_cut():
    t = np.linspace(0.0, 1.0, 11)
    cl = np.maximum(0.0, t - 0.1)
    t0, t1 = CU.steady_window(t, cl)
    assert t0 == pytest.approx(0.6) and t1 == 1.0
    assert all(math.isnan(v) for v in CU.steady_window([], []))


def test_shear_plane_stress_and_flow_stress_of_a_synthetic_shear_zone():
    """Merchant's force circle: forces built from a shear-plane stress give it back, and the
    flow stress is read from the particles on the plane only."""
    setup = CuttingSetup(dim=2, h=1e-4, y_top=0.0, edge0=np.array([0.0, -1e-4]),
                         velocity=np.array([-3.0, 0.0]), rake_deg=0.0, front=1e-3, width=1.0,
                         sign=-1.0)
    phi, tau, beta = 25.0, 500e6, 30.0            # shear angle, stress, friction angle [deg]
    p, b = np.radians(phi), np.radians(beta)
    fs = tau * setup.h / np.sin(p)                # shear force on the plane [N/m]
    r = fs / np.cos(p + b)                        # resultant (gamma = 0: lambda - gamma = beta)
    fc, ft = r * np.cos(b), r * np.sin(b)
    assert shear_plane_stress(fc, ft, phi, setup.h) == pytest.approx(tau, rel=1e-12)
    # particles on a grid: von Mises sqrt(3) * 400 MPa within 5 um of the plane, 100 MPa off it
    g = np.linspace(-3e-4, 1e-4, 161)
    x = np.array([(a, c) for a in g for c in np.linspace(-1e-4, 0.0, 41)])
    d = np.array([-np.cos(p), np.sin(p)])          # ahead of the tool is -x
    rel = x - setup.edge0
    along, off = rel @ d, np.abs(rel @ np.array([-d[1], d[0]]))
    on = (along >= 0) & (along <= 1e-4 / np.sin(p)) & (off <= 5e-6)
    vm = np.where(on, np.sqrt(3.0) * 400e6, 100e6)
    k = shear_plane_flow_stress(setup, x, vm, np.ones(len(x), bool), 0.0, phi, 5e-6)
    assert k == pytest.approx(400e6, rel=1e-12)
    assert math.isnan(shear_plane_flow_stress(setup, x, vm, np.zeros(len(x), bool), 0.0, phi,
                                              5e-6))


@pytest.mark.parametrize("feed", [-3.0, 3.0])
def test_cut_depth_is_the_uncut_surface_less_the_machined_surface_behind_the_edge(feed):
    """A machined surface whose top particles (radius r) sit at y_s behind the edge: h_cut =
    y_top - (y_s + r); the chip ahead of the edge and a particle over the edge's height do
    not count; NaN before the edge is h into the workpiece."""
    edge0 = [0.00004, 0.0, 0.0] if feed < 0 else [-0.00164, 0.0, 0.0]
    su = CuttingSetup.from_spec(_spec(feedRate=[feed, 0.0, 0.0], cuttingEdgeCenter=edge0))
    t = 2e-4
    edge = su.edge(t)
    s, r = 15e-6, 7.5e-6
    y_s = edge[1] - 2.6 * r                     # the machined surface's top row of centres
    behind = np.arange(0.0, 6 * su.h, s)
    xs = edge[0] - su.sign * behind
    rows = [np.c_[xs, np.full_like(xs, y_s - k * s)] for k in range(4)]
    ahead = edge[0] + su.sign * np.arange(s, 4 * su.h, s)      # the chip: ahead, high up
    chip = np.c_[ahead, np.full_like(ahead, su.y_top + 0.5 * su.h)]
    over = np.array([[edge[0] - su.sign * 2 * su.h, edge[1] + 1.2 * su.h]])  # above the band
    x = np.concatenate(rows + [chip, over])
    radius = np.full(len(x), r)
    mask = np.ones(len(x), bool)
    depth = CU.cut_depth(su, x, radius, mask, t)
    assert depth == pytest.approx(su.y_top - (y_s + r), rel=1e-12)
    assert depth == pytest.approx(su.h + 1.6 * r, rel=1e-12)
    # a particle standing higher inside the band lifts the surface
    x2 = np.concatenate([x, [[edge[0] - su.sign * 2 * su.h, y_s + r]]])
    assert CU.cut_depth(su, x2, np.full(len(x2), r), np.ones(len(x2), bool), t) == \
        pytest.approx(depth - r, rel=1e-12)
    t_early = (0.5 * su.h + abs(su.edge0[0] - su.front)) / abs(feed)
    assert math.isnan(CU.cut_depth(su, x, radius, mask, t_early))


@pytest.mark.parametrize("lattice, spacing",
                         [("cubic", 15e-6), ("hcp", 0.15e-3 / 12 / (math.sqrt(3.0) / 2.0))])
def test_the_cut_passes_midway_between_two_rows_of_the_workpiece(lattice, spacing):
    """CUTTING scenes anchor the workpiece lattice at its top face (generator.scenes
    cut_lattice_origin): with h a whole number of row spacings dy the top row lies dy/2 below
    the top and the edge dy/2 above one row and below the next, so h is exactly h / dy rows."""
    from chipsim.generator.scenes import build_scene
    spec = _spec(samplingLattice=lattice,
                 sampleDistanceTable=[{"material": "Steel", "value": spacing},
                                      {"material": "Tool", "value": 15e-6}])
    st = build_scene(spec).state
    y = np.unique(np.round(st.x[st.body == 0, 1], 12))
    dy = spacing if lattice == "cubic" else spacing * math.sqrt(3.0) / 2.0
    su = CuttingSetup.from_spec(spec)
    edge = su.edge0[1]
    assert su.y_top - y.max() == pytest.approx(0.5 * dy, rel=1e-6)
    above, below = y[y > edge], y[y < edge]
    assert above.min() - edge == pytest.approx(0.5 * dy, rel=1e-6)
    assert edge - below.max() == pytest.approx(0.5 * dy, rel=1e-6)
    assert above.size == round(su.h / dy)


def test_a_cut_that_is_not_whole_rows_deep_is_reported():
    """h = 0.15 mm is 10 rows of the cubic lattice at 15 um but 11.55 of the triangular one:
    the project says so and names the sample distance that gives whole rows."""
    assert not [w for w in _spec().warnings if "row spacings" in w]
    hcp = [w for w in _spec(samplingLattice="hcp").warnings if "row spacings" in w]
    assert len(hcp) == 1 and "11.55" in hcp[0] and "1.44338e-05" in hcp[0]
