"""ChipSim state files (HDF5): everything needed to resume a run bit-identically.

Layout of a file (format ``chipsim-state``, version 1)::

    /                       attrs: format = "chipsim-state", format_version = 1,
                                   chipsim_version, created (ISO 8601, UTC),
                                   time (float64), step (int64), dt (float64), dim, n,
                                   material_names (JSON list of strings)
    /particles/<field>      the core per-particle arrays (``state.CORE_FIELDS``), (n, ...) each
    /particles/extra/<name> solver-added per-particle arrays (``State.extra``), (n, ...) each
    /pairs/<name>/start     (n + 1,) int64   CSR row starts of pair table <name>
    /pairs/<name>/j         (nnz,) int64     partner of every pair
    /pairs/<name>/fields/<field>  (nnz, ...) per-pair arrays
    /rigid/<name>           rigid-body arrays (tool position...), any shape
    /spec                   the project spec, ``json.dumps(spec, sort_keys=True)`` (string)
    /meta                   free-form metadata as a JSON string (run log, host, ...)
    /bodies                 optional: the scene's bodies by state body index as a JSON list
                            (``chipsim.generator.scenes.BodyInfo.to_json``: name, material,
                            role, start, count, fixed, boundary and ``geometry``, the CSG tree
                            of ``chipsim.geometry.csg_json``); the rigid surfaces come from it.
                            A file without it (written before it existed) still loads:
                            ``Simulation.load`` re-plans the bodies from ``/spec``.

Every array dataset carries a ``crc32`` attribute (CRC-32 of its bytes), checked on load, so a
damaged file is refused instead of resuming from wrong numbers.
Arrays are stored with their own dtype and shape, uncompressed by default (``compression="gzip"``
or ``"lzf"`` is lossless but slower to write). Groups keep creation order, so the dicts of a
loaded state iterate in the order they were saved. Files are written through
:func:`chipsim.io.atomic.atomic_write`: an interrupted save never leaves a half-written file under
the final name.

:func:`load_state` refuses, with a :class:`~chipsim.errors.StateFileError` that names the file,
anything that is not a complete state file of a version it knows.
"""

from __future__ import annotations

import json
import os
import zlib
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from chipsim import __version__ as CHIPSIM_VERSION
from chipsim.errors import StateFileError
from chipsim.io.atomic import atomic_write
from chipsim.state import CORE_FIELDS, PairTable, State

__all__ = ["FORMAT", "FORMAT_VERSION", "save_state", "load_state", "read_state_header"]

FORMAT = "chipsim-state"
FORMAT_VERSION = 1

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
_COMPRESSIONS = (None, "gzip", "lzf")
_STORABLE_KINDS = "biufc"   # bool, int, uint, float, complex: stored bit-exactly by HDF5


# ----------------------------------------------------------------------------------------------
# consistency rules shared by save (programming error) and load (bad file)
# ----------------------------------------------------------------------------------------------

