"""Material-model tables (plasticityTable, johnsonCookTable, johnsonCookDamageTable,
thermalTable, equationOfStateTable): library values, parsing, errors naming key, entry and
field, round trip, describe(), and the solver's per-material arrays."""

import json
import math

import numpy as np
import pytest

from chipsim.errors import ProjectError
from chipsim.materials import LIBRARY, MODEL_TABLES, Material, lookup
from chipsim.project import parse_project
from chipsim.solvers.sph import plasticity as P

BASE = {"sceneType": "SPH_BLOCK", "blockMaterial": "42CrMo4", "floorMaterial": "Floor",
        "blockDimensions": [0.01, 0.01, 0.01], "floorDimensions": [0.05, 0.002, 0.05]}


def project(**tables):
    return parse_project({**BASE, **tables}, source="x.json")


def error_of(**tables) -> str:
    with pytest.raises(ProjectError) as exc:
        project(**tables)
    return str(exc.value)


# ---------------------------------------------------------------------------------------------
# library
# ---------------------------------------------------------------------------------------------

def test_42crmo4_has_the_validation_values():
    """VALIDATION.md section 6 (Taylor bar)."""
    m = LIBRARY["42CrMo4"]
    assert (m.youngsModulus, m.poissonRatio, m.density) == (206.9e9, 0.3, 7830.0)
    assert (m.jcA, m.jcB, m.jcN, m.jcC, m.jcM) == (806e6, 614e6, 0.168, 0.0089, 1.1)
    assert (m.specificHeat, m.taylorQuinney) == (460.0, 0.9)
    assert (m.jcTroom, m.jcTmelt) == (293.15, 1813.15)        # 20 C, 1540 C
    assert m.plasticityModel == "johnson-cook" and m.eosModel == "linear"
    assert m.damageD1 == m.damageD2 == 0.0                    # no damage in the reference
    alias = lookup("Steel42CrMo4")
    assert alias.name == "Steel42CrMo4"
    assert {k: v for k, v in vars(alias).items() if k != "name"} == \
        {k: v for k, v in vars(m).items() if k != "name"}


@pytest.mark.parametrize("name,A,B,n,C,m,tmelt", [
    ("Steel", 553.1e6, 600.8e6, 0.234, 0.0134, 1.0, 1733.15),      # Jaspers & Dautzenberg 2002
    ("Titanium", 862e6, 331e6, 0.34, 0.012, 0.8, 1836.0),          # Lee & Lin 1998
    ("Aluminium", 546e6, 678e6, 0.71, 0.024, 1.56, 908.0),         # Brar et al. 2009
    ("Copper", 90e6, 292e6, 0.31, 0.025, 1.09, 1356.0),            # Johnson & Cook 1983
])
def test_metal_library_values(name, A, B, n, C, m, tmelt):
    mat = LIBRARY[name]
    assert (mat.jcA, mat.jcB, mat.jcN, mat.jcC, mat.jcM, mat.jcTmelt) == (A, B, n, C, m, tmelt)
    assert mat.plasticityModel == "johnson-cook" and mat.yieldStress == A
    assert mat.specificHeat > 0 and mat.conductivity > 0 and mat.taylorQuinney == 0.9
    assert mat.eosC0 > 0 and mat.eosS > 0 and mat.eosGamma0 > 0
    assert mat.damageD2 > 0


def test_copper_damage_is_johnson_cook_1985():
    m = LIBRARY["Copper"]
    assert (m.damageD1, m.damageD2, m.damageD3, m.damageD4, m.damageD5) == \
        (0.54, 4.89, -3.03, 0.014, 1.12)


@pytest.mark.parametrize("name", ["Rubber", "Water", "Floor", "Tool"])
def test_non_metals_are_elastic_with_linear_eos(name):
    m = LIBRARY[name]
    assert m.plasticityModel == "elastic" and m.eosModel == "linear"
    assert m.damageD1 == m.damageD2 == 0.0
    if name == "Tool":
        # rigid: never heats by plastic work; its specific heat and conductivity (WC-6Co) are
        # for the heat it takes from a chip (chipsim.solvers.tool_heat)
        assert m.kind == "rigid" and (m.specificHeat, m.conductivity) == (200.0, 100.0)
    else:
        assert m.specificHeat == 0.0


