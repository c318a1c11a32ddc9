"""Packaging: the version, the extras of pyproject.toml, shaders as package data."""

import subprocess
import sys
import tomllib
from importlib import resources
from pathlib import Path

import chipsim
from chipsim.extras import EXTRAS

ROOT = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_version_is_printed_and_in_the_changelog():
    r = subprocess.run([sys.executable, "-m", "chipsim", "--version"], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == f"chipsim {chipsim.__version__}"
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert f"\n## {chipsim.__version__}\n" in changelog
    # one source of the version: pyproject.toml reads chipsim.__version__
    assert "version" in PYPROJECT["project"]["dynamic"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"]["attr"] == "chipsim.__version__"


def _names(requirements):
    return {r.split(">")[0].split("=")[0].split("[")[0].split("<")[0].strip().lower()
            for r in requirements}


def test_core_is_the_headless_solver_and_extras_add_the_rest():
    project = PYPROJECT["project"]
    assert _names(project["dependencies"]) == {"numpy", "numba", "h5py", "meshio", "tqdm"}
    extras = project["optional-dependencies"]
    assert _names(extras["gui"]) == {"pyside6-essentials", "pyopengl"}
    assert _names(extras["sweep"]) == {"dask", "matplotlib"}
    assert _names(extras["plot"]) == {"matplotlib"}
    # every extra that chipsim.extras checks for exists, and [test] pulls in all of them
    assert set(EXTRAS) <= set(extras)
    test = extras["test"]
    assert "chipsim[gui,sweep,plot,video]" in test
    assert {"pytest", "pytest-timeout", "pytest-qt", "scipy", "ruff"} <= _names(test)


def test_numpy_floor_matches_the_code():
    # the tests use numpy 2 API (np.trapezoid); pyproject must not allow numpy 1.x
    deps = PYPROJECT["project"]["dependencies"]
    assert "numpy>=2.0" in deps and "numba>=0.60" in deps
    assert int(__import__("numpy").__version__.split(".")[0]) >= 2


def test_shaders_are_package_data():
    data = PYPROJECT["tool"]["setuptools"]["package-data"]
    assert data == {"chipsim.render": ["shaders/*.vert", "shaders/*.frag"]}
    folder = resources.files("chipsim.render").joinpath("shaders")
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["line.frag", "line.vert", "mesh.frag", "mesh.vert", "sprite.frag",
                     "sprite.vert"]
    assert not (ROOT / "shaders").exists()              # no second copy beside the package


def test_renderer_reads_the_shaders_through_importlib_resources(monkeypatch, tmp_path):
    from chipsim.render import gl_renderer
    monkeypatch.delenv("CHIPSIM_SHADERS", raising=False)
    assert "void main" in gl_renderer._read("sprite.frag")
    (tmp_path / "sprite.frag").write_text("// mine\nvoid main() {}\n")
    monkeypatch.setenv("CHIPSIM_SHADERS", str(tmp_path))
    assert gl_renderer._read("sprite.frag").startswith("// mine")
