"""Sweep files: key paths, the seed's and the plain forms, combinations, clear errors.

No runs here (fast); the runs are in test_sweep_runner.py and test_sweep.py.
"""

import json

import pytest

from chipsim.batch.combinations import combinations, folder_name, run_hash
from chipsim.batch.overrides import apply_override, current_value, parse_path
from chipsim.batch.sweep import plan_runs, write_plan
from chipsim.batch.sweep_file import load_sweep
from chipsim.cli import main
from chipsim.errors import ProjectError
from chipsim.project import load_project, parse_project

BASE = {"sceneType": "MCA_BLOCK", "dimension": 2, "timeStepMode": "fixed", "stepTime": 1e-5,
        "maxSimulationTime": 2e-3, "blockDimensions": [0.01, 0.01, 0.01],
        "blockPosition": [0.0, 0.01, 0.0], "blockMaterial": "Steel",
        "floorDimensions": [0.02, 0.002, 0.02],
        "sampleDistanceTable": [{"material": "Steel", "value": 0.001},
                                {"material": "Floor", "value": 0.001}],
        "ljpAlphaTable": [{"material1": "Steel", "material2": "Steel", "value": 2e-3}]}

BODIES = {"sceneType": "SPH_BODIES", "dimension": 2,
          "bodies": [{"name": "plate", "material": "Steel",
                      "geometry": {"box": {"center": [0, 0, 0], "size": [0.01, 0.002, 0.01]}}}],
          "sampleDistanceTable": [{"material": "Steel", "value": 0.0005}]}


def write(tmp_path, sweep, base=BASE, name="sweep.json"):
    (tmp_path / "base.json").write_text(json.dumps(base))
    path = tmp_path / name
    path.write_text(sweep if isinstance(sweep, str) else json.dumps(sweep))
    return path


# --- key paths ---------------------------------------------------------------------------------

def test_parse_path_segments():
    assert parse_path("smoothingLength", "k") == ("smoothingLength",)
    assert parse_path("youngsModulusTable.Steel", "k") == ("youngsModulusTable", "Steel")
    assert parse_path("ljpAlphaTable.Steel.Floor", "k") == ("ljpAlphaTable", "Steel", "Floor")
    assert parse_path("blockPosition[1]", "k") == ("blockPosition", 1)
    assert parse_path("blockPosition.y", "k") == ("blockPosition", "y")
    assert parse_path("bodies[0].geometry.box.size[0]", "k") == \
        ("bodies", 0, "geometry", "box", "size", 0)


@pytest.mark.parametrize("path, message", [
    ("smoothngLength", "did you mean 'smoothingLength'"),
    ("youngsModulusTable", None),                           # whole table: allowed
    ("youngsModulusTable.Steel.Floor", "write youngsModulusTable.MATERIAL"),
    ("ljpAlphaTable.Steel", "write ljpAlphaTable.MATERIAL1.MATERIAL2"),
    ("blockPosition[3]", "is a vector"),
    ("blockPosition.w", "is a vector"),
    ("smoothingLength.x", "single value"),
    ("a..b", "cannot read the key path"),
    ("", "expected a key path"),
])
def test_parse_path_errors(path, message):
    if message is None:
        parse_path(path, "parameters.x", "s.json")
        return
    with pytest.raises(ProjectError) as err:
        parse_path(path, "parameters.x", "s.json")
    assert str(err.value).startswith("s.json: parameters.x: ")
    assert message in str(err.value)


def test_overrides_reach_nested_keys():
    base = parse_project(BASE)
    raw = json.loads(json.dumps(BASE))
    apply_override(raw, base, ("youngsModulusTable", "Steel"), 1e11, "k")   # entry added
    apply_override(raw, base, ("sampleDistanceTable", "Steel"), 5e-4, "k")  # entry replaced
    apply_override(raw, base, ("ljpAlphaTable", "Steel", "Floor"), 1e-3, "k")
    apply_override(raw, base, ("floorPosition", "y"), -0.004, "k")        # derived default
    apply_override(raw, base, ("blockPosition", 0), 0.002, "k")
    spec = parse_project(raw)
    assert spec.materials["Steel"].youngsModulus == 1e11
    assert spec.materials["Steel"].sampleDistance == 5e-4
    assert spec.materials["Floor"].sampleDistance == 1e-3
    assert spec.pairs[("Steel", "Floor")]["ljpAlpha"] == 1e-3
    assert spec.pairs[("Steel", "Steel")]["ljpAlpha"] == 2e-3
    assert spec["floorPosition"] == [0.0, -0.004, 0.0]     # the other components resolved
    assert spec["blockPosition"] == [0.002, 0.01, 0.0]
    assert BASE["sampleDistanceTable"][0]["value"] == 0.001   # the base is not touched


