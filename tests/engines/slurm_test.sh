#!/usr/bin/env bash
# Planned runs on a real Slurm: a single-node cluster (scripts/local_slurm.sh: munged, slurmctld,
# slurmd) started by this test and stopped after it. scripts/slurm_submit.sh submits the jobs as an
# array whose tasks take the next free job, fusion as an array that waits for it to end, finish after.
# - The run gives the bytes of `satstereo dsm`; without satstereo on PATH the script takes the build
#   tree's binary.
# - A task that dies and a job left out: nothing stays pending, finish names the job, a resubmission
#   finishes the run.
# - scancel of a running array stops the job in flight, leaves no temporary; a resubmission gives
#   the bytes of `satstereo dsm`.
# Usage: slurm_test.sh SATSTEREO_BINARY REPOSITORY_ROOT. Exit 77 (skipped) when Slurm cannot be
# started, unless CI=true.
set -uo pipefail
cli="$1"
root="$2"
source "$root/tests/engines/engine_support.sh"
make_work slurm
start_slurm

# Without satstereo on PATH, slurm_submit.sh takes the build tree's (SATSTEREO_BUILD_DIR, as the other
# scripts), here with an sbatch that only prints an id.
mkdir -p "$work/fakebin"
printf '#!/bin/sh\necho 42\n' > "$work/fakebin/sbatch"
chmod +x "$work/fakebin/sbatch"
mkdir -p "$work/lookup"
python3 -c 'import json; json.dump({"jobs": [{}], "fusion_tiles": [{}]}, open("'"$work"'/lookup/plan.json", "w"))'
build_dir="$(cd "$(dirname "$cli")/../.." && pwd)"
PATH="$work/fakebin:/usr/bin:/bin" SATSTEREO_BUILD_DIR="$build_dir" "$root/scripts/slurm_submit.sh" "$work/lookup" >/dev/null ||
  fail "slurm_submit.sh without satstereo on PATH"
grep -q "\"$build_dir/apps/satstereo/satstereo\" run" "$work/lookup/slurm/jobs.sbatch" ||
  fail "slurm_submit.sh did not take the build tree's binary: $(tail -1 "$work/lookup/slurm/jobs.sbatch")"

# The scene, the one-process reference, and the plan.
"$cli" synth --out "$work/data" --preset tiny --views 3 --seed 7 -q || fail "synth"
echo '{"tile_size_px": 128, "fusion": {"tile_cells": 64}}' > "$work/config.json"
images=("$work"/data/view_0{0,1,2}.ntf --labels "$work"/data/view_0{0,1,2}_labels.tif --config "$work/config.json")
"$cli" dsm "${images[@]}" --out "$work/reference" -q >/dev/null || fail "satstereo dsm"
"$cli" plan "${images[@]}" --out "$work/run" -q >/dev/null || fail "satstereo plan"

