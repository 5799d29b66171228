#!/bin/sh
# Method 2's correction (lib/correction.c) end to end: on one-sensor functional tasks with
# the forearm rotating (armtrack-sim, 60 s, --pron estimate) method 2 must be within an
# absolute bound AND at least GAIN cm better than method 3 (the elbow filter alone), so the
# test fails when the correction changes nothing or makes things worse. Checked by hand to
# FAIL with the seeding removed (lib/correction.c: the LM step skipped, the search started
# at the filter's estimate; the same as --seed-iterations 0, which is checked here too): the
# measured values are in the comments, "method 2 vs method 3 -> no LM".
# Removing the annealing does not fail it: in windows the chain explains the annealer finds
# no better mode than the seed (README "Method 2 against the estimator").
# Seeds are not those of bench/tasks.sh (101-109), which reports the README's figures.
# usage: correction_cli.sh SIM DUMP EVAL
set -u
SIM=${1:?usage: correction_cli.sh SIM DUMP EVAL}
DUMP=${2:?}
EVAL=${3:?}
W=$(mktemp -d "${TMPDIR:-/tmp}/correction_cli.XXXXXX") || exit 1
trap 'rm -rf "$W"' EXIT INT TERM
fails=0
checks=0
jget() { grep "^  \"$2\":" "$1" | tr ',{}' '\n\n\n' | sed -n "s/^ *\"$3\": *\(.*\)$/\1/p" | head -n 1; }
# wrist NAME METHOD [ARGS]: mean wrist error (m) of method METHOD on trial NAME, or ""
wrist() {
    out=$W/$1-$2$(echo "${3:-}" | tr -c 'a-z0-9\n' _)
    # shellcheck disable=SC2086
    "$DUMP" --file "$W/$1.xbus" --method "$2" --pron estimate ${3:-} >"$out.csv" 2>"$out.err" &&
        "$EVAL" --estimate "$out.csv" --truth "$W/$1.truth.csv" --skip 3 --format json \
            >"$out.json" 2>"$out.eerr" && jget "$out.json" wrist mean_m
}
# case NAME "SIM ARGS" MAX_CM GAIN_CM SEED_GAIN_CM: method 2 within MAX_CM, better by GAIN_CM
# than method 3 and by SEED_GAIN_CM than method 2 with its seeding off (--seed-iterations 0)
case_() {
    # shellcheck disable=SC2086
    if ! "$SIM" $2 --output "$W/$1.xbus" --truth "$W/$1.truth.csv" 2>"$W/$1.sim.err"; then
        echo "FAIL $1: armtrack-sim: $(cat "$W/$1.sim.err")" >&2
        fails=$((fails + 1))
        return
    fi
    m3=$(wrist "$1" chain)
    m2=$(wrist "$1" annealed)
    m2s=$(wrist "$1" annealed "--seed-iterations 0")
    if awk -v a="$m2" -v c="$m3" -v n="$m2s" -v m="$3" -v g="$4" -v gs="$5" 'BEGIN {
        if (a == "" || c == "" || n == "" || a != a + 0 || c != c + 0 || n != n + 0) exit 1
        exit !(a * 100 <= m && (c - a) * 100 >= g && (n - a) * 100 >= gs) }'; then
        checks=$((checks + 1))
        echo "ok   $1: method 2 $(awk -v a="$m2" 'BEGIN { printf "%.2f", a * 100 }') cm <= $3; method 3 $(awk -v a="$m3" 'BEGIN { printf "%.2f", a * 100 }'), seeding off $(awk -v a="$m2s" 'BEGIN { printf "%.2f", a * 100 }') cm (worse by >= $4, $5)"
    else
        echo "FAIL $1: method 2 '$m2' m (want <= $3 cm), method 3 '$m3' m, seeding off '$m2s' m (want worse by >= $4, $5 cm)" >&2
        fails=$((fails + 1))
    fi
}
# drink: 7.71 vs 8.63 -> no LM 8.07 before the elbow filter relaxed the elbow at rests;
# 6.35 vs 6.80 -> no LM 6.97 with it
case_ drink "--pattern drink --duration 60 --seed 701" 8.2 0.3 0.2
case_ comb "--pattern comb --duration 60 --seed 704" 12.5 1.5 0.5    # 11.78 vs 14.18 -> no LM 12.71
echo "correction_cli: $checks checks passed, $fails failed"
[ "$fails" -eq 0 ]
