#!/usr/bin/env bash
# Tests under AddressSanitizer and UndefinedBehaviorSanitizer, then every fuzz target for a bounded
# time (scripts/fuzz.sh), all in build-fuzz/ built by clang.
#   scripts/sanitized.sh [FUZZ_SECONDS=20]        the whole suite through ctest, then the fuzz targets
#                                                 (by hand, before a release)
#   scripts/sanitized.sh --ci [FUZZ_SECONDS=ci]   CI's share (scripts/test.sh): the unit tests in two
#                                                 processes, and the C API's (both libraries) beside them, then the fuzz targets
#                                                 (ci: each its budget of tests/fuzz/budgets.txt)
# Left out of the whole-suite run, because they measure the build rather than the code: the Python
# module (an ASan library cannot be loaded into an uninstrumented python3), the install checks
# (they configure a consumer without the sanitizers), SteadyState (it counts operator new, which ASan
# replaces), the two export checks (the sanitizers export their own symbols) and
# cli.memory_limits (ASan's shadow memory and quarantine multiply every peak it bounds).
# Left out of CI's share as well: the command-line and script tests (each starts the CLI many times;
# the Release suite runs them all), and the sphere model's size limits (a 10,000-link URDF and 1e5
# spheres: the limits themselves, which cannot be shrunk), and the four simulation tests that still
# take over 5 s there. The other experiment-heavy tests run in CI's share on a smaller case
# (tests/test_util.hpp, test::sized), so that CI stays within 15 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
ci=0
if [ "${1:-}" = "--ci" ]; then ci=1; shift; fi
seconds=${1:-$([ $ci = 1 ] && echo ci || echo 20)}
source scripts/configure_sanitized.sh
if [ $ci = 0 ]; then
  cmake --build "$dir" -j2 > "$dir.build.log" 2>&1 || { tail -40 "$dir.build.log"; exit 1; }
  ctest --test-dir "$dir" --output-on-failure -j2 -LE fuzz -E '^python\.|^install\.|^SteadyState\.|^capi\.(pipeline_library_)?exports_only_the_c_api$|^cli\.memory_limits$'
else
  cmake --build "$dir" -j2 --target contactfuse_tests contactfuse_capi_tests contactfuse_capi_pipeline_tests > "$dir.build.log" 2>&1 || { tail -40 "$dir.build.log"; exit 1; }
  # The sphere model's size limits, and the four simulation tests over 5 s under the sanitizers (the
  # touch planner's and the experiment's; the Release suite runs them, and their library code runs
  # here in the other tests): CI's 15 minutes.
  slow=(RobotModel.SphereModelsAreBoundedInSpheresAndFileSize
        ExperimentRunner.ASmallRunGivesTheSameResultsForOneAndTwoThreads
        TouchPlanner.PalmTouchesMeetWithThePalmsSideFace
        TouchPlanner.PadTouchesMeetWithThePadsOftenTwoFingersAtOnce
        RestingPose.TheExperimentTouchesAUserMeshGivenInAnArbitraryPose)
  filter="-$(IFS=:; echo "${slow[*]}")"
  # gtest's own sharding: each process runs every other test, so the two cores share the work.
  pids=()
  for shard in 0 1; do
    (cd "$dir/tests" && GTEST_TOTAL_SHARDS=2 GTEST_SHARD_INDEX=$shard ./contactfuse_tests --gtest_brief=1 --gtest_filter="$filter") \
      > "$dir/unit_tests_$shard.log" 2>&1 &
    pids+=($!)
  done
  status=0
  (cd "$dir/tests" && ./contactfuse_capi_tests --gtest_brief=1 && ./contactfuse_capi_pipeline_tests --gtest_brief=1) \
    > "$dir/capi_tests.log" 2>&1 || { status=1; tail -40 "$dir/capi_tests.log"; }
  for shard in 0 1; do
    wait "${pids[$shard]}" || { status=1; tail -60 "$dir/unit_tests_$shard.log"; }
  done
  for log in "$dir/unit_tests_0.log" "$dir/unit_tests_1.log" "$dir/capi_tests.log"; do
    echo "sanitized $(basename "$log" .log): $(grep -E '^\[==========\] [0-9]+ tests' "$log" | sed 's/^\[==========\] //' | paste -sd ';')"
  done
  [ $status = 0 ] || { echo "sanitized unit tests: FAILED (logs in $dir/)"; exit 1; }
fi
bash scripts/fuzz.sh "$seconds"
