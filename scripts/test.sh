#!/usr/bin/env bash
# Set up the venv and run the test suite: scripts/test.sh [pytest args...]
# Runs test/ unless the arguments name test paths themselves
# (e.g. scripts/test.sh test/test_flake8.py -q).
# Runs in ISCM_TEST_WORKERS parallel processes (pytest-xdist, default 2; each worker
# on its own share of the DDS domain ids, test/support/helpers.py) unless the
# arguments say how (-n N, --numprocesses, -p no:xdist); ISCM_TEST_WORKERS=0 runs serially.
# Exit code is pytest's, except that "no tests collected" (5) is reported
# as an error: a suite that collects nothing is a bug.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup_venv.sh"
# shellcheck source=scripts/env.sh
. "$ROOT/scripts/env.sh"
cd "$ROOT"

targets=(test/)
# loadgroup: the tests of one xdist_group (a module's shared build) go to one worker.
workers=(-n "${ISCM_TEST_WORKERS:-2}" --dist loadgroup)
for arg in "$@"; do
    case "$arg" in
        -n | -n* | --numprocesses* | no:xdist) workers=() ;;
        -*) ;;
        *) if [ -e "${arg%%::*}" ]; then targets=(); fi ;;
    esac
done

rc=0
"$ISCM_VENV/bin/python" -m pytest "${workers[@]}" "${targets[@]}" "$@" || rc=$?
if [ "$rc" -eq 5 ]; then
    echo "test.sh: error: pytest collected no tests (exit 5); failing" >&2
fi
exit "$rc"
