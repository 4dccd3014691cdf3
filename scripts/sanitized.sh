#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer, then every fuzz target for a
# bounded time (scripts/fuzz.sh), all in build-fuzz/ built by clang. scripts/test.sh runs this after
# the Release suite, so CI proves it. Measured in a fresh clone: about 16 minutes on 2 cores.
#   scripts/sanitized.sh [FUZZ_SECONDS_PER_TARGET=20]
# Left out of the sanitized run, because they measure the build rather than the code: the Python
# module (an ASan library cannot be loaded into an uninstrumented python3), the install checks
# (they configure a consumer without the sanitizers), SteadyState (it counts operator new, which ASan
# replaces), capi.exports_only_the_c_api (the sanitizers export their own symbols) and
# cli.memory_limits (ASan's shadow memory and quarantine multiply every peak it bounds).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
source scripts/configure_sanitized.sh
cmake --build "$dir" -j2 > "$dir.build.log" 2>&1 || { tail -40 "$dir.build.log"; exit 1; }
ctest --test-dir "$dir" --output-on-failure -j2 -E '^python\.|^install\.|^SteadyState\.|^capi\.exports_only_the_c_api$|^cli\.memory_limits$'
bash scripts/fuzz.sh "$seconds"
