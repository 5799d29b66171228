#!/bin/sh
# Accuracy benchmark (the paper's Table 2, on simulated trials): for each motion pattern ×
# subject, armtrack-sim makes a 120-s recording and its truth at the default sensor model;
# armtrack-dump tracks it with each method; armtrack-eval scores it (--skip 3: the initial
# rest). Prints one table and a PASS/FAIL line for the bar:
#   method 2 (annealed): mean Euclidean error <= 3 cm for the wrist AND the elbow in each of
#   the paper's three patterns (forearm, arm-updown, arm-leftright; both subjects), and the
#   mean over the last 20 s <= 1.5 × the whole-trial mean (wrist and elbow).
#
# usage: bench/accuracy.sh [BUILD_DIR [OUT_DIR]]
#   BUILD_DIR  meson build directory with tools/armtrack-{sim,dump,eval} (default build)
#   OUT_DIR    keep recordings, estimates, JSON, SVG plots and accuracy.csv there
#              (default: a temporary directory, removed at the end)
# environment: PATTERNS, METHODS, SUBJECTS ("1 4"), DURATION (120), SEED_BASE (1) to narrow
#   or vary a run; SVG=1 also writes a plot per trial (in OUT_DIR); DUMP_ARGS: extra
#   armtrack-dump options for every run (e.g. "--integrator expmap").
# exit status: 0 bar passed, 1 bar failed (or a step failed), 2 missing tools / bad usage.
set -u

BUILD=${1:-build}
OUT=${2:-}
PATTERNS=${PATTERNS:-"forearm arm-updown arm-leftright reach random"}
METHODS=${METHODS:-"kinematic annealed chain"}
SUBJECTS=${SUBJECTS:-"1 4"}
DURATION=${DURATION:-120}
SEED_BASE=${SEED_BASE:-1}
DUMP_ARGS=${DUMP_ARGS:-}
PAPER_PATTERNS="forearm arm-updown arm-leftright"
BAR_M=0.03
BAR_DRIFT=1.5

SIM=$BUILD/tools/armtrack-sim
DUMP=$BUILD/tools/armtrack-dump
EVAL=$BUILD/tools/armtrack-eval
for t in "$SIM" "$DUMP" "$EVAL"; do
    if [ ! -x "$t" ]; then
        echo "accuracy.sh: $t not found (build it: ninja -C $BUILD)" >&2
        exit 2
    fi
done

if [ -n "$OUT" ]; then
    mkdir -p "$OUT" || exit 2
    W=$OUT
else
    W=$(mktemp -d "${TMPDIR:-/tmp}/armtrack-accuracy.XXXXXX") || exit 2
    trap 'rm -rf "$W"' EXIT INT TERM
fi

# The paper's subjects 1 and 4 (L1, L2 in metres).
lengths() {
    case $1 in
    1) echo "0.26 0.24" ;;
    2) echo "0.272 0.244" ;;
    3) echo "0.247 0.228" ;;
    4) echo "0.316 0.285" ;;
    *) echo "accuracy.sh: unknown subject $1" >&2; exit 2 ;;
    esac
}

# jget FILE OBJECT FIELD: a value from armtrack-eval's JSON (each object on one line).
jget() {
    if [ -n "$2" ]; then
        line=$(grep "^  \"$2\":" "$1")
    else
        line=$(cat "$1")
    fi
    printf '%s\n' "$line" | tr ',{}' '\n\n\n' | sed -n "s/^ *\"$3\": *\(.*\)$/\1/p" | head -n 1
}

for S in $SUBJECTS; do
    lengths "$S" >/dev/null || exit 2
done

