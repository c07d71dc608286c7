#!/usr/bin/env bash
# Installs what is missing, builds, and runs satstereo on data it makes itself: a WorldView-like
# NITF (UInt16, 11-bit, with acquisition date and sun angles) written with GDAL, then `satstereo info`
# on it, and on the real WorldView-3 NITF in ../shared/data when that is present.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/bootstrap.sh"
build_dir="${SATSTEREO_BUILD_DIR:-$root/build}"
satstereo="$build_dir/apps/satstereo/satstereo"
out="${SATSTEREO_DEMO_DIR:-$root/out/demo}"
mkdir -p "$out"

# A 512 x 512 UInt16 image with 11 significant bits, as WorldView-3 panchromatic is stored.
# USE00A: sun elevation 56.7 deg, azimuth 123.4 deg, obliquity 12.34 deg (STDI-0002 Appendix D layout).
use00a="$(printf '04500050 02047       12.34+00.00%37s0000000001000000            056.7123.4' '')"
stdidc="$(printf '%-14sWV03%-71s' 20150317153012 '')"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
gdal_create -q -of GTiff -outsize 512 512 -ot Byte -burn 128 "$tmp/flat.tif"
gdal_translate -q -of NITF -ot UInt16 -scale 0 255 0 2047 -co ABPP=11 \
  -co "TRE=USE00A=$use00a" -co "FILE_TRE=STDIDC=$stdidc" "$tmp/flat.tif" "$out/synthetic.ntf"

echo "== satstereo info on a generated NITF"
"$satstereo" info "$out/synthetic.ntf"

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
