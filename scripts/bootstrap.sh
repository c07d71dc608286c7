#!/usr/bin/env bash
# Installs the Debian packages satstereo needs (only when one is missing), then configures and builds
# into build/ (or $SATSTEREO_BUILD_DIR). Extra CMake arguments: $SATSTEREO_CMAKE_ARGS,
# e.g. SATSTEREO_CMAKE_ARGS="-DSATSTEREO_SANITIZE=ON" SATSTEREO_BUILD_DIR=build-asan scripts/bootstrap.sh
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${SATSTEREO_BUILD_DIR:-$root/build}"

# Exactly what the project uses (docs/architecture.md, "Dependencies").
packages=(
  cmake g++ make
  libopencv-dev libopencv-contrib-dev libeigen3-dev libceres-dev
  libgdal-dev gdal-bin libproj-dev libgeographiclib-dev
  libhwy-dev libbenchmark-dev libgtest-dev libcli11-dev nlohmann-json3-dev
  # the engines' tests: GNU Parallel, a single-node Slurm, and strace to kill a worker mid-write
  parallel slurm-wlm munge strace
  # the package's tests: pkg-config for satstereo.pc, dpkg-shlibdeps for the .deb's dependencies
  pkgconf dpkg-dev
  # the outputs' tests: the readers of the field (Open3D and meshio for cloud.ply)
  python3-open3d python3-meshio
  # the Python module (pybind11 over Debian's python3) and its tests: NumPy, pytest, GDAL's Python
  # bindings (the examples read images with them) and Dask's distributed (the Dask engine)
  pybind11-dev python3-dev python3-numpy python3-pytest python3-gdal python3-distributed
  # what users check satstereo with: mypy (the type stubs), CloudCompare under Xvfb (cloud.ply's scalar
  # fields), help2man (the man page), lintian (the .deb), jsonschema (config --schema)
  python3-mypy cloudcompare xvfb xauth help2man lintian python3-jsonschema
  # the fuzz targets (scripts/fuzz.sh): clang with its libFuzzer, sanitizers and OpenMP runtime
  clang-14 libclang-rt-14-dev libomp-14-dev
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
# node and npm run the independent LAS reader of tests/io/las_writer_test.cc. Checked as commands: a
# machine may have them from another source (NodeSource's nodejs carries its own npm).
for command in node npm; do
  if ! command -v "$command" >/dev/null 2>&1; then
    missing+=("$([ "$command" = node ] && echo nodejs || echo npm)")
  fi
done

if [ "${#missing[@]}" -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "satstereo needs these Debian packages; install them as root, then run this script again:" >&2
    echo "  apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
  echo "bootstrap: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null
  apt-get install -y -qq "${missing[@]}" >/dev/null
fi

jobs="$(nproc 2>/dev/null || echo 2)"
# shellcheck disable=SC2086  # SATSTEREO_CMAKE_ARGS is a list of arguments on purpose
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release --log-level=WARNING ${SATSTEREO_CMAKE_ARGS:-} >/dev/null
cmake --build "$build_dir" -j "$jobs" -- --no-print-directory -s
echo "bootstrap: built $build_dir" >&2
