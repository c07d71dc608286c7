#!/usr/bin/env bash
# Installs what is missing, builds, and runs satstereo on data it makes itself: the `small` synthetic
# city with 8 NITF views (UInt16, 11-bit, RPC00B, date and sun angles) and its ground truth, then
# `satstereo dsm` on its NITF views and labels over its AOI (with the jobs' diagnostics), `satstereo
# eval dsm` against the ground truth and its visibility bound, `satstereo eval losses` (where the
# missing cells were lost), and where the preview is; the RPC and matching commands on the real data
# in ../shared/data when that is present.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/bootstrap.sh"
build_dir="${SATSTEREO_BUILD_DIR:-$root/build}"
satstereo="$build_dir/apps/satstereo/satstereo"
out="${SATSTEREO_DEMO_DIR:-$root/out/demo}"
mkdir -p "$out"

echo "== satstereo synth: a synthetic city (0.49 km2 at 0.5 m, 8 views over 2 years) with exact ground truth"
"$satstereo" synth --out "$out/synth" --preset small --overwrite
echo "== satstereo info on two of its NITF views"
"$satstereo" info "$out/synth/view_00.ntf" "$out/synth/view_01.ntf"

echo "== satstereo dsm: the 8 NITF views and their label images -> DSM and label map (UTM, 0.5 m), holes filled"
aoi=$(sed -n 's/.*"aoi_lonlat": *\[\([^]]*\)\].*/\1/p' "$out/synth/manifest.json" | tr -d ' \n' | tr ',' ' ')
if [ -z "$aoi" ]; then  # pretty-printed manifest: the four numbers follow the key on their own lines
  aoi=$(awk '/"aoi_lonlat"/{f=1;next} f&&/\]/{exit} f{gsub(/[ ,]/,"");printf "%s ",$0}' "$out/synth/manifest.json")
fi
images=("$out"/synth/view_??.ntf)
labels=("$out"/synth/view_??_labels.tif)
# shellcheck disable=SC2086
"$satstereo" dsm "${images[@]}" --labels "${labels[@]}" --aoi $aoi --max-pairs 6 --fill-holes --diagnostics \
  --out "$out/dsm" --overwrite
echo "== satstereo eval dsm against the scene's ground truth (registered, then scored) and its visibility bound"
"$satstereo" eval dsm --dsm "$out/dsm/dsm.tif" --gt "$out/synth/gt/dsm.tif" --crop-to-dsm \
  --labels "$out/dsm/labels.tif" --gt-labels "$out/synth/gt/labels.tif" \
  --visibility "$out/synth/manifest.json" --pairs-of "$out/dsm/report.json"
echo "== satstereo eval losses: the step that lost each truth cell the DSM misses, per class and per pair"
"$satstereo" eval losses --run "$out/dsm" --scene "$out/synth/manifest.json"
echo "== preview (hillshade | labels): $out/dsm/preview.png; report: $out/dsm/report.json"

wv3="$root/../shared/data/shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF"
if [ -f "$wv3" ]; then
  echo "== satstereo info on a real WorldView-3 NITF with RPC00B"
  "$satstereo" info "$wv3"
  echo "== satstereo rpc check, and a 3x4 fit of a 512 px window over +-100 m"
  "$satstereo" rpc check "$wv3"
  "$satstereo" rpc fit "$wv3" --window 0 0 500 500 --height-range -70 130 -q
  echo "== the pixel of the ground point under pixel (250, 250) at 31 m, back and forth"
  "$satstereo" rpc localize "$wv3" 250 250 31 | awk '{print $1, $2, 31}' | "$satstereo" rpc project "$wv3" -
fi
cones="$root/../shared/data/middlebury_cones_pandora"
if [ -f "$cones/Cones_LEFT.tif" ]; then
  echo "== satstereo match: MGM on Middlebury Cones, holes filled by WLS"
  "$satstereo" match "$cones/Cones_LEFT.tif" "$cones/Cones_RIGHT.tif" --out "$out/cones_disparity.tif" \
    --method mgm --disparity-range 0 63 --cost census5x5 --p2 32 --p2-gamma 16 --speckle-size 50 \
    --wls-fill --wls-keep --json -q
fi
echo "demo: outputs in $out"
