# Sourced by the engine tests: a work folder removed at exit, the single-node Slurm they start and
# stop (scripts/local_slurm.sh), and their verdicts. Needs $root (the repository) set first.

# Exit 77 (skipped), or fail when CI=true (CI installs every engine).
skip() {
  if [ "${CI:-}" = true ]; then echo "FAIL: $1 (and CI=true)"; exit 1; fi
  echo "SKIP: $1"; exit 77
}
fail() { echo "FAIL: $1"; exit 1; }

# NAME: a new folder in $work, removed at exit with the Slurm started in it.
make_work() {
  work="$(mktemp -d "/tmp/satstereo-$1-XXXXXX")"
  trap '"$root/scripts/local_slurm.sh" stop "$work/slurm" >/dev/null 2>&1; rm -rf "$work"' EXIT
}

# Starts the single-node Slurm in $work/slurm and exports its SLURM_CONF; skips when it cannot start.
start_slurm() {
  command -v sbatch >/dev/null || skip "sbatch is not installed (scripts/bootstrap.sh installs slurm-wlm and munge)"
  local started
  started="$("$root/scripts/local_slurm.sh" start "$work/slurm" 2>"$work/slurm_start.err")" ||
    skip "the single-node Slurm cannot start: $(cat "$work/slurm_start.err")"
  eval "$started"
}

# JOB_ID...: waits until none is in the queue, at most 300 s.
wait_for() {
  local list
  list=$(IFS=,; echo "$*")
  for _ in $(seq 600); do
    [ -z "$(squeue -h -j "$list" 2>/dev/null)" ] && return 0
    sleep 0.5
  done
  fail "Slurm jobs $list still queued after 300 s: $(squeue -h -j "$list" -o '%i %T %r' 2>/dev/null)"
}
