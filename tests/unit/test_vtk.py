"""VTK export (.vtu frames read back with meshio, .pvd collections parsed with xml.etree).

Also covers ``chipsim.io.csv_series`` (the other series output).
"""

from __future__ import annotations

import csv
import warnings
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from chipsim.io.csv_series import CSVSeries
from chipsim.io.vtk import POINT_FIELDS, VTKSeries, point_data, read_pvd, write_vtu
from chipsim.state import State


def make_state(n=64, dim=3, seed=0, step=0, time=0.0):
    rng = np.random.default_rng(seed)
    s = State.allocate(n, dim, ["Steel", "Tool"])
    for name in ("x", "v", "a", "x0", "normal", "m", "rho", "radius"):
        getattr(s, name)[...] = rng.normal(size=getattr(s, name).shape)
    s.material[:] = rng.integers(0, 2, n)
    s.body[:] = rng.integers(0, 4, n)
    s.fixed[:] = rng.random(n) < 0.3
    s.boundary[:] = rng.random(n) < 0.2
    s.id[:] = rng.permutation(n)
    s.extra["plastic_strain"] = rng.random(n)
    s.extra["displacement"] = rng.normal(size=(n, dim))
    s.extra["stress"] = rng.normal(size=(n, dim, dim))
    s.extra["cracked"] = rng.random(n) < 0.5
    s.step, s.time = step, time
    return s


def pad(arr, dim):
    """The reference padding: 2D vectors get a zero z, 2D tensors a zero third row/column."""
    n = arr.shape[0]
    if dim == 2 and arr.ndim == 2 and arr.shape[1] == 2:
        return np.column_stack([arr, np.zeros(n)])
    if arr.ndim == 3:
        full = np.zeros((n, 3, 3))
        full[:, :arr.shape[1], :arr.shape[2]] = arr
        return full.reshape(n, 9)
    return arr


@pytest.mark.parametrize("dim", [2, 3])
def test_vtu_round_trip_through_meshio(tmp_path, dim):
    state = make_state(dim=dim, seed=dim)
    path = tmp_path / "frame.vtu"
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # no meshio padding warnings: we pad ourselves
        assert write_vtu(path, state) == path
    mesh = meshio.read(path)

    assert mesh.points.shape == (state.n, 3)
    np.testing.assert_array_equal(mesh.points, pad(state.x, dim))
    if dim == 2:
        assert np.all(mesh.points[:, 2] == 0.0)
    assert [c.type for c in mesh.cells] == ["vertex"]
    np.testing.assert_array_equal(mesh.cells[0].data, np.arange(state.n).reshape(-1, 1))

    expected = {
        "velocity": pad(state.v, dim), "acceleration": pad(state.a, dim),
        "mass": state.m, "density": state.rho, "radius": state.radius,
        "material": state.material, "body": state.body, "id": state.id,
        "fixed": state.fixed.astype(np.uint8), "boundary": state.boundary.astype(np.uint8),
        "normal": pad(state.normal, dim),
        "plastic_strain": state.extra["plastic_strain"],
        "displacement": pad(state.extra["displacement"], dim),
        "stress": pad(state.extra["stress"], dim),
        "cracked": state.extra["cracked"].astype(np.uint8),
    }
    assert set(mesh.point_data) == set(expected)
    for name, want in expected.items():
        got = mesh.point_data[name]
        assert got.dtype == want.dtype, name
        assert got.shape == want.shape, name
        np.testing.assert_array_equal(got, want, err_msg=name)
    assert mesh.point_data["material"].dtype == np.int32
    assert mesh.point_data["fixed"].dtype == np.uint8


def test_vtu_is_a_vtk_unstructured_grid_of_vertices(tmp_path):
    state = make_state(n=10)
    write_vtu(tmp_path / "f.vtu", state, compression="zlib")
    root = ET.parse(tmp_path / "f.vtu").getroot()
    assert root.get("type") == "UnstructuredGrid"
    piece = root.find("UnstructuredGrid/Piece")
    assert piece.get("NumberOfPoints") == "10" and piece.get("NumberOfCells") == "10"
    names = {da.get("Name") for da in root.iter("DataArray")}
    assert {"Points", "connectivity", "offsets", "types", "velocity"} <= names
    mesh = meshio.read(tmp_path / "f.vtu")
    np.testing.assert_array_equal(mesh.point_data["velocity"], state.v)


