"""Energy conservation of the MCA step with friction and damping off (VALIDATION.md section 8).

A free block (no gravity, no fixed automata) starts undeformed with the velocity field of a
uniform axial stretching, ``v_x = rate (x - x_c)``, and oscillates (free-free axial modes). With
viscous and dry friction off and no collision correction, kinetic (translation and spin) plus pair
potential energy must stay within 1 % of its initial value over 20 oscillations of the
fundamental mode, for both pair models (the seed's LJ law with its shear springs below the yield
angle, and the calibrated springs). The oscillations are counted from the kinetic energy, which
falls to a minimum twice per period.

Runtime: about 5 s on 2 cores.
"""

import numpy as np
import pytest

from chipsim import Simulation


def block(model):
    off = [{"material1": "Steel", "material2": "Steel", "value": 0.0}]
    d = {"sceneType": "MCA_BLOCK", "mcaPairModel": model, "timeStepMode": "auto",
         "mcaCollisions": "off", "floorMaterial": "None",
         "blockDimensions": [0.008, 0.004, 0.004], "blockPosition": [0.0, 0.01, 0.0],
         "sampleDistanceTable": [{"material": "Steel", "value": 0.001}],
         "gravityTable": [{"material": "Steel", "value": 0.0}],
         "frictionEtaTable": off, "dryFriction": 0.0,
         # shear springs stay elastic: the yield angle is out of reach
         "yieldAngleTable": [{"material1": "Steel", "material2": "Steel", "value": 1.0}]}
    if model == "seed":
        # a softer shear spring than steel's (7.93e7 instead of 7.93e10 Pa) so the run needs
        # fewer steps; the LJ law is the seed's
        d["shearModulusTable"] = [{"material": "Steel", "value": 7.93e7}]
    else:
        d["youngsModulusTable"] = [{"material": "Steel", "value": 2e8}]
    return Simulation.from_dict(d)


@pytest.mark.parametrize("model", ["seed", "calibrated"])
def test_energy_drift_below_one_percent_over_twenty_oscillations(model):
    sim = block(model)
    s = sim.state
    assert not s.fixed.any()
    xc = s.x[:, 0].mean()
    s.v[:, 0] = 20.0 * (s.x[:, 0] - xc)          # 2 % strain per ms: about 0.1 % amplitude
    e0 = sim.energy()
    total0 = e0["total"]
    assert e0["elastic"] == pytest.approx(0.0, abs=1e-15 * total0)
    kinetic, totals = [], []
    minima = 0
    while minima < 41:
        sim.step(5)
        e = sim.energy()
        kinetic.append(e["kinetic"])
        totals.append(e["total"])
        if len(kinetic) >= 3 and kinetic[-2] < kinetic[-3] and kinetic[-2] <= kinetic[-1]:
            minima += 1
        assert sim.steps < 200_000
    drift = np.abs(np.array(totals) / total0 - 1.0).max()
    exchanged = 1 - min(kinetic) / total0
    print(f"{model}: {sim.steps} steps of {sim.dt:.3e} s, {minima} kinetic-energy minima, "
          f"largest energy deviation {drift:.2e}, up to {exchanged:.0%} of it in the springs")
    assert exchanged > 0.5                          # energy really goes into the springs
    assert drift < 0.01
