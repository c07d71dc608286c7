#!/usr/bin/env bash
# Measures the synthetic-scene figures of `satstereo dsm` (README, "Pipeline"): a `small` city seen by
# 12 views over two years. The DSM from the 10 selected pairs, with and without the labels steering
# matching (--label-prior), then the DSM from the 6 selected pairs against the DSM from 6 random pairs
# (seeded). Each run is scored with `eval dsm --crop-to-dsm`, registered and not registered. Usage:
# scripts/measure_pipeline.sh [OUT_DIR] (default out/measure). Needs a build (scripts/test.sh or
# scripts/demo.sh makes one). About 6 minutes on 2 cores.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
satstereo="${SATSTEREO_BUILD_DIR:-$root/build}/apps/satstereo/satstereo"
out="${1:-$root/out/measure}"
mkdir -p "$out"
[ -f "$out/set/manifest.json" ] || "$satstereo" synth --out "$out/set" --preset small --views 12 --seed 5 -q
aoi=$(python3 -c "import json,sys; print(*json.load(open(sys.argv[1]))['scene']['aoi_lonlat'])" "$out/set/manifest.json")
images=("$out"/set/view_??.ntf)
labels=("$out"/set/view_??_labels.tif)
# 6 random pairs of the 12 views, the same on every run.
python3 - "$out/random_pairs.json" <<'PY'
import itertools, json, random, sys
pairs = list(itertools.combinations(range(12), 2))
random.Random(2017).shuffle(pairs)
json.dump({"pairs": [list(p) for p in pairs[:6]]}, open(sys.argv[1], "w"))
PY

score() {  # name dsm_dir
  for register in "" "--no-register"; do
    "$satstereo" eval dsm --dsm "$2/dsm.tif" --gt "$out/set/gt/dsm.tif" --labels "$2/labels.tif" \
      --gt-labels "$out/set/gt/labels.tif" --crop-to-dsm $register --json -q |
      python3 -c "import json,sys; m=json.load(sys.stdin); print('%-28s %-13s median |dZ| %.3f m  completeness %5.1f %%  combined mIoU %.3f  mIoU %.3f' % (sys.argv[1], sys.argv[2] or 'registered', m['median_abs_dz_m'], 100*m['completeness'], m['combined_miou'] or 0, m['miou'] or 0))" "$1" "$register"
  done
}
run() {  # name extra-args...
  local name="$1"
  shift
  local start=$SECONDS
  "$satstereo" dsm "${images[@]}" --labels "${labels[@]}" --aoi $aoi --out "$out/$name" --overwrite -q "$@" >/dev/null
  echo "$name: $((SECONDS - start)) s"
}
# Every run fills the enclosed holes (--fill-holes): on a city they are mostly occluded ground.
run selected10 --max-pairs 10 --fill-holes
run selected10_prior --max-pairs 10 --fill-holes --label-prior
run selected --max-pairs 6 --fill-holes
run random --config "$out/random_pairs.json" --fill-holes
score "10 selected pairs" "$out/selected10"
score "10 selected, label prior" "$out/selected10_prior"
score "6 selected pairs" "$out/selected"
score "6 random pairs" "$out/random"
