#!/usr/bin/env bash
# The city-scale measurements (README "City scale"): the synthetic `city` preset (2 x 2 km at 0.5 m,
# 12 views over 2 years), its 10 best pairs, run
#   - by `satstereo dsm` (one process),
#   - stage by stage through a local single-node Slurm (scripts/local_slurm.sh, slurm_submit.sh, 2
#     workers), every process timed (wall, peak RSS) by a wrapper the batch scripts call,
#   - stage by stage on a sixteenth of the AOI (its central 500 x 500 m: a quarter of the side),
# then the DSM against the ground truth (eval dsm, registered, --crop-to-dsm). About 60 min here.
# Usage: scripts/measure_city.sh [DATA_DIR] [OUT_DIR] (defaults out/city_data, out/city). As root, for Slurm.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
satstereo="${SATSTEREO_BUILD_DIR:-$root/build}/apps/satstereo/satstereo"
data="${1:-$root/out/city_data}"
out="${2:-$root/out/city}"
mkdir -p "$out"
[ -f "$data/manifest.json" ] || "$satstereo" synth --out "$data" --preset city --seed 5 -q
images=("$data"/view_??.ntf)
labels=("$data"/view_??_labels.tif)
args=("${images[@]}" --labels "${labels[@]}" --max-pairs 10)

timed() {  # NAME COMMAND...: runs it, appends "NAME wall_s peak_mb" to $out/stages.txt
  local name="$1"
  shift
  /usr/bin/time -f "%e %M" -o "$out/time.txt" "$@" >/dev/null
  read -r wall kb < "$out/time.txt"
  printf "%-22s %8.1f s %8.0f MB\n" "$name" "$wall" "$((kb / 1024))" | tee -a "$out/stages.txt"
}
: > "$out/stages.txt"
rm -rf "$out/dsm" "$out/sixteenth" "$out/slurm" "$out/slurm_cluster"
timed "dsm" "$satstereo" dsm "${args[@]}" --out "$out/dsm" -q
# A sixteenth: the central square of a quarter of the side.
read -r epsg e0 n0 e1 n1 < <(python3 - "$out/dsm/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
e0, n0, e1, n1 = r["aoi_map"]
ce, cn, q = (e0 + e1) / 2, (n0 + n1) / 2, (e1 - e0) / 8
print(r["crs"].split(":")[1], ce - q, cn - q, ce + q, cn + q)
PY
)
sixteenth=("${images[@]}" --labels "${labels[@]}" --max-pairs 10 --aoi-map "$e0" "$n0" "$e1" "$n1" --epsg "$epsg")
# Its stages run as the Slurm tasks below run them (two workers of one thread each), so that each
# stage's peak compares with the whole AOI's for the same command.
timed "plan (1/16)" "$satstereo" plan "${sixteenth[@]}" --out "$out/sixteenth" -q
for i in 0 1; do timed "run (1/16)" "$satstereo" run "$out/sixteenth" --index $i --count 2 --threads 1 -q; done
for i in 0 1; do timed "fuse (1/16)" "$satstereo" fuse "$out/sixteenth" --index $i --count 2 --threads 1 -q; done
timed "finish (1/16)" "$satstereo" finish "$out/sixteenth" -q

# Slurm: plan, then the arrays; wall time from the plan's start to the end of finish. Each task runs
# satstereo through a wrapper that appends its wall time and peak RSS to $out/tasks.txt.
if started="$("$root/scripts/local_slurm.sh" start "$out/slurm_cluster")"; then
  eval "$started"
  : > "$out/tasks.txt"
  cat > "$out/timed_satstereo" <<WRAP
#!/usr/bin/env bash
exec /usr/bin/time -a -o "$out/tasks.txt" -f "\$1 %e s %M KB" "$satstereo" "\$@"
WRAP
  chmod +x "$out/timed_satstereo"
  start=$(date +%s.%N)
  "$out/timed_satstereo" plan "${args[@]}" --out "$out/slurm" -q >/dev/null
  mapfile -t ids < <("$root/scripts/slurm_submit.sh" "$out/slurm" --workers 2 --satstereo "$out/timed_satstereo")
  while [ -n "$(squeue -h -j "${ids[0]},${ids[1]},${ids[2]}" 2>/dev/null)" ]; do sleep 0.5; done
  python3 -c "import sys; print('%-22s %8.1f s' % ('slurm (plan to finish)', float(sys.argv[2]) - float(sys.argv[1])))" \
    "$start" "$(date +%s.%N)" | tee -a "$out/stages.txt"
  "$root/scripts/local_slurm.sh" stop "$out/slurm_cluster"
  awk '{printf "%-22s %8.1f s %8.0f MB\n", "slurm task: " $1, $2, $4 / 1024}' "$out/tasks.txt" | tee -a "$out/stages.txt"
  for f in dsm.tif labels.tif count.tif spread.tif cloud.ply preview.png; do
    cmp -s "$out/dsm/$f" "$out/slurm/$f" || echo "slurm: $f differs from dsm's" | tee -a "$out/stages.txt"
  done
else
  echo "slurm: the local cluster did not start (needs root, slurm-wlm and munge)" | tee -a "$out/stages.txt"
fi

python3 - "$out/dsm/report.json" "$(nproc)" <<'PY' | tee -a "$out/stages.txt"
import json, sys
r = json.load(open(sys.argv[1]))
cores = int(sys.argv[2])
g = r["grid"]
mpx = g["width"] * g["height"] / 1e6  # the AOI in cells of the images' GSD
pairs = len(r["pairs"])
print("jobs %d (%d done), %d pairs, grid %d x %d, %.1f M points; throughput %.3f Mpx x pairs per core-second"
      % (r["jobs"]["total"], r["jobs"]["done"], pairs, g["width"], g["height"], r["fusion"]["points"] / 1e6,
         mpx * pairs / (r["seconds"]["total"] * cores)))
PY
"$satstereo" eval dsm --dsm "$out/dsm/dsm.tif" --gt "$data/gt/dsm.tif" --labels "$out/dsm/labels.tif" \
  --gt-labels "$data/gt/labels.tif" --crop-to-dsm --json -q |
  python3 -c "import json,sys; m=json.load(sys.stdin); print('against the truth (registered): median |dZ| %.3f m, completeness %.1f %%, combined mIoU %.3f' % (m['median_abs_dz_m'], 100 * m['completeness'], m['combined_miou']))" |
  tee -a "$out/stages.txt"
