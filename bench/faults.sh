#!/bin/sh
# Fault benchmark: how much each stream fault changes the tracker's accuracy. For each
# pattern, armtrack-sim makes a clean 60-s recording (and the same motion and noise with
# samples dropped, or with small sensor ranges); python3 makes the bit-error and
# no-Configuration variants of the clean recording; armtrack-dump tracks each with each
# method; armtrack-eval scores it against the clean truth (--skip 3: the initial rest).
# Prints one table: fault, samples processed, gaps, rejected, bad checksums, mean wrist
# error clean vs faulty, change, and for the burst and saturation rows the lost-motion
# bound of tests/test_faults.c (lost_motion_bound_cm): the paper's 3 cm plus, for each
# stretch of lost (or clipped) samples, the wrist's travel across it, from the truth, kept
# on every later row; "over" marks a row above it. (For short bursts the test's gap-cost
# bound is the tighter; it is not computed here. Where clipping is everywhere, as in the
# forearm pattern, this bound is far above any error.)
#
# usage: bench/faults.sh [BUILD_DIR [OUT_DIR]]
#   BUILD_DIR  meson build directory with tools/armtrack-{sim,dump,eval} (default build)
#   OUT_DIR    keep recordings, estimates and faults.csv there (default: a temporary
#              directory, removed at the end)
# environment: PATTERNS ("forearm reach"), METHODS ("annealed chain"), DURATION (60),
#   SEED (7)
# exit status: 0 done, 1 a step failed, 2 missing tools / bad usage.
set -u

BUILD=${1:-build}
OUT=${2:-}
PATTERNS=${PATTERNS:-"forearm reach"}
METHODS=${METHODS:-"annealed chain"}
DURATION=${DURATION:-60}
SEED=${SEED:-7}

SIM=$BUILD/tools/armtrack-sim
DUMP=$BUILD/tools/armtrack-dump
EVAL=$BUILD/tools/armtrack-eval
for t in "$SIM" "$DUMP" "$EVAL"; do
    if [ ! -x "$t" ]; then
        echo "faults.sh: $t not found: build the tools first (ninja -C $BUILD)" >&2
        exit 2
    fi
done
command -v python3 >/dev/null 2>&1 || { echo "faults.sh: needs python3" >&2; exit 2; }

if [ -n "$OUT" ]; then
    mkdir -p "$OUT" || exit 1
    dir=$OUT
else
    dir=$(mktemp -d) || exit 1
    trap 'rm -rf "$dir"' EXIT
fi
csv=$dir/faults.csv
echo "pattern,method,fault,processed,gaps,missing,rejected,bad_checksums,clean_cm,faulty_cm,change_cm,bound_cm" >"$csv"

