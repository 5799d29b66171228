#!/bin/sh
# bench/tasks.sh end to end on a small grid: every cell runs, the CSV has one ok row per
# cell with numbers in it, the task's repetitions are counted, a condition reaches the
# recording (the magnet changes the bytes, not the truth), each sensor setup reaches the
# tracker (--pron estimate and --pron fixed give different estimates of one recording), and
# the README's tables and the bar counts are printed.
# usage: tests/tasks_bench.sh SOURCE_ROOT BUILD_ROOT
set -u
SRC=$1 BUILD=$2
W=$(mktemp -d "${TMPDIR:-/tmp}/tasks-bench.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT INT TERM
fail() { echo "tasks_bench: $*" >&2; exit 1; }
TASKS=key CONDITIONS="nominal magnet" SENSORS="1 2 1e 1f" DURATION=20 JOBS=1 \
    sh "$SRC/bench/tasks.sh" "$BUILD" "$W" >"$W/out.md" || fail "tasks.sh exited $?"
[ "$(grep -c '^key,' "$W/tasks.csv")" -eq 8 ] || fail "expected 8 rows: $(cat "$W/tasks.csv")"
awk -F, 'NR > 1 && !($10 == "ok" && $4 + 0 > 0 && $4 + 0 < 2 && $5 + 0 > 0 && $6 + 0 >= 0 && $9 + 0 >= 1) { bad++ }
    END { exit bad ? 1 : 0 }' "$W/tasks.csv" || fail "bad row in $(cat "$W/tasks.csv")"
grep -q '^| key | 2 | nominal |' "$W/out.md" && fail "the nominal table has a condition column"
grep -q '^| key | 1, estimate | [0-9.]* | [0-9.]* |' "$W/out.md" || fail "no nominal row for key / 1, estimate"
for t in 'Mean wrist error (cm)' 'Mean elbow error (cm)' 'Elbow-flexion RMS (deg)' \
    'Forearm-rotation RMS (deg)' "Drift: the wrist's last 20 s / its mean"; do
    grep -q "^$t by condition:" "$W/out.md" || fail "no matrix '$t'"
done
grep -q '^| key | 2 | [0-9.]* | [0-9.]* |$' "$W/out.md" || fail "no matrix row for key / 2"
grep -q '^| two sensors: wrist ≤ 1 cm.* | - | [0-9]*/1 | - | - |$' "$W/out.md" || fail "no two-sensor bar count"
grep -q '^Measured at commit ' "$W/out.md" || fail "no commit line"
cmp -s "$W/key-1-nominal.xbus" "$W/key-1-magnet.xbus" && fail "the magnet did not reach the recording"
cmp -s "$W/key-1-nominal.truth.csv" "$W/key-1-magnet.truth.csv" || fail "the magnet changed the truth"
cmp -s "$W/key-1e-nominal.xbus" "$W/key-1f-nominal.xbus" || fail "one recording differs between 1e and 1f"
cmp -s "$W/key-1e-nominal.est.csv" "$W/key-1f-nominal.est.csv" && fail "--pron estimate and fixed gave one estimate"
echo "tasks_bench: ok"
