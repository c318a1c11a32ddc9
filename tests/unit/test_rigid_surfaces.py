"""Rigid surfaces (chipsim.solvers.contact): compiled signed distances against the geometry and
analytic values, gradients, the rounded cutting edge, moving bodies, Newton's third law, the
force and moment bookkeeping against a brute-force re-computation, the friction cap, the
candidate lists, the SPH solver hook (time step, energy, state files, tool force) and the
rigid_forces.csv of ``chipsim run``."""

import csv
import json
import math

import numpy as np
import pytest

from chipsim import Simulation
from chipsim.cli import main
from chipsim.errors import ProjectError
from chipsim.generator import geometry as G
from chipsim.generator.scenes import tool_shape
from chipsim.project import parse_project
from chipsim.snapshot import Snapshot
from chipsim.solvers.contact import compile_shape

S = 1e-3        # sample distance of the small scenes [m]


def _mats(*names, **kw):
    return [{"material": n, "value": kw.get(n, S)} for n in names]


def bodies_scene(bodies, **extra):
    """A 2D BODIES scene of ``bodies`` (rigid surfaces on, no gravity unless given)."""
    d = {"sceneType": "SPH_BODIES", "dimension": 2, "rigidSurfaces": "surfaces",
         "sampleDistanceTable": _mats("Steel", "Floor", "Tool"),
         "gravityTable": [{"material": m, "value": 0.0} for m in ("Steel", "Floor", "Tool")],
         "bodies": bodies}
    d.update(extra)
    return d


def box(c, size):
    return {"box": {"center": list(c) + [0.0], "size": list(size) + [0.01]}}


def block_on_floor(v=(0.3, -0.5), mu=0.4, **extra):
    """A 6 x 3 steel block touching a box floor (top face y = 0), thrown down and sideways."""
    bodies = [{"name": "block", "material": "Steel", "geometry": box((0.0, 1.5 * S),
                                                                      (6 * S, 3 * S)),
               "velocity": [v[0], v[1], 0.0]},
              {"name": "floor", "material": "Floor", "fixed": True,
               "geometry": box((0.0, -S), (20 * S, 2 * S))}]
    extra.setdefault("dryFrictionTable", [{"material1": "Steel", "material2": "Floor",
                                           "value": mu}])
    return bodies_scene(bodies, **extra)


# ----------------------------------------------------------------------------------------------
# signed distances
# ----------------------------------------------------------------------------------------------

SHAPES = [
    G.Box([0.1, 0.2, 0.3], [1.0, 2.0, 0.5]),
    G.Sphere([0.1, 0.0, 0.2], 0.7),
    G.Cylinder([0.0, 0.1, 0.0], 0.5, 1.5, "x"),
    G.Cylinder([0.0, 0.1, 0.0], 0.5, 1.5, "y"),
    G.Cylinder([0.0, 0.1, 0.0], 0.5, 1.5, "z"),
    G.HalfSpace([0.0, 0.1, 0.0], [1.0, 2.0, 0.5]),
    G.Wedge([0.1, 0.2, 0.0], 30.0, 100.0),
    G.Wedge([0.1, 0.2, 0.0], 30.0, 100.0, edge_radius=0.3),
    G.Rotate(G.Box([0, 0, 0], [1.0, 0.5, 0.3]), [10.0, 20.0, 30.0], center=[0.1, 0.2, 0.3]),
    G.Rotate(G.Box([0, 0, 0], [1.0, 0.5, 0.3]), 25.0, center=[0.1, 0.2, 0.3]),
    G.Scale(G.Sphere([0.1, 0.0, 0.0], 0.5), 2.0, center=[0.1, 0.2, 0.0]),
    G.Scale(G.Box([0.1, 0.0, 0.0], [0.5, 1.0, 1.0]), [2.0, 1.0, 0.5]),
    G.Difference(G.Box([0, 0, 0], [2, 2, 2]), G.Sphere([0.5, 0.5, 0], 0.7),
                 G.Cylinder([0, 0, 0], 0.2, 3.0, "z")),
    G.Union(G.Box([0, 0, 0], [1, 1, 1]), G.Translate(G.Sphere([0, 0, 0], 0.5), [1, 0, 0]),
            G.HalfSpace([0, -2, 0], [0, 1, 0])),
    G.Shell(G.Box([0, 0, 0], [1, 1, 1]), 0.2),
    G.Intersection(G.Box([0, 0, 0], [3, 3, 3]),
                   G.Rotate(G.Wedge([0, 0, 0], 200.0, 260.0, edge_radius=0.1), 15.0)),
]


