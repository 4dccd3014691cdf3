#!/usr/bin/env bash
# Every libFuzzer target (tests/fuzz/) for a bounded time each, on a copy of its seed corpus
# (tests/fuzz/corpus/<target>/: the shipped logs' records, robot files, config, a .cfl and a bag),
# built by clang with AddressSanitizer and UndefinedBehaviorSanitizer in build-fuzz/.
#   scripts/fuzz.sh                 20 s a target
#   scripts/fuzz.sh ci              each target its own budget of tests/fuzz/budgets.txt (CI's, through
#                                   scripts/sanitized.sh --ci; chosen on scripts/fuzz_budgets.py)
#   scripts/fuzz.sh 3600            an hour a target (nightly); from 60 s on, in build-fuzz-coverage/,
#                                   whose libraries carry libFuzzer's coverage counters
# Each target first replays its whole seed corpus (the regression inputs among it) however short the
# budget, then fuzzes.
# A crash, a leak, a sanitizer report, a hang over 10 s or 2 GB of memory stops the target, leaves
# its input as build-fuzz/findings/<target>/crash-* (turn it into a regression test with its input)
# and makes this script fail. Prints each target's executions.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
budgets=tests/fuzz/budgets.txt
[ "$seconds" = ci ] || [[ "$seconds" =~ ^[0-9]+$ ]] || { echo "usage: scripts/fuzz.sh [SECONDS | ci]" >&2; exit 2; }
# A minute or more a target is real fuzzing: the libraries' coverage guides it (build-fuzz-coverage/).
# Shorter is a smoke run beside the unit tests, in their tree (build-fuzz/, no counters in the libraries).
if [ "$seconds" != ci ] && [ "$seconds" -ge 60 ]; then export FUZZ_COVERAGE=ON; fi
source scripts/configure_sanitized.sh
targets=$(cd tests/fuzz && ls fuzz_*.cpp | sed 's/^fuzz_//; s/\.cpp$//')
built=()
for t in $targets; do
  if grep -q "fuzz_$t:" <(cmake --build "$dir" --target help); then built+=("fuzz_$t"); fi
done
cmake --build "$dir" -j2 --target "${built[@]}"
# Two targets at a time (each is one process on one core): the machine's 2 cores, half the wall time.
budget_of() {  # seconds for target $1
  if [ "$seconds" = ci ]; then awk -v t="$1" '$1 == t { print $2 }' "$budgets"; else echo "$seconds"; fi
}
fuzz_one() {
  local exe=$1 t=${1#fuzz_} work budget
  mkdir -p "$dir/findings/$t"
  budget=$(budget_of "$t")
  [ -n "$budget" ] || { echo "fuzz $t: FOUND A PROBLEM: it has no budget in $budgets" > "$dir/findings/$t.result"; return; }
  work=$(mktemp -d)
  cp -r "tests/fuzz/corpus/$t/." "$work/"
  # fuzz_python: LeakSanitizer cannot follow the embedded interpreter's own objects (it reports them
  # from the first input on, and its heap scans cut 4,700 runs a second to 25); a reference leak in the
  # module would still grow past -rss_limit_mb. Its RSS levels off near 640 MB (ASan's quarantine).
  local extra=() asan=${ASAN_OPTIONS:-}
  if [ "$t" = python ]; then extra=(-detect_leaks=0); asan="${asan:+$asan:}detect_leaks=0"; fi
  # -runs=0: every corpus input once, then stop; a regression fails here whatever the budget.
  if ASAN_OPTIONS="$asan" "$dir/tests/fuzz/$exe" "${extra[@]}" -runs=0 -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="$dir/findings/$t/" "$work" > "$dir/findings/$t.log" 2>&1 &&
     ASAN_OPTIONS="$asan" "$dir/tests/fuzz/$exe" "${extra[@]}" -max_total_time="$budget" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
       -artifact_prefix="$dir/findings/$t/" -print_final_stats=1 "$work" >> "$dir/findings/$t.log" 2>&1; then
    echo "fuzz $t: its $(ls "tests/fuzz/corpus/$t" | wc -l) seeds replayed, $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$dir/findings/$t.log" | grep -o '[0-9]*$') executions in ${budget} s, clean" > "$dir/findings/$t.result"
  else
    { echo "fuzz $t: FOUND A PROBLEM (input in $dir/findings/$t/):"
      grep -E "ERROR|SUMMARY|runtime error|deadly signal|Timeout|out-of-memory" "$dir/findings/$t.log" | head -5; } > "$dir/findings/$t.result"
  fi
  rm -rf "$work"
}
# Longest budget first, the next target as soon as either core is free: the wall time is near half
# the budgets' sum.
# A target without a budget is scheduled too (0), so that fuzz_one reports it.
order=$(for exe in "${built[@]}"; do b=$(budget_of "${exe#fuzz_}"); echo "${b:-0} $exe"; done | sort -k1,1nr -k2 | awk '{ print $2 }')
mkdir -p "$dir/findings"
rm -f "$dir"/findings/*.result  # an earlier run's verdicts must not stand in for this one's
running=0
for exe in $order; do
  if [ "$running" -ge 2 ]; then wait -n || true; running=$((running - 1)); fi
  fuzz_one "$exe" &
  running=$((running + 1))
done
wait
status=0
for exe in "${built[@]}"; do
  result="$dir/findings/${exe#fuzz_}.result"
  if [ ! -s "$result" ]; then
    echo "fuzz ${exe#fuzz_}: FOUND A PROBLEM: it left no result (killed?)"
    status=1
    continue
  fi
  cat "$result"
  if grep -q "FOUND A PROBLEM" "$result"; then status=1; fi
done
exit $status
