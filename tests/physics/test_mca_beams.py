"""Calibrated MCA against beam theory (seed 7.3, VALIDATION.md section 5).

The seed's bar could not be compared with mechanics (its pair parameters had no link to E). With
``mcaPairModel: "calibrated"`` the pair springs come from E and G (calibration.py), and:

* a simply supported bar under its own weight settles to the Euler-Bernoulli mid-span deflection
  ``w = 5 q L^4 / (384 E I)`` within 10 %;
* a cantilever's first period is ``2 pi / omega_1``,
  ``omega_1 = 1.8751^2 / L^2 sqrt(E I / (rho A))``, within 5 %.

Material: a rubber-like elastomer derived from the library's Rubber (rho = 3265 kg/m^3,
nu = 0.49) with E = 10 MPa, so that the bar of the seed's cross-section (B = H = 2.2 mm) deflects
about 1 % of its height (small-deflection theory holds; the seed's own rubber, 3.05 MPa on its
62 mm span, would deflect 2.3 H). The cubic lattice represents E along its axes and G exactly
(and nu = 0). Expected deviations, all making the model softer: the lattice's second moment is
``I (1 - 1/N^2)`` for N layers (+4 % deflection for N = 5, +1.4 % period for N = 6 in 2D), shear
deformation (Timoshenko: +2.9 % deflection at L/H = 10, +0.7 % period). Supports and clamp are
fixed automata of a rigid material (Floor), so their half of each link is stiff; one support is a
roller (its material has G = 0: no tangential spring), as VALIDATION.md asks.

Runtime: about 25 s in all on 2 cores.
"""

import math

import numpy as np

from chipsim import Simulation

E, RHO, NU, G_ACC = 1e7, 3265.0, 0.49, 9.81


def box(c, size, dim):
    return {"box": {"center": list(c)[:dim], "size": list(size)[:dim]}}


def beam_project(dim, s, bodies, gravity=True):
    mats = ("BeamRubber", "Pin", "Roller", "Clamp")
    return {
        "sceneType": "MCA_BODIES", "dimension": dim, "mcaPairModel": "calibrated",
        "timeStepMode": "auto",
        "materialTable": [{"material": "BeamRubber", "baseMaterial": "Rubber"},
                          {"material": "Pin", "baseMaterial": "Floor"},
                          {"material": "Roller", "baseMaterial": "Floor"},
                          {"material": "Clamp", "baseMaterial": "Floor"}],
        "youngsModulusTable": [{"material": "BeamRubber", "value": E}],
        "shearModulusTable": [{"material": "Roller", "value": 0.0}],
        "gravityTable": [{"material": "BeamRubber", "value": G_ACC if gravity else 0.0}],
        "sampleDistanceTable": [{"material": m, "value": s} for m in mats],
        # elastic test: no plastic slip, no viscous friction
        "yieldAngleTable": [{"material1": a, "material2": b, "value": 1.0}
                            for a in mats for b in mats],
        "frictionEtaTable": [{"material1": a, "material2": b, "value": 0.0}
                             for a in mats for b in mats],
        "bodies": bodies}