def _problem(dim: Any, material_names: Any, particles: dict[str, np.ndarray],
             extra: dict[str, np.ndarray], pairs: dict[str, PairTable],
             rigid: dict[str, np.ndarray]) -> str | None:
    """The first inconsistency in the parts of a state, as a message, or ``None``.

    Names follow the file layout (``particles/v``, ``pairs/links/j``) so the same message serves
    a refused save and a refused load.
    """
    if not isinstance(dim, (int, np.integer)) or isinstance(dim, bool) or int(dim) not in (2, 3):
        return f"dim must be 2 or 3, got {dim!r}"
    dim = int(dim)
    if not isinstance(material_names, (list, tuple)) or \
            not all(isinstance(s, str) for s in material_names):
        return f"material_names must be a list of strings, got {material_names!r}"

    x = particles["x"]
    if x.ndim != 2 or x.shape[1] != dim:
        return f"particles/x has shape {x.shape}, expected (n, {dim})"
    n = x.shape[0]
    for name, (trail, dtype) in CORE_FIELDS.items():
        arr = particles[name]
        shape = (n, dim) if trail == "d" else (n,)
        if arr.shape != shape:
            if arr.ndim >= 1 and arr.shape[0] != n:
                return (f"array lengths disagree: particles/{name} has {arr.shape[0]} rows, "
                        f"particles/x has {n}")
            return f"particles/{name} has shape {arr.shape}, expected {shape}"
        if arr.dtype != np.dtype(dtype):
            return f"particles/{name} has dtype {arr.dtype}, expected {np.dtype(dtype)}"
    for name, arr in extra.items():
        if arr.ndim == 0 or arr.shape[0] != n:
            rows = "a scalar" if arr.ndim == 0 else f"{arr.shape[0]} rows"
            return (f"array lengths disagree: particles/extra/{name} has {rows}, "
                    f"particles/x has {n}")
    for name, table in pairs.items():
        where = f"pairs/{name}"
        start, j = table.start, table.j
        if start.shape != (n + 1,):
            return (f"array lengths disagree: {where}/start has shape {start.shape}, "
                    f"expected ({n + 1},) for {n} particles")
        if j.ndim != 1:
            return f"{where}/j has shape {j.shape}, expected (nnz,)"
        for part, arr in (("start", start), ("j", j)):
            if arr.dtype != np.int64:
                return f"{where}/{part} has dtype {arr.dtype}, expected int64"
        nnz = j.shape[0]
        if start[0] != 0 or start[-1] != nnz or np.any(np.diff(start) < 0):
            return (f"{where}/start is not a CSR row index for {nnz} pairs "
                    f"(must rise from 0 to {nnz})")
        if nnz and (j.min() < 0 or j.max() >= n):
            return f"{where}/j holds particle indices outside 0..{n - 1}"
        for fname, arr in table.fields.items():
            if arr.ndim == 0 or arr.shape[0] != nnz:
                rows = "a scalar" if arr.ndim == 0 else f"{arr.shape[0]} rows"
                return (f"array lengths disagree: {where}/fields/{fname} has {rows}, "
                        f"{where}/j has {nnz}")
    return None


def _crc32(arr: np.ndarray) -> int:
    """CRC-32 of the array's bytes in C order (about 3 GB/s)."""
    return zlib.crc32(np.ascontiguousarray(arr).reshape(-1).view(np.uint8))


def _check_name(kind: str, name: Any) -> None:
    if not isinstance(name, str) or not name or "/" in name or name in (".", ".."):
        raise ValueError(f"cannot save {kind} {name!r}: "
                         "names must be non-empty strings without '/'")


def _as_storable(kind: str, name: str, value: Any) -> np.ndarray:
    if not isinstance(value, np.ndarray):
        raise TypeError(f"cannot save {kind} {name!r}: expected a numpy array, got "
                        f"{type(value).__name__}")
    if value.dtype.kind not in _STORABLE_KINDS or value.dtype.fields is not None:
        raise TypeError(f"cannot save {kind} {name!r}: dtype {value.dtype} cannot be stored "
                        "(use bool, integer, float or complex arrays)")
    return value


# ----------------------------------------------------------------------------------------------
# save
# ----------------------------------------------------------------------------------------------

