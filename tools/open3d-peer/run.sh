#!/usr/bin/env bash
# Open3D's decimations of the benchmark models, for
# `cargo bench -p meshwalk-simplify --bench versus_meshopt` (which `make bench` runs next).
#
# Usage: tools/open3d-peer/run.sh [OUT_DIR] [simplify.py options]   (see simplify.py --help)
#
# Makes a virtual environment in target/open3d-venv (OPEN3D_VENV overrides) with the
# pinned requirements.txt, installing only when that file changed since the last install,
# then runs simplify.py, which writes target/open3d-peer/ by default. Needs python3 with
# the venv module and the registry the first time (about 450 MB of wheels).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${OPEN3D_VENV:-$root/target/open3d-venv}"
python="${PYTHON:-python3}"
requirements="$here/requirements.txt"

fail() {
    echo "open3d-peer: $*" >&2
    exit 1
}

command -v "$python" >/dev/null ||
    fail "$python not found: install Python 3.10 or later (Debian: apt-get install python3 python3-venv)"

# Debian splits ensurepip out of the standard library into python3-venv; without it
# `python3 -m venv` stops half-way and leaves a venv with no pip in it.
if [ ! -x "$venv/bin/python" ]; then
    "$python" -c 'import venv, ensurepip' 2>/dev/null ||
        fail "$python has no venv/ensurepip module: install it (Debian: apt-get install python3-venv)"
    echo "open3d-peer: creating $venv"
    "$python" -m venv "$venv" || {
        rm -rf "$venv"
        fail "could not create a virtual environment in $venv"
    }
fi

# The stamp holds the hash of the requirements last installed, so a second run starts
# at once and a changed pin reinstalls.
stamp="$venv/.open3d-peer-requirements"
wanted="$(sha256sum "$requirements" | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$wanted" ]; then
    echo "open3d-peer: installing $requirements into $venv (about 450 MB the first time)"
    "$venv/bin/python" -m pip install --disable-pip-version-check --quiet -r "$requirements" ||
        fail "pip could not install $requirements (no network or no registry?)"
    echo "$wanted" >"$stamp"
fi

# Open3D's library links the system's GL, EGL and X11 libraries even when nothing is
# drawn; a bare server or container lacks them and the import fails on a missing .so.
if ! import_error="$("$venv/bin/python" -c 'import open3d' 2>&1)"; then
    echo "$import_error" | tail -n 3 >&2
    if echo "$import_error" | grep -q 'cannot open shared object file'; then
        fail "Open3D needs system libraries (Debian: apt-get install libgl1 libegl1 libx11-6 libusb-1.0-0 libudev1)"
    fi
    fail "open3d does not import in $venv"
fi

exec "$venv/bin/python" "$here/simplify.py" "$@"
