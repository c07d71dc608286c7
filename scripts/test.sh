#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test with ctest.
# Real test data is read from ../shared/data beside the repository (or $SATSTEREO_DATA_DIR);
# tests that need it skip when it is absent, and fail when CI=true.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/bootstrap.sh"
build_dir="${SATSTEREO_BUILD_DIR:-$root/build}"
jobs="$(nproc 2>/dev/null || echo 2)"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "$@"
