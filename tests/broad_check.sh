#!/bin/sh
# The orientation on the seven BROAD trials in ../shared/real-data/broad (real IMU data with
# optical truth, Laidig et al. 2021), with absolute bounds on what the README states: the
# free model with one set of defaults, scored by bench/broad_score (the dataset's metric).
# Skips (77) when the data are absent.
# usage: broad_check.sh ARMTRACK_DUMP BROAD_SCORE
set -u
DUMP=${1:?usage: broad_check.sh ARMTRACK_DUMP BROAD_SCORE}
SCORE=${2:?usage: broad_check.sh ARMTRACK_DUMP BROAD_SCORE}
data=${AT_SHARED_DIR:-../shared}/real-data/broad
if [ ! -f "$data/34_disturbed_attached_magnet_3cm.imu.csv" ]; then
    echo "broad_check: $data absent: skipped"
    exit 77
fi
W=$(mktemp -d "${TMPDIR:-/tmp}/broad_check.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT INT TERM
fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }
# le A B: A ≤ B
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }'; }
si=0 sh=0 sr=0 n=0
for imu in "$data"/*.imu.csv; do
    name=$(basename "$imu" .imu.csv)
    if ! "$DUMP" --imu-csv "$imu" --model free --gyro-timing interval --output "$W/x.csv" \
            2>"$W/err"; then
        fail "$name: armtrack-dump: $(tail -n 1 "$W/err")"
        continue
    fi
    # n incl head total pos1 pos2 pos5 transitions head9
    line=$("$SCORE" "$W/x.csv" "$data/$name.truth.csv") || { fail "$name: broad_score"; continue; }
    set -- $line
    echo "$name: inclination $2 deg, heading $3 deg, heading after alignment $9 deg"
    si=$(awk -v a="$si" -v b="$2" 'BEGIN { print a + b }')
    sh=$(awk -v a="$sh" -v b="$9" 'BEGIN { print a + b }')
    sr=$(awk -v a="$sr" -v b="$3" 'BEGIN { print a + b }')
    n=$((n + 1))
    # every trial: inclination within 2° and heading within 2.5° (after alignment); the
    # magnet trials as the issue asks: trial 34 within 1.8° either way
    le "$2" 2.0 || fail "$name: inclination $2 deg > 2.0"
    le "$9" 2.5 || fail "$name: heading after alignment $9 deg > 2.5"
    case $name in
    34_*)
        le "$3" 1.8 || fail "$name: heading $3 deg > 1.8"
        le "$9" 1.8 || fail "$name: heading after alignment $9 deg > 1.8" ;;
    28_*)
        le "$9" 1.6 || fail "$name: heading after alignment $9 deg > 1.6" ;;
    esac
done
[ "$n" -eq 7 ] || fail "$n trials scored, expected 7"
mi=$(awk -v a="$si" -v n="$n" 'BEGIN { printf "%.3f", a / n }')
mh=$(awk -v a="$sh" -v n="$n" 'BEGIN { printf "%.3f", a / n }')
mr=$(awk -v a="$sr" -v n="$n" 'BEGIN { printf "%.3f", a / n }')
echo "mean: inclination $mi deg, heading $mr deg, heading after alignment $mh deg"
le "$mi" 0.85 || fail "mean inclination $mi deg > 0.85"
# the issue's bar, on the heading as the dataset scores it (no alignment)
le "$mr" 1.5 || fail "mean heading $mr deg > 1.5"
le "$mh" 1.2 || fail "mean heading after alignment $mh deg > 1.2"
[ "$fails" -eq 0 ] || exit 1
echo "broad_check: all bounds hold"