def test_overrides_inside_bodies_by_index_and_name():
    base = parse_project(BODIES)
    raw = json.loads(json.dumps(BODIES))
    apply_override(raw, base, parse_path("bodies.plate.velocity.y", "k"), -2.0, "k")
    apply_override(raw, base, parse_path("bodies[0].geometry.box.size[0]", "k"), 0.02, "k")
    spec = parse_project(raw)
    assert spec.bodies[0].velocity == [0.0, -2.0, 0.0]
    assert spec.bodies[0].geometry["box"]["size"] == [0.02, 0.002, 0.01]
    with pytest.raises(ProjectError, match="no body named 'plat'.*did you mean 'plate'"):
        current_value(raw, base, parse_path("bodies.plat.velocity", "k"), "k")


def test_current_value_uses_resolved_defaults():
    base = parse_project(BASE)
    assert current_value(BASE, base, ("smoothingLength",), "k") == 0.002   # 2 x sample distance
    assert current_value(BASE, base, ("youngsModulusTable", "Steel"), "k") == \
        base.materials["Steel"].youngsModulus
    assert current_value(BASE, base, ("floorPosition", 1), "k") == -0.001


# --- combinations ------------------------------------------------------------------------------

class P:
    def __init__(self, values):
        self.values = values


def test_product_and_zip():
    a, b = P([1, 2]), P(["x", "y", "z"])
    prod = combinations([a, b], "product")
    assert prod == [[1, "x"], [1, "y"], [1, "z"], [2, "x"], [2, "y"], [2, "z"]]
    assert combinations([P([1, 2, 3]), b], "zip") == [[1, "x"], [2, "y"], [3, "z"]]


def test_folder_names_are_safe_and_carry_the_hash():
    digest = run_hash({"a": 1})
    name = folder_name(["bodies[0].velocity", "blockMaterial"], [[0, -1.5], "Steel"], digest)
    assert "/" not in name and " " not in name
    assert name.endswith("-" + digest[:10])
    assert run_hash({"b": [1, 2], "a": 1}) == run_hash({"a": 1, "b": [1, 2]})   # sorted keys
    long = folder_name(["smoothingLength"] * 20, [0.001] * 20, digest)
    assert len(long) <= 80 + 11


# --- sweep files -------------------------------------------------------------------------------

def test_plain_form(tmp_path):
    sweep = load_sweep(write(tmp_path, {"project": "base.json", "maxSimulationTime": 1e-3,
                                        "parameters": {"gravityTable.Steel": [0.0, 9.81, 20],
                                                       "stepTime": [1e-5, 2e-5]}}))
    assert sweep.keys == ["gravityTable.Steel", "stepTime"]
    assert sweep.project_path == tmp_path / "base.json"
    runs = plan_runs(sweep)
    assert len(runs) == 6
    assert [r.values for r in runs[:2]] == [[0.0, 1e-5], [0.0, 2e-5]]
    spec = parse_project(runs[3].project)
    assert spec.materials["Steel"].gravity == 9.81 and spec["stepTime"] == 2e-5
    assert spec["maxSimulationTime"] == 1e-3
    assert len({r.hash for r in runs}) == 6


def test_seed_form_top_level_with_search_value(tmp_path):
    """User guide section 5: key, searchForValue, valueList, valueDelimiter."""
    base = dict(BASE, smoothingLength=0.034422, blockDimensions=[0.1, 0.1, 0.1],
                sampleDistanceTable=[{"material": "Steel", "value": 0.02},
                                     {"material": "Floor", "value": 0.001}])
    sweep = load_sweep(write(tmp_path, {"project": "base.json", "key": "smoothingLength",
                                        "searchForValue": 0.034422,
                                        "valueList": "0.03, 0.04, 0.05",
                                        "valueDelimiter": ","}, base=base))
    assert sweep.parameters[0].values == [0.03, 0.04, 0.05]
    assert [parse_project(r.project)["smoothingLength"] for r in plan_runs(sweep)] == \
        [0.03, 0.04, 0.05]


