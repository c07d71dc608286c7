#!/usr/bin/env bash
# Measures `satstereo dsm` on the Pléiades pair's ROI (the ROI of s2p's own config in
# ../shared/data/s2p_pleiades/input_pair): wall time of 3 runs and the report's seconds per stage and
# peak RSS (the speed target: s2p takes 28 s on this machine, the target is 3 s), then the DSM against
# s2p's (`eval dsm`, not registered and registered) and both DSMs' coverage of our grid.
# Usage: scripts/measure_pleiades.sh [OUT_DIR] (default out/pleiades). Needs a build and GDAL's tools.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
satstereo="${SATSTEREO_BUILD_DIR:-$root/build}/apps/satstereo/satstereo"
data="$root/../shared/data/s2p_pleiades"
out="${1:-$root/out/pleiades}"
[ -d "$data/input_pair" ] || { echo "no $data/input_pair: the Pléiades data is not beside the repository" >&2; exit 1; }
mkdir -p "$out"
aoi=(55.648510 -21.232170 55.651930 -21.228946)
for run in 1 2 3; do
  start=$(date +%s.%N)
  "$satstereo" dsm "$data/input_pair/img_01.tif" "$data/input_pair/img_02.tif" --aoi "${aoi[@]}" \
    --out "$out/dsm" --overwrite -q >/dev/null
  python3 -c "import sys; print('run %s: %.2f s wall' % (sys.argv[1], float(sys.argv[3]) - float(sys.argv[2])))" \
    "$run" "$start" "$(date +%s.%N)"
done
python3 - "$out/dsm/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print("last run's report: %.2f s, peak RSS %.0f MB; stages:" % (r["seconds"]["total"], r["peak_rss_mb"]),
      ", ".join("%s %.2f" % (k, v) for k, v in r["seconds"].items() if k != "total"))
PY
for register in "--no-register" ""; do
  "$satstereo" eval dsm --dsm "$out/dsm/dsm.tif" --gt "$data/expected_output/pair/dsm.tif" $register --json -q |
    python3 -c "import json,sys; m=json.load(sys.stdin); print('against s2p (%s): median |dZ| %.3f m over %d cells' % (sys.argv[1] or 'registered', m['median_abs_dz_m'], m['both_cells']))" "$register"
done
# Coverage of our grid: ours, and s2p's DSM resampled onto it.
read -r e0 n1 e1 n0 res < <(python3 - "$out/dsm/report.json" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))["grid"]
t = g["geotransform"]
print(t[0], t[3], t[0] + t[1] * g["width"], t[3] + t[5] * g["height"], t[1])
PY
)
gdalwarp -q -overwrite -te "$e0" "$n0" "$e1" "$n1" -tr "$res" "$res" -r near \
  "$data/expected_output/pair/dsm.tif" "$out/s2p_on_our_grid.tif"
for f in "$out/dsm/dsm.tif" "$out/s2p_on_our_grid.tif"; do
  echo "coverage of our grid: $(gdalinfo -stats "$f" | sed -n 's/.*STATISTICS_VALID_PERCENT=//p') % ($(basename "$f"))"
done
rm -f "$out"/*.aux.xml "$out"/dsm/*.aux.xml
