#!/usr/bin/env bash
# Set up the venv and run the test suite: scripts/test.sh [pytest args...]
# Runs test/ unless the arguments name test paths themselves
# (e.g. scripts/test.sh test/test_flake8.py -q).
# Exit code is pytest's, except that "no tests collected" (5) is reported
# as an error: a suite that collects nothing is a bug.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup_venv.sh"
# shellcheck source=scripts/env.sh
. "$ROOT/scripts/env.sh"
cd "$ROOT"

targets=(test/)
for arg in "$@"; do
    case "$arg" in
        -*) ;;
        *) if [ -e "${arg%%::*}" ]; then targets=(); break; fi ;;
    esac
done

rc=0
"$ISCM_VENV/bin/python" -m pytest "${targets[@]}" "$@" || rc=$?
if [ "$rc" -eq 5 ]; then
    echo "test.sh: error: pytest collected no tests (exit 5); failing" >&2
fi
exit "$rc"
