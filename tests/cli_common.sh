# The common start of the end-to-end shell tests that take armtrack-sim, armtrack-dump and
# armtrack-eval (accuracy_cli.sh, calib_cli.sh, correction_cli.sh, onesensor_rest.sh,
# rate_cli.sh, start_cli.sh). Sourced, not run: `. "$(dirname "$0")/cli_common.sh"` with the
# caller's arguments SIM DUMP EVAL. Sets SIM, DUMP, EVAL, the work directory W (removed on
# exit), the counters fails and checks, and jget FILE OBJECT KEY, which reads one value of
# armtrack-eval's JSON (`"OBJECT": {... "KEY": value ...}` on one line).
# shellcheck shell=sh disable=SC2034
set -u
cli_name=$(basename "$0" .sh)
SIM=${1:?usage: $cli_name.sh SIM DUMP EVAL}
DUMP=${2:?}
EVAL=${3:?}
W=$(mktemp -d "${TMPDIR:-/tmp}/$cli_name.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT INT TERM
fails=0
checks=0
jget() { grep "^  \"$2\":" "$1" | tr ',{}' '\n\n\n' | sed -n "s/^ *\"$3\": *\(.*\)$/\1/p" | head -n 1; }
