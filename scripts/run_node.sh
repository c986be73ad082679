#!/usr/bin/env bash
# Run the ISCM node from the development venv with the repo's parameters.
# Extra arguments are appended after --ros-args, e.g.
#   scripts/run_node.sh -p publish_rate:=50.0
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup_venv.sh"
# shellcheck source=scripts/env.sh
. "$ROOT/scripts/env.sh"
cd "$ROOT"
exec iscm_node --ros-args --params-file "$ROOT/config/iscm.yaml" "$@"