def save_state(path: str | os.PathLike, state: State, spec: dict,
               meta: dict | None = None, *, compression: str | None = None,
               bodies: list | None = None) -> Path:
    """Write ``state``, the project ``spec`` and ``meta`` to the HDF5 file ``path``, atomically.

    ``spec`` and ``meta`` must be JSON-serialisable dicts (``meta`` defaults to ``{}``).
    ``bodies``: the scene's bodies as a JSON-serialisable list (``/bodies``); None writes none.
    ``compression`` is ``None`` (default, fastest), ``"gzip"`` or ``"lzf"``; all are lossless.
    Raises ``ValueError``/``TypeError`` for a state whose arrays disagree or cannot be stored
    (nothing is written then). Returns ``path`` as a ``Path``.
    """
    path = Path(path)
    if compression not in _COMPRESSIONS:
        raise ValueError(f"compression must be one of {_COMPRESSIONS}, got {compression!r}")
    if not isinstance(spec, dict):
        raise TypeError(f"spec must be a dict, got {type(spec).__name__}")
    meta = {} if meta is None else meta
    if not isinstance(meta, dict):
        raise TypeError(f"meta must be a dict, got {type(meta).__name__}")
    spec_json = json.dumps(spec, sort_keys=True)
    meta_json = json.dumps(meta, sort_keys=True)
    if bodies is not None and not isinstance(bodies, list):
        raise TypeError(f"bodies must be a list, got {type(bodies).__name__}")
    bodies_json = None if bodies is None else json.dumps(bodies, sort_keys=True)

    particles = {}
    for name in CORE_FIELDS:
        particles[name] = _as_storable("particle array", name, getattr(state, name))
    for name, arr in state.extra.items():
        _check_name("extra array", name)
        _as_storable("extra array", name, arr)
    for name, table in state.pairs.items():
        _check_name("pair table", name)
        _as_storable("pair table", f"{name}.start", table.start)
        _as_storable("pair table", f"{name}.j", table.j)
        for fname, arr in table.fields.items():
            _check_name(f"field of pair table {name!r}", fname)
            _as_storable("pair field", f"{name}.{fname}", arr)
    for name, arr in state.rigid.items():
        _check_name("rigid array", name)
        _as_storable("rigid array", name, arr)
    problem = _problem(state.dim, state.material_names, particles, state.extra, state.pairs,
                       state.rigid)
    if problem:
        raise ValueError(f"cannot save an inconsistent state to {path}: {problem}")

    def put(group: h5py.Group, name: str, arr: np.ndarray) -> None:
        kw = {}
        if compression and arr.ndim >= 1 and arr.size:
            kw = {"compression": compression, "shuffle": True}
            if compression == "gzip":
                kw["compression_opts"] = 4
        ds = group.create_dataset(name, data=arr, **kw)
        ds.attrs["crc32"] = np.uint32(_crc32(arr))

    def put_text(group: h5py.Group, name: str, text: str) -> None:
        group.create_dataset(name, data=text, dtype=h5py.string_dtype("utf-8"))

    with atomic_write(path) as tmp:
        with h5py.File(tmp, "w", track_order=True) as f:
            a = f.attrs
            a["format"] = FORMAT
            a["format_version"] = np.int64(FORMAT_VERSION)
            a["chipsim_version"] = CHIPSIM_VERSION
            a["created"] = datetime.now(UTC).isoformat(timespec="seconds")
            a["time"] = np.float64(state.time)
            a["step"] = np.int64(state.step)
            a["dt"] = np.float64(state.dt)
            a["dim"] = np.int64(state.dim)
            a["n"] = np.int64(state.n)
            a["material_names"] = json.dumps(list(state.material_names))

            g = f.create_group("particles", track_order=True)
            for name, arr in particles.items():
                put(g, name, arr)
            ge = g.create_group("extra", track_order=True)
            for name, arr in state.extra.items():
                put(ge, name, arr)

            gp = f.create_group("pairs", track_order=True)
            for name, table in state.pairs.items():
                gt = gp.create_group(name, track_order=True)
                put(gt, "start", table.start)
                put(gt, "j", table.j)
                gf = gt.create_group("fields", track_order=True)
                for fname, arr in table.fields.items():
                    put(gf, fname, arr)

            gr = f.create_group("rigid", track_order=True)
            for name, arr in state.rigid.items():
                put(gr, name, arr)

            put_text(f, "spec", spec_json)
            put_text(f, "meta", meta_json)
            if bodies_json is not None:
                put_text(f, "bodies", bodies_json)
    return path


# ----------------------------------------------------------------------------------------------
# load
# ----------------------------------------------------------------------------------------------

def _has_hdf5_signature(path: Path) -> bool:
    """HDF5's signature is at byte 0, or at 512, 1024, 2048... after a user block."""
    try:
        size = path.stat().st_size
        with open(path, "rb") as fh:
            offset = 0
            while offset + 8 <= size:
                fh.seek(offset)
                if fh.read(8) == _HDF5_SIGNATURE:
                    return True
                offset = 512 if offset == 0 else offset * 2
    except OSError:
        return False
    return False


def _open(path: Path) -> h5py.File:
    if not path.exists():
        raise StateFileError(f"{path}: no such file")
    if path.is_dir():
        raise StateFileError(f"{path}: is a directory, not a ChipSim state file")
    if path.stat().st_size == 0:
        raise StateFileError(f"{path}: empty file, not a ChipSim state file")
    try:
        return h5py.File(path, "r")
    except OSError as err:
        if not _has_hdf5_signature(path):
            raise StateFileError(f"{path}: not a ChipSim state file (not an HDF5 file)") from None
        reason = str(err).strip().splitlines()[-1] if str(err).strip() else type(err).__name__
        raise StateFileError(
            f"{path}: cannot read this HDF5 file, it is truncated or corrupt ({reason})"
        ) from None


