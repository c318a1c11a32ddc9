"""VTK export for ParaView: one ``.vtu`` per frame and a ``.pvd`` collection over time.

Particles are written as an UnstructuredGrid of ``VTK_VERTEX`` cells (one per particle) with
their fields as point data, through meshio (binary, base64-encoded, UInt64 block headers so
arrays over 4 GiB are fine). 2D states are padded: positions get z = 0, vectors a zero third
component, (n, 2, 2) tensors become (n, 3, 3); tensors are flattened to 9 components, which
ParaView shows as a tensor. Booleans are written as uint8 (VTK has no bool arrays).

Every file is written through :func:`chipsim.io.atomic.atomic_write`, and :class:`VTKSeries`
rewrites its ``.pvd`` after each frame, so ParaView can open the series at any moment of a run.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from pathlib import Path

import meshio
import numpy as np

from chipsim.io.atomic import atomic_write, atomic_write_text

__all__ = ["POINT_FIELDS", "OPTIONAL_FIELDS", "point_data", "write_vtu", "VTKSeries",
           "write_pvd", "read_pvd"]

#: state array -> VTK point-data name, written by default
POINT_FIELDS = {
    "v": "velocity",
    "a": "acceleration",
    "m": "mass",
    "rho": "density",
    "radius": "radius",
    "material": "material",
    "body": "body",
    "fixed": "fixed",
    "boundary": "boundary",
    "normal": "normal",
    "id": "id",
}
#: state array -> VTK point-data name, written only when asked for in ``fields``
OPTIONAL_FIELDS = {
    "x0": "reference_position",
}

_VTK_DTYPES = {np.dtype(t) for t in (np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint16,
                                     np.uint32, np.uint64, np.float32, np.float64)}


def _to_vtk(name: str, arr: np.ndarray, n: int, dim: int) -> np.ndarray:
    """One per-particle array as VTK wants it: (n,) or (n, k), a dtype VTK knows."""
    arr = np.asarray(arr)
    if arr.ndim == 0 or arr.shape[0] != n:
        raise ValueError(f"point data {name!r} has shape {arr.shape}, expected ({n}, ...)")
    if arr.dtype == np.bool_:
        arr = arr.astype(np.uint8)
    elif arr.dtype.kind == "f" and arr.dtype.itemsize < 4:
        arr = arr.astype(np.float32)
    elif arr.dtype.newbyteorder("=") not in _VTK_DTYPES:
        raise TypeError(f"point data {name!r}: dtype {arr.dtype} cannot be written to VTK")
    if dim == 2 and arr.ndim == 2 and arr.shape[1] == 2:            # 2D vector -> 3 components
        arr = np.concatenate([arr, np.zeros((n, 1), arr.dtype)], axis=1)
    elif dim == 2 and arr.ndim == 3 and arr.shape[1:] == (2, 2):    # 2D tensor -> 3 x 3
        padded = np.zeros((n, 3, 3), arr.dtype)
        padded[:, :2, :2] = arr
        arr = padded
    if arr.ndim > 2:
        arr = arr.reshape(n, int(np.prod(arr.shape[1:])))
    return np.ascontiguousarray(arr)


def _selected(state, fields: Iterable[str] | None) -> list[tuple[str, np.ndarray]]:
    """(VTK name, array) pairs for the requested fields, in a stable order."""
    extra = dict(getattr(state, "extra", {}) or {})
    if fields is None:
        chosen = [(vtk, getattr(state, name)) for name, vtk in POINT_FIELDS.items()]
        chosen += list(extra.items())
    else:
        by_name = {}
        for name, vtk in {**POINT_FIELDS, **OPTIONAL_FIELDS}.items():
            by_name[name] = by_name[vtk] = (vtk, name)
        chosen = []
        for key in fields:
            if key in extra:
                chosen.append((key, extra[key]))
            elif key in by_name:
                vtk, name = by_name[key]
                chosen.append((vtk, getattr(state, name)))
            else:
                known = sorted(set(POINT_FIELDS.values()) | set(OPTIONAL_FIELDS.values())
                               | set(extra))
                raise ValueError(f"unknown VTK field {key!r}; known: {', '.join(known)}")
    out, seen = [], set()
    for vtk, arr in chosen:
        if vtk in seen:                       # an extra array named like a core output
            vtk = f"extra_{vtk}"
        if vtk in seen:
            continue
        seen.add(vtk)
        out.append((vtk, arr))
    return out


def point_data(state, fields: Iterable[str] | None = None) -> dict[str, np.ndarray]:
    """The point-data arrays :func:`write_vtu` writes, by VTK name (padded, VTK dtypes)."""
    n, dim = int(state.x.shape[0]), int(state.dim)
    return {vtk: _to_vtk(vtk, arr, n, dim) for vtk, arr in _selected(state, fields)}


def write_vtu(path: str | os.PathLike, state, fields: Iterable[str] | None = None, *,
              compression: str | None = None) -> Path:
    """Write the particles of ``state`` as a VTK UnstructuredGrid of vertex cells, atomically.

    ``state`` is a :class:`~chipsim.state.State` (or anything with its attributes, such as a
    snapshot). ``fields`` selects point data by state name (``"v"``) or VTK name
    (``"velocity"``) or extra-array name; ``None`` writes all of :data:`POINT_FIELDS` and every
    extra array. ``compression`` is ``None`` (default, fastest) or ``"zlib"``/``"lzma"``.
    Positions ``x: (n, d) float64 [m]`` become the points, padded to z = 0 in 2D.
    """
    path = Path(path)
    n, dim = int(state.x.shape[0]), int(state.dim)
    points = np.asarray(state.x, np.float64)
    if dim == 2:
        points = np.concatenate([points, np.zeros((n, 1))], axis=1)
    data = point_data(state, fields)
    cells = [meshio.CellBlock("vertex", np.arange(n, dtype=np.int64).reshape(n, 1))]
    mesh = meshio.Mesh(np.ascontiguousarray(points), cells, point_data=data)
    with atomic_write(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu", binary=True, compression=compression,
                     header_type="UInt64")
    return path


def write_pvd(path: str | os.PathLike, entries: Iterable[tuple[float, str]]) -> Path:
    """Write a ParaView collection file listing ``(time, file)`` entries, atomically.

    ``file`` is relative to the directory of ``path``.
    """
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    collection = ET.SubElement(root, "Collection")
    for time, file in entries:
        ET.SubElement(collection, "DataSet", timestep=repr(float(time)), group="", part="0",
                      file=str(file))
    ET.indent(root)
    text = '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
    atomic_write_text(path, text)
    return Path(path)


def read_pvd(path: str | os.PathLike) -> list[tuple[float, str]]:
    """The ``(time, file)`` entries of a ParaView collection file, in file order."""
    root = ET.parse(path).getroot()
    return [(float(ds.get("timestep", "0")), ds.get("file", ""))
            for ds in root.iter("DataSet")]


class VTKSeries:
    """A time series of ``.vtu`` frames and the ``.pvd`` collection that lists them.

    ``VTKSeries("out/vtk").write(state)`` writes ``out/vtk/particles_000123.vtu`` (step number,
    zero-padded to six digits) and rewrites ``out/vtk/particles.pvd``. A frame whose time is not
    later than the ones listed replaces them (a run resumed from an earlier state rewrites its
    future). With ``resume=True`` the entries of an existing ``.pvd`` are kept; otherwise the
    collection starts empty (old ``.vtu`` files are left on disk but no longer listed).
    """

    def __init__(self, directory: str | os.PathLike, basename: str = "particles",
                 fields: Iterable[str] | None = None, *, compression: str | None = None,
                 resume: bool = False):
        self.directory = Path(directory)
        self.basename = basename
        self.fields = None if fields is None else list(fields)
        self.compression = compression
        self.pvd_path = self.directory / f"{basename}.pvd"
        self.directory.mkdir(parents=True, exist_ok=True)
        self.entries: list[tuple[float, str]] = []
        if resume and self.pvd_path.exists():
            self.entries = read_pvd(self.pvd_path)

    def filename(self, step: int) -> str:
        return f"{self.basename}_{int(step):06d}.vtu"

    def write(self, state) -> Path:
        """Write one frame of ``state`` and update the collection; returns the ``.vtu`` path."""
        name = self.filename(state.step)
        path = write_vtu(self.directory / name, state, self.fields, compression=self.compression)
        time = float(state.time)
        self.entries = [(t, f) for t, f in self.entries if f != name and t < time]
        self.entries.append((time, name))
        write_pvd(self.pvd_path, self.entries)
        return path

    def __len__(self) -> int:
        return len(self.entries)
