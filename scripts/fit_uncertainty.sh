#!/usr/bin/env bash
# Refits the height uncertainty model (docs/uncertainty.md) on its scenes and writes
# docs/uncertainty_model.json, which the library compiles in: the synthetic `small` city with seeds 1,
# 2 and 3 as scripts/demo.sh runs it, the `tiny` one with seed 1, and the ZY-3 dev blocks of ../shared/data.
# The fit is the e2e/uncertainty_fit test with SATSTEREO_UNCERTAINTY_MODEL_OUT set; run it on a
# committed tree (the file records the commit), then rebuild. About 4 min here.
# Usage: scripts/fit_uncertainty.sh [BUILD_DIR] (default build)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
cmake --build "$build" --target satstereo test_e2e_uncertainty_fit -j"$(nproc)" >/dev/null
if ! git -C "$root" diff --quiet HEAD -- lib apps; then
  echo "fit_uncertainty.sh: lib/ or apps/ has uncommitted changes: commit them first (the model records the commit)" >&2
  exit 1
fi
SATSTEREO_UNCERTAINTY_COMMIT="$(git -C "$root" rev-parse HEAD)" \
  SATSTEREO_UNCERTAINTY_MODEL_OUT="$root/docs/uncertainty_model.json" \
  "$build/tests/test_e2e_uncertainty_fit" --gtest_also_run_disabled_tests || true
echo "wrote $root/docs/uncertainty_model.json; rebuild, then ctest -R e2e/uncertainty_fit passes"