def test_simply_supported_bar_deflects_as_euler_bernoulli():
    dim, N, slender = 3, 5, 10
    H = 2.2e-3
    s = H / N
    nx = slender * N + 1                  # span (nx - 1) s = 10 H between the support lines
    span = (nx - 1) * s
    y = 0.01
    bodies = [
        {"name": "bar", "geometry": box([0, y, 0], [nx * s, H, H], dim), "material": "BeamRubber"},
        {"name": "pin", "material": "Pin", "fixed": True,
         "geometry": box([-span / 2, y - H / 2 - s / 2, 0], [1.2 * s, 1.2 * s, H], dim)},
        {"name": "roller", "material": "Roller", "fixed": True,
         "geometry": box([span / 2, y - H / 2 - s / 2, 0], [1.2 * s, 1.2 * s, H], dim)}]
    sim = Simulation.from_dict(beam_project(dim, s, bodies))
    st = sim.state
    bar = sim.bodies[0]
    assert bar.count == nx * N * N
    sl = slice(bar.start, bar.start + bar.count)
    x0 = st.x[sl].copy()
    mid = np.abs(x0[:, 0]) < 0.5 * s                # the mid-span cross-section
    assert mid.sum() == N * N
    q = RHO * G_ACC * H * H
    inertia = H ** 4 / 12
    w_theory = 5 * q * span ** 4 / (384 * E * inertia)
    omega1 = (math.pi / span) ** 2 * math.sqrt(E * inertia / (RHO * H * H))
    period = 2 * math.pi / omega1
    # the weight is a step load: the bar oscillates about the static deflection; its time
    # average over one full oscillation (from the start to the next minimum) is the static one
    t, w = [], []
    while sim.time < 1.6 * period:
        sim.step(50)
        t.append(sim.time)
        w.append(-(st.x[sl][mid, 1] - x0[mid, 1]).mean())
    t, w = np.array(t), np.array(w)
    peak = int(np.argmax(w[t < 1.2 * period]))
    low = peak + int(np.argmin(w[peak:]))         # the end of the first oscillation
    assert t[low] > 0.8 * period
    w_static = np.trapezoid(w[:low + 1], t[:low + 1]) / t[low]
    ratio = w_static / w_theory
    print(f"simply supported: w = {w_static:.4e} m, beam theory {w_theory:.4e} m "
          f"(ratio {ratio:.4f}), w/H = {w_static / H:.4f}, oscillation period "
          f"{t[low]:.4e} s against {period:.4e} s")
    assert abs(ratio - 1.0) < 0.10
    assert w_static / H < 0.1                        # small deflection, as the theory assumes


def test_cantilever_first_period_matches_euler_bernoulli():
    """2D plane strain: bending modulus E / (1 - nu^2), I = H^3 / 12 per metre depth. The
    cantilever starts straight with the velocity of its first mode shape (tip amplitude
    1e-3 H); the period is read from the zero crossings of the modal coordinate."""
    dim, N, slender = 2, 6, 10
    H = 3e-3
    s = H / N
    L = slender * H
    clamp = 3 * s
    bodies = [
        {"name": "beam", "geometry": box([L / 2, 0, 0], [L, H, H], dim), "material": "BeamRubber"},
        {"name": "clamp", "geometry": box([-clamp / 2, 0, 0], [clamp, H, H], dim),
         "material": "Clamp", "fixed": True}]
    sim = Simulation.from_dict(beam_project(dim, s, bodies, gravity=False))
    st = sim.state
    beam = sim.bodies[0]
    sl = slice(beam.start, beam.start + beam.count)
    x0 = st.x[sl].copy()
    e_plane = E / (1 - NU ** 2)
    inertia, area = H ** 3 / 12, H
    bl = 1.8751
    omega1 = bl ** 2 / L ** 2 * math.sqrt(e_plane * inertia / (RHO * area))
    period = 2 * math.pi / omega1
    k = bl / L
    xx = x0[:, 0]
    M = math.sin(bl) + math.sinh(bl)
    Nn = math.cos(bl) + math.cosh(bl)
    shape = M * (np.cos(k * xx) - np.cosh(k * xx)) - Nn * (np.sin(k * xx) - np.sinh(k * xx))
    shape /= np.abs(shape).max()
    st.v[sl, 1] = 1e-3 * H * omega1 * shape
    m = st.m[sl]
    t, q = [], []
    while sim.time < 1.6 * period:
        sim.step(20)
        t.append(sim.time)
        q.append(np.sum(shape * m * (st.x[sl][:, 1] - x0[:, 1])) / np.sum(shape ** 2 * m))
    t, q = np.array(t), np.array(q)
    crossings = [t0 - q0 * (t1 - t0) / (q1 - q0)
                 for t0, t1, q0, q1 in zip(t[:-1], t[1:], q[:-1], q[1:]) if q0 * q1 < 0]
    assert len(crossings) >= 3
    measured = crossings[2] - crossings[0]
    ratio = measured / period
    print(f"cantilever: period {measured:.5e} s, Euler-Bernoulli {period:.5e} s "
          f"(ratio {ratio:.4f}), {sim.steps} steps")
    assert abs(ratio - 1.0) < 0.05