def _cases():
    for d in (2, 3):
        for k, sh in enumerate(SHAPES):
            try:
                sh.sdf(np.zeros((1, d)))
            except ValueError:           # a 3D rotation has no 2D meaning
                continue
            yield pytest.param(sh, d, id=f"{d}d-{k}-{type(sh).__name__}")


@pytest.mark.parametrize("shape, d", list(_cases()))
def test_compiled_sdf_equals_the_geometry(shape, d):
    """The compiled program gives Shape.sdf (exact primitives, the CSG bounds) to round-off,
    and its gradient is the derivative of that distance (central differences)."""
    rng = np.random.default_rng(7)
    p = rng.uniform(-2.0, 2.0, (3000, d))
    phi, grad = compile_shape(shape, d).evaluate(p)
    np.testing.assert_allclose(phi, shape.sdf(p), rtol=0, atol=1e-14)
    h = 1e-6
    fd = np.stack([(shape.sdf(p + h * e) - shape.sdf(p - h * e)) / (2 * h)
                   for e in np.eye(d)], axis=1)
    err = np.abs(grad - fd).max(axis=1)
    # away from kinks (medial axes, CSG seams: a set of measure zero) they agree
    assert np.mean(err < 1e-6) > 0.995, np.mean(err < 1e-6)


def test_primitives_against_analytic_values():
    def phi(shape, p, d):
        return compile_shape(shape, d).evaluate(np.array(p, float))[0]

    np.testing.assert_allclose(phi(G.Box([0, 0], [2, 4]), [[3, 0], [0, 0], [2, 3]], 2),
                               [2.0, -1.0, math.sqrt(2.0)], atol=1e-15)
    np.testing.assert_allclose(phi(G.Box([0, 0, 0], [2, 2, 2]), [[2, 2, 2]], 3), [math.sqrt(3)])
    np.testing.assert_allclose(phi(G.Sphere([1, 0, 0], 1.0), [[3, 0, 0], [1, 0, 0]], 3),
                               [1.0, -1.0])
    cyl = G.Cylinder([0, 0, 0], 1.0, 2.0, "z")
    np.testing.assert_allclose(phi(cyl, [[3, 0, 0], [0, 0, 3], [2, 0, 2], [0, 0, 0.5]], 3),
                               [2.0, 2.0, math.sqrt(2.0), -0.5])
    np.testing.assert_allclose(phi(cyl, [[0, 3]], 2), [2.0])            # 2D: the disc
    np.testing.assert_allclose(phi(G.HalfSpace([0, 1], [0, 2]), [[5, 3], [-1, 0]], 2),
                               [2.0, -1.0])
    quadrant = G.Wedge([0, 0], 0.0, 90.0)
    np.testing.assert_allclose(phi(quadrant, [[-1, -1], [2, -1], [1, 3]], 2),
                               [math.sqrt(2), 1.0, -1.0], atol=1e-15)
    # the quadrant with edge radius 1: the arc centred at (1, 1), the faces unchanged
    rounded = G.Wedge([0, 0], 0.0, 90.0, edge_radius=1.0)
    q = 1 / math.sqrt(2)
    np.testing.assert_allclose(
        phi(rounded, [[-1, -1], [0, 0], [5, -2], [0.5, 5], [1 - q, 1 - q], [3, 3]], 2),
        [2 * math.sqrt(2) - 1, math.sqrt(2) - 1, 2.0, -0.5, 0.0, -3.0], atol=1e-14)


