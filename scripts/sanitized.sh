#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer, then every fuzz target for a
# bounded time (scripts/fuzz.sh), all in build-fuzz/ built by clang. scripts/test.sh runs this after
# the Release suite, so CI proves it. Takes about 15 minutes on 2 cores (RELIABILITY.md).
#   scripts/sanitized.sh [FUZZ_SECONDS_PER_TARGET=20]
# Left out of the sanitized run, because they measure the build rather than the code: the Python
# module (an ASan library cannot be loaded into an uninstrumented python3), the install checks
# (they configure a consumer without the sanitizers), SteadyState (it counts operator new, which ASan
# replaces) and capi.exports_only_the_c_api (the sanitizers export their own symbols).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
dir=build-fuzz
CC=clang CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCONTACTFUSE_FUZZ=ON \
  -DCONTACTFUSE_SANITIZE=address,undefined -DCONTACTFUSE_BUILD_TESTS=ON -DCONTACTFUSE_BUILD_BENCH=OFF > "$dir.configure.log" \
  || { cat "$dir.configure.log"; exit 1; }
cmake --build "$dir" -j2 > "$dir.build.log" 2>&1 || { tail -40 "$dir.build.log"; exit 1; }
export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$dir" --output-on-failure -j2 -E '^python\.|^install\.|^SteadyState\.|^capi\.exports_only_the_c_api$'
bash scripts/fuzz.sh "$seconds"