def test_dataclass_defaults_mean_elastic_linear_eos():
    m = Material("X", density=1000.0, youngsModulus=1e9, poissonRatio=0.3)
    assert m.plasticityModel == "elastic" and m.eosModel == "linear"
    assert m.specificHeat == 0.0 and m.damageD1 == m.damageD2 == 0.0
    assert all(isinstance(v, float) for v in m.values().values() if v is not None)


# ---------------------------------------------------------------------------------------------
# parsing
# ---------------------------------------------------------------------------------------------

def test_defaults_come_from_the_library():
    spec = project()
    m = spec.materials["42CrMo4"]
    for fields in MODEL_TABLES.values():
        for f in fields.values():
            assert getattr(m, f.attr) == getattr(LIBRARY["42CrMo4"], f.attr)


def test_subset_of_fields_overrides_only_those():
    spec = project(johnsonCookTable=[{"material": "42CrMo4", "A": 700e6, "Tmelt": 1700}],
                   thermalTable=[{"material": "42CrMo4", "initialTemperature": 500}],
                   equationOfStateTable=[{"material": "42CrMo4", "model": "mie-gruneisen"}],
                   plasticityTable=[{"material": "Floor", "model": "perfectly-plastic",
                                     "yieldStress": 1e9}])
    m = spec.materials["42CrMo4"]
    assert (m.jcA, m.jcTmelt, m.initialTemperature, m.eosModel) == \
        (700e6, 1700.0, 500.0, "mie-gruneisen")
    assert (m.jcB, m.jcN, m.specificHeat, m.eosC0) == (614e6, 0.168, 460.0, 4578.0)
    f = spec.materials["Floor"]
    assert f.plasticityModel == "perfectly-plastic" and f.yieldStress == 1e9


def test_derived_material_carries_and_overrides_the_base_values():
    spec = parse_project({**BASE, "blockMaterial": "Soft",
                          "materialTable": [{"material": "Soft", "baseMaterial": "Copper"}],
                          "johnsonCookTable": [{"material": "Soft", "B": 100e6}]})
    m = spec.materials["Soft"]
    assert m.jcB == 100e6 and m.jcA == LIBRARY["Copper"].jcA
    assert m.damageD2 == LIBRARY["Copper"].damageD2
    assert LIBRARY["Copper"].jcB == 292e6                     # the library is untouched


def test_alias_name_in_tables():
    spec = parse_project({**BASE, "blockMaterial": "Steel42CrMo4",
                          "johnsonCookTable": [{"material": "Steel42CrMo4", "C": 0.01}]})
    assert spec.materials["Steel42CrMo4"].jcC == 0.01


def test_round_trip_and_describe():
    spec = project(plasticityTable=[{"material": "42CrMo4", "model": "linear-hardening",
                                     "yieldStress": 800e6, "hardeningModulus": 2e9}],
                   johnsonCookDamageTable=[{"material": "42CrMo4", "D1": 0.05, "D2": 3.44,
                                            "D3": -2.12}],
                   equationOfStateTable=[{"material": "Floor", "model": "mie-gruneisen",
                                          "c0": 4500, "s": 1.5, "gamma0": 2}])
    d = spec.to_dict()
    for table, fields in MODEL_TABLES.items():
        assert {e["material"] for e in d[table]} == {"42CrMo4", "Floor"}
        assert all(set(e) == {"material", *fields} for e in d[table])
    again = parse_project(json.loads(json.dumps(d)), source="again.json")
    assert again.materials == spec.materials
    assert again.to_dict() == d
    text = "\n".join(spec.describe())
    assert "plasticityModel=linear-hardening" in text and "hardeningModulus=2e+09" in text
    assert "eosModel=mie-gruneisen" in text and "damageD3=-2.12" in text


