#!/bin/sh
# Two-sensor accuracy benchmark (issue 7), like bench/accuracy.sh: for each pattern x
# subject, armtrack-sim --sensors 2 makes a 120-s recording and its truth; it is tracked and
# scored by armtrack-eval (--skip 3). Configurations (CONFIGS):
#   plain      no mounting error; armtrack-dump --upper-arm-sensor 2 (the tracker, with
#              the fusion defaults: magnetometer heading hold at 0.2/s)
#   mag        the same with a stronger heading hold (--mag-gain 0.5)
#   mount      10° per axis on both sensors (--mount-error / --upper-mount-error 10,10,10),
#              mountings assumed identity; armtrack-dump --upper-arm-sensor 2
#   mount-cal  the same after the calibration step (lib/calib.c) on two 20-s calibration
#              recordings with the same mountings (elbow flexion: pattern forearm; shoulder
#              flexion: pattern arm-updown): armtrack-dump --calibrate-elbow/--calibrate-shoulder
#   mount-cal-mag  mount-cal with the magnetometer heading hold
# Shoulder-angle RMS (flex, abd, rot) is computed here from the two CSVs (t >= 3 s).
# Bar: mean Euclidean error <= 1.5 cm for wrist and elbow in every paper pattern and
# last-20-s mean <= 1.5 x mean (or <= 0.5 cm: the noise floor), for each configuration.
# usage: bench/accuracy2.sh [BUILD_DIR [OUT_DIR]]; env PATTERNS, SUBJECTS, DURATION, CONFIGS
set -u
BUILD=${1:-build}
OUT=${2:-}
PATTERNS=${PATTERNS:-"forearm arm-updown arm-leftright reach random"}
SUBJECTS=${SUBJECTS:-"1 4"}
DURATION=${DURATION:-120}
CONFIGS=${CONFIGS:-"plain mag mount mount-cal mount-cal-mag"}
PAPER_PATTERNS="forearm arm-updown arm-leftright"
SIM=$BUILD/tools/armtrack-sim
DUMP=$BUILD/tools/armtrack-dump
EVAL=$BUILD/tools/armtrack-eval
for t in "$SIM" "$DUMP" "$EVAL"; do
    [ -x "$t" ] || { echo "accuracy2.sh: $t not found (ninja -C $BUILD)" >&2; exit 2; }
done
if [ -n "$OUT" ]; then mkdir -p "$OUT" || exit 2; W=$OUT; else
    W=$(mktemp -d "${TMPDIR:-/tmp}/armtrack-acc2.XXXXXX") || exit 2
    trap 'rm -rf "$W"' EXIT INT TERM
fi
lengths() { case $1 in 1) echo "0.26 0.24" ;; 4) echo "0.316 0.285" ;;
    *) echo "accuracy2.sh: unknown subject $1" >&2; exit 2 ;; esac; }
