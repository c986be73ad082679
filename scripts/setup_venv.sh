#!/usr/bin/env bash
# Create or refresh the development virtualenv <repo>/.venv.
#
# Idempotent and fast on a second run: the (slow) requirement install is
# skipped while a stamp matches a hash of requirements/*.txt, and the
# project's own install is redone only when one of its files changes.
#
# Environment: ISCM_PYTHON  interpreter used to create the venv (default: the
#                           newest python3.X of requirements/python-versions found)
#              ISCM_VENV    venv location (default <repo>/.venv)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${ISCM_VENV:-$ROOT/.venv}"

log() { echo "setup_venv: $*" >&2; }

# The Python versions the pinned wheels exist for (one "3.X" a line, oldest first).
mapfile -t SUPPORTED < <(grep -Eo '^[0-9]+\.[0-9]+' "$ROOT/requirements/python-versions")

# major.minor of interpreter $1, empty when it does not run (e.g. a pyenv shim
# of a version that is installed but not selected).
python_version() {
    "$1" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null || true
}

is_supported() {
    local v
    for v in "${SUPPORTED[@]}"; do [ "$v" = "$1" ] && return 0; done
    return 1
}

# The interpreter for a new venv: ISCM_PYTHON, else the newest supported python3.X.
choose_python() {
    local i
    if [ -n "${ISCM_PYTHON:-}" ]; then
        printf '%s' "$ISCM_PYTHON"
        return
    fi
    for ((i = ${#SUPPORTED[@]} - 1; i >= 0; i--)); do
        if [ -n "$(python_version "python${SUPPORTED[i]}")" ]; then
            printf '%s' "python${SUPPORTED[i]}"
            return
        fi
    done
}

# Keep an existing venv of a supported Python (and of ISCM_PYTHON's, when set).
venv_version="$(python_version "$VENV/bin/python")"
if [ -n "${ISCM_PYTHON:-}" ]; then
    wanted="$(python_version "$ISCM_PYTHON")"
else
    wanted="$venv_version"
fi
if [ -z "$venv_version" ] || [ "$wanted" != "$venv_version" ] \
        || ! is_supported "$venv_version"; then
    PYTHON="$(choose_python)"
    wanted="$(python_version "${PYTHON:-false}")"
    if [ -z "$PYTHON" ]; then
        log "error: no Python ${SUPPORTED[*]} found (python3.X on PATH); install one" \
            "or set ISCM_PYTHON"
        exit 1
    elif [ -z "$wanted" ]; then
        log "error: ISCM_PYTHON=$PYTHON does not run; need Python ${SUPPORTED[*]}"
        exit 1
    elif ! is_supported "$wanted"; then
        log "error: $PYTHON is Python $wanted: need Python ${SUPPORTED[*]}"
        exit 1
    fi
    log "creating $VENV with $PYTHON (Python $wanted)"
    rm -rf "$VENV"
    "$PYTHON" -m venv "$VENV"
fi
# Keep colcon's and ament's crawlers out of the venv.
touch "$VENV/COLCON_IGNORE" "$VENV/AMENT_IGNORE"

PIP=("$VENV/bin/python" -m pip --disable-pip-version-check --no-input)

# pip, minus the per-package notes this machine's extra file:// indexes emit
# for every name they do not carry.  pip's exit status is kept (pipefail).
pip_install() {
    "${PIP[@]}" install "$@" 2>&1 \
        | { grep -v 'is ignored: it is neither a file nor a directory' || true; }
}

# Hash of the given files (names and contents); missing files hash as absent.
hash_files() {
    local f
    for f in "$@"; do
        if [ -f "$f" ]; then
            printf '%s\n' "$f"
            sha256sum <"$f"
        fi
    done | sha256sum | cut -d' ' -f1
}

cd "$ROOT"

# 1. Third-party requirements (ROS wheels, test and build tools).
req_files=(requirements/ros.txt requirements/test.txt)
req_hash="$(hash_files "${req_files[@]}"; "$VENV/bin/python" -VV)"
req_stamp="$VENV/.iscm-requirements.stamp"
if [ "$(cat "$req_stamp" 2>/dev/null || true)" != "$req_hash" ]; then
    log "installing requirements (${req_files[*]})"
    pip_install --quiet -r requirements/ros.txt -r requirements/test.txt
    printf '%s' "$req_hash" >"$req_stamp"
    rm -f "$VENV/.iscm-project.stamp"
else
    log "requirements up to date"
fi

# 2. The project itself, installed as a regular (non-editable) package:
#    pip's editable modes install no data_files, so share/iscm_ros (config,
#    launch, package.xml) and the ament index marker would be missing.
#    It is built from a temporary copy so no build/ or *.egg-info lands in the
#    work tree, and redone whenever any installed file changes (hash below).
#    Tests run "python -m pytest" from the repo root, so they import the work
#    tree's iscm_ros anyway; the console scripts in $VENV/bin use this copy.
proj_items=(setup.py setup.cfg package.xml LICENSE resource iscm_ros config
            launch)
present=()
for item in "${proj_items[@]}"; do
    [ -e "$item" ] && present+=("$item")
done
mapfile -t proj_files < <(find "${present[@]}" -type f \
    ! -path '*/__pycache__/*' ! -name '*.pyc' | LC_ALL=C sort)
proj_hash="$(hash_files "${proj_files[@]}")"
proj_stamp="$VENV/.iscm-project.stamp"
if [ "$(cat "$proj_stamp" 2>/dev/null || true)" != "$proj_hash" ] \
        || [ ! -f "$VENV/share/ament_index/resource_index/packages/iscm_ros" ]; then
    log "installing iscm_ros"
    src="$(mktemp -d "${TMPDIR:-/tmp}/iscm_ros-src.XXXXXX")"
    trap 'rm -rf "$src"' EXIT
    cp -r "${present[@]}" "$src/"
    find "$src" -name __pycache__ -prune -exec rm -rf {} +
    # Remove stale data files so deleted config/launch files go away.
    rm -rf "$VENV/share/iscm_ros"
    # --use-pep517: without a pyproject.toml pip would run "setup.py install",
    # which honours setup.cfg install_scripts ($VENV/lib/iscm_ros, off PATH).
    pip_install --quiet --no-build-isolation --use-pep517 \
        --force-reinstall --no-deps "$src"
    printf '%s' "$proj_hash" >"$proj_stamp"
else
    log "iscm_ros install up to date"
fi
# `ros2 run iscm_ros EXE` and `ros2 pkg executables` look in <prefix>/lib/iscm_ros/, where
# colcon puts the console scripts; pip puts them in bin/: link each one there too.
"$VENV/bin/python" - "$VENV" <<'PY'
import importlib.metadata
import os
import shutil
import sys

lib = os.path.join(sys.argv[1], 'lib', 'iscm_ros')
shutil.rmtree(lib, ignore_errors=True)
os.makedirs(lib)
scripts = importlib.metadata.distribution('iscm_ros').entry_points.select(
    group='console_scripts')
for script in scripts:
    os.symlink(os.path.join('..', '..', 'bin', script.name), os.path.join(lib, script.name))
PY

# 3. The ROS 2 command-line tools (ros2 run/launch/topic/param/lifecycle..., launch,
#    launch_ros: no wheels) from their sources in ../shared/ros2_cli, when this machine
#    has that folder (scripts/ros2_cli_dir.sh says where).  Its install.sh is idempotent:
#    it keeps a stamp of the sources' VERSION in the venv and does nothing a second time.
ros2_cli="$(bash "$ROOT/scripts/ros2_cli_dir.sh")"
if [ -n "$ros2_cli" ]; then
    if [ "$(cat "$VENV/.ros2_cli_installed" 2>/dev/null || true)" \
            != "$(cat "$ros2_cli/VERSION")" ]; then
        log "installing the ros2 CLI tools from $ros2_cli"
    else
        log "ros2 CLI tools up to date"
    fi
    bash "$ros2_cli/install.sh" "$VENV" 2>&1 \
        | { grep -v 'is ignored: it is neither a file nor a directory' || true; }
else
    log "no ../shared/ros2_cli: ros2 CLI not installed (the tests that need it skip)"
fi