def test_field_selection(tmp_path):
    state = make_state(n=8, dim=2)
    data = point_data(state, ["v", "density", "stress", "x0"])
    assert list(data) == ["velocity", "density", "stress", "reference_position"]
    assert data["reference_position"].shape == (8, 3)
    assert list(point_data(state)) == list(POINT_FIELDS.values()) + list(state.extra)
    with pytest.raises(ValueError, match="unknown VTK field 'velocty'.*velocity"):
        point_data(state, ["velocty"])
    write_vtu(tmp_path / "f.vtu", state, fields=["mass"])
    assert set(meshio.read(tmp_path / "f.vtu").point_data) == {"mass"}


def test_extra_array_named_like_a_core_output(tmp_path):
    state = make_state(n=5)
    state.extra["density"] = np.ones(5)
    data = point_data(state)
    np.testing.assert_array_equal(data["density"], state.rho)
    np.testing.assert_array_equal(data["extra_density"], np.ones(5))


def test_empty_state_writes_a_valid_file(tmp_path):
    write_vtu(tmp_path / "e.vtu", State.allocate(0, 2, ["Steel"]))
    piece = ET.parse(tmp_path / "e.vtu").getroot().find("UnstructuredGrid/Piece")
    assert piece.get("NumberOfPoints") == "0"


def pvd_entries(path):
    root = ET.parse(path).getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection"
    (collection,) = list(root)
    assert collection.tag == "Collection"
    return [(float(ds.get("timestep")), ds.get("file")) for ds in collection.findall("DataSet")]


def test_vtk_series_keeps_a_pvd_collection(tmp_path):
    directory = tmp_path / "vtk"
    series = VTKSeries(directory)
    expected = []
    for k, (step, time) in enumerate([(0, 0.0), (100, 1e-5), (250, 2.5e-5 + 1e-20)]):
        path = series.write(make_state(n=20, seed=k, step=step, time=time))
        assert path == directory / f"particles_{step:06d}.vtu"
        expected.append((time, path.name))
        assert pvd_entries(directory / "particles.pvd") == expected   # valid after every write
        assert meshio.read(path).points.shape == (20, 3)
    assert len(series) == 3
    assert read_pvd(directory / "particles.pvd") == expected
    assert sorted(p.name for p in directory.iterdir()) == [
        "particles.pvd", "particles_000000.vtu", "particles_000100.vtu", "particles_000250.vtu"]


def test_vtk_series_resumed_from_an_earlier_state(tmp_path):
    series = VTKSeries(tmp_path, basename="chip", fields=["velocity"])
    for step in (0, 10, 20, 30):
        series.write(make_state(n=4, step=step, time=step * 0.1))
    resumed = VTKSeries(tmp_path, basename="chip", fields=["velocity"], resume=True)
    assert len(resumed) == 4
    resumed.write(make_state(n=4, step=10, time=1.0))      # rewinds: 20 and 30 are dropped
    assert pvd_entries(tmp_path / "chip.pvd") == [(0.0, "chip_000000.vtu"),
                                                  (1.0, "chip_000010.vtu")]
    fresh = VTKSeries(tmp_path, basename="chip")
    assert len(fresh) == 0


# ---------------------------------------------------------------------------------- CSV series

def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def test_csv_series_writes_header_once_and_flushes_each_row(tmp_path):
    path = tmp_path / "out" / "forces.csv"
    series = CSVSeries(path, ["time", "fx", "fy"])
    assert read_rows(path) == [["time", "fx", "fy"]]
    series.append({"time": 0.0, "fx": 0.1, "fy": -2.0})
    series.append([np.float64(1e-7), np.float32(1.5), 3])
    assert read_rows(path) == [["time", "fx", "fy"], ["0.0", "0.1", "-2.0"],
                               ["1e-07", "1.5", "3"]]          # readable while still open
    with pytest.raises(ValueError, match="unknown: \\['fz'\\]"):
        series.append({"time": 0.0, "fx": 0.1, "fy": 0.2, "fz": 1.0})
    with pytest.raises(ValueError, match="2 values for 3 columns"):
        series.append([1, 2])
    series.close()
    assert series.closed

    x = 0.1 + 0.2
    with CSVSeries(path, ["time", "fx", "fy"], append=True) as more:
        more.append([x, 1, 2])
    rows = read_rows(path)
    assert rows[0] == ["time", "fx", "fy"] and len(rows) == 4 and float(rows[-1][0]) == x

    with pytest.raises(ValueError, match="cannot append"):
        CSVSeries(path, ["time", "energy"], append=True)
    with CSVSeries(path, ["time", "energy"]) as new:          # append=False starts afresh
        new.append([0, 1])
    assert read_rows(path) == [["time", "energy"], ["0", "1"]]