def test_entry_list_form_zip_with_strings_and_delimiter(tmp_path):
    sweep = load_sweep(write(tmp_path, {
        "project": str(tmp_path / "base.json"), "combine": "zip",
        "parameters": [
            {"key": "blockMaterial", "valueList": "Steel; Aluminium", "valueDelimiter": ";"},
            {"key": "blockPosition[1]", "searchForValue": 0.01, "values": [0.01, 0.02]}]}))
    runs = plan_runs(sweep)
    assert [r.values for r in runs] == [["Steel", 0.01], ["Aluminium", 0.02]]
    assert parse_project(runs[1].project)["blockMaterial"] == "Aluminium"


def test_generate_only_writes_project_files_that_hash_back(tmp_path, capsys):
    path = write(tmp_path, {"project": "base.json", "screenshotIntervall": 50,
                            "parameters": {"youngsModulusTable.Steel": [1e11, 2e11]}})
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--generate-only"]) == 0
    assert "wrote 2 project files" in capsys.readouterr().out
    plan = json.loads((out / "sweep.json").read_text())
    assert [r["values"] for r in plan["runs"]] == [[1e11], [2e11]]
    for r in plan["runs"]:
        folder = out / r["folder"]
        assert sorted(p.name for p in folder.iterdir()) == ["project.json"]
        spec = load_project(folder / "project.json")
        assert spec.materials["Steel"].youngsModulus == r["values"][0]
        assert spec["screenshotIntervall"] == 50
        assert run_hash(spec.to_dict()) == r["hash"]      # a run is found again by its hash
    assert not (out / "summary.csv").exists()
    # planning again rewrites nothing
    mtimes = {p: p.stat().st_mtime_ns for p in out.glob("runs/*/project.json")}
    write_plan(load_sweep(path), plan_runs(load_sweep(path)), out)
    assert mtimes == {p: p.stat().st_mtime_ns for p in out.glob("runs/*/project.json")}


@pytest.mark.parametrize("sweep, key, message", [
    ('{"project": "base.json",, }', None, "malformed JSON at line 1"),
    ('[1, 2]', None, "a sweep file must hold a JSON object"),
    ({"project": "base.json", "paramters": {}}, "paramters", "did you mean 'parameters'"),
    ({"parameters": {"stepTime": [1e-5]}}, "project", "missing: the base project"),
    ({"project": "nope.json", "parameters": {"stepTime": [1e-5]}}, "project",
     "does not exist"),
    ({"project": "base.json"}, "parameters", "missing: the swept keys"),
    ({"project": "base.json", "parameters": {"youngsModulsTable.Steel": [1]}},
     "parameters.youngsModulsTable.Steel", "did you mean 'youngsModulusTable'"),
    ({"project": "base.json", "parameters": {"youngsModulusTable.Copper": [1]}},
     "parameters.youngsModulusTable.Copper", "not used by the base project"),
    ({"project": "base.json", "parameters": {"stepTime": 1e-5}}, "parameters.stepTime",
     "expected a list of values"),
    ({"project": "base.json", "parameters": {"stepTime": []}}, "parameters.stepTime",
     "the value list is empty"),
    ({"project": "base.json", "parameters": [{"key": "stepTime", "valus": [1]}]},
     "parameters[0].valus", "did you mean 'values'"),
    ({"project": "base.json", "parameters": [{"values": [1]}]}, "parameters[0]",
     "missing 'key'"),
    ({"project": "base.json", "key": "stepTime", "valueList": "1e-5,,2e-5"}, "valueList",
     "empty item"),
    ({"project": "base.json", "key": "stepTime", "searchForValue": 3e-5,
      "valueList": "1e-5"}, "searchForValue", "does not match the base project's value 1e-05"),
    ({"project": "base.json", "combine": "prodcut", "parameters": {"stepTime": [1e-5]}},
     "combine", "did you mean 'product'"),
    ({"project": "base.json", "combine": "zip",
      "parameters": {"stepTime": [1e-5, 2e-5], "dryFriction": [0.1]}},
     "parameters.dryFriction", "one length"),
    ({"project": "base.json", "maxSimulationTime": -1, "parameters": {"stepTime": [1e-5]}},
     "maxSimulationTime", "greater than zero"),
    ({"project": "base.json", "maxSimulationTime": 1e-3,
      "parameters": {"maxSimulationTime": [1e-3]}}, "maxSimulationTime", "both swept and set"),
    ({"project": "base.json", "metric": "max_displacment", "parameters": {"stepTime": [1e-5]}},
     "metric", "did you mean 'max_displacement'"),
    ({"project": "base.json", "plotAgainst": "dryFriction",
      "parameters": {"stepTime": [1e-5]}}, "plotAgainst", "not a swept key"),
    ({"project": "base.json", "parameters": {"stepTime": [1e-5],
                                             "sampleDistanceTable.Steel": [1.0]}},
     None, "run 0 (stepTime=1e-05,sampleDistanceTable.Steel=1.0): sampleDistanceTable"),
    ({"project": "base.json", "parameters": {"stepTime": [1e-5, "fast"]}},
     None, "run 1 (stepTime=fast): stepTime: expected a number"),
    ({"project": "base.json", "parameters": {"dryFriction": [1, 1.0]}}, "parameters.dryFriction",
     "runs 0 and 1 (dryFriction=1.0) are the same project"),
])
def test_malformed_sweep_files_get_clear_errors(tmp_path, sweep, key, message):
    path = write(tmp_path, sweep)
    with pytest.raises(ProjectError) as err:
        plan_runs(load_sweep(path))
    text = str(err.value)
    assert text.startswith(str(path) + ": "), text
    if key:
        assert text.startswith(f"{path}: {key}: "), text
    assert message in text, text


