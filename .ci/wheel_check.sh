#!/usr/bin/env bash
# CI: does the package work when installed from its wheel, away from the checkout?
#
# Builds the wheel, installs it into a fresh virtual environment in a temporary folder outside
# the checkout, and runs it from there (so nothing can come from the source tree):
#   1. the core only (pip resolves numpy, numba, h5py, meshio, tqdm from the wheel's metadata):
#      chipsim --version, chipsim info, a short chipsim run; chipsim gui must name [gui];
#   2. then chipsim[gui]: one headless frame with the modern renderer (EGL offscreen), whose
#      pixels are checked: lit sprites need the shaders the wheel carries as package data.
# Needs .venv (bash dev.sh sets it up) for pip and the build; pip's cache keeps the installs
# short (about 20 s for both on the development machine).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PROJECT=$ROOT/projects/mca_cube_rest.json
WORK=$(mktemp -d "${TMPDIR:-/tmp}/chipsim-wheel.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
say() { printf '[wheel_check] %s\n' "$*" >&2; }
start=$SECONDS

say "building the wheel"
.venv/bin/python -m pip wheel -q --no-deps -w "$WORK/dist" "$ROOT" 2>&1 | grep -v "is ignored" || true
WHEEL=$(ls "$WORK"/dist/chipsim-*.whl)
.venv/bin/python - "$WHEEL" <<'PY'
import sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
shaders = sorted(n for n in names if n.startswith("chipsim/render/shaders/"))
want = [f"chipsim/render/shaders/{s}" for s in ("line.frag", "line.vert", "mesh.frag", "mesh.vert",
                                                "sprite.frag", "sprite.vert")]
assert shaders == want, f"the wheel's shaders: {shaders}"
meta = next(n for n in names if n.endswith(".dist-info/METADATA"))
text = zipfile.ZipFile(sys.argv[1]).read(meta).decode()
extras = sorted(l.split(":", 1)[1].strip() for l in text.splitlines() if l.startswith("Provides-Extra:"))
assert extras == ["gui", "plot", "sweep", "test", "video"], extras
print(f"[wheel_check] {sys.argv[1].rsplit('/', 1)[-1]}: {len(names)} files, shaders, extras {extras}", file=sys.stderr)
PY

say "fresh virtual environment, core only"
"${PYTHON:-python3}" -m venv "$WORK/venv"
VENV=$WORK/venv/bin
"$VENV/pip" install -q "$WHEEL" 2>&1 | grep -v "is ignored" || true
cd "$WORK"                                   # away from the checkout: chipsim must be the wheel's
"$VENV/python" -c "import chipsim, sys; assert chipsim.__file__.startswith('$WORK/venv/'), chipsim.__file__"
"$VENV/chipsim" --version
"$VENV/chipsim" info "$PROJECT" > info.txt
grep -q "^particles    4,380" info.txt || { cat info.txt; say "chipsim info: unexpected output"; exit 1; }
"$VENV/chipsim" run "$PROJECT" --steps 20 --out "$WORK/run" --quiet
test -f "$WORK/run/run.json" && test -f "$WORK/run/state_00000020.h5"
set +e
"$VENV/chipsim" gui "$PROJECT" 2> gui.err
rc=$?
set -e
if [ $rc -ne 2 ] || ! grep -q "install chipsim\[gui\]" gui.err || grep -q Traceback gui.err; then
    cat gui.err; say "chipsim gui without [gui]: expected exit code 2 and 'install chipsim[gui]'"; exit 1
fi

say "chipsim[gui]: one frame with the modern renderer"
"$VENV/pip" install -q "$WHEEL[gui]" 2>&1 | grep -v "is ignored" || true
env -u DISPLAY -u WAYLAND_DISPLAY "$VENV/chipsim" run "$PROJECT" --steps 1 --frames-every 1 \
    --renderer modern --frame-size 320x240 --out "$WORK/frames" --quiet > frames.txt
grep -q "(modern renderer" frames.txt || { cat frames.txt; say "no modern frame"; exit 1; }
env -u DISPLAY -u WAYLAND_DISPLAY "$VENV/python" - "$WORK/frames/frames/frame_00000001.png" <<'PY'
import sys
import numpy as np
from PySide6.QtGui import QImage
from chipsim.render.offscreen import from_qimage
img = from_qimage(QImage(sys.argv[1])).astype(int)
assert img.shape == (240, 320, 3), img.shape
view = img[:215, :200]                       # not the legend, not the info text
bg = np.round(np.array((0.11, 0.12, 0.14)) * 255).astype(int)
drawn = np.abs(view - bg).max(axis=2) > 3
share = drawn.mean()
shades = len(np.unique(view[drawn].reshape(-1, 3), axis=0))
# the cube and floor fill part of the view; lit pseudo-spheres give many shades of each colour
# (measured at this size: modern 2,242 colours, the legacy renderer's points 192)
assert 0.05 < share < 0.95, f"particles cover {share:.1%} of the view"
assert shades > 800, f"only {shades} colours: not the modern renderer's lit sprites"
print(f"[wheel_check] modern frame: particles cover {share:.0%} of the view, {shades} shades",
      file=sys.stderr)
PY
say "passed in $((SECONDS - start)) s"