# Bit errors at rate BER over every byte after the Configuration (seeded, deterministic);
# the Configuration removed (the first frame).
mangle() { # mode in out [ber seed]
    python3 - "$@" <<'PY'
import random, sys
mode, src, dst = sys.argv[1:4]
b = bytearray(open(src, "rb").read())
n = b[3] if b[3] != 0xFF else (b[4] << 8) | b[5]
first = (4 if b[3] != 0xFF else 6) + n + 1  # the Configuration frame
if mode == "noconfig":
    b = b[first:]
else:
    ber, rng = float(sys.argv[4]), random.Random(int(sys.argv[5]))
    nbits = (len(b) - first) * 8
    # flips at geometric spacing: each bit independently with probability ber
    pos = -1
    while True:
        pos += 1 + int(rng.expovariate(ber))
        if pos >= nbits:
            break
        b[first + pos // 8] ^= 1 << (pos % 8)
open(dst, "wb").write(bytes(b))
PY
}

# the number after a label in armtrack-dump's summary ("... 12 gaps ...")
count() { # summary label
    printf '%s\n' "$1" | sed -n "s/.* \([0-9][0-9]*\) $2.*/\1/p" | head -n 1
}

# The lost-motion bound (tests/test_faults.c, lost_motion_bound_cm) over the rows armtrack-eval
# scores (t >= 3 s): lost rows are the truth's rows missing from the estimate, clipped rows
# those whose IMU reading reached ACC_RANGE or GYR_RANGE; "-" when there are none.
bound_cm() { # estimate truth [imu_csv acc_range_m_s2 gyr_range_deg_s]
    python3 - "$@" <<'PY'
import csv, math, sys
est, tru = sys.argv[1], sys.argv[2]
tr = list(csv.DictReader(open(tru)))
dt = float(tr[1]["t_s"]) - float(tr[0]["t_s"])
w = [[float(r["wrist_%s_m" % a]) for a in "xyz"] for r in tr]
t = [float(r["t_s"]) for r in tr]
got = {round(float(r["t_s"]) / dt) for r in csv.DictReader(open(est))}
lost = [k not in got for k in range(len(tr))]
if len(sys.argv) > 3:
    acc, gyr = float(sys.argv[4]), math.radians(float(sys.argv[5]))
    for k, r in enumerate(csv.reader(open(sys.argv[3]))):
        if k == 0:
            continue
        v = [float(x) for x in r[1:7]]
        if k - 1 < len(lost) and max(max(abs(x) / acc for x in v[:3]),
                                     max(abs(x) / gyr for x in v[3:6])) >= 0.999:
            lost[k - 1] = True
scored = [k for k in range(len(tr)) if not lost[k] and t[k] >= 3.0 - 1e-9]
if not any(lost) or not scored:
    print("-")
    sys.exit(0)
total, s, last = len(scored), 0.0, None
for k in range(len(tr)):
    if lost[k]:
        continue
    if last is not None and last + 1 < k:
        after = sum(1 for j in scored if j >= k)
        s += math.dist(w[k], w[last]) * after
    last = k
print("%.2f" % (3.0 + 100.0 * s / total))
PY
}

wrist_cm() { # estimate truth
    "$EVAL" --estimate "$1" --truth "$2" --skip 3 --format json 2>/dev/null |
        python3 -c 'import json,sys; print("%.2f" % (100 * json.load(sys.stdin)["wrist"]["mean_m"]))'
}

fail=0
for pat in $PATTERNS; do
    base="--pattern $pat --duration $DURATION --seed $SEED"
    p=$dir/$pat
    # name|how the recording is made
    set -- \
        "clean|sim" \
        "drop 1 %|sim --drop-rate 0.01" \
        "drop 5 %|sim --drop-rate 0.05" \
        "drop 20 %|sim --drop-rate 0.20" \
        "bursts of 10|sim --drop-rate 0.002 --drop-burst 10" \
        "bursts of 50|sim --drop-rate 0.0005 --drop-burst 50" \
        "BER 1e-5|ber 1e-5" \
        "BER 1e-4|ber 1e-4" \
        "BER 1e-3|ber 1e-3" \
        "range 15 m/s2 100 dps|sim --acc-range 15 --gyr-range 100" \
        "no Configuration --rate|noconfig"
    k=0
    for spec in "$@"; do
        k=$((k + 1))
        name=${spec%%|*}
        how=${spec#*|}
        rec=$p.$k.xbus
        case $how in
            sim*)
                # shellcheck disable=SC2086
                "$SIM" $base ${how#sim} --output "$rec" --truth "$p.$k.truth.csv" \
                    --imu-csv "$p.$k.imu.csv" 2>/dev/null ||
                    { echo "faults.sh: armtrack-sim failed for $pat $name" >&2; fail=1; continue; } ;;
            ber*) mangle ber "$p.1.xbus" "$rec" "${how#ber }" "$k" || { fail=1; continue; } ;;
            noconfig) mangle noconfig "$p.1.xbus" "$rec" || { fail=1; continue; } ;;
        esac
        extra=""
        [ "$how" = noconfig ] && extra="--rate 100"
        for m in $METHODS; do
            est=$p.$k.$m.csv
            # shellcheck disable=SC2086
            summary=$("$DUMP" --file "$rec" --method "$m" $extra --output "$est" 2>&1 >/dev/null |
                grep ' samples, ' | tail -n 1)
            if [ -z "$summary" ]; then
                echo "faults.sh: armtrack-dump gave no summary for $pat $name $m" >&2
                fail=1
                continue
            fi
            e=$(wrist_cm "$est" "$p.1.truth.csv")
            [ -n "$e" ] || { echo "faults.sh: eval failed for $pat $name $m" >&2; fail=1; continue; }
            [ "$k" -eq 1 ] && eval "clean_$m=$e"
            c=$(eval "echo \${clean_$m}")
            d=$(python3 -c "print('%+.2f' % ($e - $c))")
            b="-"
            case $how in
                *--acc-range*)
                    ar=$(printf '%s\n' "$how" | sed -n 's/.*--acc-range \([0-9.]*\).*/\1/p')
                    gr=$(printf '%s\n' "$how" | sed -n 's/.*--gyr-range \([0-9.]*\).*/\1/p')
                    b=$(bound_cm "$est" "$p.1.truth.csv" "$p.$k.imu.csv" "${ar:-50}" "${gr:-1200}") ;;
                *--drop-burst*) b=$(bound_cm "$est" "$p.1.truth.csv") ;;
            esac
            if [ "$b" != "-" ] && ! python3 -c "import sys; sys.exit(0 if $e <= $b else 1)"; then
                b="$b over"
            fi
            printf '%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n' "$pat" "$m" "$name" \
                "$(count "$summary" samples)" "$(count "$summary" gaps)" \
                "$(printf '%s\n' "$summary" | sed -n 's/.*(\([0-9]*\) samples missing).*/\1/p')" \
                "$(count "$summary" 'rejected')" "$(count "$summary" 'bad checksums')" \
                "$c" "$e" "$d" "$b" >>"$csv"
        done
    done
done

echo "Fault benchmark: $DURATION-s recordings (armtrack-sim seed $SEED), mean wrist error after the"
echo "3-s initial rest against the clean truth; change = faulty - clean, same method, same build."
echo
python3 - "$csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
h = ("pattern", "method", "fault", "processed", "gaps", "missing", "rejected", "bad cs",
     "clean cm", "faulty cm", "change", "bound cm")
k = ("pattern", "method", "fault", "processed", "gaps", "missing", "rejected",
     "bad_checksums", "clean_cm", "faulty_cm", "change_cm", "bound_cm")
w = [max(len(h[i]), *(len(r[k[i]]) for r in rows)) for i in range(len(h))]
fmt = lambda v: "  ".join(s.ljust(w[i]) if i < 3 else s.rjust(w[i]) for i, s in enumerate(v))
print(fmt(h))
for r in rows:
    print(fmt([r[x] for x in k]))
PY
[ -n "$OUT" ] && echo && echo "table: $csv"
exit $fail