def test_cli_reports_a_malformed_sweep_with_exit_code_2(tmp_path, capsys):
    path = write(tmp_path, {"project": "base.json", "parameters": {"stepTme": [1e-5]}})
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.strip() == (f"chipsim: error: {path}: parameters.stepTme: unknown key "
                           f"'stepTme' (did you mean 'stepTime'?)")
    assert not (tmp_path / "out").exists()


def test_base_project_errors_name_the_project_file(tmp_path):
    path = write(tmp_path, {"project": "base.json", "parameters": {"stepTime": [1e-5]}},
                 base=dict(BASE, blockMaterial="Steal"))
    with pytest.raises(ProjectError, match=r"base\.json: blockMaterial: unknown material"):
        load_sweep(path)


# --- summary -----------------------------------------------------------------------------------

def test_summary_rows_and_plot_from_results(tmp_path):
    from chipsim.batch.summary import metric_unit, plot_summary, read_summary, write_summary
    from chipsim.batch.sweep import PlannedRun
    keys = ["stepTime", "blockMaterial"]
    combos = [(1e-7, "Steel"), (1e-6, "Steel"), (1e-7, "Copper"), (1e-6, "Copper")]
    runs = [PlannedRun(i, list(c), "", f"run{i}", f"h{i}", {}) for i, c in enumerate(combos)]
    results = [
        {"status": "ok", "stable": True, "max_displacement": 1e-5, "steps": 10,
         "energy_final": {"total": 2.0, "kinetic": 1.0, "plastic": 0.5},
         "tool_force_mean": [1.0, -2.0, 0.0]},
        {"status": "unstable", "stable": False, "max_displacement": None,
         "reason": "non-finite positions"},
        {"status": "ok", "stable": True, "max_displacement": 2e-5},
        None,
    ]
    write_summary(tmp_path / "summary.csv", keys, runs, results)
    rows = read_summary(tmp_path / "summary.csv")
    assert [r["index"] for r in rows] == ["0", "1", "2", "3"]
    assert [r["status"] for r in rows] == ["ok", "unstable", "ok", "not run"]
    assert [r["blockMaterial"] for r in rows] == ["Steel", "Steel", "Copper", "Copper"]
    assert float(rows[0]["stepTime"]) == 1e-7 and rows[0]["stable"] == "True"
    assert rows[0]["energy_plastic_final"] == "0.5"      # a component another solver adds
    assert rows[0]["tool_force_y_mean"] == "-2.0" and rows[2]["tool_force_y_mean"] == ""
    assert rows[1]["max_displacement"] == "" and rows[1]["reason"] == "non-finite positions"
    assert metric_unit("energy_kinetic", 2) == "J/m" and metric_unit("tool_force_peak") == "N"
    png = plot_summary(tmp_path / "summary.png", keys, runs, results, "max_displacement",
                       "stepTime")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    png = plot_summary(tmp_path / "by_material.png", keys, runs, results, "max_displacement",
                       "blockMaterial")
    assert png.stat().st_size > 10_000
