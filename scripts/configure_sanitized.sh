# Sourced by scripts/sanitized.sh and scripts/fuzz.sh: configures a sanitized clang tree (ASan +
# UBSan, the fuzz targets and the tests) and sets `dir` to it:
#   build-fuzz/            the libraries without libFuzzer's coverage counters: the unit tests, and
#                          fuzzing for short budgets (CI's tests/fuzz/budgets.txt: corpus replay and a smoke run)
#   build-fuzz-coverage/   with them (FUZZ_COVERAGE=ON, which scripts/fuzz.sh sets for a minute or
#                          more a target): libFuzzer guided through the libraries' code
set -euo pipefail  # the callers' settings, stated here too
coverage=${FUZZ_COVERAGE:-OFF}
dir=build-fuzz
if [ "$coverage" = ON ]; then dir=build-fuzz-coverage; fi
# -O1 and line tables only (file:line in every report, no full debug info): ASan's advice, and a
# sixth less compile time than -O2 -g.
CC=clang CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCONTACTFUSE_FUZZ=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
  -DCONTACTFUSE_FUZZ_COVERAGE="$coverage" -DCONTACTFUSE_SANITIZE=address,undefined -DCONTACTFUSE_BUILD_TESTS=ON -DCONTACTFUSE_BUILD_BENCH=OFF -DCONTACTFUSE_REQUIRE_ALL=ON > "$dir.configure.log" \
  || { cat "$dir.configure.log"; exit 1; }
# urdfdom leaks what it built of a URDF it refuses (its own code), and a rosbag::Bag being written whose
# close failed is let go of on purpose: tests/fuzz/lsan.supp.
export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
