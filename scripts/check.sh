#!/usr/bin/env bash
# The quick check, for a change in the making: installs dependencies, builds the library, CLI, Python
# module and tests in Release (no benchmarks) in build/, and runs every test but those labelled `slow`
# (cli.memory_limits: hostile sizes, the longest; install.consumer_builds_against_package: configures a
# consumer). Every component keeps its tests: the kernels, the core, the generators, the formats, the
# CLI, the C API, Python, ROS bags and Slurm. Its target: under 6 minutes on 2 cores from a fresh clone.
# The test programs' own code is built at -Og (CONTACTFUSE_TEST_OPTIMIZATION; the library they test keeps
# -O3): at -O3 they were half the build, for optimising gtest's macros. scripts/test.sh (CI) does the
# same, and runs everything: clang-tidy on the changed lines (scripts/tidy.sh, tens of seconds for a
# few files), the slow tests, the sanitizers and the fuzz targets too.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/format.sh --check  # the C and C++ style (.clang-format), before a build is spent
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCONTACTFUSE_BUILD_BENCH=OFF -DCONTACTFUSE_BUILD_TESTS=ON -DCONTACTFUSE_REQUIRE_ALL=ON \
  -DCONTACTFUSE_TEST_OPTIMIZATION=-Og
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2 -LE slow
