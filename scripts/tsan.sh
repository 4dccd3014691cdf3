#!/usr/bin/env bash
# ThreadSanitizer over the kernels and the core: contactfuse_tsan_tests (tests/CMakeLists.txt) compiles
# them again with their parallel loops on std::threads (kernels/parallel.hpp), which TSan sees, since
# Debian's TBB is not instrumented; then runs their tests (ctest names tsan.*), in build-tsan/ by
# clang. What it covers and what it cannot: RELIABILITY.md, "Sanitizers". Not part of .ci/run (a third
# instrumented build would take CI past its time); run it when a kernel's parallel loop changes.
#   scripts/tsan.sh
set -euo pipefail
cd "$(dirname "$0")/.."
dir=build-tsan
CC=clang CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCONTACTFUSE_SANITIZE=thread \
  -DCONTACTFUSE_BUILD_TESTS=ON -DCONTACTFUSE_BUILD_BENCH=OFF > "$dir.configure.log" || { cat "$dir.configure.log"; exit 1; }
cmake --build "$dir" -j2 --target contactfuse_tsan_tests > "$dir.build.log" 2>&1 || { tail -40 "$dir.build.log"; exit 1; }
# TBB's worker threads synchronise in uninstrumented code: reports from inside libtbb are not ours.
export TSAN_OPTIONS="halt_on_error=1:suppressions=$PWD/tests/tsan.supp"
ctest --test-dir "$dir" -R '^tsan\.' -j2 --output-on-failure