def test_gradients_are_unit_normals_of_exact_primitives():
    rng = np.random.default_rng(3)
    for shape, d in [(G.Box([0, 0, 0], [1, 2, 3]), 3), (G.Sphere([0, 0], 1.0), 2),
                     (G.Cylinder([0, 0, 0], 1.0, 2.0, "y"), 3),
                     (G.HalfSpace([0, 0, 0], [1, 1, 1]), 3),
                     (G.Wedge([0, 0], 20.0, 80.0, edge_radius=0.2), 2)]:
        phi, g = compile_shape(shape, d).evaluate(rng.uniform(-3, 3, (500, d)))
        np.testing.assert_allclose(np.linalg.norm(g, axis=1), 1.0, atol=1e-12)
    # the half space's gradient is its normal everywhere
    _, g = compile_shape(G.HalfSpace([0, 0], [3, 4]), 2).evaluate(rng.uniform(-1, 1, (5, 2)))
    np.testing.assert_allclose(g, [[0.6, 0.8]] * 5)


def test_cutting_edge_radius_rounds_the_tool_tip():
    """``cuttingEdgeRadius`` rounds the tool's edge with an arc tangent to rake and flank
    face; the faces stay, so far from the edge the tool is unchanged."""
    base = {"sceneType": "SPH_CUTTING", "dimension": 2, "cuttingAngle": 10.0,
            "wedgeAngle": 70.0, "cuttingEdgeCenter": [0.0, 0.0, 0.0],
            "toolDimensions": [0.01, 0.01, 0.01]}
    rho = 2e-4
    sharp = tool_shape(parse_project(base))
    round_ = tool_shape(parse_project({**base, "cuttingEdgeRadius": rho}))
    # bisector of the tool's sector (alpha = 10 deg .. 90 - gamma = 80 deg), beta = 70 deg
    bis = math.radians(45.0)
    u = np.array([math.cos(bis), math.sin(bis)])
    centre_dist = rho / math.sin(math.radians(35.0))
    for shape in (sharp, round_):
        compiled = compile_shape(shape, 2)
        p = np.array([-1e-4 * u, [0.005, 0.003]])
        np.testing.assert_allclose(compiled.evaluate(p)[0], shape.sdf(p), atol=1e-15)
    # the old apex lies outside the rounded tool by centre_dist - rho
    assert round_.sdf(np.zeros((1, 2)))[0] == pytest.approx(centre_dist - rho, rel=1e-12)
    assert sharp.sdf(np.zeros((1, 2)))[0] == 0.0
    # a point on the rake face far up is on the surface of both
    rake = np.array([[math.sin(math.radians(10.0)) * 0.004, math.cos(math.radians(10.0)) * 0.004]])
    assert abs(round_.sdf(rake)[0]) < 1e-15 and abs(sharp.sdf(rake)[0]) < 1e-15
    # the edge radius survives JSON
    from chipsim.generator.csg_json import shape_from_json
    again = shape_from_json(round_.to_json())
    p = np.random.default_rng(0).uniform(-1e-3, 1e-3, (100, 2))
    np.testing.assert_array_equal(again.sdf(p), round_.sdf(p))


def test_unsupported_shape_is_refused_with_the_key():
    with pytest.raises(ValueError, match="Ripple"):
        compile_shape(G.Ripple(G.Box([0, 0], [1, 1]), 0.1, 2.0), 2)
    d = block_on_floor()
    d["bodies"][1]["geometry"] = {"ripple": {"amplitude": 1e-4, "frequency": 100.0,
                                             "shape": box((0.0, -S), (20 * S, 2 * S))}}
    with pytest.raises(ProjectError, match="rigidSurfaces.*floor.*Ripple"):
        Simulation.from_dict(d)


# ----------------------------------------------------------------------------------------------
# contact law and bookkeeping
# ----------------------------------------------------------------------------------------------