jget() { grep "^  \"$2\":" "$1" | tr ',{}' '\n\n\n' | sed -n "s/^ *\"$3\": *\(.*\)$/\1/p" | head -n 1; }
# shoulder RMS (deg) of flex, abd, rot over t >= 3: est and truth rows matched by t
shrms() {
    awk -F, 'BEGIN { n[0] = "sh_flex_deg"; n[1] = "sh_abd_deg"; n[2] = "sh_rot_deg" }
    FNR == 1 { for (i = 1; i <= NF; i++) col[FILENAME, $i] = i; next }
    FILENAME == ARGV[1] { k = sprintf("%.2f", $1); for (j = 0; j < 3; j++) tr[k, j] = $(col[ARGV[1], n[j]]); next }
    { k = sprintf("%.2f", $1); if ($1 < 3 || !((k, 0) in tr)) next; m++
      for (j = 0; j < 3; j++) { d = $(col[ARGV[2], n[j]]) - tr[k, j]; while (d > 180) d -= 360; while (d < -180) d += 360; s[j] += d * d } }
    END { if (m) printf "%.2f,%.2f,%.2f", sqrt(s[0] / m), sqrt(s[1] / m), sqrt(s[2] / m); else printf ",," }' \
        "$1" "$2"
}
CSV=$W/accuracy2.csv
echo "pattern,subject,config,wrist_mean_m,wrist_last_m,elbow_mean_m,elbow_last_m,flex_rms_deg,shflex_rms_deg,shabd_rms_deg,shrot_rms_deg,status" >"$CSV"
MERR="--mount-error 10,10,10 --upper-mount-error 10,10,10"
pi=0
for P in $PATTERNS; do
    pi=$((pi + 1))
    for S in $SUBJECTS; do
        set -- $(lengths "$S"); L1=$1; L2=$2
        seed=$((1 + 10 * pi + S)); base=$W/$P-s$S
        LEN="--upper-arm $L1 --forearm $L2"
        for C in $CONFIGS; do
            case $C in mount*) me=$MERR ;; *) me= ;; esac
            rec=$base.${me:+m}.xbus; tru=$base.${me:+m}.truth.csv
            if [ ! -f "$rec" ]; then
                # shellcheck disable=SC2086
                "$SIM" --sensors 2 --pattern "$P" --duration "$DURATION" $LEN $me --seed "$seed" \
                    --output "$rec" --truth "$tru" 2>/dev/null || { echo "$P,$S,$C,,,,,,,,,sim failed" >>"$CSV"; continue; }
            fi
            est=$base.$C.csv; st=ok
            case $C in
            plain|mount)
                # shellcheck disable=SC2086
                "$DUMP" --file "$rec" --upper-arm-sensor 2 $LEN --output "$est" 2>"$base.$C.err" || st="dump failed" ;;
            mag)
                # shellcheck disable=SC2086
                "$DUMP" --file "$rec" --upper-arm-sensor 2 $LEN --mag-gain 0.5 --output "$est" 2>"$base.$C.err" || st="dump failed" ;;
            mount-cal*)
                ce=$W/cal-s$S-elbow.xbus; cs=$W/cal-s$S-shoulder.xbus
                # shellcheck disable=SC2086
                [ -f "$ce" ] || "$SIM" --sensors 2 --pattern forearm --duration 20 $LEN $MERR --seed $((900 + S)) --output "$ce" 2>/dev/null
                # shellcheck disable=SC2086
                [ -f "$cs" ] || "$SIM" --sensors 2 --pattern arm-updown --duration 20 $LEN $MERR --seed $((950 + S)) --output "$cs" 2>/dev/null
                mg=; [ "$C" = mount-cal-mag ] && mg="--mag-gain 0.5"
                # shellcheck disable=SC2086
                "$DUMP" --calibrate-elbow "$ce" --calibrate-shoulder "$cs" --file "$rec" --upper-arm-sensor 2 \
                    $LEN $mg --output "$est" 2>"$base.$C.err" || st="dump failed"
                echo "  $P s$S $C $(sed -n 's/^armtrack-dump: calibration: //p' "$base.$C.err" | paste -sd ' ' -)" >>"$W/calib.txt" ;;
            esac
            if [ "$st" = ok ] && "$EVAL" --estimate "$est" --truth "$tru" --skip 3 --json "$base.$C.json" >/dev/null 2>&1; then
                j=$base.$C.json
                echo "$P,$S,$C,$(jget "$j" wrist mean_m),$(jget "$j" wrist last_mean_m),$(jget "$j" elbow mean_m),$(jget "$j" elbow last_mean_m),$(grep -o '"elbow_flex_rms_deg": *[0-9.e+-]*' "$j" | sed 's/.*: *//'),$(shrms "$tru" "$est"),ok" >>"$CSV"
            else
                echo "$P,$S,$C,,,,,,,,,${st}" >>"$CSV"
            fi
        done
    done
done
awk -F, -v dur="$DURATION" 'NR == 1 { printf "Two-sensor accuracy, %s-s simulated trials (armtrack-eval --skip 3); cm and deg\n", dur
    printf "%-13s %-2s %-13s | %6s %6s | %6s %6s | %5s | %5s %5s %5s\n", "pattern", "s", "config", "wrist", "last20", "elbow", "last20", "flex", "shF", "shA", "shR"; next }
$12 != "ok" { printf "%-13s %-2s %-13s | %s\n", $1, $2, $3, $12; next }
{ printf "%-13s %-2s %-13s | %6.2f %6.2f | %6.2f %6.2f | %5.2f | %5.2f %5.2f %5.2f\n", $1, $2, $3, $4 * 100, $5 * 100, $6 * 100, $7 * 100, $8, $9, $10, $11 }' "$CSV"
[ -f "$W/calib.txt" ] && { echo; echo "calibration (first trial per subject):"; awk '!seen[$2 $3]++' "$W/calib.txt" | grep "mount-cal " ; }
echo
echo "Bar per config (paper patterns, both subjects: mean <= 1.5 cm wrist and elbow, last-20-s <= 1.5 x mean or <= 0.5 cm):"
allpass=1
for C in $CONFIGS; do
    v=$(awk -F, -v c="$C" -v pp=" $PAPER_PATTERNS " '$3 == c && index(pp, " " $1 " ") {
        n++; if ($12 != "ok" || $4 > 0.015 || $6 > 0.015 || ($5 > 1.5 * $4 && $5 > 0.005) || ($7 > 1.5 * $6 && $7 > 0.005)) { bad++; w = w " " $1 "/s" $2 } }
        END { if (!n) print "no trials"; else if (bad) print "FAIL (" bad "/" n ":" w ")"; else print "PASS (" n " trials)" }' "$CSV")
    echo "  $C: $v"
    case $v in PASS*) ;; *) allpass=0 ;; esac
done
[ -n "$OUT" ] && echo "details: $OUT"
[ $allpass -eq 1 ] && exit 0 || exit 1
