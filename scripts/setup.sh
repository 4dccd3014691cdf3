#!/usr/bin/env bash
# Installs every build and test dependency of contactfuse from Debian 12 packages. Idempotent: a second
# run installs nothing new. Needs root (or sudo). Nothing is downloaded at build time.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev          # linear algebra (public headers use it)
  libtbb-dev             # oneTBB: parallel_sort, parallel_for, task_arena
  libembree-dev          # Embree 3: ray casting (OGM initialisation, scene queries)
  libpcl-dev             # PCL 1.13: baseline EuclideanClusterExtraction, ICP, PCD I/O
  libflann-dev liblz4-dev  # FLANN's k-d tree, searched directly by the range generator's ICP (PCL's own)
  libopenmpi-dev         # VTK's CMake config (pulled by PCL) needs MPI's target
  liboctomap-dev         # OctoMap: the seed's OcTree baseline
  liburdfdom-dev         # URDF robot descriptions
  libyaml-cpp-dev        # sphere models and sensor descriptions (YAML)
  libtinyobjloader-dev   # object meshes (OBJ)
  libassimp-dev          # object meshes in STL, PLY, DAE (Assimp)
  libbenchmark-dev       # Google Benchmark
  libabsl-dev            # absl::flat_hash_map: a baseline of the fusion kernel in bench/
  libgtest-dev           # GoogleTest
  python3                # the end-to-end contract check in tests/ and the data generators
  python3-dev pybind11-dev  # the Python module `contactfuse` (src/python)
  python3-numpy python3-pytest  # its arrays, and its tests
  nlohmann-json3-dev     # JSON Lines parsing: the reference parser, with precise error positions
  libsimdjson-dev        # JSON Lines parsing: the fast path for well-formed records
  libcli11-dev           # CLI11 2.1: the command line's verbs, options and --help (header-only)
  libzstd-dev libxxhash-dev  # .cfl binary logs: per-chunk zstd compression, XXH3-64 checksums
  librosbag-dev libsensor-msgs-dev libgeometry-msgs-dev libstd-msgs-dev libvisualization-msgs-dev
                         # ROS 1 bags in and out (docs/ros.md); CONTACTFUSE_WITH_ROS=OFF builds without
  python3-rosbag python3-sensor-msgs python3-geometry-msgs python3-std-msgs python3-visualization-msgs
                         # the bag test writes its bags with python3-rosbag, not with contactfuse
  slurm-wlm munge        # the test of scripts/slurm/ starts a single-node Slurm (docs/batch.md)
  clang libfuzzer-14-dev # the sanitized suite and the fuzz targets (scripts/sanitized.sh, RELIABILITY.md)
  clang-format           # the style of the C and C++ files, checked in CI (scripts/format.sh, .clang-format)
  clang-tidy             # the checks of .clang-tidy on the lines a change touches, in CI (scripts/tidy.sh)
  time                   # GNU time: the peak memory of each run in tests/cli/memory_limits.py
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${packages[@]}"
