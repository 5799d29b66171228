#!/usr/bin/env bash
# Instructions per sample for each method, counted by callgrind (repeatable on a noisy
# machine). Usage: bench/callgrind_step.sh [BUILD_DIR] [RECORDING]
# Figures for a user's build come from a release build: meson setup build-rel -Dbuildtype=release.
set -euo pipefail
build=${1:-build}
rec=${2:-fixtures/demo.xbus}
exe="$build/bench/bench_step"
[ -x "$exe" ] || { echo "callgrind_step: build $exe first (ninja -C $build)" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "callgrind_step: valgrind is not installed" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The baseline (a run that processes nothing beyond start-up) is subtracted per method, so
# the figure is the cost of the samples alone.
for m in free kinematic annealed chain nlopt annealed-pron chain-pron; do
  out=$(valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.$m" "$exe" --file "$rec" --repeat 1 --only "$m" 2>/dev/null | grep -E "^$m " || true)
  [ -n "$out" ] || continue
  samples=$(echo "$out" | awk '{print $2}')
  total=$(callgrind_annotate "$tmp/cg.$m" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",","",$1); print $1}')
  base=$(valgrind --tool=callgrind --callgrind-out-file="$tmp/cg0.$m" "$exe" --file /dev/null --repeat 1 --only "$m" >/dev/null 2>&1; callgrind_annotate "$tmp/cg0.$m" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",","",$1); print $1}')
  awk -v m="$m" -v t="$total" -v b="${base:-0}" -v n="$samples" \
    'BEGIN { printf "%-10s %9d samples  %10.0f instructions/sample\n", m, n, (t - b) / n }'
done
# two-sensor tracking on the two-sensor fixture
if [ -f fixtures/two_sensors.xbus ]; then
  out=$(valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.two" "$exe" --file fixtures/two_sensors.xbus --repeat 1 --only two 2>/dev/null | grep -E "^two " || true)
  if [ -n "$out" ]; then
    samples=$(echo "$out" | awk '{print $2}')
    total=$(callgrind_annotate "$tmp/cg.two" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",","",$1); print $1}')
    base=$(valgrind --tool=callgrind --callgrind-out-file="$tmp/cg0.two" "$exe" --file /dev/null --repeat 1 --only two >/dev/null 2>&1; callgrind_annotate "$tmp/cg0.two" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",","",$1); print $1}')
    awk -v t="$total" -v b="${base:-0}" -v n="$samples" \
      'BEGIN { printf "%-10s %9d samples  %10.0f instructions/sample (two sensors)\n", "two", n, (t - b) / n }'
  fi
fi
# The orientation alone (at_fusion_orient: rotation, tilt and heading corrections, gyro bias,
# rest, magnetic disturbance handling), then with the free model's dead reckoning, per
# BROAD trial (285.7 Hz) and on trial 34 thinned to every third sample (95 Hz, an MTi's
# rate), with and without the magnetometer. bench_orient loads the CSV first; only
# run_fusion is counted (--toggle-collect).
orient_exe="$build/bench/bench_orient"
broad=${AT_SHARED_DIR:-../shared}/real-data/broad
if [ -x "$orient_exe" ] && [ -d "$broad" ]; then
  awk -F, 'NR == 1 || NR % 3 == 2' "$broad/34_disturbed_attached_magnet_3cm.imu.csv" >"$tmp/34_95hz.imu.csv"
  printf '%-44s %10s %10s %10s %10s   (instructions/sample, %s)\n' trial orient_9D orient_6D full_9D full_6D \
    "$(basename "$build")"
  for imu in "$broad"/*.imu.csv "$tmp/34_95hz.imu.csv"; do
    row=""
    for a in "" "--no-mag" "--part full" "--part full --no-mag"; do
      # shellcheck disable=SC2086
      n=$(valgrind --tool=callgrind --toggle-collect=run_fusion --callgrind-out-file="$tmp/cgo" \
            "$orient_exe" --imu-csv "$imu" --gyro-timing interval $a 2>/dev/null |
          sed -n 's/^bench_orient: \([0-9]*\) samples.*/\1/p')
      total=$(callgrind_annotate "$tmp/cgo" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",","",$1); print $1}')
      row="$row $(awk -v t="$total" -v n="$n" 'BEGIN { printf "%10.0f", t / n }')"
    done
    printf '%-44s%s\n' "$(basename "$imu" .imu.csv)" "$row"
  done
  # The peers, measured on BROAD with their defaults (constants, not re-run here).
  echo "peers, orientation instructions/sample 6D / 9D: VQF (Laidig & Seel 2023) 2280 / 3013;" \
       "BasicVQF (same paper) 694 / 1149; x-io Fusion 332 / 419"
fi