start=$(date +%s.%N)
mapfile -t ids < <("$root/scripts/slurm_submit.sh" "$work/run" --workers 2 --satstereo "$cli")
[ ${#ids[@]} -eq 3 ] || fail "slurm_submit.sh printed ${#ids[@]} job ids"
wait_for "${ids[@]}"
wall=$(python3 -c "import sys; print('%.1f' % (float(sys.argv[2]) - float(sys.argv[1])))" "$start" "$(date +%s.%N)")

tasks=$(ls "$work/run/slurm/logs" | wc -l)
[ "$tasks" -eq 5 ] || fail "expected 5 task logs (2 jobs, 2 fusion, 1 finish), found $tasks: $(ls "$work/run/slurm/logs")"
for f in dsm.tif labels.tif count.tif spread.tif uncertainty.tif cloud.ply preview.png; do
  cmp -s "$work/reference/$f" "$work/run/$f" || fail "$f from Slurm differs from satstereo dsm's ($(cat "$work/run/slurm/logs/"*.log | tail -5))"
done
jobs=$(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["jobs"]))' "$work/run/plan.json")
echo "slurm: $jobs jobs in 2 array tasks, fusion in 2, finish: the bytes of satstereo dsm, ${wall} s from submission"
ls "$work/run/slurm/logs" | grep -q '^finish-[0-9]*\.log$' || fail "finish's log is not finish-JOBID.log: $(ls "$work/run/slurm/logs")"

# A failed task: job task 1 dies at once, and task 0 leaves job 0 out (as a job that failed). Fusion
# and finish still run (afterany), nothing stays pending, finish names job 0; submitted again with
# the real binary, the run finishes with the bytes of satstereo dsm.
"$cli" plan "${images[@]}" --out "$work/failing" -q >/dev/null || fail "satstereo plan"
first_job=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["jobs"][0]["name"])' "$work/failing/plan.json")
cat > "$work/flaky" <<FLAKY
#!/usr/bin/env bash
if [ "\$1" = run ] && [ "\${SLURM_ARRAY_TASK_ID:-}" = 1 ]; then echo "the test's task dies" >&2; exit 1; fi
if [ "\$1" = run ]; then dir="\$2"; shift 2; exec "$cli" run "\$dir" --jobs 1- "\$@"; fi
exec "$cli" "\$@"
FLAKY
chmod +x "$work/flaky"
mapfile -t ids < <("$root/scripts/slurm_submit.sh" "$work/failing" --workers 2 --satstereo "$work/flaky")
[ ${#ids[@]} -eq 3 ] || fail "slurm_submit.sh printed ${#ids[@]} job ids"
wait_for "${ids[@]}"
finish_log=$(ls "$work/failing/slurm/logs"/finish-*.log)
grep -q "$first_job" "$finish_log" || fail "finish's log does not name $first_job: $(cat "$finish_log")"
grep -q "not run" "$finish_log" || fail "finish's log does not say why: $(cat "$finish_log")"
[ ! -e "$work/failing/dsm.tif" ] || fail "finish wrote a DSM without job 0"
mapfile -t ids < <("$root/scripts/slurm_submit.sh" "$work/failing" --workers 2 --satstereo "$cli")
wait_for "${ids[@]}"
for f in dsm.tif labels.tif count.tif spread.tif uncertainty.tif cloud.ply preview.png; do
  cmp -s "$work/reference/$f" "$work/failing/$f" || fail "$f after the resubmission differs from satstereo dsm's"
done
echo "slurm: a failed task leaves nothing pending, finish names $first_job, and a resubmission finishes the run"

# scancel while a job runs: one slow job (a wide height range over the full volume, about 2 s of
# matching), cancelled once it has started: the task stops in it (SIGTERM, exit 10), leaves no
# temporary, and a resubmission gives the bytes of satstereo dsm.
echo '{"pairs": [[0, 1]], "matching": {"search": "full"}}' > "$work/slow.json"
slow=("$work"/data/view_0{0,1,2}.ntf --config "$work/slow.json" --height-range -150 450)
"$cli" dsm "${slow[@]}" --out "$work/slow_reference" -q >/dev/null || fail "satstereo dsm (slow)"
"$cli" plan "${slow[@]}" --out "$work/cancelled" -q >/dev/null || fail "satstereo plan (slow)"
mapfile -t ids < <("$root/scripts/slurm_submit.sh" "$work/cancelled" --workers 1 --satstereo "$cli")
for _ in $(seq 3000); do
  ls -a "$work/cancelled/jobs" 2>/dev/null | grep -q '^\.tmp-' && break
  sleep 0.01
done
ls -a "$work/cancelled/jobs" 2>/dev/null | grep -q '^\.tmp-' || fail "the slow job did not start"
sleep 0.3
cancelled_at=$(date +%s.%N)
scancel "${ids[0]}" "${ids[1]}" "${ids[2]}"
wait_for "${ids[@]}"
stopped=$(python3 -c "import sys; print('%.1f' % (float(sys.argv[2]) - float(sys.argv[1])))" "$cancelled_at" "$(date +%s.%N)")
grep -q "interrupted by SIGTERM" "$work/cancelled/slurm/logs"/jobs-*.log ||
  fail "the task did not stop on SIGTERM: $(cat "$work/cancelled/slurm/logs"/jobs-*.log)"
[ -z "$(find "$work/cancelled" -name '*.tmp-*')" ] || fail "scancel left temporaries: $(find "$work/cancelled" -name '*.tmp-*')"
[ ! -e "$work/cancelled/jobs/$(ls "$work/cancelled/jobs" | head -1)/status.json" ] || fail "the job ran to its end"
mapfile -t ids < <("$root/scripts/slurm_submit.sh" "$work/cancelled" --workers 1 --satstereo "$cli")
wait_for "${ids[@]}"
for f in dsm.tif labels.tif count.tif spread.tif uncertainty.tif cloud.ply preview.png; do
  [ "$f" = labels.tif ] && continue  # no labels in this run
  cmp -s "$work/slow_reference/$f" "$work/cancelled/$f" || fail "$f after scancel and resubmission differs from satstereo dsm's"
done
echo "slurm: scancel stops the job in flight (the queue empty ${stopped} s later), no temporary, and a resubmission gives dsm's bytes"
echo "3 passed, 0 failed"