# ---------------------------------------------------------------------------------------------
# errors: key, entry index, field
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("tables,expect", [
    ({"johnsonCookTable": [{"material": "42CrMo4", "Tmelting": 1700}]},
     "x.json: johnsonCookTable[0].Tmelting: unknown field (did you mean 'Tmelt'?)"),
    ({"plasticityTable": [{"material": "Floor", "model": "elastic"},
                          {"material": "42CrMo4", "yieldstress": 1e9}]},
     "x.json: plasticityTable[1].yieldstress: unknown field (did you mean 'yieldStress'?)"),
    ({"johnsonCookTable": [{"material": "42CrMo4", "A": "806e6"}]},
     "x.json: johnsonCookTable[0].A: expected a number, got \"806e6\""),
    ({"johnsonCookTable": [{"material": "42CrMo4", "n": True}]},
     "x.json: johnsonCookTable[0].n: expected a number"),
    ({"johnsonCookTable": [{"material": "42CrMo4", "B": -1.0}]},
     "x.json: johnsonCookTable[0].B: must be at least 0, got -1"),
    ({"johnsonCookTable": [{"material": "42CrMo4", "epsDot0": 0}]},
     "x.json: johnsonCookTable[0].epsDot0: must be greater than zero"),
    ({"thermalTable": [{"material": "42CrMo4", "taylorQuinney": 1.5}]},
     "x.json: thermalTable[0].taylorQuinney: must be at most 1, got 1.5"),
    ({"thermalTable": [{"material": "42CrMo4", "specificHeat": -460}]},
     "x.json: thermalTable[0].specificHeat: must be at least 0"),
    ({"equationOfStateTable": [{"material": "42CrMo4", "c0": -1}]},
     "x.json: equationOfStateTable[0].c0: must be at least 0"),
    ({"plasticityTable": [{"material": "42CrMo4", "model": "johnson-cok"}]},
     "x.json: plasticityTable[0].model: unknown flow-stress model 'johnson-cok' "
     "(did you mean 'johnson-cook'?)"),
    ({"equationOfStateTable": [{"material": "42CrMo4", "model": "gruneisen"}]},
     "x.json: equationOfStateTable[0].model: unknown equation of state 'gruneisen'"),
    ({"plasticityTable": [{"material": "42CrMo4", "model": 3}]},
     "x.json: plasticityTable[0].model: expected one of elastic, perfectly-plastic"),
    ({"johnsonCookTable": [{"material": "Steal", "A": 1e9}]},
     "x.json: johnsonCookTable[0].material: unknown material 'Steal' (did you mean 'Steel'?)"),
    ({"johnsonCookTable": [{"A": 1e9}]}, "x.json: johnsonCookTable[0]: entry missing 'material'"),
    ({"johnsonCookTable": [{"material": 7, "A": 1e9}]},
     "x.json: johnsonCookTable[0].material: expected a material name"),
    ({"johnsonCookTable": [{"material": "42CrMo4"}]},
     "x.json: johnsonCookTable[0]: entry sets no field"),
    ({"johnsonCookTable": [{"material": "42CrMo4", "A": 1e9}, {"material": "42CrMo4", "B": 1}]},
     "x.json: johnsonCookTable[1]: material '42CrMo4' appears twice"),
    ({"johnsonCookTable": {"material": "42CrMo4", "A": 1e9}},
     "x.json: johnsonCookTable: expected a table: a list of"),
    ({"johnsonCookTable": [["42CrMo4", 1e9]]},
     "x.json: johnsonCookTable[0]: expected an object"),
    # combinations
    ({"plasticityTable": [{"material": "Floor", "model": "perfectly-plastic"}]},
     "x.json: plasticityTable[0].model: material 'Floor': model 'perfectly-plastic' needs a "
     "yieldStress greater than zero"),
    ({"johnsonCookTable": [{"material": "42CrMo4", "A": 0}]},
     "x.json: johnsonCookTable[0].A: material '42CrMo4': model 'johnson-cook' needs "
     "Johnson-Cook A greater than zero"),
    ({"johnsonCookTable": [{"material": "42CrMo4", "Tmelt": 250}]},
     "x.json: johnsonCookTable[0].Tmelt: material '42CrMo4': Tmelt 250 K must be greater than "
     "Troom 293.15 K"),
])
def test_table_errors_name_key_entry_and_field(tables, expect):
    assert error_of(**tables).startswith(expect)


