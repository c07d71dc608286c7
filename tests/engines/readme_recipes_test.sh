#!/usr/bin/env bash
# The README's GNU Parallel and Slurm recipes (and GNU Parallel's with --joblog, --retries and --halt),
# run as the README writes them: each fenced block after
# its "<!-- recipe: NAME -->" marker, with IMAGES... replaced by a tiny scene's images, from a fresh
# install prefix (`cmake --install`) whose bin/ is the only satstereo on PATH, in a folder of its own
# (the Slurm one with the clone's scripts/ beside it). Each run must give the bytes of `satstereo dsm`.
# The single-node Slurm is started by this test and stopped after it (scripts/local_slurm.sh).
# Usage: readme_recipes_test.sh BUILD_DIR REPOSITORY_ROOT. Exit 77 (skipped) when GNU Parallel or
# Slurm is missing, unless CI=true.
set -uo pipefail
build="$1"
root="$2"
source "$root/tests/engines/engine_support.sh"
command -v parallel >/dev/null || skip "GNU Parallel is not installed (scripts/bootstrap.sh installs it)"
command -v sbatch >/dev/null || skip "sbatch is not installed (scripts/bootstrap.sh installs slurm-wlm and munge)"
make_work recipes

# The install, and nothing else of satstereo on PATH.
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log" 2>&1 || fail "cmake --install: $(tail -3 "$work/install.log")"
clean_path=""
IFS=: read -ra dirs <<<"$PATH"
for d in "${dirs[@]}"; do [ -x "$d/satstereo" ] || clean_path="$clean_path${clean_path:+:}$d"; done
export PATH="$work/prefix/bin:$clean_path"
[ "$(command -v satstereo)" = "$work/prefix/bin/satstereo" ] || fail "satstereo on PATH is $(command -v satstereo)"

# The scene and the one-process reference.
satstereo synth --out "$work/data" --preset tiny --views 3 --seed 7 -q || fail "synth"
echo '{"tile_size_px": 128, "fusion": {"tile_cells": 64}}' > "$work/config.json"
images="$work/data/view_00.ntf $work/data/view_01.ntf $work/data/view_02.ntf --labels $work/data/view_00_labels.tif"
images="$images $work/data/view_01_labels.tif $work/data/view_02_labels.tif --config $work/config.json"
satstereo dsm $images --out "$work/reference" -q >/dev/null || fail "satstereo dsm"

recipe() {  # NAME: the README's block after its marker, IMAGES... replaced
  awk -v marker="<!-- recipe: $1 -->" '!found && index($0, marker) {found = 1; next}
    found && /^ *```sh/ {inside = 1; next} inside && /^ *```/ {exit} inside {print}' "$root/README.md" |
    sed "s|IMAGES\.\.\.|$images|g"
}
same_bytes() {  # RUN_DIR WHAT
  for f in dsm.tif labels.tif count.tif spread.tif uncertainty.tif cloud.ply preview.png; do
    cmp -s "$work/reference/$f" "$1/$f" || fail "$2: $f differs from satstereo dsm's"
  done
}

# GNU Parallel.
mkdir -p "$work/parallel"
recipe gnu-parallel > "$work/parallel.sh"
grep -q "parallel" "$work/parallel.sh" || fail "no GNU Parallel recipe in the README"
(cd "$work/parallel" && bash -e "$work/parallel.sh" </dev/null >"$work/parallel.log" 2>&1) ||
  fail "the GNU Parallel recipe: $(tail -5 "$work/parallel.log")"
same_bytes "$work/parallel/run" "GNU Parallel"
echo "GNU Parallel recipe: $(grep -c . "$work/parallel.sh") lines, the bytes of satstereo dsm"

# GNU Parallel with its joblog, retries and halt ("When something fails"), on a planned run.
mkdir -p "$work/retries"
recipe gnu-parallel-retries > "$work/retries.sh"
grep -q "joblog" "$work/retries.sh" || fail "no GNU Parallel recipe with --joblog in the README"
(cd "$work/retries" && satstereo plan $images --out run -q >/dev/null && bash -e "$work/retries.sh" </dev/null \
  >"$work/retries.log" 2>&1) || fail "the GNU Parallel recipe with retries: $(tail -5 "$work/retries.log")"
same_bytes "$work/retries/run" "GNU Parallel with retries"
[ "$(awk 'NR > 1 && $7 != 0' "$work/retries/run/jobs.joblog" | wc -l)" -eq 0 ] || fail "a worker failed: $(cat "$work/retries/run/jobs.joblog")"
echo "GNU Parallel recipe with --joblog, --retries and --halt: the bytes of satstereo dsm"

# Slurm, from a folder with the clone's scripts beside it.
start_slurm
mkdir -p "$work/clone"
ln -s "$root/scripts" "$work/clone/scripts"
recipe slurm > "$work/slurm.sh"
grep -q "slurm_submit.sh" "$work/slurm.sh" || fail "no Slurm recipe in the README"
(cd "$work/clone" && bash -e "$work/slurm.sh" </dev/null >"$work/slurm.out" 2>"$work/slurm.err") ||
  fail "the Slurm recipe: $(tail -5 "$work/slurm.err")"
mapfile -t ids < <(grep -E '^[0-9]+$' "$work/slurm.out")
[ ${#ids[@]} -eq 3 ] || fail "the Slurm recipe printed ${#ids[@]} job ids: $(cat "$work/slurm.out")"
wait_for "${ids[@]}"
grep -q "$work/prefix/bin/satstereo" "$work/clone/run/slurm/jobs.sbatch" || fail "the batch scripts do not run the installed satstereo"
same_bytes "$work/clone/run" "Slurm"
echo "Slurm recipe: the bytes of satstereo dsm, the installed binary in the batch scripts"
echo "3 passed, 0 failed"
