"""The import contract (DESIGN.md, style rule 7), checked on the source with ``ast``.

1. ``chipsim.solvers``, ``chipsim.generator``, ``chipsim.neighbors`` and ``chipsim.io`` import
   no Qt (PySide6), no OpenGL and nothing of ``chipsim.render`` or ``chipsim.gui``, directly or
   through other chipsim modules. Every import statement counts, also one inside a function
   (a lazy import is still a dependency), so this is stricter than importing the modules and
   looking at ``sys.modules`` (``test_layering.py`` does that as well).
2. ``chipsim.gui`` imports no kernels: no ``numba`` and no ``chipsim.solvers`` module whose name
   ends in ``kernels``. Only the GUI's own import statements count: the GUI runs simulations
   through ``chipsim.simulation``, which of course reaches the kernels.

The same as an import-linter "forbidden" contract, without the extra tool.
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "chipsim"
CORE = ("chipsim.solvers", "chipsim.generator", "chipsim.neighbors", "chipsim.io",
        "chipsim.geometry")
CORE_FORBIDDEN = ("PySide6", "OpenGL", "chipsim.render", "chipsim.gui")


def _module_files() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _module_files()


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


@cache
def direct_imports(module: str) -> frozenset[str]:
    """Every module ``module`` names in an import statement, anywhere in its source.

    ``from a.b import c`` counts as ``a.b.c`` when that is a chipsim module, else as ``a.b``;
    relative imports are resolved.
    """
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in MODULES else base)
    return frozenset(found)


def import_chains(start: str, forbidden) -> list[list[str]]:
    """Chains start -> ... -> X through chipsim modules, for every forbidden X reached."""
    chains, seen, todo = [], {start}, [[start]]
    while todo:
        chain = todo.pop()
        for name in sorted(direct_imports(chain[-1])):
            if any(_within(name, f) for f in forbidden):
                chains.append(chain + [name])
            elif name in MODULES and name not in seen and not any(
                    _within(name, f) for f in forbidden):
                seen.add(name)
                todo.append(chain + [name])
    return chains


def test_the_walker_sees_lazy_and_relative_imports():
    # chipsim.cli imports the GUI inside cmd_gui only; the walker must see that
    assert "chipsim.gui.main_window" in direct_imports("chipsim.cli")
    assert any(_within(n, "chipsim.solvers") for n in direct_imports("chipsim.simulation"))
    # a chain is found through an intermediate module
    assert import_chains("chipsim.cli", ("PySide6",))


@pytest.mark.parametrize("package", CORE)
def test_core_packages_import_no_qt_opengl_render_or_gui(package):
    modules = [m for m in MODULES if _within(m, package)]
    assert modules, package
    bad = [" -> ".join(c) for m in modules for c in import_chains(m, CORE_FORBIDDEN)]
    assert not bad, "forbidden imports:\n" + "\n".join(bad)


def test_gui_imports_no_kernels_and_no_numba():
    gui = [m for m in MODULES if _within(m, "chipsim.gui")]
    assert gui
    bad = []
    for m in gui:
        for name in direct_imports(m):
            if _within(name, "numba") or (_within(name, "chipsim.solvers")
                                          and name.rsplit(".", 1)[-1].endswith("kernels")):
                bad.append(f"{m} -> {name}")
    assert not bad, "the GUI imports kernels:\n" + "\n".join(bad)


def test_geometry_is_a_leaf_package():
    """``chipsim.geometry`` (CSG shapes and their JSON) imports nothing of ChipSim but itself
    and ``chipsim.errors``: the generator and the solvers both use it."""
    modules = [m for m in MODULES if _within(m, "chipsim.geometry")]
    assert "chipsim.geometry.shapes" in modules and "chipsim.geometry.csg_json" in modules
    bad = [f"{m} -> {name}" for m in modules for name in direct_imports(m)
           if _within(name, "chipsim") and not _within(name, "chipsim.geometry")
           and name not in ("chipsim", "chipsim.errors")]
    assert not bad, "chipsim.geometry is not a leaf:\n" + "\n".join(bad)


def test_solvers_import_nothing_of_the_generator():
    """The rigid surfaces come from the scene's bodies, not from re-planning the project:
    no solver module names ``chipsim.generator`` in an import statement (shapes come from
    ``chipsim.geometry``)."""
    modules = [m for m in MODULES if _within(m, "chipsim.solvers")]
    bad = [f"{m} -> {name}" for m in modules for name in direct_imports(m)
           if _within(name, "chipsim.generator")]
    assert not bad, "the solvers import the generator:\n" + "\n".join(bad)
