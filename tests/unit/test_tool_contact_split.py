"""The split of the tool force into rake face, edge and flank (chipsim.analysis.cutting)."""

import math

import numpy as np
import pytest

from chipsim.analysis.cutting import CuttingSetup, tool_contact_split


def setup(rake=-7.0):
    return CuttingSetup(dim=2, h=1.5e-4, y_top=5e-4, edge0=np.array([0.0, 3.5e-4]),
                        velocity=np.array([-3.0, 0.0]), rake_deg=rake, front=0.0, width=1.0,
                        sign=-1.0)


def test_rake_flank_and_edge_contacts_sum_to_the_total_with_the_set_friction():
    """A chip pressing the rake face with N and dragging it up with mu N, one edge contact and
    one flank contact: each zone gets its own force back, the rake friction is mu, the zones
    sum to the total."""
    cs, t, r = setup(), 1e-5, 7.5e-6
    edge = cs.edge(t)
    r_hat, n_rake = cs.rake_frame()
    mu, N = 0.43, 2.0e4                       # per contact [N/m]
    pf, pc = [], []
    for k in range(1, 6):                     # rake contacts at 2r .. 10r up the face
        pc.append(edge + 2 * k * r * r_hat)
        f_tool = -N * n_rake + mu * N * r_hat  # the chip presses into the face and drags it up
        pf.append(-f_tool)
    pc.append(edge + 0.2 * r * r_hat)         # at the edge
    pf.append(np.array([-5e3, -1e3]))
    a = math.radians(7.0)
    f_hat = np.array([math.cos(a), math.sin(a)])
    pc.append(edge + 3 * r * f_hat)           # on the flank: pushed up by the machined surface
    pf.append(np.array([0.0, -4e3]))
    pf.append(np.zeros(2))                    # a candidate that does not touch
    pc.append(np.zeros(2))
    pf = np.array([[*f, 0.0] for f in pf])
    pc = np.array([[*p, 0.0] for p in pc])
    out = tool_contact_split(cs, pf, pc, t, clearance_deg=7.0, radius=r)
    assert out["rake"]["contacts"] == 5 and out["edge"]["contacts"] == 1
    assert out["flank"]["contacts"] == 1
    assert out["rake"]["N"] == pytest.approx(5 * N * 1e-3, rel=1e-12)
    assert out["rake_friction"] == pytest.approx(mu, rel=1e-12)
    assert out["flank"]["N"] == pytest.approx(4e3 * math.cos(a) * 1e-3, rel=1e-12)
    total = cs.per_width(-pf[:, :2].sum(axis=0))
    assert sum(out[z]["Fc"] for z in ("rake", "edge", "flank")) == pytest.approx(total[0])
    assert sum(out[z]["Ft"] for z in ("rake", "edge", "flank")) == pytest.approx(total[1])
    assert out["edge"]["Fc"] == pytest.approx(5.0) and out["flank"]["Ft"] == pytest.approx(4.0)
