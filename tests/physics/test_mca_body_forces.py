"""The force on a fixed MCA body against Newton's third law (``MCASolver.body_forces``).

A free steel block, no gravity, no other body, is pushed by a fixed tool of automata moving at
(5, -1.5) m/s, so that it links to the block, collides with it (seed pair model, collisions on
contact) and slides along it with dry friction (mu = 0.3). Whatever the tool does to the block,
the block does back: the time integral of the force on the tool equals minus the block's
momentum change (the issue's bar: 1 %). Leapfrog changes the momentum over a step by
``dt (F_n + F_n+1) / 2``, so the impulse is that trapezoid sum over the forces after every step
(``chipsim.solvers.mca.reactions``: a collision impulse counts as ``J / dt`` in its step's
force, exact at the constant step these runs keep). Measured: 1e-15 to 1e-13 relative.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

from chipsim.simulation import Simulation
from chipsim.solvers.mca import reactions

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from mca_scenes import pushed_block  # noqa: E402


def impulse_and_momentum(sim, steps):
    st = sim.state
    block = st.body == 0
    p0 = (st.m[block, None] * st.v[block]).sum(axis=0)
    forces = [sim.body_forces()["pusher"]]
    dts = []
    for _ in range(steps):
        dts.append(sim.dt)
        sim.step()
        forces.append(sim.body_forces()["pusher"])
    f = np.array(forces)
    impulse = (0.5 * np.array(dts)[:, None] * (f[1:] + f[:-1])).sum(axis=0)
    dp = (st.m[block, None] * st.v[block]).sum(axis=0) - p0
    return impulse, dp, f


@pytest.mark.parametrize("dim, model", [(2, "seed"), (2, "calibrated"), (3, "seed")])
def test_impulse_on_the_tool_is_minus_the_blocks_momentum_change(dim, model):
    sim = Simulation.from_dict(pushed_block(dim, model))
    assert sim.body_names == ["block", "pusher"] and sim.fixed_bodies == [1]
    impulse, dp, f = impulse_and_momentum(sim, 1500)
    assert np.linalg.norm(dp) > 1e-3                  # the tool pushed the block [N s (/m)]
    if model == "seed":
        assert sim.solver.n_collisions > 0            # collision impulses are in the balance
    assert sim.solver.friction
    np.testing.assert_allclose(impulse[:dim], -dp[:dim], rtol=0,
                               atol=1e-2 * np.linalg.norm(dp))
    if dim == 2:
        assert np.all(f[:, 2] == 0.0)


def test_serial_and_parallel_kernels_give_bit_identical_body_forces():
    runs = []
    for threads in (1, 2):
        sim = Simulation.from_dict(pushed_block(2, "seed"))
        sim.solver.set_threads(threads)
        _, _, f = impulse_and_momentum(sim, 600)
        runs.append((f, sim.state.v.copy()))
    assert np.abs(runs[0][0]).max() > 0.0
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def test_resumed_run_reports_the_saved_force_and_continues_identically(tmp_path):
    ref = Simulation.from_dict(pushed_block(2, "seed"))
    ref.step(900)
    sim = Simulation.from_dict(pushed_block(2, "seed"))
    sim.step(600)
    saved = sim.body_forces()["pusher"]
    assert np.abs(saved).max() > 0.0
    resumed = Simulation.load(sim.save(tmp_path / "state.h5"))
    np.testing.assert_array_equal(resumed.body_forces()["pusher"], saved)
    resumed.step(300)
    np.testing.assert_array_equal(resumed.body_forces()["pusher"], ref.body_forces()["pusher"])


def test_a_tool_far_from_the_block_feels_zero_and_the_clamp_is_no_body():
    sim = Simulation.from_dict(pushed_block(2, "seed", tool_x=-0.02))
    sim.step(20)
    np.testing.assert_array_equal(sim.body_forces()["pusher"], np.zeros(3))
    body = np.array([0, 0, 1, 1, 2, 2])
    fixed = np.array([False, True, True, True, False, False])
    np.testing.assert_array_equal(reactions.fixed_bodies(body, fixed), [1])
