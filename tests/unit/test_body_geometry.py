"""The bodies' geometry travels with the scene (issue 15): ``Scene.bodies`` carry their CSG
shapes, the rigid surfaces are built from them (not by re-planning the project), the state file
keeps them as JSON (``/bodies``), and an older state file without them still loads (the bodies
re-planned from its saved project) and continues bit-identically."""

import dataclasses

import h5py
import numpy as np
import pytest

from chipsim import Simulation
from chipsim.generator import scenes
from chipsim.generator.scenes import BodyInfo, build_scene
from chipsim.geometry import shape_from_json, shape_to_json
from chipsim.io.hdf5_state import load_state, save_state
from chipsim.project import parse_project
from chipsim.solvers.contact import compile_shape

S = 1e-3


def _scene(rigid=True):
    """A block pushed by a fixed tool whose edge is a rounded wedge (a 2D BODIES scene)."""
    tool = {"intersection": [
        {"box": {"center": [4 * S, 2 * S, 0.0], "size": [2 * S, 4 * S, 0.01]}},
        {"rotate": {"angles": 10.0, "center": [3 * S, 0.0, 0.0], "shape": {
            "wedge": {"apex": [3 * S, 0.0, 0.0], "angles": [-20.0, 95.0],
                      "edgeRadius": 0.2 * S}}}}]}
    mats = ("Steel", "Tool")
    return {"sceneType": "SPH_BODIES", "dimension": 2,
            "rigidSurfaces": "surfaces" if rigid else "particles",
            "sampleDistanceTable": [{"material": m, "value": S} for m in mats],
            "gravityTable": [{"material": m, "value": 0.0} for m in mats],
            "bodies": [
                {"name": "block", "material": "Steel",
                 "geometry": {"box": {"center": [0.0, 1.5 * S, 0.0],
                                      "size": [6 * S, 3 * S, 0.01]}}},
                {"name": "pusher", "material": "Tool", "fixed": True,
                 "velocity": [-0.5, 0.0, 0.0], "geometry": tool}]}


def _same_program(a, b, d):
    pa, pb = compile_shape(a, d), compile_shape(b, d)
    for f in dataclasses.fields(pa):
        assert np.array_equal(np.asarray(getattr(pa, f.name)), np.asarray(getattr(pb, f.name)))


@pytest.mark.parametrize("project", ["cutting", "bodies"])
def test_scene_bodies_carry_their_shapes_and_json_round_trips(project):
    if project == "cutting":
        from chipsim.project import load_project
        spec = load_project("projects/cutting/aisi1045_oxley.json")
    else:
        spec = parse_project(_scene(), source="scene")
    scene = build_scene(spec)
    plans = scenes.plan_scene(spec)
    assert [b.name for b in scene.bodies] == [p.name for p in plans]
    pts = np.random.default_rng(1).uniform(-5 * S, 5 * S, (400, spec.dim))
    for body, plan in zip(scene.bodies, plans, strict=True):
        assert body.shape is not None and body.shape.to_json() == plan.shape.to_json()
        back = BodyInfo.from_json(body.to_json(), dim=spec.dim)
        assert back.to_json() == body.to_json()
        assert np.array_equal(back.shape.sdf(pts), body.shape.sdf(pts))
        assert shape_to_json(shape_from_json(shape_to_json(body.shape))) == \
            shape_to_json(body.shape)
        try:
            _same_program(back.shape, body.shape, spec.dim)
        except ValueError:                          # not a shape the surfaces can compile
            pass


def test_rigid_surfaces_come_from_the_scene_not_from_the_plan(monkeypatch):
    spec = parse_project(_scene(), source="scene")
    scene = build_scene(spec)

    def no_plan(_spec):
        raise AssertionError("re-planned the scene")

    monkeypatch.setattr(scenes, "plan_scene", no_plan)
    sim = Simulation(spec, scene.state, bodies=scene.bodies)
    rs = sim.solver.surfaces
    assert rs is not None and rs.names == ["pusher"] and sim.body_names == ["block", "pusher"]


def _resume_three_ways(tmp_path):
    """(unbroken, resumed from a new file, resumed from a file without /bodies) after 60 + 60
    steps, and the loaded simulations."""
    spec = parse_project(_scene(), source="scene")
    sim = Simulation.from_spec(spec)
    sim.run(steps=60)
    new = sim.save(tmp_path / "new.h5")
    state, spec_dict, meta = load_state(new)
    old = save_state(tmp_path / "old.h5", state, spec_dict, meta)       # the older layout
    sim.run(steps=60)
    out = [sim]
    for path in (new, old):
        s2 = Simulation.load(path)
        s2.run(steps=60)
        out.append(s2)
    return out


def test_state_file_keeps_the_bodies_and_an_older_file_still_loads(tmp_path, monkeypatch):
    sim, from_new, from_old = _resume_three_ways(tmp_path)
    with h5py.File(tmp_path / "new.h5") as f:
        assert "bodies" in f
    with h5py.File(tmp_path / "old.h5") as f:
        assert "bodies" not in f
    _, _, _, saved = load_state(tmp_path / "new.h5", with_bodies=True)
    assert [b["name"] for b in saved] == ["block", "pusher"]
    assert saved == [b.to_json() for b in sim.bodies]
    assert load_state(tmp_path / "old.h5", with_bodies=True)[3] is None
    for other in (from_new, from_old):
        assert other.steps == sim.steps
        for name in ("x", "v", "rho"):
            assert np.array_equal(getattr(other.state, name), getattr(sim.state, name)), name
        assert np.array_equal(other.state.rigid["offset"], sim.state.rigid["offset"])
        assert other.solver.surfaces.names == ["pusher"]
        assert [b.to_json() for b in other.bodies] == [b.to_json() for b in sim.bodies]
    # a new file needs no re-planning; an old one does
    monkeypatch.setattr(scenes, "plan_scene", lambda _spec: pytest.fail("re-planned"))
    assert Simulation.load(tmp_path / "new.h5").solver.surfaces.names == ["pusher"]
