#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test with ctest, then every fuzz target for
# $SATSTEREO_FUZZ_SECONDS (default 20; 0 skips; skipped too when ctest is given arguments).
# Real test data is read from ../shared/data beside the repository (or $SATSTEREO_DATA_DIR);
# tests that need it skip when it is absent, and fail when CI=true.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/bootstrap.sh"
build_dir="${SATSTEREO_BUILD_DIR:-$root/build}"
jobs="$(nproc 2>/dev/null || echo 2)"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "$@"
fuzz_seconds="${SATSTEREO_FUZZ_SECONDS:-20}"
if [ "$#" -eq 0 ] && [ "$fuzz_seconds" != 0 ]; then
  SATSTEREO_BUILD_DIR="$build_dir" "$root/scripts/fuzz.sh" "$fuzz_seconds"
fi
