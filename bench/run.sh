#!/usr/bin/env bash
# The performance report in one command: parser throughput per stream type, samples/s and
# callgrind instructions per sample for each method, the embedded sizes, and the soak.
#   bench/run.sh [BUILD_DIR] [--quick]     (default build/; --quick: a 1-hour soak)
# Wall-clock figures are noisy on a shared machine; the instruction counts are repeatable.
set -uo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
hours=24
[ "${2:-}" = "--quick" ] && hours=1
[ -f "$build/build.ninja" ] || meson setup "$build" >/dev/null
ninja -C "$build" >/dev/null || exit 1
echo "# machine: $(lscpu 2>/dev/null | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2; exit}'), $(nproc) cores"
echo "# build type: $(meson introspect --buildoptions "$build" 2>/dev/null | python3 -c 'import json,sys; print(next(o["value"] for o in json.load(sys.stdin) if o["name"]=="buildtype"))' 2>/dev/null || echo unknown) ($build)"
echo "# parser throughput (parse: the parser alone; +sample: with the tracker's sample decode;"
echo "#   +values: with every MTData2 packet's values, as armtrack-dump --messages)"
"$build/bench/bench_parser"
[ -f ../shared/real-data/xsens-go/5/output.bin ] &&
  "$build/bench/bench_parser" --file ../shared/real-data/xsens-go/5/output.bin
echo "# parser and MTData2 decode, instructions per byte (callgrind; aim: every packet <= 12)"
bash bench/callgrind_parser.sh "$build" 1000000 | grep -v '^# build type'
echo "# peers, parser: no peer parser (einride/xsens-go, Scottapotamas/xsens-mti) has been"
echo "#   measured on this machine; nothing to print beside these figures"
echo "# step: samples per second (best of 5)"
"$build/bench/bench_step" --repeat 5
"$build/bench/bench_step" --repeat 5 --only two --file fixtures/two_sensors.xbus | tail -n 1
echo "# step: instructions per sample (callgrind)"
bash bench/callgrind_step.sh "$build"
echo "# embedded sizes (one sensor; AT_CROSS_TWO_SENSOR=true for the two-sensor build)"
if command -v arm-none-eabi-gcc >/dev/null; then
  cross/build.sh 2>&1 | grep -E "^=== |RAM:|flash:|sizeof tracker_state|deepest" || true
  cross/link_check.sh 2>&1 | grep -E "^=== |ok:|FAIL|TOTAL|firmware:" || true
else
  echo "cross compilers not installed: skipped (scripts/install-deps.sh gcc-arm-none-eabi libnewlib-arm-none-eabi gcc-riscv64-unknown-elf)"
fi
echo "# soak: $hours h of 100 Hz motion"
"$build/bench/soak" --hours "$hours" --quiet | tail -n 4
