#!/bin/sh
# The one-sensor estimate must not improve when it is given fewer samples. A filter whose
# measurements and priors are weighted consistently with the sampling gains nothing from a
# lower rate or from dropped samples: it has less information, so its error may grow, but
# a clear improvement means a timing or weighting error that fewer samples hide. Before
# the fix (the elbow filter given the step's mean rate, dt/2 before the instant its
# velocity is valid, and a Jacobian sharing the innovation's gyro noise) these trials
# measured 100 Hz / 50 Hz / 40 % drops: seed 2 2.46 / 1.78 / 1.69 cm, seed 3 2.45 / 1.88 /
# 1.88 cm, seed 2 with ideal signals 1.68 / 1.30 / 1.15 cm; after: 2.05 / 2.12 / 2.06,
# 2.00 / 1.96 / 1.97, 1.79 / 1.77 / 1.74. Checks, per trial (forearm pattern, 60 s, one
# sensor, method 2): each mean wrist error at most 3 cm (the paper's acceptable accuracy),
# and at 50 Hz and with 40 % of the frames dropped at least the 100-Hz error less 0.25 cm
# (assumed: the scatter allowed between two samplings of one motion; the old code's gain
# was 0.38-0.77 cm). Seed 7, on which the cause was found, is not among them.
# usage: rate_cli.sh SIM DUMP EVAL
# shellcheck source=tests/cli_common.sh
. "$(dirname "$0")/cli_common.sh"
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
# mean wrist error (cm) of one trial: SEED NOISE SIM-OPTIONS...
err() {
    seed=$1 noise=$2
    shift 2
    "$SIM" --pattern forearm --duration 60 --seed "$seed" --noise "$noise" "$@" \
        --output "$W/r.xbus" --truth "$W/t.csv" 2>"$W/sim.txt" || { echo "sim failed" >&2; return 1; }
    "$DUMP" --file "$W/r.xbus" --output "$W/e.csv" 2>"$W/dump.txt" || { echo "dump failed" >&2; return 1; }
    "$EVAL" --skip 3 --truth "$W/t.csv" --estimate "$W/e.csv" | awk '$1 == "wrist" { print $3 }'
}
for trial in "2 default" "3 default" "2 off"; do
    set -- $trial
    seed=$1 noise=$2
    e100=$(err "$seed" "$noise" --rate 100) || { fail "seed $seed $noise: a tool failed"; continue; }
    e50=$(err "$seed" "$noise" --rate 50) || { fail "seed $seed $noise: a tool failed"; continue; }
    e40=$(err "$seed" "$noise" --drop-rate 0.4) || { fail "seed $seed $noise: a tool failed"; continue; }
    echo "seed $seed, noise $noise: wrist mean 100 Hz $e100, 50 Hz $e50, 40 % dropped $e40 cm"
    for v in "100 Hz:$e100" "50 Hz:$e50" "40 % dropped:$e40"; do
        awk -v e="${v#*:}" 'BEGIN { exit !(e != "" && e <= 3.0) }' ||
            fail "seed $seed $noise, ${v%%:*}: wrist mean '${v#*:}' cm > 3"
    done
    awk -v a="$e50" -v b="$e100" 'BEGIN { exit !(a >= b - 0.25) }' ||
        fail "seed $seed $noise: 50 Hz $e50 cm better than 100 Hz $e100 cm by more than 0.25"
    awk -v a="$e40" -v b="$e100" 'BEGIN { exit !(a >= b - 0.25) }' ||
        fail "seed $seed $noise: 40 % dropped $e40 cm better than none $e100 cm by more than 0.25"
done
[ "$fails" -eq 0 ] || { echo "rate_cli: $fails failure(s)"; exit 1; }
echo "rate_cli: all trials consistent"