def test_fluid_cannot_be_plastic():
    with pytest.raises(ProjectError) as exc:
        parse_project({"sceneType": "SPH_BLOCK", "blockMaterial": "Water",
                       "floorMaterial": "None",
                       "plasticityTable": [{"material": "Water", "model": "perfectly-plastic",
                                            "yieldStress": 1e6}]}, source="x.json")
    assert str(exc.value).startswith("x.json: plasticityTable[0].model: material 'Water' is a "
                                     "fluid")


# ---------------------------------------------------------------------------------------------
# per-material arrays for the solver
# ---------------------------------------------------------------------------------------------

def test_material_model_arrays():
    spec = project(plasticityTable=[{"material": "Floor", "model": "linear-hardening",
                                     "yieldStress": 5e8, "hardeningModulus": 1e9}],
                   equationOfStateTable=[{"material": "42CrMo4", "model": "mie-gruneisen"}])
    arr = P.material_model_arrays(spec, ["Floor", "42CrMo4"])
    assert list(arr.flow) == [P.FLOW_LINEAR, P.FLOW_JC]
    assert list(arr.eos) == [P.EOS_LINEAR, P.EOS_MIE_GRUNEISEN]
    assert arr.prm.shape == (2, P.NPRM) and arr.prm.dtype == np.float64
    f, s = arr.prm
    assert (f[P.J_A], f[P.H_LIN]) == (5e8, 1e9)
    assert (s[P.J_A], s[P.J_B], s[P.J_N], s[P.J_C], s[P.J_M]) == (806e6, 614e6, 0.168, 0.0089, 1.1)
    assert (s[P.J_EPSDOT0], s[P.J_TROOM], s[P.J_TMELT]) == (1.0, 293.15, 1813.15)
    assert (s[P.T_CP], s[P.T_CHI], s[P.T_INIT]) == (460.0, 0.9, 293.15)
    assert (s[P.E_C0], s[P.E_S], s[P.E_GAMMA]) == (4578.0, 1.33, 1.67)
    assert s[P.D_1] == s[P.D_2] == 0.0
    E, nu = 206.9e9, 0.3
    assert math.isclose(arr.G[1], E / (2 * (1 + nu)), rel_tol=1e-15)
    assert math.isclose(arr.K[1], E / (3 * (1 - 2 * nu)), rel_tol=1e-15)
    assert arr.rho0[1] == 7830.0
    # c0 = 0 in a table: the linear EOS's bulk sound speed sqrt(K / rho0)
    spec = project(equationOfStateTable=[{"material": "42CrMo4", "c0": 0}])
    arr = P.material_model_arrays(spec, ["42CrMo4"])
    assert math.isclose(arr.prm[0, P.E_C0], math.sqrt(arr.K[0] / 7830.0), rel_tol=1e-15)
    with pytest.raises(ProjectError):
        P.material_model_arrays(spec, ["Copper"])            # not in this project


def test_ductile_damage_is_off_in_cuts_by_default():
    """``ductileDamage``: the library Steel's Johnson-Cook damage (4340 constants) reaches the
    solver's rows in a BLOCK scene, not in a CUTTING scene unless the project asks for it."""
    steel = lookup("Steel")
    block = project(blockMaterial="Steel")
    cut_keys = {"sceneType": "SPH_CUTTING", "sphSolidModel": "updated-lagrangian",
                "workpieceDimensions": [0.0016, 0.0005, 0.0001], "uncutChipThickness": 0.00015,
                "cuttingEdgeCenter": [0.00004, 0.0, 0.0], "toolDimensions": [0.0006, 0.0008, 1e-4],
                "feedRate": [-3.0, 0.0, 0.0]}
    cut = parse_project(cut_keys)
    cut_on = parse_project(dict(cut_keys, ductileDamage=True))
    assert block["ductileDamage"] is True and cut["ductileDamage"] is False
    for spec, on in ((block, True), (cut, False), (cut_on, True)):
        row = P.material_model_arrays(spec, ["Steel"]).prm[0]
        assert (row[P.D_1], row[P.D_2]) == ((steel.damageD1, steel.damageD2) if on else (0, 0))
    assert steel.damageD1 > 0.0 and steel.damageD2 > 0.0
