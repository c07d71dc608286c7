#!/usr/bin/env bash
# Where a run's time goes, stage by stage, on the two real scenes: the Pléiades pair over s2p's ROI
# and the WHU-TLC ZY-3 triple-view blocks 0066 and 0067. Each scene runs `satstereo dsm` RUNS times
# (wall seconds, process start to exit: min / median / max); the last run's report.json then gives
# each stage's seconds and what it processed, printed as a rate beside the rate its kernel reaches
# in benchmarks/ on as many threads (sgm_bench's MGM 8 paths at D = 128, rpc_bench's batched RPC
# projection and localization). The table in benchmarks/README.md ("Where a run's time goes")
# comes from this script.
# Usage: scripts/profile.sh [OUT_DIR] (default out/profile). Needs a Release build (scripts/test.sh
# makes one) and ../shared/data; RUNS (default 5) and THREADS (default 2) from the environment.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SATSTEREO_BUILD_DIR:-$root/build}"
satstereo="$build/apps/satstereo/satstereo"
data="${SATSTEREO_DATA_DIR:-$root/../shared/data}"
out="${1:-$root/out/profile}"
runs="${RUNS:-5}"
threads="${THREADS:-2}"
for f in "$satstereo" "$build/benchmarks/sgm_bench" "$build/benchmarks/rpc_bench"; do
  [ -x "$f" ] || { echo "no $f: build first (scripts/test.sh)" >&2; exit 1; }
done
[ -d "$data/s2p_pleiades/input_pair" ] && [ -d "$data/whu_tlc_dev/image" ] ||
  { echo "no real data under $data (s2p_pleiades, whu_tlc_dev)" >&2; exit 1; }
mkdir -p "$out"

# The kernels' rates on one thread, from the benchmarks (JSON output, the counters they print).
"$build/benchmarks/sgm_bench" --benchmark_filter="BM_Mgm8/128/$threads/" --benchmark_min_time=0.5 \
  --benchmark_out="$out/sgm_bench.json" --benchmark_out_format=json > /dev/null 2>&1
"$build/benchmarks/rpc_bench" --benchmark_filter="BM_Satstereo(Project|Localize)Batch/$threads/" --benchmark_min_time=0.5 \
  --benchmark_out="$out/rpc_bench.json" --benchmark_out_format=json > /dev/null 2>&1

whu_images() {  # block
  local v
  for v in 0 1 2; do
    echo "$data/whu_tlc_dev/image/$v/$1.png:$data/whu_tlc_dev/rpc/$v/$1.rpc"
  done
}

scene() {  # name, then the arguments of dsm
  local name="$1" run start
  shift
  : > "$out/$name.wall"
  for run in $(seq "$runs"); do
    start=$(date +%s.%N)
    "$satstereo" dsm "$@" --threads "$threads" --out "$out/$name" --overwrite -q > /dev/null
    python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$start" "$(date +%s.%N)" >> "$out/$name.wall"
  done
}

scene pleiades "$data/s2p_pleiades/input_pair/img_01.tif" "$data/s2p_pleiades/input_pair/img_02.tif" \
  --aoi 55.648510 -21.232170 55.651930 -21.228946
for block in base0126block0066 base0126block0067; do
  mapfile -t images < <(whu_images "$block")
  scene "zy3_${block: -4}" "${images[@]}"
done

python3 - "$out" "$threads" pleiades zy3_0066 zy3_0067 <<'PY'
import json, os, statistics, sys

out, threads, scenes = sys.argv[1], sys.argv[2], sys.argv[3:]

def counter(path, name, key):
    for b in json.load(open(os.path.join(out, path)))["benchmarks"]:
        if b["name"].startswith(name):
            return b[key]
    raise SystemExit("no %s in %s" % (name, path))

# Kernel rates on the run's threads: MGM 8 in disparity cells per second; RPC projection / localization in
# points per second (the benchmark's batch size over its real time).
mgm = counter("sgm_bench.json", "BM_Mgm8/128/%s/" % threads, "MDE/s")
def per_second(name):
    for b in json.load(open(os.path.join(out, "rpc_bench.json")))["benchmarks"]:
        if b["name"].startswith(name):
            return b["items_per_second"] if "items_per_second" in b else None
    return None
project = per_second("BM_SatstereoProjectBatch/%s/" % threads)
localize = per_second("BM_SatstereoLocalizeBatch/%s/" % threads)

def rate(value, unit):
    for scale, prefix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if value >= scale:
            return "%.1f %s%s/s" % (value / scale, prefix, unit)
    return "%.0f %s/s" % (value, unit)

print("kernels (%s threads): MGM 8 at D = 128 %s%s%s" % (
    threads, rate(mgm, "cells"),
    ", RPC projection " + rate(project, "points") if project else "",
    ", localization " + rate(localize, "points") if localize else ""))
for name in scenes:
    walls = sorted(float(x) for x in open(os.path.join(out, name + ".wall")))
    r = json.load(open(os.path.join(out, name, "report.json")))
    s = r["seconds"]
    jobs = [t for t in r["tiles"] if t.get("details")]
    pixels = sum(t["details"]["crop"][0] * t["details"]["crop"][1] for t in jobs)
    cells = sum(t["details"]["crop"][0] * t["details"]["crop"][1] *
                (t["details"]["disparity_range"][1] - t["details"]["disparity_range"][0] + 1) for t in jobs)
    disparities = sum(t["details"]["triangulation"]["valid_disparities"] for t in jobs)
    points = r["fusion"]["points"]
    grid = r["fusion"]["cells"]
    print()
    print("%s: wall %.2f / %.2f / %.2f s (min / median / max of %d), %d jobs, %d points, peak %.0f MB" % (
        name, walls[0], statistics.median(walls), walls[-1], len(walls), len(jobs), points, r["peak_rss_mb"]))
    print("  %-12s %8s  %-34s %s" % ("stage", "seconds", "throughput", "kernel"))
    rows = [
        ("views", s.get("views"), "", ""),
        ("heights", s.get("heights"), "", ""),
        ("pairs", s.get("pairs"), "", ""),
        ("rectify", s.get("rectify_job_seconds"), pixels and rate(pixels / max(s["rectify_job_seconds"], 1e-9), "px"), ""),
        ("match", s.get("match_job_seconds"), cells and rate(cells / max(s["match_job_seconds"], 1e-9), "cells"),
         rate(mgm, "cells")),
        ("triangulate", s.get("triangulate_job_seconds"),
         disparities and rate(disparities / max(s["triangulate_job_seconds"], 1e-9), "points"),
         localize and "localization " + rate(localize, "points") or ""),
        ("label check", s.get("label_check_job_seconds"), "", ""),
        ("fusion", s.get("fusion"), points and rate(points / max(s.get("fusion") or 1e-9, 1e-9), "points"), ""),
        ("write", s.get("write"), grid and rate(grid / max(s.get("write") or 1e-9, 1e-9), "cells"), ""),
        ("total", s.get("total"), "", ""),
    ]
    for stage, seconds, throughput, kernel in rows:
        if seconds is None:
            continue
        print("  %-12s %8.3f  %-34s %s" % (stage, seconds, throughput or "", kernel))
PY
