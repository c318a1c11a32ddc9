"""State.permute reorders every array together and remaps pair tables."""

import numpy as np

from chipsim.state import PairTable, State


def make_state(n=7, dim=3, seed=0):
    rng = np.random.default_rng(seed)
    s = State.allocate(n, dim, ["A", "B"])
    s.x[:] = rng.random((n, dim))
    s.v[:] = rng.random((n, dim))
    s.m[:] = rng.random(n)
    s.material[:] = rng.integers(0, 2, n)
    s.extra["eps"] = rng.random(n)
    # pair table of all pairs i != j with a field that encodes (id_i, id_j)
    rows, cols = [], []
    for i in range(n):
        for j in range(n):
            if i != j and (i + j) % 3:
                rows.append(i)
                cols.append(j)
    rows, cols = np.array(rows), np.array(cols)
    start = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(rows, minlength=n), out=start[1:])
    s.pairs["links"] = PairTable(start, cols.astype(np.int64),
                                 {"tag": (rows * 100 + cols).astype(np.float64)})
    return s


def test_permute_keeps_every_field_in_step():
    s = make_state()
    before = s.copy()
    order = np.array([3, 0, 6, 1, 5, 2, 4])
    s.permute(order)
    for name in ("x", "v", "m", "material", "id"):
        assert np.array_equal(getattr(s, name), getattr(before, name)[order])
    assert np.array_equal(s.extra["eps"], before.extra["eps"][order])
    # every pair still connects the same two original particles with the same data
    p = s.pairs["links"]
    rows = p.rows()
    ids_i, ids_j = s.id[rows], s.id[p.j]
    assert np.array_equal(p.fields["tag"], ids_i * 100.0 + ids_j)
    assert p.nnz == before.pairs["links"].nnz


def test_permute_rejects_non_permutation():
    s = make_state()
    try:
        s.permute(np.zeros(s.n, np.int64))
    except ValueError:
        pass
    else:
        raise AssertionError("expected ValueError")