CSV=$W/accuracy.csv
echo "pattern,subject,method,wrist_mean_m,wrist_sd_m,wrist_rms_x_m,wrist_rms_y_m,wrist_rms_z_m,elbow_mean_m,elbow_sd_m,elbow_rms_x_m,elbow_rms_y_m,elbow_rms_z_m,elbow_flex_rms_deg,wrist_last_mean_m,elbow_last_mean_m,wrist_drift,elbow_drift,status" >"$CSV"
BARLOG=$W/bar.txt
: >"$BARLOG"
stepfail=0
pi=0
start=$(date +%s)
for P in $PATTERNS; do
    pi=$((pi + 1))
    for S in $SUBJECTS; do
        set -- $(lengths "$S")
        L1=$1
        L2=$2
        seed=$((SEED_BASE + 10 * pi + S))
        base=$W/$P-s$S
        if ! "$SIM" --pattern "$P" --duration "$DURATION" --upper-arm "$L1" --forearm "$L2" \
            --seed "$seed" --output "$base.xbus" --truth "$base.truth.csv" 2>"$base.sim.err"; then
            echo "accuracy.sh: armtrack-sim failed for $P s$S: $(tail -n 1 "$base.sim.err")" >&2
            stepfail=1
            continue
        fi
        for M in $METHODS; do
            est=$base.$M.csv
            js=$base.$M.json
            st=ok
            # shellcheck disable=SC2086 # DUMP_ARGS: extra armtrack-dump options, word-split
            "$DUMP" --file "$base.xbus" --method "$M" --upper-arm "$L1" --forearm "$L2" \
                $DUMP_ARGS --output "$est" 2>"$base.$M.dump.err"
            drc=$?
            if [ "$drc" -eq 2 ] && grep -qi 'method' "$base.$M.dump.err"; then
                st="method n/a"
            elif [ "$drc" -ne 0 ]; then
                st="dump exit $drc"
                echo "accuracy.sh: armtrack-dump $M on $P s$S: exit $drc: $(tail -n 1 "$base.$M.dump.err")" >&2
            else
                svg=
                [ "${SVG:-0}" = 1 ] && svg="--svg $base.$M.svg"
                # shellcheck disable=SC2086
                "$EVAL" --estimate "$est" --truth "$base.truth.csv" --skip 3 --label "$P s$S $M" \
                    --json "$js" $svg >"$base.$M.txt" 2>"$base.$M.eval.err"
                erc=$?
                [ "$erc" -ne 0 ] && st="eval exit $erc" &&
                    echo "accuracy.sh: armtrack-eval $M on $P s$S: $(tail -n 1 "$base.$M.eval.err")" >&2
            fi
            if [ "$st" = ok ]; then
                row="$P,$S,$M"
                for o in wrist:mean_m wrist:sd_m wrist:rms_x_m wrist:rms_y_m wrist:rms_z_m \
                    elbow:mean_m elbow:sd_m elbow:rms_x_m elbow:rms_y_m elbow:rms_z_m \
                    :elbow_flex_rms_deg wrist:last_mean_m elbow:last_mean_m \
                    wrist:drift_ratio elbow:drift_ratio; do
                    row="$row,$(jget "$js" "${o%%:*}" "${o#*:}")"
                done
                echo "$row,ok" >>"$CSV"
            else
                echo "$P,$S,$M,,,,,,,,,,,,,,,,$st" >>"$CSV"
                [ "$st" != "method n/a" ] && stepfail=1
            fi
        done
    done
done
elapsed=$(($(date +%s) - start))

# The table, in cm like the paper's Table 2.
awk -F, -v dur="$DURATION" -v el="$elapsed" '
# fit: v in at most w characters, two decimals when they fit (a diverged method can be
# kilometres off), right-aligned; left-aligned when left is set
function fit(v, w, left,   d, s) {
    if (v == "" || v == "null") s = "-"
    else {
        for (d = 2; d >= 0; d--) { s = sprintf("%." d "f", v); if (length(s) <= w) break }
        if (length(s) > w) s = sprintf("%.0e", v)
    }
    return sprintf("%" (left ? "-" : "") w "s", s)
}
function cm(v) { return fit(v == "" || v == "null" ? v : v * 100, 6) }
function pm(m, s) { return m == "" || m == "null" ? sprintf("%13s", "-") : fit(m * 100, 5) " ± " fit(s * 100, 5, 1) }
function r(v) { return fit(v, 5) }
NR == 1 { next }
NR == 2 {
    printf "Accuracy on simulated %s-s trials (armtrack-sim default sensor model; armtrack-eval --skip 3)\n", dur
    printf "errors in cm; mean ± sd of the Euclidean error, RMS per axis; flex in deg; drift = last-20-s mean / mean\n\n"
    # "mean±sd" is one column wider in bytes than on screen (±), hence the literal
    printf "%-13s %-2s %-9s | wrist mean±sd %6s %6s %6s | elbow mean±sd %6s %6s %6s | %6s | %-11s\n",
        "pattern", "s", "method", "RMS x", "RMS y", "RMS z",
        "RMS x", "RMS y", "RMS z", "flex", "drift w / e"
}
{
    if ($19 != "ok") {
        printf "%-13s %-2s %-9s | %s\n", $1, $2, $3, $19
        next
    }
    printf "%-13s %-2s %-9s | %s %s %s %s | %s %s %s %s | %6.2f | %s / %s\n", $1, $2, $3,
        pm($4, $5), cm($6), cm($7), cm($8), pm($9, $10), cm($11), cm($12), cm($13),
        $14, r($17), r($18)
}
END { printf "\n(%d s wall time)\n", el }' "$CSV"

# The bar: method 2 in each paper pattern, every subject run.
pass=1
checked=0
for P in $PAPER_PATTERNS; do
    for S in $SUBJECTS; do
        line=$(awk -F, -v p="$P" -v s="$S" '$1 == p && $2 == s && $3 == "annealed"' "$CSV")
        if [ -z "$line" ]; then
            case " $PATTERNS " in *" $P "*) ;; *) continue ;; esac
            echo "  $P s$S annealed: no result" >>"$BARLOG"
            pass=0
            continue
        fi
        checked=$((checked + 1))
        verdict=$(echo "$line" | awk -F, -v bar="$BAR_M" -v drift="$BAR_DRIFT" '{
            if ($19 != "ok") { print "FAIL " $19; exit }
            ok = 1; msg = ""
            if ($4 == "null" || $4 > bar) { ok = 0; msg = msg sprintf(" wrist mean %.2f cm > 3;", $4 * 100) }
            if ($9 == "null" || $9 > bar) { ok = 0; msg = msg sprintf(" elbow mean %.2f cm > 3;", $9 * 100) }
            if ($15 == "null" || $15 > drift * $4) { ok = 0; msg = msg sprintf(" wrist last-20-s %.2f > 1.5 x %.2f cm;", $15 * 100, $4 * 100) }
            if ($16 == "null" || $16 > drift * $9) { ok = 0; msg = msg sprintf(" elbow last-20-s %.2f > 1.5 x %.2f cm;", $16 * 100, $9 * 100) }
            if (ok) printf "ok   wrist %.2f, elbow %.2f cm; last 20 s %.2f, %.2f cm\n", $4 * 100, $9 * 100, $15 * 100, $16 * 100
            else print "FAIL" msg }')
        echo "  $P s$S annealed: $verdict" >>"$BARLOG"
        case $verdict in ok*) ;; *) pass=0 ;; esac
    done
done
echo
echo "Bar (method 2 = annealed; mean <= 3 cm wrist and elbow; last-20-s mean <= 1.5 x mean):"
cat "$BARLOG"
if [ "$checked" -eq 0 ]; then
    echo "BAR: FAIL (no paper pattern with method annealed was run)"
    exit 1
fi
if [ "$pass" -eq 1 ] && [ "$stepfail" -eq 0 ]; then
    echo "BAR: PASS ($checked trials)"
    exit 0
fi
[ "$stepfail" -ne 0 ] && echo "(a simulation, dump or evaluation step failed: see the messages above)"
echo "BAR: FAIL"
[ -n "$OUT" ] && echo "details: $OUT (accuracy.csv, *.json, *.txt)"
exit 1