def _attr(f: h5py.File, path: Path, key: str) -> Any:
    if key not in f.attrs:
        raise StateFileError(f"{path}: not a complete ChipSim state file (no '{key}' attribute)")
    return f.attrs[key]


def _check_header(f: h5py.File, path: Path) -> None:
    if "format" not in f.attrs:
        raise StateFileError(f"{path}: not a ChipSim state file (no 'format' attribute)")
    fmt = f.attrs["format"]
    if isinstance(fmt, bytes):
        fmt = fmt.decode("utf-8", "replace")
    if fmt != FORMAT:
        raise StateFileError(
            f"{path}: not a ChipSim state file (format is {fmt!r}, expected {FORMAT!r})")
    version = _attr(f, path, "format_version")
    if not isinstance(version, (int, np.integer)) or isinstance(version, (bool, np.bool_)):
        raise StateFileError(f"{path}: format_version is {version!r}, expected an integer")
    version = int(version)
    if version > FORMAT_VERSION:
        writer = f.attrs.get("chipsim_version", "unknown")
        raise StateFileError(
            f"{path}: state file format version {version} (written by ChipSim {writer}) is newer "
            f"than this ChipSim {CHIPSIM_VERSION} reads (up to version {FORMAT_VERSION}); "
            "upgrade ChipSim to load it")
    if version < 1:
        raise StateFileError(f"{path}: unknown state file format version {version}")


def _dataset(f: h5py.File, path: Path, key: str) -> np.ndarray:
    obj = f.get(key)
    if obj is None:
        raise StateFileError(f"{path}: not a complete ChipSim state file "
                             f"(missing dataset '{key}')")
    if not isinstance(obj, h5py.Dataset):
        raise StateFileError(f"{path}: '{key}' should be a dataset, found a group")
    arr = obj[...]
    crc = obj.attrs.get("crc32")
    if crc is not None and isinstance(arr, np.ndarray) and arr.dtype.kind in _STORABLE_KINDS \
            and int(crc) != _crc32(arr):
        raise StateFileError(f"{path}: the file is corrupt (checksum mismatch in '{key}')")
    return arr


def _group(f: h5py.File, path: Path, key: str, required: bool = False) -> h5py.Group | None:
    obj = f.get(key)
    if obj is None:
        if required:
            raise StateFileError(f"{path}: not a complete ChipSim state file "
                                 f"(missing group '{key}')")
        return None
    if not isinstance(obj, h5py.Group):
        raise StateFileError(f"{path}: '{key}' should be a group, found a dataset")
    return obj


def _arrays(f: h5py.File, path: Path, key: str, skip: tuple[str, ...] = ()) -> dict:
    group = _group(f, path, key)
    if group is None:
        return {}
    return {name: _dataset(f, path, f"{key}/{name}") for name in group if name not in skip}


def _json(f: h5py.File, path: Path, key: str, required: bool, kind: type) -> Any:
    if key not in f:
        if required:
            raise StateFileError(f"{path}: not a complete ChipSim state file "
                                 f"(missing dataset '{key}')")
        return kind()
    raw = _dataset(f, path, key)[()]
    text = raw.decode("utf-8") if isinstance(raw, bytes) else raw
    try:
        value = json.loads(text)
    except (TypeError, ValueError) as err:
        raise StateFileError(f"{path}: '{key}' is not valid JSON ({err})") from None
    if not isinstance(value, kind):
        raise StateFileError(f"{path}: '{key}' should hold a JSON {kind.__name__}, "
                             f"got {type(value).__name__}")
    return value