def brute_force(sim, dt):
    """The contact law of the module docstring, evaluated for every eligible particle and
    body with the geometry's numpy sdf (central-difference normals); forces on the particles
    (n, 3), force and moment on each body (nb, 3)."""
    st, rs = sim.state, sim.solver.surfaces
    d, n = st.dim, st.n
    f = np.zeros((n, 3))
    F = np.zeros((rs.nb, 3))
    M = np.zeros((rs.nb, 3))
    kfac, zeta = sim.spec["contactStiffness"], sim.spec["contactDamping"]
    for b, k in enumerate(rs.bodies):
        shape = sim.bodies[k].shape                 # the scene's body (Scene.bodies)
        off = rs.offset[b, :d]
        for i in np.flatnonzero(rs.eligible):
            p = st.x[i] - off
            phi = shape.sdf(p[None])[0]
            delta = st.radius[i] - phi
            if delta <= 0:
                continue
            h = 1e-9
            g = np.array([(shape.sdf((p + h * e)[None])[0] - shape.sdf((p - h * e)[None])[0])
                          / (2 * h) for e in np.eye(d)])
            nrm = np.zeros(3)
            nrm[:d] = g / np.linalg.norm(g)
            E = sim.spec.materials[st.material_names[st.material[i]]].youngsModulus
            kk = kfac * E * (2 * st.radius[i]) ** (d - 2)
            w = np.zeros(3)
            w[:d] = st.v[i] - st.v[rs.rep[b]]
            vn = w @ nrm
            fn = max(kk * delta - 2 * zeta * math.sqrt(kk * st.m[i]) * vn, 0.0)
            vt = w - vn * nrm
            fi = fn * nrm
            mu = rs.mu[st.material[i], b]
            if np.linalg.norm(vt) > 0 and mu > 0:
                ft = min(mu * fn, st.m[i] * np.linalg.norm(vt) / dt)
                fi -= ft * vt / np.linalg.norm(vt)
            f[i] += fi
            F[b] -= fi
            xc = np.zeros(3)
            xc[:d] = st.x[i]
            pc = xc - phi * nrm
            M[b] += np.cross(pc - rs.reference()[b], -fi)
    return f, F, M


def block_on_floor_3d(**extra):
    """A 4 x 3 x 3 steel block touching a tilted box floor, thrown down and sideways."""
    floor = {"rotate": {"angles": [4.0, 0.0, 7.0],
                        "shape": {"box": {"center": [0.0, -S, 0.0],
                                          "size": [20 * S, 2 * S, 20 * S]}}}}
    bodies = [{"name": "block", "material": "Steel", "velocity": [0.3, -0.5, 0.2],
               "geometry": {"box": {"center": [0.0, 1.6 * S, 0.0], "size": [4 * S, 3 * S, 3 * S]}}},
              {"name": "floor", "material": "Floor", "fixed": True, "geometry": floor}]
    d = bodies_scene(bodies, dimension=3, dryFrictionTable=[
        {"material1": "Steel", "material2": "Floor", "value": 0.4}])
    d.update(extra)
    return d


