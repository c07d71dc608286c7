#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang with ASan and UBSan, into build-fuzz/ or
# $SATSTEREO_FUZZ_BUILD_DIR) and runs each for SECONDS (default 60) on a corpus seeded from
# fuzz/regressions/, ../shared/data (or $SATSTEREO_DATA_DIR) and a tiny run of the CLI (build/, or
# $SATSTEREO_BUILD_DIR). The corpora grow in the build folder from one run to the next. Prints each
# target's executions per second and total executions; a crash, a leak or a hang fails the script
# and leaves its input in build-fuzz/findings/ (add it to fuzz/regressions/NAME/ with its fix).
# Usage: scripts/fuzz.sh [SECONDS] [NAME...]      e.g. scripts/fuzz.sh 3600 rpc_text
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
build="${SATSTEREO_FUZZ_BUILD_DIR:-$root/build-fuzz}"
cli="${SATSTEREO_BUILD_DIR:-$root/build}/apps/satstereo/satstereo"
data="${SATSTEREO_DATA_DIR:-$root/../shared/data}"
jobs="$(nproc 2>/dev/null || echo 2)"

mapfile -t all < <(sed -n 's/^ *\([a-z_]*\):[a-z]*)\{0,1\}$/\1/p' "$root/fuzz/targets.cmake")
targets=("$@")
[ "${#targets[@]}" -gt 0 ] || targets=("${all[@]}")

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-14 -DSATSTEREO_FUZZ=ON \
  --log-level=WARNING >/dev/null
cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}" -- --no-print-directory -s >/dev/null

# Seeds: the authored regression inputs, the real files of each kind, and the CLI's own outputs.
seeds="$build/seeds"
rm -rf "$seeds"
for t in "${all[@]}"; do mkdir -p "$seeds/$t" "$build/corpus/$t"; cp "$root/fuzz/regressions/$t/"* "$seeds/$t/"; done
if [ -d "$data" ]; then
  find "$data/rpc_formats" "$data/whu_tlc_dev/rpc" "$data/shareloc_pleiades_wv3" -type f \
    \( -iname '*.rpc' -o -iname '*.xml' -o -iname '*.rpb' -o -iname '*rpc*.txt' -o -iname '*.geom' -o -iname '*.json' \) \
    -size -1M -exec cp {} "$seeds/rpc_text/" \; 2>/dev/null || true
  find "$data/shareloc_pleiades_wv3" -iname '*.ntf' -size -1M -exec cp {} "$seeds/nitf_metadata/" \; 2>/dev/null || true
  find "$data" -name 'config.json' -size -64k -exec sh -c 'cp "$1" "$2/$(echo "$1" | md5sum | cut -c1-8).json"' _ {} \
    "$seeds/pipeline_config" \; 2>/dev/null || true
else
  echo "fuzz: $data is absent: seeds from fuzz/regressions and the CLI only" >&2
fi
if [ -x "$cli" ]; then
  run="$build/seed_run"
  rm -rf "$run"
  "$cli" synth --out "$run/data" --preset tiny --views 3 --seed 3 -q >/dev/null
  echo '{"tile_size_px": 96}' >"$run/config.json"
  "$cli" dsm "$run"/data/view_0?.ntf --config "$run/config.json" --out "$run/dsm" -q >/dev/null 2>&1
  cp "$run"/data/view_0?.ntf "$seeds/nitf_metadata/"
  cp "$run/dsm/plan.json" "$seeds/plan_json/"
  cp "$run/dsm/config.effective.json" "$seeds/pipeline_config/"
  find "$run/dsm/jobs" -name 'points.bin' -size -256k | head -3 | while read -r f; do
    cp "$f" "$seeds/point_cloud_file/$(basename "$(dirname "$f")").bin"
  done
  "$cli" rectify "$run/data/view_00.ntf" "$run/data/view_01.ntf" --window 10 10 120 120 --height-range 0 40 --out "$run/rect" -q >/dev/null
  cp "$run/rect/rectification.json" "$seeds/rectification_json/"
else
  echo "fuzz: $cli is not built: no seeds from a run" >&2
fi

mkdir -p "$build/findings"
failed=0
printf "%-20s %10s %14s %8s  %s\n" target exec/s executions corpus result
for t in "${targets[@]}"; do
  log="$build/fuzz_$t.log"
  set +e
  "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=25 -rss_limit_mb=4096 -max_len=1048576 \
    -print_final_stats=1 -artifact_prefix="$build/findings/$t-" "$build/corpus/$t" "$seeds/$t" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  corpus=$(find "$build/corpus/$t" -type f | wc -l)
  result=ok
  if [ "$rc" -ne 0 ]; then
    result="FAILED (exit $rc): $(grep -m1 -E 'ERROR: |SUMMARY: |deadly signal|Test unit written' "$log" || echo "see $log")"
    failed=1
  fi
  printf "%-20s %10s %14s %8s  %s\n" "$t" "${rate:-?}" "${execs:-?}" "$corpus" "$result"
done
[ "$failed" -eq 0 ] || { echo "fuzz: findings in $build/findings (logs: $build/fuzz_*.log)" >&2; exit 1; }
