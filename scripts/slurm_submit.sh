#!/usr/bin/env bash
# Submits a planned run (satstereo plan ... --out RUN_DIR) to Slurm as three batch jobs:
#   1. the plan's jobs as one array of W tasks, each taking the next job nobody holds until none is
#      left (`satstereo run RUN_DIR`; with --fixed-shares task i runs `--index i --count W` instead),
#   2. the fusion tiles as an array of F tasks, the same way, started when every task of 1 has ended
#      (afterany: a failed task leaves no dependency that never resolves; fuse itself refuses, naming
#      the jobs that have not finished),
#   3. finish, after every task of 2 has ended (it names the jobs a missing tile lacks).
# The batch scripts and the tasks' logs go to RUN_DIR/slurm/. A task that dies or is requeued is
# simply run again: the stages are idempotent. Prints the three Slurm job ids, one per line.
#
# Usage: scripts/slurm_submit.sh RUN_DIR [--workers W] [--fusion-workers F] [--cpus C] [--fixed-shares]
#                                [--satstereo PATH] [-- SBATCH_OPTION...]
# e.g.   scripts/slurm_submit.sh /scratch/run --workers 64 --cpus 4 -- --partition=batch --time=02:00:00
set -euo pipefail

usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -ge 1 ] || usage
run_dir="$(cd "$1" && pwd)" || { echo "slurm_submit: $1: no such folder" >&2; exit 8; }
shift
workers=0 fusion_workers=0 cpus=1 fixed_shares=0
# The satstereo on PATH, else the build tree's beside this script (SATSTEREO_BUILD_DIR as the other scripts).
satstereo="$(command -v satstereo || true)"
if [ -z "$satstereo" ]; then
  here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  built="${SATSTEREO_BUILD_DIR:-$here/build}/apps/satstereo/satstereo"
  [ -x "$built" ] && satstereo="$built"
fi
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --workers) workers="$2"; shift 2 ;;
    --fusion-workers) fusion_workers="$2"; shift 2 ;;
    --cpus) cpus="$2"; shift 2 ;;
    --fixed-shares) fixed_shares=1; shift ;;
    --satstereo) satstereo="$2"; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) usage ;;
  esac
done
[ -n "$satstereo" ] && [ -x "$satstereo" ] ||
  { echo "slurm_submit: no satstereo on PATH nor in the build tree (--satstereo PATH)" >&2; exit 2; }
satstereo="$(cd "$(dirname "$satstereo")" && pwd)/$(basename "$satstereo")"
[ -f "$run_dir/plan.json" ] || { echo "slurm_submit: $run_dir/plan.json: no plan (run satstereo plan first)" >&2; exit 8; }
command -v sbatch >/dev/null || { echo "slurm_submit: sbatch is not on PATH" >&2; exit 2; }

# The plan's sizes: jobs and fusion tiles.
read -r jobs tiles < <(python3 -c 'import json,sys; p=json.load(open(sys.argv[1])); print(len(p["jobs"]), len(p["fusion_tiles"]))' "$run_dir/plan.json")
[ "$workers" -gt 0 ] || workers=$jobs
[ "$fusion_workers" -gt 0 ] || fusion_workers=$workers
[ "$workers" -le "$jobs" ] || workers=$jobs
[ "$fusion_workers" -le "$tiles" ] || fusion_workers=$tiles

mkdir -p "$run_dir/slurm/logs"
write_script() {  # NAME BODY [LOG]: LOG the log's name pattern (default NAME-ARRAYJOB_TASK.log)
  cat > "$run_dir/slurm/$1.sbatch" <<SCRIPT
#!/usr/bin/env bash
#SBATCH --job-name=satstereo-$1
#SBATCH --cpus-per-task=$cpus
#SBATCH --output=$run_dir/slurm/logs/${3:-$1-%A_%a.log}
set -euo pipefail
$2
SCRIPT
}
# Each task takes the next free job (or tile) by its lock file; fixed shares give task i the ids i mod W.
share() { [ "$fixed_shares" = 1 ] && echo "--index \"\$SLURM_ARRAY_TASK_ID\" --count $1 "; true; }
write_script jobs "exec \"$satstereo\" run \"$run_dir\" $(share "$workers")--threads $cpus -q"
write_script fuse "exec \"$satstereo\" fuse \"$run_dir\" $(share "$fusion_workers")--threads $cpus -q"
write_script finish "exec \"$satstereo\" finish \"$run_dir\" -q" "finish-%j.log"  # not an array: no %a

first=$(sbatch --parsable "${extra[@]}" --array="0-$((workers - 1))" "$run_dir/slurm/jobs.sbatch")
second=$(sbatch --parsable "${extra[@]}" --array="0-$((fusion_workers - 1))" --dependency="afterany:${first%%;*}" \
  "$run_dir/slurm/fuse.sbatch")
third=$(sbatch --parsable "${extra[@]}" --dependency="afterany:${second%%;*}" "$run_dir/slurm/finish.sbatch")
echo "${first%%;*}"
echo "${second%%;*}"
echo "${third%%;*}"
