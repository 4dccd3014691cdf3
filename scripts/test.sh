#!/usr/bin/env bash
# Fresh machine to a tested build: installs dependencies, builds everything (library, CLI, tests,
# benchmarks) and runs the whole test suite with CTest; then the unit tests under ASan + UBSan and
# every fuzz target for its CI budget (scripts/sanitized.sh --ci, tests/fuzz/budgets.txt). CI runs this; it must stay under 15 minutes
# on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/format.sh --check  # the C and C++ style (.clang-format), before a build is spent
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCONTACTFUSE_BUILD_BENCH=ON -DCONTACTFUSE_BUILD_TESTS=ON -DCONTACTFUSE_REQUIRE_ALL=ON \
  -DCONTACTFUSE_TEST_OPTIMIZATION=-Og
cmake --build build -j2
# .clang-tidy on the lines the last commit (and the working tree) changed, beside the tests: many of
# them wait (on a child process, a kill, Slurm, fsync) more than they compute, so the two share the
# cores better than one after the other. Its report is printed after the tests'.
bash scripts/tidy.sh > build/tidy.log 2>&1 &
tidy=$!
tests=0
ctest --test-dir build --output-on-failure -j2 || tests=$?
tidy_status=0
wait "$tidy" || tidy_status=$?
cat build/tidy.log
[ "$tests" -eq 0 ] || { echo "test.sh: the Release tests failed"; exit "$tests"; }
[ "$tidy_status" -eq 0 ] || { echo "test.sh: clang-tidy reported findings (above)"; exit "$tidy_status"; }
# The unit tests under ASan + UBSan, and every fuzz target for its budget (clang; RELIABILITY.md):
# CI's share, to stay within its time; scripts/sanitized.sh is the whole suite, scripts/fuzz.sh 3600
# the nightly fuzzing.
bash scripts/sanitized.sh --ci
