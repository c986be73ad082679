#!/usr/bin/env bash
# Print the folder of the ROS 2 command-line tools' sources (ros2 run/launch/lifecycle...,
# which have no wheels), or nothing when this machine has none; exit 0 either way.
#
# The one place that says where it is, first match wins:
#   1. ISCM_ROS2_CLI, when set (an explicit choice: nothing else is tried);
#   2. ../shared/ros2_cli beside the repository (as CI lays a fresh clone);
#   3. ../shared/ros2_cli beside the main checkout, for a git worktree elsewhere;
#   4. /work/shared/ros2_cli (the development machines' shared folder).
# scripts/setup_venv.sh installs from it; test/ros2_cli.py runs or skips by it.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
candidates=()
if [ -n "${ISCM_ROS2_CLI:-}" ]; then
    candidates=("$ISCM_ROS2_CLI")
else
    candidates=("$ROOT/../shared/ros2_cli")
    common="$(git -C "$ROOT" rev-parse --path-format=absolute --git-common-dir 2>/dev/null \
              || true)"
    [ -n "$common" ] && candidates+=("$(dirname "$common")/../shared/ros2_cli")
    candidates+=("/work/shared/ros2_cli")
fi
for dir in "${candidates[@]}"; do
    if [ -f "$dir/install.sh" ] && [ -f "$dir/VERSION" ]; then
        (cd "$dir" && pwd)
        exit 0
    fi
done