def _read(f: h5py.File, path: Path, with_bodies: bool = False) -> tuple:
    _check_header(f, path)
    time = _attr(f, path, "time")
    step = _attr(f, path, "step")
    dt = _attr(f, path, "dt")
    dim = _attr(f, path, "dim")
    names_json = _attr(f, path, "material_names")
    try:
        material_names = json.loads(names_json)
    except (TypeError, ValueError) as err:
        raise StateFileError(f"{path}: attribute 'material_names' is not valid JSON ({err})") \
            from None
    real, integer = (np.floating, float), (np.integer, int)
    for key, value, kinds in (("time", time, real), ("dt", dt, real),
                              ("step", step, integer), ("dim", dim, integer)):
        if not isinstance(value, kinds) or isinstance(value, (bool, np.bool_)):
            raise StateFileError(f"{path}: attribute '{key}' is {value!r}, expected a "
                                 f"{'float' if key in ('time', 'dt') else 'integer'}")

    _group(f, path, "particles", required=True)
    particles = {name: _dataset(f, path, f"particles/{name}") for name in CORE_FIELDS}
    extra = _arrays(f, path, "particles/extra")

    pairs = {}
    pairs_group = _group(f, path, "pairs")
    for name in pairs_group if pairs_group is not None else ():
        where = f"pairs/{name}"
        _group(f, path, where, required=True)
        pairs[name] = PairTable(_dataset(f, path, f"{where}/start"),
                                _dataset(f, path, f"{where}/j"),
                                _arrays(f, path, f"{where}/fields"))
    rigid = _arrays(f, path, "rigid")

    problem = _problem(int(dim), material_names, particles, extra, pairs, rigid)
    if problem:
        raise StateFileError(f"{path}: {problem}")
    if "n" in f.attrs and int(f.attrs["n"]) != particles["x"].shape[0]:
        raise StateFileError(f"{path}: array lengths disagree: attribute n = {int(f.attrs['n'])}, "
                             f"particles/x has {particles['x'].shape[0]} rows")

    spec = _json(f, path, "spec", required=True, kind=dict)
    meta = _json(f, path, "meta", required=False, kind=dict)
    state = State(dim=int(dim), material_names=material_names, **particles,
                  time=float(time), step=int(step), dt=float(dt),
                  extra=extra, pairs=pairs, rigid=rigid)
    if with_bodies:
        bodies = _json(f, path, "bodies", required=False, kind=list) if "bodies" in f else None
        return state, spec, meta, bodies
    return state, spec, meta


def _guarded(path: Path, reader):
    f = _open(path)
    try:
        with f:
            return reader(f, path)
    except StateFileError:
        raise
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as err:
        # h5py reports damaged objects (a file cut inside a dataset, a broken B-tree) this way
        raise StateFileError(f"{path}: cannot read the state file, it is truncated or corrupt "
                             f"({type(err).__name__}: {err})") from None


def load_state(path: str | os.PathLike, with_bodies: bool = False) -> tuple:
    """Read a state file written by :func:`save_state`: ``(state, spec, meta)``, and with
    ``with_bodies`` ``(state, spec, meta, bodies)``, ``bodies`` the saved list or None for a
    file without ``/bodies``.

    Every array comes back with the dtype, shape and bytes it was saved with; ``time``, ``dt``
    (float) and ``step`` (int) are exact. Raises :class:`StateFileError`, with a message that
    starts with the file name, for a missing, foreign (not HDF5, or HDF5 without
    ``format = "chipsim-state"``), truncated, newer-version or inconsistent file.
    """
    return _guarded(Path(path), lambda f, p: _read(f, p, with_bodies))


def _read_header(f: h5py.File, path: Path) -> dict:
    _check_header(f, path)
    out = {key: f.attrs[key] for key in ("format", "format_version", "chipsim_version", "created",
                                         "time", "step", "dt", "dim", "n") if key in f.attrs}
    for key in ("format_version", "step", "dim", "n"):
        if key in out:
            out[key] = int(out[key])
    for key in ("time", "dt"):
        if key in out:
            out[key] = float(out[key])
    if "material_names" in f.attrs:
        out["material_names"] = json.loads(f.attrs["material_names"])
    groups = {"extra": "particles/extra", "pairs": "pairs", "rigid": "rigid"}
    for key, where in groups.items():
        group = f.get(where)
        out[key] = list(group) if isinstance(group, h5py.Group) else []
    return out


def read_state_header(path: str | os.PathLike) -> dict:
    """The header of a state file without its arrays (for ``chipsim info``).

    Keys: format, format_version, chipsim_version, created, time, step, dt, dim, n,
    material_names, and the names in ``extra``, ``pairs`` and ``rigid``. Refuses foreign and
    newer files like :func:`load_state`, but does not check the arrays.
    """
    return _guarded(Path(path), _read_header)
