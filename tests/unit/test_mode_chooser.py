"""The serial/parallel chooser of the updated-Lagrangian passes (``parallel.ModeChooser``):
it follows the faster version, probes the slower one rarely, and the choice never changes a
result (the twins compute the same numbers)."""

import numba
import numpy as np
import pytest

from chipsim import Simulation
from chipsim.solvers import parallel as PAR


def drive(ch, cost, calls):
    """Run ``calls`` evaluations with wall times ``cost(parallel)``; the number run parallel."""
    n_par = 0
    for _ in range(calls):
        par = ch.pick()
        n_par += par
        ch.record(cost(par))
    return n_par


@pytest.fixture
def two_threads(monkeypatch):
    monkeypatch.setattr(PAR.ModeChooser, "__init__", _init_with_threads(2))


def _init_with_threads(k):
    orig = PAR.ModeChooser.__init__

    def init(self, parallel):
        orig(self, parallel)
        self._threads = lambda: k
    return init


def test_follows_the_faster_version_and_probes_rarely(two_threads):
    ch = PAR.ModeChooser(True)
    # parallel 4x slower (a busy co-runner): serial after the first probe, parallel rarely
    n_par = drive(ch, lambda par: 4.0 if par else 1.0, 4000)
    assert ch.mode == 0
    assert n_par <= 4 + 2 * 4000 / (PAR.PROBE_EVERY * 4.0) + 2
    # the load goes away: parallel twice as fast, found again within one probe interval
    drive(ch, lambda par: 0.5 if par else 1.0, PAR.PROBE_MAX + 10)
    assert ch.mode == 1
    n_par = drive(ch, lambda par: 0.5 if par else 1.0, 1000)
    assert n_par >= 1000 - 2 * (1000 // PAR.PROBE_EVERY + 1)


def test_a_sudden_load_is_followed_within_a_few_calls(two_threads):
    """Parallel is the faster until another process takes a core at call 1000 and makes it 5x
    slower: the chooser goes serial within 5 calls, not after a probe interval."""
    ch = PAR.ModeChooser(True)
    drive(ch, lambda par: 0.5 if par else 1.0, 1000)
    assert ch.mode == 1
    drive(ch, lambda par: 2.5 if par else 1.0, 5)
    assert ch.mode == 0


def test_one_thread_is_always_serial(monkeypatch):
    monkeypatch.setattr(PAR.ModeChooser, "__init__", _init_with_threads(1))
    ch = PAR.ModeChooser(True)
    assert drive(ch, lambda par: 0.1 if par else 1.0, 200) == 0


def _bar(n):
    return {"sceneType": "SPH_BODIES", "dimension": 2, "smoothingLength": 3e-3,
            "sphSolidModel": "updated-lagrangian", "timeStepMode": "fixed", "stepTime": 2e-8,
            "artificialViscosityAlpha": 1.0, "artificialViscosityBeta": 1.0,
            "xsphEpsilon": 0.3,
            "materialTable": [{"material": "M", "baseMaterial": "Steel"}],
            "gravityTable": [{"material": "M", "value": 0.0}],
            "sampleDistanceTable": [{"material": "M", "value": 1e-3}],
            "bodies": [{"name": "b", "material": "M", "velocity": [30.0, -60.0],
                        "geometry": {"box": {"center": [0.0, 0.0],
                                             "size": [n[0] * 1e-3, n[1] * 1e-3]}}}]}


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two threads")
def test_serial_parallel_and_chosen_passes_are_bit_identical(monkeypatch):
    """A 20 x 16 block (320 particles, above SERIAL_BELOW) in shear: 40 steps with the passes forced
    serial, forced parallel and chosen, identical to the last bit."""
    runs = {}
    for name, force in (("serial", False), ("parallel", True), ("chosen", None)):
        sim = Simulation.from_dict(_bar((20, 16)))
        x = sim.state.x
        sim.state.v[:, 0] += 3e4 * x[:, 1] * (1.0 + 50.0 * x[:, 0])     # shear, not uniform
        ch = sim.solver.solid_model.chooser
        assert ch is not None
        if force is not None:
            monkeypatch.setattr(ch, "pick", lambda f=force: f)
        sim.run(steps=40)
        runs[name] = sim.state
        monkeypatch.undo()
    a = runs["serial"]
    for name in ("parallel", "chosen"):
        b = runs[name]
        for key in ("x", "v", "a", "rho"):
            assert np.array_equal(getattr(a, key), getattr(b, key)), (name, key)
        for key in a.extra:
            assert np.array_equal(a.extra[key], b.extra[key]), (name, key)
    assert np.abs(a.extra["stress_deviator"]).max() > 0.0
