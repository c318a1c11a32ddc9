"""GUI tests: a real window in a real X server (Xvfb) with Mesa's OpenGL, no mocks.

``bash dev.sh test`` runs pytest under ``xvfb-run``. Without an X display, or when Qt cannot make
an OpenGL context there, every test in this folder is skipped with the reason; with
``CHIPSIM_REQUIRE_GUI=1`` (set by ``.ci/run``) the run fails instead, so CI cannot pass with the
GUI tests skipped. The check runs
in a subprocess, because a Qt that finds no display aborts the process instead of raising.
Tests that need only EGL (offscreen frames without X) check for EGL separately (``egl_ok``).
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]

_PROBE_GL = """
from PySide6.QtGui import QGuiApplication, QOffscreenSurface, QOpenGLContext
app = QGuiApplication([])
ctx = QOpenGLContext()
ok = ctx.create()
surface = QOffscreenSurface()
surface.setFormat(ctx.format())
surface.create()
ok = ok and ctx.makeCurrent(surface)
print("GL-OK" if ok else "NO-GL", app.platformName())
"""

_PROBE_EGL = """
from chipsim.render.offscreen import EGLContext
c = EGLContext(16, 16)
print("EGL-OK", c.platform)
"""


def _probe(code: str, env=None) -> tuple[bool, str]:
    try:
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           timeout=60, cwd=ROOT, env=env)
    except subprocess.TimeoutExpired:
        return False, "timed out"
    out = (r.stdout + r.stderr).strip()
    last = out.splitlines()[-1] if out else f"rc {r.returncode}"
    return r.returncode == 0 and "OK" in r.stdout, last


@functools.lru_cache(maxsize=1)
def display_gl() -> tuple[bool, str]:
    """(usable, reason) for a Qt window with an OpenGL context."""
    platform = os.environ.get("QT_QPA_PLATFORM", "")
    if platform.startswith(("offscreen", "minimal")):
        return False, f"QT_QPA_PLATFORM={platform} has no OpenGL (unset it, run under xvfb-run)"
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return False, ("no X display: run the GUI tests under xvfb-run "
                       "(`bash dev.sh test` does), see DESIGN.md 'GUI under test'")
    ok, detail = _probe(_PROBE_GL)
    return ok, "" if ok else f"no OpenGL context from Qt on this display ({detail})"


@functools.lru_cache(maxsize=1)
def egl_ok() -> tuple[bool, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "PYOPENGL_PLATFORM")}
    ok, detail = _probe(_PROBE_EGL, env)
    return ok, "" if ok else f"no EGL OpenGL context for offscreen frames ({detail})"


def pytest_configure(config):
    config.addinivalue_line("markers", "gui: needs a display with OpenGL (Xvfb in CI)")
    config.addinivalue_line("markers", "egl: needs EGL offscreen OpenGL (no display needed)")


#: environment variable: "1" makes a GUI test that cannot run an error instead of a skip
REQUIRE_GUI = "CHIPSIM_REQUIRE_GUI"


#: the session's QApplication, made at collection (``_session_application``)
_APP = None


def _session_application() -> None:
    """One QApplication for the whole run, made before any test runs. A test outside this
    folder that renders frames in-process (a sweep run, ``chipsim.render.offscreen``) makes a
    plain QGuiApplication when none exists, and Qt aborts when a QWidget is made on top of that
    later (``pytest tests/unit tests/gui`` died in the first window); pytest-qt's ``qapp``
    takes this one."""
    global _APP
    from PySide6.QtWidgets import QApplication
    _APP = QApplication.instance() or QApplication([])


def pytest_collection_modifyitems(config, items):
    mine = [it for it in items if HERE in Path(str(it.fspath)).resolve().parents]
    required = os.environ.get(REQUIRE_GUI) == "1"
    if any(it.get_closest_marker("egl") is None for it in mine) and display_gl()[0]:
        _session_application()
    for it in mine:
        if it.get_closest_marker("egl") is not None:
            ok, reason = egl_ok()
        else:
            it.add_marker(pytest.mark.gui)
            ok, reason = display_gl()
        if not ok and required:
            raise pytest.UsageError(f"{REQUIRE_GUI}=1 but the GUI tests cannot run: {reason}")
        if not ok:
            it.add_marker(pytest.mark.skip(reason=reason))


@pytest.fixture
def qsettings(tmp_path):
    """Window settings (recent files) in a temporary INI file, not the user's."""
    from PySide6.QtCore import QSettings
    return QSettings(str(tmp_path / "chipsim.ini"), QSettings.Format.IniFormat)


@pytest.fixture
def window(qtbot, qsettings):
    """The real main window, shown, with a short step batch; closed (thread joined) after."""
    from chipsim.gui.main_window import MainWindow
    win = MainWindow(renderer="auto", settings=qsettings, batch_seconds=0.02)
    win.view.setFixedSize(640, 480)
    qtbot.addWidget(win)
    win.show()
    qtbot.waitExposed(win)
    yield win
    win.close()


@pytest.fixture
def view(qtbot):
    """A 640 x 480 GL view with the modern (shader) renderer, shown and exposed."""
    from chipsim.gui.gl_widget import GLView
    v = GLView("modern")
    v.setFixedSize(640, 480)
    qtbot.addWidget(v)
    v.show()
    qtbot.waitExposed(v)
    return v
