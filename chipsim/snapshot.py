"""Snapshot: an immutable, read-only copy of what viewers and exporters need from a run.

The worker thread of the GUI makes one after each batch of steps and hands it to the GUI thread
by signal (DESIGN.md, style rule 6): the GUI never touches the live arrays of a running
``Simulation``. Offscreen frame export and the plotter read the same object.

    snap = Snapshot.from_simulation(sim)
    snap.scalar("speed")            # (n,) float64 [m/s]
    snap.vector("force")            # (n, 3) float64 [N], padded with z = 0 in 2D
    snap.attributes()               # the attributes this run can be coloured by

All arrays are copies with ``writeable = False``; the dataclass is frozen. Units are SI.
This module must not import Qt or OpenGL (the core packages stay free of them).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from chipsim.errors import ChipSimError, did_you_mean

#: attributes a run can be coloured by: name -> (label, unit, kind, extra-array aliases).
#: ``kind`` is "category" (material), "scalar" or "vector". Extra arrays a solver stores in
#: ``State.extra`` under one of the aliases appear under the attribute's name; any other
#: per-particle extra array appears under its own name.
ATTRIBUTES: dict[str, tuple[str, str, str, tuple[str, ...]]] = {
    "material": ("material", "", "category", ()),
    "speed": ("speed |v|", "m/s", "scalar", ()),
    "velocity": ("velocity v", "m/s", "vector", ()),
    "acceleration": ("acceleration a", "m/s^2", "vector", ()),
    "force": ("force m a", "N", "vector", ()),
    "density": ("density", "kg/m^3", "scalar", ()),
    "height": ("height y", "m", "scalar", ()),
    "pressure": ("pressure", "Pa", "scalar", ("pressure", "p")),
    "von_mises": ("von Mises stress", "Pa", "scalar",
                  ("von_mises", "vonMises", "mises", "von_mises_stress", "sigma_vm")),
    "plastic_strain": ("equivalent plastic strain", "", "scalar",
                       ("plastic_strain", "eps_p", "plasticStrain", "equivalent_plastic_strain")),
    "temperature": ("temperature", "K", "scalar", ("temperature", "T")),
    "damage": ("damage", "", "scalar", ("damage", "D")),
    "link_count": ("link count", "", "scalar", ("link_count", "links", "n_links", "linkCount")),
}

#: pair tables that hold links, each pair stored once, and the per-pair field flagging a live
#: link (None: every pair is a link). Link count of a particle = links with it at either end.
LINK_TABLES = {"mca": "linked", "links": None, "bonds": None}


def _frozen(a) -> np.ndarray:
    a = np.array(a, copy=True)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class Snapshot:
    """Read-only particle arrays at one moment of a run.

    ``x, v, a: (n, d) float64`` [m], [m/s], [m/s^2]; ``m``, ``radius``, ``density``: (n,)
    [kg], [m], [kg/m^3]; ``material: (n,) int32`` (index into ``material_names``);
    ``fixed, boundary: (n,) bool``; ``body: (n,) int32``; ``normal: (n, d)``; ``id: (n,)
    int64``; ``fields``: per-particle extra arrays of the
    solver by name (pressure [Pa], von Mises stress [Pa], plastic strain, temperature [K],
    damage, link count...); ``rigid``: small rigid-body arrays of the solver (saved with the
    state); ``body_forces``: the force on every fixed body by name, ``tool_force`` the tool's;
    ``energy``: energies [J] by name; ``time`` [s], ``step``, ``dt`` [s]; ``surfaces``,
    ``symmetry_planes``: rigid surfaces and mirror planes to draw (``chipsim.snapshot_geometry``);
    ``search_radius`` [m]: the neighbour search radius (smoothing length), for the grid view.
    """

    dim: int
    material_names: tuple
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    m: np.ndarray
    material: np.ndarray
    fixed: np.ndarray
    radius: np.ndarray
    density: np.ndarray
    body: np.ndarray
    boundary: np.ndarray
    normal: np.ndarray
    id: np.ndarray
    time: float = 0.0
    step: int = 0
    dt: float = 0.0
    energy: Mapping = field(default_factory=dict)
    fields: Mapping = field(default_factory=dict)
    rigid: Mapping = field(default_factory=dict)
    search_radius: float = 0.0
    solver: str = ""
    source: str = ""
    #: force on every fixed or rigid body [N] (3,) by body name (``Simulation.body_forces``;
    #: NaN where the solver does not account for a body); ``tool``: the tool body's name or ""
    body_forces: Mapping = field(default_factory=dict)
    tool: str = ""
    #: the solver's implicit rigid surfaces where they are at this moment
    #: (``chipsim.snapshot_geometry.RigidSurface``: triangles and outline in the body frame
    #: plus the body's offset), and the project's symmetry planes (``SymmetryPlane``)
    surfaces: tuple = ()
    symmetry_planes: tuple = ()

    # --- construction -------------------------------------------------------------------------

    @classmethod
    def from_state(cls, state, energy: dict | None = None, search_radius: float = 0.0,
                   solver: str = "", source: str = "", body_forces: dict | None = None,
                   tool: str = "", surfaces: tuple = (), symmetry_planes: tuple = (),
                   fields: tuple | None = None) -> Snapshot:
        """Copy the arrays of a :class:`~chipsim.state.State` (or anything with its fields).
        ``fields``: the names of the extra arrays to copy (a solver's declared ``fields``);
        None: every per-particle array of ``state.extra``."""
        n = int(state.x.shape[0])
        extra = {}
        source_extra = getattr(state, "extra", None) or {}
        names = source_extra.keys() if fields is None else \
            [k for k in fields if k in source_extra]
        for k in names:
            arr = np.asarray(source_extra[k])
            if arr.ndim >= 1 and arr.shape[0] == n:
                extra[k] = _frozen(arr)
        # link count from an MCA link table when the solver keeps no per-particle count
        if not any(alias in extra for alias in ATTRIBUTES["link_count"][3]):
            for name, flag in LINK_TABLES.items():
                table = (getattr(state, "pairs", None) or {}).get(name)
                if table is None or table.start.shape[0] != n + 1:
                    continue
                live = np.ones(table.nnz, bool) if flag is None else \
                    np.asarray(table.fields[flag]) != 0
                rows = table.rows()[live]
                count = np.bincount(rows, minlength=n) + np.bincount(table.j[live], minlength=n)
                extra["link_count"] = _frozen(count.astype(np.float64))
                break
        rigid = {k: _frozen(v) for k, v in (getattr(state, "rigid", None) or {}).items()}
        return cls(
            dim=int(state.dim),
            material_names=tuple(state.material_names),
            x=_frozen(state.x), v=_frozen(state.v), a=_frozen(state.a), m=_frozen(state.m),
            material=_frozen(state.material), fixed=_frozen(state.fixed),
            radius=_frozen(state.radius), density=_frozen(state.rho), body=_frozen(state.body),
            boundary=_frozen(state.boundary), normal=_frozen(state.normal), id=_frozen(state.id),
            time=float(state.time), step=int(state.step), dt=float(state.dt),
            energy=MappingProxyType({k: float(v) for k, v in (energy or {}).items()}),
            fields=MappingProxyType(extra), rigid=MappingProxyType(rigid),
            search_radius=float(search_radius or 0.0), solver=solver, source=source,
            body_forces=MappingProxyType({k: _frozen(np.asarray(f, np.float64))
                                          for k, f in (body_forces or {}).items()}),
            tool=tool, surfaces=tuple(surfaces), symmetry_planes=tuple(symmetry_planes))

    @classmethod
    def from_simulation(cls, sim) -> Snapshot:
        """Snapshot of a :class:`~chipsim.simulation.Simulation` (arrays, energies, time): the
        solver's declared ``fields``, ``search_radius``, ``name`` and ``surfaces``
        (``chipsim.solvers.SolverContract``)."""
        from chipsim.snapshot_geometry import rigid_surfaces, symmetry_planes
        solver = sim.solver
        solver.sync(sim.state)
        tool = sim.tool_body
        return cls.from_state(sim.state, energy=sim.energy(),
                              search_radius=solver.search_radius, solver=solver.name,
                              source=str(sim.spec.source or ""),
                              body_forces=sim.body_forces(),
                              tool=sim.body_names[tool] if tool is not None else "",
                              surfaces=rigid_surfaces(solver.surfaces, sim.state),
                              symmetry_planes=symmetry_planes(sim.spec),
                              fields=solver.fields)

    # --- properties ---------------------------------------------------------------------------

    @property
    def n(self) -> int:
        return int(self.x.shape[0])

    @property
    def rho(self) -> np.ndarray:
        """Alias of ``density`` (the State's name), so exporters can treat both alike."""
        return self.density

    @property
    def extra(self) -> Mapping:
        """Alias of ``fields`` (the State's name): ``write_vtu(snapshot)`` works."""
        return self.fields

    def positions3(self) -> np.ndarray:
        """Positions as (n, 3) float64 [m], z = 0 in 2D."""
        return _pad3(self.x)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi), each (3,) [m]: the bounding box of the particle spheres (z = 0 in 2D)."""
        cached = self.__dict__.get("_bounds")
        if cached is not None:
            return cached[0].copy(), cached[1].copy()
        if self.n == 0:
            return np.zeros(3), np.zeros(3)
        p = self.positions3()
        r = float(self.radius.max()) if self.n else 0.0
        # column by column: much faster than min(axis=0) on (n, 3)
        lo = np.array([p[:, k].min() for k in range(3)]) - r
        hi = np.array([p[:, k].max() for k in range(3)]) + r
        if self.dim == 2:
            lo[2], hi[2] = -r, r
        self.__dict__["_bounds"] = (lo, hi)        # frozen: cache outside the fields
        return lo.copy(), hi.copy()

    @property
    def max_speed(self) -> float:
        """max |v| over the free particles [m/s] (0 when all are fixed)."""
        free = ~self.fixed
        if not free.any():
            return 0.0
        return float(np.sqrt(np.max(np.sum(self.v[free] ** 2, axis=1))))

    @property
    def tool_force(self) -> np.ndarray | None:
        """Force on the tool [N], (3,) (from ``body_forces``); None when the scene has no tool
        or the solver does not report the force on it."""
        f = self.body_forces.get(self.tool) if self.tool else None
        if f is None or not np.isfinite(f).all():
            return None
        return np.asarray(f, np.float64).reshape(-1)

    # --- attributes ---------------------------------------------------------------------------

    def _extra_for(self, name: str):
        if name in ATTRIBUTES:
            for alias in ATTRIBUTES[name][3]:
                if alias in self.fields:
                    return self.fields[alias]
            return None
        return self.fields.get(name)

    def attributes(self) -> list[str]:
        """Attributes available in this snapshot, known ones first, then other extra arrays."""
        out = [name for name, (_l, _u, _k, aliases) in ATTRIBUTES.items()
               if not aliases or self._extra_for(name) is not None]
        claimed = {a for _l, _u, _k, aliases in ATTRIBUTES.values() for a in aliases}
        for k, arr in self.fields.items():
            if k not in claimed and k not in out and arr.ndim in (1, 2):
                if arr.ndim == 1 or arr.shape[1] in (2, 3):
                    out.append(k)
        return out

    def kind(self, name: str) -> str:
        """"category", "scalar" or "vector"."""
        if name in ATTRIBUTES:
            return ATTRIBUTES[name][2]
        arr = self._require(name)
        return "vector" if arr.ndim == 2 else "scalar"

    def label(self, name: str) -> tuple[str, str]:
        """(label, unit) of an attribute, for legends."""
        if name in ATTRIBUTES:
            return ATTRIBUTES[name][0], ATTRIBUTES[name][1]
        return name, ""

    def _require(self, name: str) -> np.ndarray:
        if name in ("material", "speed", "velocity", "acceleration", "force", "density",
                    "height"):
            return {"material": self.material, "speed": self.v, "velocity": self.v,
                    "acceleration": self.a, "force": self.a, "density": self.density,
                    "height": self.x}[name]
        arr = self._extra_for(name)
        if arr is None:
            raise ChipSimError(self.unknown_message(name))
        return arr

    def unknown_message(self, name: str) -> str:
        avail = self.attributes()
        if name in ATTRIBUTES:
            solver = f"the {self.solver} solver" if self.solver else "this solver"
            return (f"attribute {name!r} is not computed by {solver} in this run; "
                    f"available: {', '.join(avail)}")
        hint = did_you_mean(name, list(ATTRIBUTES) + avail)
        return f"unknown attribute {name!r}{hint}; available: {', '.join(avail)}"

    def vector(self, name: str) -> np.ndarray:
        """A vector attribute as (n, 3) float64, z = 0 in 2D: velocity, acceleration, force."""
        if name == "velocity":
            out = self.v
        elif name == "acceleration":
            out = self.a
        elif name == "force":
            out = self.m[:, None] * self.a
        else:
            out = self._require(name)
            if out.ndim != 2:
                raise ChipSimError(f"attribute {name!r} is a scalar, not a vector")
        return _pad3(np.asarray(out, np.float64))

    def scalar(self, name: str) -> np.ndarray:
        """A scalar per particle, (n,) float64; vectors give their magnitude."""
        if name == "material":
            return self.material.astype(np.float64)
        if name == "speed":
            return np.sqrt(np.sum(self.v ** 2, axis=1))
        if name == "density":
            return np.asarray(self.density, np.float64)
        if name == "height":
            return np.asarray(self.x[:, 1], np.float64)
        if self.kind(name) == "vector":
            return np.sqrt(np.sum(self.vector(name) ** 2, axis=1))
        return np.asarray(self._require(name), np.float64).reshape(self.n)


def _pad3(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, np.float64)
    if x.ndim == 2 and x.shape[1] == 3:
        return x
    out = np.zeros((x.shape[0], 3))
    out[:, :x.shape[1]] = x
    return out
