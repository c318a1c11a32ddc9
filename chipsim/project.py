"""Project files: JSON -> validated ``ProjectSpec`` with every default resolved.

The keys and their meaning are the seed's (user guide, appendix C, section 4), declared once in
``chipsim.parameters``. Parsing is strict and says where: every problem is a ``ProjectError``
naming the file and the key path, e.g.
``projects/x.json: blockMaterial: unknown material 'Steal' (did you mean 'Steel'?)``.

``ProjectSpec.to_dict()`` writes the resolved project back (every key explicit, tables listing
every material used); reading that dict again gives an equal spec.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from chipsim import materials as matlib
from chipsim.errors import ProjectError, did_you_mean
from chipsim.json_file import read_json  # noqa: F401 (the readers' entry point, kept here)
from chipsim.parameters import BODY_KEYS, BY_KEY, DERIVED, RENAMED, Param

#: material keys each scene family uses, with the body they describe
FAMILY_MATERIAL_KEYS = {
    "BLOCK": ["blockMaterial", "floorMaterial", "wedgeMaterial", "obstacleBlocksMaterial"],
    "CUTTING": ["workpieceMaterial", "toolMaterial"],
    "BOUNDARY": ["blockMaterial", "obstacleBlocksMaterial", "vesselMaterial"],
    "BODIES": [],
}
#: the dimension key of the body each material key names (for sample-distance checks)
BODY_SIZE_KEY = {
    "blockMaterial": "blockDimensions", "floorMaterial": "floorDimensions",
    "wedgeMaterial": "wedgeDimensions", "obstacleBlocksMaterial": "obstacleBlocksDimensions",
    "workpieceMaterial": "workpieceDimensions", "toolMaterial": "toolDimensions",
    "vesselMaterial": "vesselDimensions",
}
#: bodies thinner than this many sample distances are refused
MIN_LAYERS = 1.0
#: derived sample distance = smallest body extent / this
DEFAULT_LAYERS = 10.0
#: default smoothing length (kernel support H = 2 h) of a fluid scene in sample distances dx:
#: H = 2.6 dx, h = H / 2 = 1.3 dx, the usual WCSPH choice (PySPH 1.0b2's
#: examples/dam_break_2d.py: hdx = 1.3; 20 neighbours on a square lattice, 80 on a cubic
#: one). With the seed's H = 2 dx (h = dx) only the first fluid row sees a wall and a still
#: tank 20 particles deep reads +18.6 % of hydrostatic there, +2.7 % with 2.6 dx
#: (tests/physics/test_fluid_defaults.py).
FLUID_H_FACTOR = 2.6


def _describe(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."


# ----------------------------------------------------------------------------------------------
# value checks
# ----------------------------------------------------------------------------------------------

def _number(value, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ProjectError(f"expected a number, got {_describe(value)}", key)
    if not math.isfinite(value):
        raise ProjectError(f"expected a finite number, got {value}", key)
    return float(value)


def _bounds(x: float, p: Param | None, key: str, positive=False, minimum=None, maximum=None):
    positive = positive or (p is not None and p.positive)
    minimum = minimum if minimum is not None else (p.minimum if p else None)
    maximum = maximum if maximum is not None else (p.maximum if p else None)
    if positive and x <= 0:
        raise ProjectError(f"must be greater than zero, got {x:g}", key)
    if minimum is not None and x < minimum:
        raise ProjectError(f"must be at least {minimum:g}, got {x:g}", key)
    if maximum is not None and x > maximum:
        raise ProjectError(f"must be at most {maximum:g}, got {x:g}", key)


def check_vector(value, key: str, dim: int, positive=False) -> list[float]:
    """A vector of 3 numbers (2 or 3 in 2D; a missing z is 0). Returns 3 floats."""
    lengths = (2, 3) if dim == 2 else (3,)
    if not isinstance(value, list) or len(value) not in lengths:
        want = "2 or 3 numbers [x, y(, z)]" if dim == 2 else "3 numbers [x, y, z]"
        raise ProjectError(f"expected {want}, got {_describe(value)}", key)
    out = [_number(c, f"{key}[{i}]") for i, c in enumerate(value)]
    if len(out) == 2:
        out.append(0.0)
    if positive:
        for i in range(dim):
            if out[i] <= 0:
                raise ProjectError(f"sizes must be greater than zero, got {out[i]:g} "
                                   f"in component {'xyz'[i]}", key)
    return out


def _check_simple(p: Param, value, dim: int):
    key = p.key
    if p.type == "float":
        x = _number(value, key)
        _bounds(x, p, key)
        return x
    if p.type == "int":
        x = _number(value, key)
        if x != int(x):
            raise ProjectError(f"expected a whole number, got {value}", key)
        x = int(x)
        if p.choices and x not in p.choices:
            raise ProjectError(f"must be one of {', '.join(map(str, p.choices))}, got {x}", key)
        _bounds(x, p, key)
        return x
    if p.type == "bool":
        if not isinstance(value, bool):
            raise ProjectError(f"expected true or false, got {_describe(value)}", key)
        return value
    if p.type in ("str", "material", "enum"):
        if not isinstance(value, str):
            raise ProjectError(f"expected a string, got {_describe(value)}", key)
        if p.type == "enum" and value not in p.choices:
            raise ProjectError(f"'{value}' is not one of {', '.join(p.choices)}"
                               f"{did_you_mean(value, p.choices)}", key)
        return value
    if p.type == "vec":
        return check_vector(value, key, dim, positive=p.positive)
    if p.type == "planes":
        return check_planes(value, key, dim)
    raise AssertionError(p.type)


def check_planes(value, key: str, dim: int) -> list:
    """A list of planes ``{"point": [x, y, z], "normal": [nx, ny, nz]}``: normals made unit
    length, in 2D in the x-y plane; two planes are orthogonal (their mirror images commute) or
    opposite (a slab between two parallel planes, e.g. a thin slice of a 3D cut; two planes
    with the same normal are refused, so a direction has at most two)."""
    if not isinstance(value, list):
        raise ProjectError(f"expected a list of planes {{\"point\": [x, y, z], \"normal\": "
                           f"[nx, ny, nz]}}, got {_describe(value)}", key)
    out = []
    for i, e in enumerate(value):
        where = f"{key}[{i}]"
        if not isinstance(e, dict) or set(e) != {"point", "normal"}:
            raise ProjectError("expected {\"point\": [x, y, z], \"normal\": [nx, ny, nz]}, "
                               f"got {_describe(e)}", where)
        point = check_vector(e["point"], f"{where}.point", dim)
        normal = check_vector(e["normal"], f"{where}.normal", dim)
        if dim == 2 and normal[2] != 0.0:
            raise ProjectError("in 2D a plane's normal lies in the x-y plane (z component 0)",
                               f"{where}.normal")
        length = sum(c * c for c in normal) ** 0.5
        if not length > 0.0:
            raise ProjectError("the normal must not be zero", f"{where}.normal")
        normal = [c / length for c in normal]
        for j, other in enumerate(out):
            dot = sum(a * b for a, b in zip(normal, other["normal"]))
            if abs(dot) <= 1e-9:
                continue
            if dot < -1.0 + 1e-9:
                gap = sum((a - b) * c for a, b, c in zip(point, other["point"], normal))
                if not gap < 0.0:
                    raise ProjectError(f"this plane and {key}[{j}] are parallel with their "
                                       "normals facing away from each other: the material "
                                       "between them must lie on both normals' sides",
                                       f"{where}.point")
                continue
            raise ProjectError(f"planes must be mutually orthogonal or opposite (a slab); "
                               f"this one is neither to {key}[{j}]", f"{where}.normal")
        out.append({"point": point, "normal": normal})
    return out


# ----------------------------------------------------------------------------------------------
# the spec
# ----------------------------------------------------------------------------------------------

@dataclass
class Body:
    """One body of a BODIES scene, validated. ``geometry`` is the CSG tree as JSON."""

    name: str
    geometry: dict
    material: str
    fixed: bool = False
    boundary: bool = False
    velocity: list = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def to_dict(self) -> dict:
        return dict(name=self.name, geometry=self.geometry, material=self.material,
                    fixed=self.fixed, boundary=self.boundary, velocity=list(self.velocity))


@dataclass
class ProjectSpec:
    """A validated project: every declared key resolved, the materials it uses, pair values.

    ``values[key]`` holds every simple key (defaults filled in); ``materials[name]`` the
    resolved ``Material`` of each material the scene uses (library values overridden by the
    tables); ``pairs[(a, b)]`` the MCA pair values for each ordered pair of used materials;
    ``from_file`` records which keys the file set; ``warnings`` what was deprecated or odd.
    """

    values: dict
    materials: dict
    pairs: dict
    bodies: list
    source: str | None = None
    from_file: set = field(default_factory=set)
    warnings: list = field(default_factory=list)

    def __getitem__(self, key):
        return self.values[key]

    @property
    def scene_type(self) -> str:
        return self.values["sceneType"]

    @property
    def method(self) -> str:
        return self.scene_type.split("_", 1)[0]

    @property
    def family(self) -> str:
        return self.scene_type.split("_", 1)[1]

    @property
    def dim(self) -> int:
        return self.values["dimension"]

    @property
    def material_names(self) -> list[str]:
        return list(self.materials)

    def sample_distance(self, material: str) -> float:
        return self.materials[material].sampleDistance

    def to_dict(self) -> dict:
        """The resolved project as a JSON-ready dict; ``parse_project`` of it gives this spec."""
        out = {}
        for key, value in self.values.items():
            if (BY_KEY[key].deprecated and key not in self.from_file) or value is None:
                continue        # None: a derived value this scene family does not use
            out[key] = list(value) if isinstance(value, list) else value
        out["materialTable"] = [dict(e) for e in self.values.get("materialTable", [])]
        for table, attr in matlib.MATERIAL_TABLES.items():
            out[table] = [{"material": name, "value": getattr(m, attr)}
                          for name, m in self.materials.items()]
        for table, attr in matlib.PAIR_TABLES.items():
            out[table] = [{"material1": a, "material2": b, "value": v[attr]}
                          for (a, b), v in self.pairs.items()]
        for table, fields in matlib.MODEL_TABLES.items():
            out[table] = [{"material": name, **{f: getattr(m, spec.attr)
                                                for f, spec in fields.items()}}
                          for name, m in self.materials.items()]
        out["bodies"] = [b.to_dict() for b in self.bodies]
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    def describe(self) -> list[str]:
        """Lines for the run log: every resolved value and where it came from."""
        lines = [f"project {self.source or '(dict)'}: {self.scene_type}, {self.dim}D"]
        for key, value in self.values.items():
            p = BY_KEY.get(key)
            if p is None or p.type in ("materialTable", "pairTable", "definitionTable", "bodies",
                                       "modelTable"):
                continue
            origin = "file" if key in self.from_file else "default"
            unit = f" {p.unit}" if p.unit else ""
            lines.append(f"  {key} = {_describe(value)}{unit} ({origin})")
        for name, m in self.materials.items():
            vals = ", ".join([f"{k}={v}" for k, v in m.models().items()]
                             + [f"{k}={v:g}" for k, v in m.values().items() if v is not None])
            lines.append(f"  material {name}: {vals}")
        for (a, b), v in self.pairs.items():
            vals = ", ".join(f"{k}={x:g}" for k, x in v.items())
            lines.append(f"  pair {a}->{b}: {vals}")
        for w in self.warnings:
            lines.append(f"  warning: {w}")
        return lines


def load_project(path: str | Path) -> ProjectSpec:
    """Read and validate a project file."""
    data = read_json(path)
    return parse_project(data, source=str(path))


def parse_project(data: dict, source: str | None = None) -> ProjectSpec:
    """Validate a project dict; errors name ``source`` and the key path."""
    try:
        return _parse(data, source)
    except ProjectError as err:
        raise err.located(source=source) from None


def _parse(data: dict, source: str | None) -> ProjectSpec:
    if not isinstance(data, dict):
        raise ProjectError("a project must be a JSON object {...}")
    warnings: list[str] = []
    data = dict(data)
    for old, new in RENAMED.items():
        if old in data:
            if new in data:
                raise ProjectError(f"both '{old}' (old spelling) and '{new}' are given", old)
            warnings.append(f"{old} is an old spelling of {new}; read as {new}")
            data[new] = data.pop(old)
    for key in data:
        if key not in BY_KEY:
            raise ProjectError(f"unknown key{did_you_mean(key, BY_KEY)}", key)
    if "sceneType" not in data:
        raise ProjectError("missing: every project needs a sceneType, one of "
                           + ", ".join(BY_KEY["sceneType"].choices), "sceneType")
    scene = data["sceneType"]
    dim_value = data.get("dimension", 2 if isinstance(scene, str) and scene.endswith("_CUTTING")
                         else 3)
    dim = _check_simple(BY_KEY["dimension"], dim_value, 3)

    values: dict = {}
    for p in BY_KEY.values():
        if p.type in ("materialTable", "pairTable", "definitionTable", "bodies", "modelTable"):
            continue
        if p.key in data:
            if p.deprecated:
                warnings.append(p.deprecated)
            values[p.key] = _check_simple(p, data[p.key], dim)
        else:
            values[p.key] = p.default if p.default != DERIVED else None
            if isinstance(values[p.key], list):
                values[p.key] = list(values[p.key])
    values["dimension"] = dim
    family = values["sceneType"].split("_", 1)[1]

    # materials: library names, aliases and the project's own definitions
    definitions = _parse_definitions(data.get("materialTable", []))
    known = {**{n: matlib.lookup(n) for n in matlib.known_names()},
             **{n: m for n, (m, _) in definitions.items()}}

    def check_material(name: str, key: str) -> str:
        if name == matlib.NO_MATERIAL or name in known:
            return name
        raise ProjectError(f"unknown material '{name}'{did_you_mean(name, known)}; known: "
                           + ", ".join(sorted(matlib.LIBRARY)) + " (or define it in materialTable)",
                           key)

    used: list[str] = []
    extents: dict[str, list] = {}          # material -> [(key, smallest extent)]
    for key in FAMILY_MATERIAL_KEYS[family]:
        name = check_material(values[key], key)
        if name == matlib.NO_MATERIAL:
            continue
        if name not in used:
            used.append(name)
        size = values[BODY_SIZE_KEY[key]]
        extents.setdefault(name, []).append((BODY_SIZE_KEY[key], min(size[:dim])))
    # other materials named in other keys must still exist (a typo is an error everywhere)
    for p in BY_KEY.values():
        if p.type == "material" and p.key in data:
            check_material(values[p.key], p.key)
    bodies = []
    if family == "BODIES":
        bodies = _parse_bodies(data.get("bodies", []), dim, check_material)
        if not bodies:
            raise ProjectError("a BODIES scene needs at least one body", "bodies")
        for i, b in enumerate(bodies):
            if b.material not in used:
                used.append(b.material)
            where = f"bodies[{i}].geometry"
            extents.setdefault(b.material, []).append(
                (where, _geometry_extent(b.geometry, dim, where)))
    elif "bodies" in data and data["bodies"]:
        warnings.append(f"bodies is only read in BODIES scenes; ignored in {values['sceneType']}")
    if not used:
        keys = FAMILY_MATERIAL_KEYS[family]
        raise ProjectError("the scene has no bodies (every material key is \"None\")",
                           keys[0] if keys else None)

    # per-material tables
    overrides: dict[str, dict] = {n: {} for n in known}
    for table, attr in matlib.MATERIAL_TABLES.items():
        p = BY_KEY[table]
        for idx, (name, value) in enumerate(_parse_table(data.get(table, []), table, warnings)):
            check_material(name, f"{table}[{idx}].material")
            _bounds(value, p, f"{table}[{idx}].value")
            overrides.setdefault(name, {})[attr] = value
    if "gammaTable" in data:
        _parse_table(data["gammaTable"], "gammaTable", warnings)
        warnings.append(BY_KEY["gammaTable"].deprecated)
    # multi-field material-model tables (plasticity, Johnson-Cook, damage, thermal, EOS)
    set_by: dict[tuple, str] = {}            # (material, attr) -> "table[idx].field"
    for table, fields in matlib.MODEL_TABLES.items():
        entries = _parse_model_table(data.get(table, []), table, fields)
        for idx, entry in enumerate(entries):
            name = check_material(entry["material"], f"{table}[{idx}].material")
            for fname, value in entry.items():
                if fname == "material":
                    continue
                overrides.setdefault(name, {})[fields[fname].attr] = value
                set_by[(name, fields[fname].attr)] = f"{table}[{idx}].{fname}"

    resolved = {}
    for name in used:
        base = known[name]
        m = replace(base, name=name, **overrides.get(name, {}))
        if "youngsModulus" in overrides.get(name, {}) or "poissonRatio" in overrides.get(name, {}):
            if "shearModulus" not in overrides.get(name, {}) and base.shearModulus is not None \
                    and base.kind != "fluid":
                m = replace(m, shearModulus=None)   # re-derive G from the new E, nu
        if m.sampleDistance is None:
            smallest = min(e for _, e in extents[name])
            m = replace(m, sampleDistance=smallest / DEFAULT_LAYERS)
        _check_material_models(m, set_by)
        resolved[name] = m.resolved()
    for name, m in resolved.items():
        for key, extent in extents[name]:
            if m.sampleDistance > extent / MIN_LAYERS * (1.0 + 1e-9):   # float rounding
                raise ProjectError(
                    f"sample distance {m.sampleDistance:g} m of material '{name}' is larger "
                    f"than the body ({key}: smallest extent {extent:g} m); use a smaller "
                    f"sampleDistanceTable value", "sampleDistanceTable")

    # pair tables: defaults derived per ordered pair, then the file's entries
    pairs = {}
    for a in used:
        for b in used:
            pairs[(a, b)] = matlib.pair_defaults(resolved[a].sampleDistance,
                                                 resolved[b].sampleDistance,
                                                 values["dryFriction"])
    for table, attr in matlib.PAIR_TABLES.items():
        for idx, (a, b, value) in enumerate(_parse_pair_table(data.get(table, []), table)):
            check_material(a, f"{table}[{idx}].material1")
            check_material(b, f"{table}[{idx}].material2")
            if attr != "ljpAlpha" and attr != "frictionEta":
                # the seed used negative alpha/eta in experiments (7.1.2); radii, angles, mu not
                _bounds(value, None, f"{table}[{idx}].value", minimum=0.0)
            if (a, b) in pairs:
                pairs[(a, b)][attr] = value

    if values["smoothingLength"] is None:
        dx = min(m.sampleDistance for m in resolved.values())
        if _fluid_scene(family, values, resolved, bodies):
            values["smoothingLength"] = FLUID_H_FACTOR * dx
            warnings.append(f"smoothingLength = {FLUID_H_FACTOR:g} x the sample distance "
                            f"{dx:g} m = {values['smoothingLength']:g} m: the default of an SPH "
                            "scene whose free particles are all fluid (h = H/2 = 1.3 dx, as "
                            "PySPH's dam break; with 2 dx a still tank's first row reads 19 % "
                            "above hydrostatic)")
        else:
            factor = 3.0 if values["sphSolidModel"] == "updated-lagrangian" else 2.0
            values["smoothingLength"] = factor * dx
    if family == "BLOCK" and values["floorPosition"] is None:
        values["floorPosition"] = [0.0, -0.5 * values["floorDimensions"][1], 0.0]
    # the numerics of the updated-Lagrangian solid that cutting needs (parameters.py)
    if values["hourglassViscosity"] is None:
        values["hourglassViscosity"] = 1.0 if family == "CUTTING" else 0.0
    if values["heatConduction"] is None:
        values["heatConduction"] = family == "CUTTING"
    if values["ductileDamage"] is None:
        values["ductileDamage"] = family != "CUTTING"
    if values["toolHeatConduction"] is None:
        values["toolHeatConduction"] = bool(values["heatConduction"])
    if values["courantNumber"] is None:
        ul_cut = (family == "CUTTING" and values["sceneType"].startswith("SPH")
                  and values["sphSolidModel"] == "updated-lagrangian")
        values["courantNumber"] = 0.6 if ul_cut else 0.25
    if family == "CUTTING":
        L, H, _ = values["workpieceDimensions"]
        if values["workpiecePosition"] is None:
            values["workpiecePosition"] = [-0.5 * L, 0.5 * H, 0.0]
        if values["fixedColumnHeight"] is None:
            values["fixedColumnHeight"] = H
        top = values["workpiecePosition"][1] + 0.5 * H
        if values["uncutChipThickness"] is not None:
            h = values["uncutChipThickness"]
            if h >= H:
                raise ProjectError(f"uncutChipThickness {h:g} m is not less than the workpiece "
                                   f"height {H:g} m", "uncutChipThickness")
            edge = list(values["cuttingEdgeCenter"])
            edge[1] = top - h
            values["cuttingEdgeCenter"] = edge
        _warn_rows_in_cut(values, resolved, top, warnings)
        clearance = 90.0 - values["wedgeAngle"] - values["cuttingAngle"]
        if clearance < 0:
            raise ProjectError(f"the clearance angle 90 - wedgeAngle - cuttingAngle is "
                               f"{clearance:g} deg; it must be >= 0", "wedgeAngle")
    values["materialTable"] = [{"material": n, "baseMaterial": base}
                               for n, (_, base) in definitions.items()]
    for table, fields in matlib.MODEL_TABLES.items():     # resolved, as to_dict writes them
        values[table] = [{"material": n, **{f: getattr(m, fs.attr) for f, fs in fields.items()}}
                         for n, m in resolved.items()]
    return ProjectSpec(values=values, materials=resolved, pairs=pairs, bodies=bodies,
                       source=source, from_file=set(data), warnings=warnings)


def _warn_rows_in_cut(values: dict, resolved: dict, top: float, warnings: list) -> None:
    """A cut whose uncut chip thickness is not a whole number of the workpiece lattice's row
    spacings: the scene anchors the top row half a row below the top face
    (generator.scenes.cut_lattice_origin), so the edge then meets a row off its middle and
    the chip takes that row unevenly (the machined surface wandered 0.5-2 spacings below
    the edge in such cuts, the forces with it)."""
    m = resolved.get(values["workpieceMaterial"])
    lattice = values["samplingLattice"]
    if m is None or values["latticeOrigin"] is not None or lattice == "cylindrical" or \
            (lattice == "hcp" and values["dimension"] == 3):
        return
    factor = 1.0 if lattice == "cubic" else math.sqrt(3.0) / 2.0
    dy = m.sampleDistance * factor
    h = top - values["cuttingEdgeCenter"][1]
    rows = h / dy
    if h > 0.0 and abs(rows - round(rows)) > 0.1:
        whole = max(1, round(rows))
        warnings.append(
            f"uncutChipThickness: h = {h:g} m is {rows:.2f} row spacings of the {lattice} "
            f"lattice (rows {dy:g} m apart); the cutting edge meets a row of particles off its "
            f"middle and the chip takes it unevenly; a sample distance of "
            f"{h / whole / factor:.6g} m for '{values['workpieceMaterial']}' gives {whole} "
            "whole rows")


def _fluid_scene(family: str, values: dict, resolved: dict, bodies: list) -> bool:
    """Whether an SPH scene's free particles are all fluid: at least one used material is of
    kind "fluid" and every other material is rigid or only makes walls (boundary bodies: in
    BODIES scenes those with ``boundary``; SPH obstacles, vessel and tool in the others).
    Such a scene gets the fluid smoothing length ``FLUID_H_FACTOR`` x dx."""
    if not values["sceneType"].startswith("SPH"):
        return False
    if family == "BODIES":
        free = {b.material for b in bodies if not b.boundary}
    else:
        walls = {"BOUNDARY": ("obstacleBlocksMaterial", "vesselMaterial"),
                 "CUTTING": ("toolMaterial",)}.get(family, ())
        free = {values[k] for k in FAMILY_MATERIAL_KEYS[family]
                if k not in walls and values[k] != matlib.NO_MATERIAL}
    kinds = {resolved[n].kind for n in free if n in resolved}
    return "fluid" in kinds and kinds <= {"fluid", "rigid"}


def _entry_material(e: dict, where: str, seen: set) -> str:
    """The material name of a table entry ``e`` (one that has the key): a string that no
    earlier entry of the table (``seen``, updated) named."""
    name = e["material"]
    if not isinstance(name, str):
        raise ProjectError(f"expected a material name, got {_describe(name)}",
                           f"{where}.material")
    if name in seen:
        raise ProjectError(f"material '{name}' appears twice", where)
    seen.add(name)
    return name


def _parse_table(entries, table: str, warnings: list) -> list[tuple[str, float]]:
    if not isinstance(entries, list):
        raise ProjectError("expected a table: a list of {\"material\": ..., \"value\": ...}", table)
    out, seen = [], set()
    for _idx, where, e in _objects(entries, table, None,
                                   "an object {\"material\": ..., \"value\": ...}"):
        for k in e:
            if k == "valueImp":
                warnings.append(f"{where}.valueImp is not used (a seed leftover); ignored")
            elif k not in ("material", "value"):
                raise ProjectError(f"unknown key{did_you_mean(k, ['material', 'value'])}",
                                   f"{where}.{k}")
        if "material" not in e:
            raise ProjectError("entry missing 'material'", where)
        if "value" not in e:
            raise ProjectError("entry missing 'value'", where)
        name = _entry_material(e, where, seen)
        out.append((name, _number(e["value"], f"{where}.value")))
    return out


def _parse_model_table(entries, table: str, fields: dict) -> list[dict]:
    """A multi-field material-model table (``materials.MODEL_TABLES``): a list of
    ``{"material": M, field: value, ...}``; returns the entries with checked values."""
    if not isinstance(entries, list):
        raise ProjectError("expected a table: a list of {\"material\": ..., "
                           + ", ".join(f"\"{f}\": ..." for f in list(fields)[:2]) + ", ...}", table)
    out, seen = [], set()
    names = ["material", *fields]
    for _idx, where, e in _objects(entries, table, None,
                                   f"an object {{\"material\": ..., \"{names[1]}\": ..., ...}}"):
        for k in e:
            if k not in names:
                raise ProjectError(f"unknown field{did_you_mean(k, names)}; the fields of {table} "
                                   "are " + ", ".join(names), f"{where}.{k}")
        if "material" not in e:
            raise ProjectError("entry missing 'material'", where)
        _entry_material(e, where, seen)
        if len(e) == 1:
            raise ProjectError("entry sets no field; give at least one of "
                               + ", ".join(fields), where)
        entry = {"material": e["material"]}
        for fname, spec in fields.items():
            if fname not in e:
                continue
            key = f"{where}.{fname}"
            value = e[fname]
            if spec.choices:
                if not isinstance(value, str):
                    raise ProjectError(f"expected one of {', '.join(spec.choices)}, got "
                                       f"{_describe(value)}", key)
                if value not in spec.choices:
                    raise ProjectError(f"unknown {spec.text} '{value}'"
                                       f"{did_you_mean(value, spec.choices)}; one of "
                                       + ", ".join(spec.choices), key)
                entry[fname] = value
            else:
                x = _number(value, key)
                _bounds(x, None, key, positive=spec.positive, minimum=spec.minimum,
                        maximum=spec.maximum)
                entry[fname] = x
        out.append(entry)
    return out


def _check_material_models(m, set_by: dict) -> None:
    """Values that are valid one by one but not together (a model without its constants)."""
    def where(attr: str, table: str) -> str:
        return set_by.get((m.name, attr), set_by.get((m.name, "plasticityModel"), table))

    if m.plasticityModel in ("perfectly-plastic", "linear-hardening") and m.yieldStress <= 0:
        raise ProjectError(f"material '{m.name}': model '{m.plasticityModel}' needs a "
                           "yieldStress greater than zero", where("yieldStress", "plasticityTable"))
    if m.plasticityModel == "johnson-cook" and m.jcA <= 0:
        raise ProjectError(f"material '{m.name}': model 'johnson-cook' needs Johnson-Cook A "
                           "greater than zero (johnsonCookTable)", where("jcA", "johnsonCookTable"))
    if m.jcTmelt != 0 and m.jcTmelt <= m.jcTroom:
        raise ProjectError(f"material '{m.name}': Tmelt {m.jcTmelt:g} K must be greater than "
                           f"Troom {m.jcTroom:g} K (or 0: no thermal softening)",
                           set_by.get((m.name, "jcTmelt"), set_by.get((m.name, "jcTroom"),
                                                                      "johnsonCookTable")))
    if m.plasticityModel != "elastic" and m.kind == "fluid":
        raise ProjectError(f"material '{m.name}' is a fluid; it cannot have the plasticity "
                           f"model '{m.plasticityModel}'",
                           where("plasticityModel", "plasticityTable"))


def _objects(entries, key: str, keys, what: str):
    """``(index, where, entry)`` of every entry of the list ``entries`` (project key ``key``),
    each checked to be an object (``what``: "an object", "a body object") with no key outside
    ``keys`` (None: the caller checks the keys)."""
    for idx, e in enumerate(entries):
        where = f"{key}[{idx}]"
        if not isinstance(e, dict):
            raise ProjectError(f"expected {what}, got {_describe(e)}", where)
        for k in e if keys is not None else ():
            if k not in keys:
                raise ProjectError(f"unknown key{did_you_mean(k, keys)}", f"{where}.{k}")
        yield idx, where, e


def _parse_pair_table(entries, table: str) -> list[tuple[str, str, float]]:
    if not isinstance(entries, list):
        raise ProjectError("expected a table: a list of {\"material1\": ..., \"material2\": ..., "
                           "\"value\": ...}", table)
    out, seen = [], set()
    names = ["material1", "material2", "value"]
    for _idx, where, e in _objects(entries, table, names, "an object"):
        for k in names:
            if k not in e:
                raise ProjectError(f"entry missing '{k}'", where)
        for k in names[:2]:
            if not isinstance(e[k], str):
                raise ProjectError(f"expected a material name, got {_describe(e[k])}",
                                   f"{where}.{k}")
        pair = (e["material1"], e["material2"])
        if pair in seen:
            raise ProjectError(f"pair {pair[0]} -> {pair[1]} appears twice", where)
        seen.add(pair)
        out.append((pair[0], pair[1], _number(e["value"], f"{where}.value")))
    return out


def _parse_definitions(entries) -> dict:
    """``materialTable``: new names derived from library materials."""
    key = "materialTable"
    if not isinstance(entries, list):
        raise ProjectError("expected a list of {\"material\": ..., \"baseMaterial\": ...}", key)
    out = {}
    for idx, e in enumerate(entries):
        where = f"{key}[{idx}]"
        if not isinstance(e, dict) or set(e) != {"material", "baseMaterial"}:
            raise ProjectError("expected {\"material\": NAME, \"baseMaterial\": LIBRARY_NAME}",
                               where)
        name, base = e["material"], e["baseMaterial"]
        if not isinstance(name, str) or not name or name == matlib.NO_MATERIAL:
            raise ProjectError(f"not a usable material name: {_describe(name)}",
                               f"{where}.material")
        found = matlib.lookup(base) if isinstance(base, str) else None
        if found is None:
            raise ProjectError(f"unknown base material {_describe(base)}"
                               f"{did_you_mean(str(base), matlib.known_names())}",
                               f"{where}.baseMaterial")
        if name in out or matlib.lookup(name) is not None:
            raise ProjectError(f"material '{name}' is already defined", f"{where}.material")
        out[name] = (replace(found, name=name, source=f"{found.source} (as {base})"), base)
    return out


def _parse_bodies(entries, dim: int, check_material) -> list[Body]:
    from chipsim.geometry.csg_json import shape_from_json
    if not isinstance(entries, list):
        raise ProjectError("expected a list of body objects", "bodies")
    bodies = []
    for idx, where, e in _objects(entries, "bodies", BODY_KEYS, "a body object"):
        for k in ("geometry", "material"):
            if k not in e:
                raise ProjectError(f"missing '{k}'", where)
        if not isinstance(e["material"], str):
            raise ProjectError(f"expected a material name, got {_describe(e['material'])}",
                               f"{where}.material")
        check_material(e["material"], f"{where}.material")
        if e["material"] == matlib.NO_MATERIAL:
            raise ProjectError("a body needs a material", f"{where}.material")
        shape_from_json(e["geometry"], key=f"{where}.geometry", dim=dim)     # validates the tree
        for k in ("fixed", "boundary"):
            if k in e and not isinstance(e[k], bool):
                raise ProjectError(f"expected true or false, got {_describe(e[k])}", f"{where}.{k}")
        name = e.get("name", f"body{idx}")
        if not isinstance(name, str):
            raise ProjectError(f"expected a string, got {_describe(name)}", f"{where}.name")
        velocity = check_vector(e.get("velocity", [0.0, 0.0, 0.0]), f"{where}.velocity", dim)
        bodies.append(Body(name=name, geometry=e["geometry"], material=e["material"],
                           fixed=e.get("fixed", False), boundary=e.get("boundary", False),
                           velocity=velocity))
    return bodies


def _geometry_extent(tree: dict, dim: int, key: str) -> float:
    from chipsim.geometry.csg_json import shape_from_json
    shape = shape_from_json(tree, key=key, dim=dim)
    lo, hi = shape.bounds(dim)
    ext = [h - l for l, h in zip(lo, hi)]
    if not all(math.isfinite(x) for x in ext):
        raise ProjectError("the geometry is unbounded (a halfSpace needs to be intersected "
                           "with a bounded shape)", key)
    return min(ext)