@pytest.mark.parametrize("make", [block_on_floor, block_on_floor_3d], ids=["2d", "3d"])
def test_forces_and_moments_match_brute_force_and_newtons_third_law(make):
    sim = Simulation.from_dict(make(contactDamping=0.3))
    sim.run(steps=8 if sim.state.dim == 2 else 3)    # the block lands and slides
    st, rs = sim.state, sim.solver.surfaces
    a = np.zeros_like(st.a)
    dt = st.dt
    rs.forces(st, a, dt=dt)
    f, F, M = brute_force(sim, dt)
    d = st.dim
    touching = np.linalg.norm(f, axis=1) > 0
    assert touching.sum() >= 3                                # the bottom layer touches
    scale = np.abs(f).max()
    np.testing.assert_allclose(st.m[:, None] * a, f[:, :d], rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(rs.force, F, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(rs.moment, M, rtol=0, atol=1e-6 * scale * S)
    assert abs(rs.force[0, 0]) > 1e-3 * abs(rs.force[0, 1])  # friction is on
    # Newton's third law to round-off: what the particles get, the body loses
    total = (st.m[:, None] * a).sum(axis=0)
    np.testing.assert_allclose(total + rs.force[0, :d], 0.0, rtol=0,
                               atol=1e-13 * np.abs(rs.force).max())
    # state.rigid has the step's values
    sim.step()
    assert st.rigid["force"].shape == (1, 3) and st.rigid["moment"].shape == (1, 3)
    np.testing.assert_array_equal(st.rigid["body"], [1])


def test_momentum_of_particles_plus_impulse_on_the_body_is_zero():
    """A block thrown at the floor, bouncing and sliding with friction and damping, no
    gravity: over N leapfrog steps the particles' momentum change is dt (f_0/2 + f_1 + ... +
    f_{N-1} + f_N/2) of the contact forces, the negative of the impulse on the floor."""
    d = block_on_floor(v=(0.4, -1.0), contactDamping=0.2, timeStepMode="fixed",
                       stepTime=2e-8)
    sim = Simulation.from_dict(d)
    st, rs = sim.state, sim.solver.surfaces
    rs.start_history()
    free = ~st.fixed
    p0 = (st.m[free, None] * st.v[free]).sum(axis=0)
    sim.run(steps=600)
    p1 = (st.m[free, None] * st.v[free]).sum(axis=0)
    rows = rs.drain()
    assert rows.shape == (601, 7)
    F = rows[:, 1:3]
    impulse = st.dt * (F[1:-1].sum(axis=0) + 0.5 * (F[0] + F[-1]))
    assert np.abs(F[:, 1]).max() > 0 and np.abs(F[:, 0]).max() > 0
    scale = st.dt * np.abs(F).sum(axis=0).max()
    np.testing.assert_allclose(p1 - p0 + impulse, 0.0, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(rows[:, 0], np.arange(601) * 2e-8, rtol=1e-12, atol=0)


def test_friction_stops_but_never_reverses_the_sliding():
    """A particle pressed into a plane with a small sideways velocity: the friction impulse of
    one step is capped at m |v_t| (the particle stops); a fast one gets mu f_n."""
    sim = Simulation.from_dict(block_on_floor(v=(0.0, 0.0), mu=0.5))
    st, rs = sim.state, sim.solver.surfaces
    i = int(np.flatnonzero(rs.eligible)[0])
    st.x[i, 1] = st.radius[i] - 1e-6                   # 1 um into the floor (its top at y=0)
    dt = 1e-8
    kn = 200e9 * 1e-6                                   # k delta, 2D
    for vt, expect in [(1e-4, st.m[i] * 1e-4 / dt), (10.0, 0.5 * kn)]:
        st.v[i] = [vt, 0.0]
        a = np.zeros_like(st.a)
        rs.forces(st, a, dt=dt)
        assert a[i, 1] * st.m[i] == pytest.approx(kn, rel=1e-9)
        assert -a[i, 0] * st.m[i] == pytest.approx(min(expect, 0.5 * kn), rel=1e-9)
        assert st.v[i, 0] + a[i, 0] * dt >= -1e-15 * vt   # no reversal in one step


def test_candidate_lists_miss_no_contact():
    """Particles teleported into the body between steps are found (the rebuild criterion),
    and the forces equal those with every particle a candidate."""
    sim = Simulation.from_dict(block_on_floor())
    st, rs = sim.state, sim.solver.surfaces
    sim.run(steps=20)
    builds = rs.rebuilds
    a1 = np.zeros_like(st.a)
    rs.forces(st, a1)
    assert rs.rebuilds == builds                      # nothing moved far: no rebuild
    st.x[rs.eligible, 1] = -0.5 * S                   # the whole block sinks into the floor
    a2 = np.zeros_like(st.a)
    rs.forces(st, a2)
    assert rs.rebuilds == builds + 1
    assert np.count_nonzero(a2[:, 1] > 0) == rs.eligible.sum()
    skin = rs.skin
    rs.skin = rs.margin = 1.0                         # everything a candidate
    rs._rebuild(st)
    a3 = np.zeros_like(st.a)
    rs.forces(st, a3)
    rs.skin = skin
    np.testing.assert_array_equal(a2, a3)


def test_contact_energy_and_time_step_bound():
    sim = Simulation.from_dict(block_on_floor(contactStiffness=50.0))
    sim.run(steps=100)
    st, rs = sim.state, sim.solver.surfaces
    e = sim.energy()
    k = 50.0 * 200e9
    phi = G.Box([0.0, -S], [20 * S, 2 * S]).sdf(st.x)
    delta = np.where(rs.eligible, np.maximum(st.radius - phi, 0.0), 0.0)
    assert delta.max() > 0
    assert e["rigid_contact"] == pytest.approx(0.5 * k * np.sum(delta ** 2), rel=1e-12)
    # the stiff contact sets the step: C sqrt(m / k)
    m = st.m[rs.eligible].min()
    assert rs.stable_dt() == pytest.approx(0.25 * math.sqrt(m / k), rel=1e-12)
    assert sim.dt <= rs.stable_dt() * (1 + 1e-12)


# ----------------------------------------------------------------------------------------------
# bodies in the scene and the solver hook
# ----------------------------------------------------------------------------------------------

def test_moving_body_follows_its_particles():
    """A fixed rigid body with a velocity moves with it; its reference point moves along."""
    bodies = [{"name": "block", "material": "Steel", "geometry": box((0, 1.5 * S), (6 * S, 3 * S))},
              {"name": "pusher", "material": "Tool", "fixed": True, "velocity": [-0.5, 0.0, 0.0],
               "geometry": box((4 * S, 1.5 * S), (2 * S, 3 * S))}]
    sim = Simulation.from_dict(bodies_scene(bodies))
    st, rs = sim.state, sim.solver.surfaces
    ref0 = rs.reference().copy()
    np.testing.assert_allclose(ref0[0, :2], [4 * S, 1.5 * S])
    rs.start_history()
    sim.run(steps=300)
    assert rs.offset[0, 0] == pytest.approx(-0.5 * st.time, rel=1e-12)
    pusher = st.body == 1
    np.testing.assert_allclose(st.x[pusher] - st.x0[pusher],
                               np.broadcast_to(rs.offset[0, :2], (pusher.sum(), 2)), rtol=0,
                               atol=1e-15)
    np.testing.assert_allclose(st.rigid["reference"], ref0 + rs.offset)
    fx = rs.drain()[:, 1]
    assert fx.max() > 0 and fx.min() >= 0              # the block pushes back on the pusher
    # the block was pushed: its centre of mass moves along -x
    assert (st.m[st.body == 0] * st.v[st.body == 0, 0]).sum() < 0


def test_driven_body_work_closes_the_energy_balance():
    """A pusher driven at 0.5 m/s into a free block feeds it energy; the work it does
    (``work``, ``rigid_work`` = minus it in the energies) balances the block's energy gain,
    so the total stays within 2 % of that work (the updated-Lagrangian solid: its internal
    energy holds the heat of its artificial viscosity; no friction, no contact damping)."""
    bodies = [{"name": "block", "material": "Steel", "geometry": box((0, 1.5 * S), (6 * S, 3 * S))},
              {"name": "pusher", "material": "Tool", "fixed": True, "velocity": [-0.5, 0.0, 0.0],
               "geometry": box((4 * S, 1.5 * S), (2 * S, 3 * S))}]
    sim = Simulation.from_dict(bodies_scene(bodies, sphSolidModel="updated-lagrangian"))
    e0 = sim.energy()
    sim.run(steps=600)
    e1 = sim.energy()
    work = float(sim.solver.surfaces.work.sum())
    assert work > 0.0 and e1["rigid_work"] == -work
    gained = (e1["total"] - e1["rigid_work"]) - (e0["total"] - e0["rigid_work"])
    assert gained == pytest.approx(work, rel=0.02)
    assert abs(e1["total"] - e0["total"]) < 0.02 * work
    assert sim.state.rigid["work"][0] == work


def test_frictional_heat_closes_the_energy_balance():
    """A block thrown along a floor with mu = 0.4 (updated-Lagrangian solid, no contact
    damping): friction takes about half its kinetic energy in 1,500 steps; that heat goes into
    the particles' internal energy, so the total (kinetic + elastic + dissipated + contact)
    stays within 0.5 % (without the frictional heat 43 % of it went missing)."""
    sim = Simulation.from_dict(block_on_floor(v=(1.0, -0.5), mu=0.4,
                                              sphSolidModel="updated-lagrangian",
                                              contactDamping=0.0))
    e0 = sim.energy()
    T0 = sim.state.extra["temperature"].copy()
    sim.run(steps=1500)
    e1 = sim.energy()
    assert e1["kinetic"] < 0.6 * e0["kinetic"]            # friction did act
    assert e1["total"] == pytest.approx(e0["total"], rel=5e-3)
    assert sim.state.extra["temperature"].max() > T0.max()  # and heated the contact layer


def test_friction_is_limited_by_the_shear_flow_stress():
    """tau = min(mu p, k) (frictionShearLimit): a block thrown along the floor, the kinetic
    friction of every contact pair equals min(mu f_n, k s) for a shear limit k that caps about
    half of them; the updated-Lagrangian solid's limit is its flow stress / sqrt(3)."""
    sim = Simulation.from_dict(block_on_floor(v=(1.0, -0.5), mu=0.4,
                                              sphSolidModel="updated-lagrangian",
                                              frictionShearLimit=True))
    st, rs = sim.state, sim.solver.surfaces
    assert rs.shear_limit == sim.solver.solid_model.shear_strength
    k_ul = rs.shear_limit(st, np.arange(3))
    sy = 553.1e6 * (1.0 + 0.0134 * 0.0) * 1.0            # Steel: JC A at eps_p = 0, T = T_room
    assert k_ul == pytest.approx(np.full(3, sy / np.sqrt(3.0)), rel=0.02)
    sim.run(steps=12)                                       # all 6 bottom particles touch
    rs.shear_limit = None
    rs.forces(st, np.zeros_like(st.a), dt=0.0)
    fn = rs.pf[:, 1].copy()
    touching = fn > 0.0
    assert touching.sum() == 6
    s_i = 2.0 * st.radius[rs.cp]
    assert np.abs(rs.pf[touching, 0]) == pytest.approx(0.4 * fn[touching], rel=1e-9)
    k = float(np.median(0.4 * fn[touching] / s_i[touching]))
    rs.shear_limit = lambda state, idx: np.full(idx.size, k)
    rs.forces(st, np.zeros_like(st.a), dt=0.0)
    expected = np.minimum(0.4 * rs.pf[:, 1], k * s_i)
    assert np.abs(rs.pf[touching, 0]) == pytest.approx(expected[touching], rel=1e-9)
    assert (0.4 * rs.pf[touching, 1] > k * s_i[touching]).sum() >= 2     # some were capped
    off = Simulation.from_dict(block_on_floor(sphSolidModel="updated-lagrangian"))
    assert off.solver.surfaces.shear_limit is None         # off by default


def test_solver_switches_the_floor_particles_off_for_solid_contact():
    on = Simulation.from_dict(block_on_floor())
    s = on.solver
    notes = " | ".join(on.notes)
    assert "rigid surfaces: floor" in notes and "no neighbour search" in notes
    assert s.verlet is None and not s.contact
    assert np.all(s.can_touch[on.state.body == 1] == 0)
    # "auto" with the corotated solid and "particles": today's wall particles
    for mode in ("auto", "particles"):
        off = Simulation.from_dict(block_on_floor(rigidSurfaces=mode))
        assert off.solver.surfaces is None and off.solver.contact
        assert not hasattr(off.solver, "tool_force")
        assert "rigid_contact" not in off.energy()


def test_boundary_body_touches_with_its_solid_outline():
    """A hollow (boundary-particle) rigid body is a surface of its full shape."""
    d = block_on_floor()
    d["bodies"][1]["boundary"] = True
    sim = Simulation.from_dict(d)
    rs = sim.solver.surfaces
    prog = rs.programs[0]
    deep = np.array([[0.0, -S]])                       # the floor's centre: inside the solid
    assert prog.evaluate(deep)[0][0] == pytest.approx(-S)


def cutting(**extra):
    d = {"sceneType": "SPH_CUTTING", "dimension": 2, "rigidSurfaces": "surfaces",
         "workpieceDimensions": [0.004, 0.002, 0.01], "toolDimensions": [0.001, 0.0015, 0.01],
         "cuttingEdgeCenter": [-1e-5, 0.0015, 0.0], "cuttingAngle": 5.0, "wedgeAngle": 70.0,
         "cuttingEdgeRadius": 2e-5, "feedRate": [-5.0, 0.0, 0.0], "fixedLayerHeight": 2e-4,
         "fixedColumnWidth": 2e-4, "dryFriction": 0.3,
         "sampleDistanceTable": _mats("Steel", "Tool", Steel=1e-4, Tool=1e-4),
         "gravityTable": [{"material": m, "value": 0.0} for m in ("Steel", "Tool")]}
    d.update(extra)
    return d


def test_tool_force_reaches_body_forces_and_snapshots():
    """The one way to read the force on the tool: ``Simulation.body_forces`` (the solver's
    ``body_forces``), the rigid surface's contact reaction; snapshots carry the same."""
    sim = Simulation.from_dict(cutting())
    sim.run(steps=50)
    st, s = sim.state, sim.solver
    f = sim.tool_force()
    assert f.shape == (3,) and f[0] > 0                # the workpiece pushes the tool back (+x)
    np.testing.assert_array_equal(f, s.surfaces.force[0])
    assert sim.body_names == ["workpiece", "tool"] and sim.fixed_bodies == [1]
    np.testing.assert_array_equal(sim.body_forces()["tool"], f)
    np.testing.assert_array_equal(s.body_forces(st)[1], f)
    np.testing.assert_array_equal(Snapshot.from_simulation(sim).tool_force, f)
    # 2D: the moment has only a z component
    assert np.all(st.rigid["moment"][:, :2] == 0.0) and st.rigid["moment"][0, 2] != 0.0


def test_save_load_continue_is_bit_identical(tmp_path):
    a = Simulation.from_dict(cutting())
    a.run(steps=40)
    path = tmp_path / "state.h5"
    a.save(path)
    a.run(steps=60)
    b = Simulation.load(path)
    b.run(steps=60)
    for name in ("x", "v", "a"):
        np.testing.assert_array_equal(getattr(a.state, name), getattr(b.state, name), name)
    for name in ("force", "moment", "offset", "tool_force"):
        np.testing.assert_array_equal(a.state.rigid[name], b.state.rigid[name], name)


def test_cli_writes_rigid_forces_csv(tmp_path):
    project = tmp_path / "cut.json"
    project.write_text(json.dumps(cutting()))
    out = tmp_path / "out"
    assert main(["run", str(project), "--steps", "12", "--out", str(out), "--quiet",
                 "--save-every", "5"]) == 0
    with open(out / "rigid_forces.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["time", "tool_Fx", "tool_Fy", "tool_Fz", "tool_Mx", "tool_My", "tool_Mz"]
    assert len(rows) == 1 + 13                          # t = 0 and 12 steps
    times = [float(r[0]) for r in rows[1:]]
    assert times[0] == 0.0 and all(b > a for a, b in zip(times, times[1:]))
    # resuming from step 10 rewrites the rows after it
    assert main(["run", "--resume", str(out / "state_00000010.h5"), "--steps", "4", "--out",
                 str(out), "--quiet"]) == 0
    with open(out / "rigid_forces.csv", newline="") as f:
        again = list(csv.reader(f))
    assert len(again) == 1 + 15
    assert again[:12] == rows[:12]
    last = Simulation.load(out / "state_00000014.h5").state.rigid["force"][0]
    assert [float(v) for v in again[-1][1:4]] == list(last)


def test_particles_starting_inside_the_contact_range_are_warned_about():
    """A block whose lowest particle row starts closer to the floor than its radius gets one
    warning naming the surface, the count and the overlap (the Taylor bar's lattice that stuck
    out 0.2 mm doubled its peak plastic strain); a block that fits gets none."""
    def notes(y_centre, height):
        bodies = [{"name": "block", "material": "Steel",
                   "geometry": box((0.0, y_centre), (6 * S, height))},
                  {"name": "floor", "material": "Floor", "fixed": True,
                   "geometry": box((0.0, -S), (20 * S, 2 * S))}]
        sim = Simulation.from_spec(parse_project(bodies_scene(bodies), source="overlap"))
        return [n for n in sim.notes if n.startswith("warning")]

    assert notes(1.5 * S, 3 * S) == []
    # 3.6 spacings tall: the centred lattice puts 4 rows, the lowest 0.3 S above y = 0
    (w,) = notes(1.8 * S, 3.6 * S)
    assert "'floor'" in w and w.startswith("warning: 6 particles")
    assert "overlap up to 0.0002 m" in w and "0.4 radii" in w
