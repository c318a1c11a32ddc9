#!/usr/bin/env bash
# Set up everything ChipSim needs on a fresh Debian machine with only Python, then run a job.
#   bash dev.sh demo   - the desktop application on the default project (a short cut); without a
#                        display the same run headless, with frames and a screenshot
#   bash dev.sh test   - run the whole test suite (GUI tests in a real X server under Xvfb)
#   bash dev.sh lint   - ruff (configuration in pyproject.toml)
#   bash dev.sh setup  - only the set-up below
# It installs what is missing: the Debian packages the GUI and its tests need (as root or with
# sudo), a virtual environment in .venv and the Python packages of pyproject.toml (.[test]: the
# core and every extra). With CHIPSIM_REQUIRE_GUI=1 (CI) a missing GUI set-up is an error, not
# a reason to skip the GUI tests.
set -euo pipefail
cd "$(dirname "$0")"

DEBIAN_PACKAGES="xvfb xauth libxcb-cursor0 libxkbcommon-x11-0 libxcb-icccm4 libxcb-keysyms1
libxcb-image0 libxcb-render-util0 libxcb-xinerama0 libxcb-shape0 libgl1 libegl1 libgl1-mesa-dri
libglib2.0-0 libfontconfig1 libdbus-1-3"
PYTHON=${PYTHON:-python3}

say() { printf '[dev.sh] %s\n' "$*" >&2; }

# without the GUI set-up: an error under CHIPSIM_REQUIRE_GUI=1, else a warning
gui_missing() {
    if [ "${CHIPSIM_REQUIRE_GUI:-0}" = "1" ]; then
        say "error: $* (CHIPSIM_REQUIRE_GUI=1: the GUI tests must run)"
        exit 1
    fi
    say "$*: the GUI tests will be skipped"
}

install_debian_packages() {
    local missing=() p
    if ! command -v dpkg >/dev/null 2>&1; then
        say "not a Debian system: skipping system packages"
        return 0
    fi
    for p in $DEBIAN_PACKAGES; do
        dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
    done
    if ! "$PYTHON" -c 'import ensurepip, venv' >/dev/null 2>&1; then
        missing+=("python3-venv")
    fi
    [ ${#missing[@]} -eq 0 ] && return 0
    local sudo=""
    if [ "$(id -u)" -ne 0 ]; then
        if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
            gui_missing "cannot install ${missing[*]} (not root, no sudo)"
            return 0
        fi
    fi
    say "installing Debian packages: ${missing[*]}"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

setup_python() {
    if [ ! -x .venv/bin/python ]; then
        say "creating the virtual environment .venv"
        "$PYTHON" -m venv .venv
    fi
    # reinstall only when pyproject.toml changed
    local stamp=.venv/.chipsim-installed want
    want=$(sha256sum pyproject.toml | cut -d' ' -f1)
    if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
        say "installing Python packages into .venv"
        .venv/bin/python -m pip install -q --upgrade pip
        .venv/bin/python -m pip install -q -e ".[test]"
        echo "$want" > "$stamp"
    fi
}

case "${1:-}" in
    demo)
        # with a display: the desktop application on the default project (a short AISI 1045
        # cut); without one (or CHIPSIM_DEMO_HEADLESS=1): the same project headless, with its
        # frames, states and a screenshot (the last frame) in out/default
        install_debian_packages
        setup_python
        shift
        if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ] && [ "${CHIPSIM_DEMO_HEADLESS:-0}" != "1" ] \
                && .venv/bin/python -c 'import PySide6.QtWidgets, OpenGL' >/dev/null 2>&1; then
            .venv/bin/chipsim gui projects/default.json "$@"
        else
            .venv/bin/chipsim run projects/default.json --out out/default "$@"
            last=$(ls out/default/frames/frame_*.png 2>/dev/null | tail -n 1 || true)
            if [ -n "$last" ]; then
                cp "$last" out/default/screenshot.png
                say "screenshot: out/default/screenshot.png; replay the run: chipsim gui out/default"
            fi
        fi
        ;;
    test)
        install_debian_packages
        setup_python
        shift
        if command -v xvfb-run >/dev/null 2>&1; then
            xvfb-run -a -s "-screen 0 1280x1024x24" .venv/bin/python -m pytest "$@"
        else
            gui_missing "no xvfb-run"
            .venv/bin/python -m pytest "$@"
        fi
        ;;
    setup)
        install_debian_packages
        setup_python
        ;;
    lint)
        setup_python
        .venv/bin/ruff check .
        ;;
    *)
        echo "usage: bash dev.sh demo | test [pytest arguments] | lint | setup" >&2
        exit 2
        ;;
esac
