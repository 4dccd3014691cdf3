#!/usr/bin/env bash
# Fresh machine to a tested build: installs dependencies, builds everything (library, CLI, tests,
# benchmarks) and runs the whole test suite with CTest; then the suite again under ASan + UBSan and
# every fuzz target for 10 s (scripts/sanitized.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCONTACTFUSE_BUILD_BENCH=ON -DCONTACTFUSE_BUILD_TESTS=ON
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2
# The same suite under ASan + UBSan, and every fuzz target for 10 s (clang; RELIABILITY.md): CI's
# share of fuzzing, to stay well within its time; scripts/fuzz.sh 3600 is the nightly run.
bash scripts/sanitized.sh 10
