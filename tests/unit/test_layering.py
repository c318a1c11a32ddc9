"""The core packages stay free of Qt and OpenGL (DESIGN.md, style rule 7)."""

import subprocess
import sys

CORE = ["chipsim.project", "chipsim.generator.scenes", "chipsim.neighbors", "chipsim.solvers.base",
        "chipsim.simulation", "chipsim.io.hdf5_state", "chipsim.io.vtk", "chipsim.cli"]


def test_core_imports_no_gui_library():
    code = ("import sys\n" + "".join(f"import {m}\n" for m in CORE) +
            "bad = [m for m in sys.modules if m.split('.')[0] in ('PySide6', 'OpenGL')]\n"
            "print(','.join(bad))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == ""
