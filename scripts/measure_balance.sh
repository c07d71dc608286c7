#!/usr/bin/env bash
# How evenly workers share a run's jobs: one plan of a synthetic scene, run twice by W workers of one
# thread each, side by side on this machine,
#   - with fixed shares (`satstereo run DIR --index i --count W`: worker i the ids i mod W),
#   - with workers that take the next free job (`satstereo run DIR`, the default),
# then fused and finished, and the two DSMs compared byte for byte. Prints each worker's wall time,
# their mean, the slowest over the mean and the last worker's finish (the run's wall time).
# Usage: scripts/measure_balance.sh DATA_DIR OUT_DIR [--workers W] [--modes "fixed claim"] [-- PLAN_OPTION...]
#   --modes: which runs, in this order (the machine's speed drifts: run both orders to see by how much)
#   DATA_DIR: a `satstereo synth` folder (its views, labels and AOI); e.g. the city:
#   scripts/measure_balance.sh out/city_data out/balance -- --max-pairs 10
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
satstereo="${SATSTEREO_BUILD_DIR:-$root/build}/apps/satstereo/satstereo"
[ $# -ge 2 ] || { sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
data="$1" out="$2"
shift 2
workers=2 modes="fixed claim"
plan_options=()
while [ $# -gt 0 ]; do
  case "$1" in
    --workers) workers="$2"; shift 2 ;;
    --modes) modes="$2"; shift 2 ;;
    --) shift; plan_options=("$@"); break ;;
    *) echo "measure_balance: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -f "$data/manifest.json" ] || { echo "measure_balance: $data/manifest.json: not a synth folder" >&2; exit 8; }
mkdir -p "$out"
images=("$data"/view_??.ntf)
labels=("$data"/view_??_labels.tif)

for mode in $modes; do
  run="$out/$mode"
  rm -rf "$run"
  "$satstereo" plan "${images[@]}" --labels "${labels[@]}" "${plan_options[@]}" --out "$run" -q >/dev/null
  for ((i = 0; i < workers; ++i)); do
    share=()
    [ "$mode" = fixed ] && share=(--index "$i" --count "$workers")
    /usr/bin/time -f "%e" -o "$run/worker_$i.time" "$satstereo" run "$run" "${share[@]}" --threads 1 --json -q \
      > "$run/worker_$i.json" &
  done
  wait
  "$satstereo" fuse "$run" -q >/dev/null
  "$satstereo" finish "$run" -q >/dev/null
  python3 - "$run" "$workers" "$mode" <<'PY'
import json, sys
run, n, mode = sys.argv[1], int(sys.argv[2]), sys.argv[3]
walls = [float(open(f"{run}/worker_{i}.time").read().split()[-1]) for i in range(n)]
done = [json.load(open(f"{run}/worker_{i}.json"))["done"] for i in range(n)]
mean = sum(walls) / n
print(f"{mode:5s}  workers' wall {' / '.join(f'{w:.1f}' for w in walls)} s, jobs done {' / '.join(map(str, done))}; "
      f"mean {mean:.1f} s, slowest / mean {max(walls) / mean:.3f}, run {max(walls):.1f} s")
PY
done
if [ -f "$out/fixed/dsm.tif" ] && [ -f "$out/claim/dsm.tif" ]; then
  if cmp -s "$out/fixed/dsm.tif" "$out/claim/dsm.tif"; then echo "dsm.tif: the same bytes"; else echo "dsm.tif differs"; exit 1; fi
fi
