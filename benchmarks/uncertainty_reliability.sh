#!/usr/bin/env bash
# The calibration of uncertainty.tif on scenes the model was not fitted on (docs/uncertainty.md): the
# synthetic `small` city with seed 4, run as scripts/demo.sh runs it, and the central sixteenth of the
# `city` preset with seed 5 (500 x 500 m, 10 pairs, as scripts/measure_city.sh runs it). For each,
# `satstereo eval uncertainty` prints the shares within the 68 % and 90 % bounds and the reliability
# diagram (per decile of each bound: its median against the observed quantile of |dZ|). The ZY-3
# blocks' figures, each by a model fitted without it, are the e2e/uncertainty_fit test's output.
# About 25 min here, most of it generating the city. Usage: benchmarks/uncertainty_reliability.sh [OUT]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
satstereo="${SATSTEREO_BUILD_DIR:-$root/build}/apps/satstereo/satstereo"
out="${1:-$root/out/reliability}"
mkdir -p "$out"

aoi_of() {  # MANIFEST: the scene's AOI in lon / lat
  python3 -c "import json, sys; print(*json.load(open(sys.argv[1]))['scene']['aoi_lonlat'])" "$1"
}

[ -f "$out/small4/manifest.json" ] || "$satstereo" synth --out "$out/small4" --preset small --seed 4 -q
# shellcheck disable=SC2046
"$satstereo" dsm "$out"/small4/view_??.ntf --labels "$out"/small4/view_??_labels.tif --aoi $(aoi_of "$out/small4/manifest.json") \
  --max-pairs 6 --fill-holes --out "$out/small4_run" --overwrite -q
echo "== small, seed 4 (the demo's command)"
"$satstereo" eval uncertainty --run "$out/small4_run" --gt "$out/small4/gt/dsm.tif" --crop-to-dsm

[ -f "$out/city5/manifest.json" ] || "$satstereo" synth --out "$out/city5" --preset city --seed 5 -q
read -r epsg e0 n0 e1 n1 < <(python3 - "$out/city5/manifest.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
e0, n0, e1, n1 = m["scene"]["aoi_utm"]
ce, cn, q = (e0 + e1) / 2, (n0 + n1) / 2, (e1 - e0) / 8
print(m["scene"]["crs"].split(":")[1], ce - q, cn - q, ce + q, cn + q)
PY
)
"$satstereo" dsm "$out"/city5/view_??.ntf --labels "$out"/city5/view_??_labels.tif --max-pairs 10 \
  --aoi-map "$e0" "$n0" "$e1" "$n1" --epsg "$epsg" --out "$out/city16_run" --overwrite -q
echo "== city, seed 5, the central sixteenth"
"$satstereo" eval uncertainty --run "$out/city16_run" --gt "$out/city5/gt/dsm.tif" --crop-to-dsm
