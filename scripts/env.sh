# shellcheck shell=bash
# Source me (". scripts/env.sh") after scripts/setup_venv.sh: puts the
# repo's .venv on PATH and on AMENT_PREFIX_PATH (the venv is an ament
# prefix: the ROS wheels install share/ament_index there).

_iscm_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export ISCM_VENV="${ISCM_VENV:-$_iscm_root/.venv}"
export VIRTUAL_ENV="$ISCM_VENV"

_iscm_prepend() {  # _iscm_prepend VAR DIR: put DIR first in VAR unless present
    local cur="${!1:-}"
    case ":$cur:" in
        *":$2:"*) ;;
        *) export "$1=$2${cur:+:$cur}" ;;
    esac
}
_iscm_prepend AMENT_PREFIX_PATH "$ISCM_VENV"
_iscm_prepend PATH "$ISCM_VENV/bin"
unset -f _iscm_prepend
unset _iscm_root

# Keep DDS discovery on this machine (no multicast off the host).
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
