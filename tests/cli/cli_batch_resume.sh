#!/usr/bin/env bash
# A batch killed again and again (kill -9 at random moments, a SIGTERM among them) and resumed with
# --resume each time ends with exactly what one uninterrupted batch writes: every frames file and the
# summary byte for byte, no partial file, no journal, each log counted once. Then what --resume must
# not trust: a frames file changed since, a log changed since, other settings.
#   cli_batch_resume.sh CLI DATA_DIR [KILLS=20]
set -euo pipefail
cli=$1
data=$(cd "$2" && pwd)
kills=${3:-20}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

mkdir -p "$dir/logs" "$dir/objects"
cp "$data/objects/box.obj" "$dir/objects/"
cp "$data/logs/camera_push_first_view.pcd" "$dir/logs/"
# 80 logs of four kinds (names sorted, so the kinds interleave over the list and the shards)
for i in $(seq -w 1 20); do
  for kind in camera_push finger_touch force_touch tactile_touch; do
    cp "$data/logs/$kind.jsonl" "$dir/logs/${kind}_$i.jsonl"
  done
done
run() { "$cli" run "$dir/logs" --robot "$data/robot" --threads 2 "$@"; }
run --out-dir "$dir/reference" 2> "$dir/reference.err" || fail "the uninterrupted batch: $(tail -3 "$dir/reference.err")"

out=$dir/out
RANDOM=7  # the same kill points on every run of the test
killed=0 attempts=0
while [ "$killed" -lt "$kills" ]; do
  attempts=$((attempts + 1))
  [ "$attempts" -le $((kills * 4)) ] || fail "only $killed kills in $attempts attempts: the batch ends too fast to be killed"
  "$cli" run "$dir/logs" --robot "$data/robot" --threads 2 --out-dir "$out" --resume 2>> "$dir/resumed.err" &
  pid=$!  # contactfuse's own (not a subshell's, which a kill would leave running)
  sleep "0.$(printf '%03d' $((RANDOM % 280 + 20)))"  # 0.02-0.3 s: most kills land with logs running
  signal=KILL
  [ $((killed % 7)) -eq 3 ] && signal=TERM  # a scheduler's stop among the kills
  kill -"$signal" "$pid" 2> /dev/null || true
  status=0
  wait "$pid" 2> /dev/null || status=$?
  # A kill counts only if it ended the run (137 SIGKILL; 130 our SIGTERM handler, 143 before it); one that came
  # after the batch had finished (0) does not.
  case "$status" in 137 | 130 | 143) killed=$((killed + 1)) ;; esac
done
run --out-dir "$out" --resume 2> "$dir/last.err" || fail "the last resume: $(tail -3 "$dir/last.err")"
grep -q ", [1-9][0-9]* carried over from the earlier run" "$dir/last.err" \
  || fail "the last resume carried nothing over: $(tail -1 "$dir/last.err")"
carried=$(grep -o ", [0-9]* carried over" "$dir/last.err" | grep -o "[0-9]*")
! ls "$out" | grep -q 'partial\|journal' || fail "left behind: $(ls "$out" | grep 'partial\|journal')"
diff -r "$dir/reference" "$out" > "$dir/diff" || fail "the resumed batch differs from the uninterrupted one: $(head -5 "$dir/diff")"
echo "killed $killed times ($((attempts - killed)) runs ended before their signal); the last resume carried $carried of 80 logs over and ran the rest: outputs and summary identical"

# What --resume must not keep.
frames=$out/force_touch_05.frames.jsonl
printf 'X' | dd of="$frames" bs=1 seek=10 conv=notrunc status=none  # changed since, same size
touch -d '2020-01-01' "$dir/logs/tactile_touch_07.jsonl"  # the log changed since (its modification time)
run --out-dir "$out" --resume 2> "$dir/checks.err" || fail "resume after the changes: $(tail -3 "$dir/checks.err")"
grep -q "force_touch_05.jsonl: its earlier output is not kept (.*changed since it was written" "$dir/checks.err" \
  || fail "the changed frames file was not noticed: $(cat "$dir/checks.err")"
grep -q "tactile_touch_07.jsonl: its earlier output is not kept (the log changed since" "$dir/checks.err" \
  || fail "the changed log was not noticed: $(cat "$dir/checks.err")"
grep -q ", 78 carried over from the earlier run" "$dir/checks.err" || fail "not 78 carried over: $(tail -1 "$dir/checks.err")"
cmp -s "$frames" "$dir/reference/force_touch_05.frames.jsonl" || fail "the changed frames file was not rebuilt"

# Other settings: refused, nothing touched.
printf 'integrator:\n  threshold: 0.7\n' > "$dir/other.yml"
cp "$out/summary.json" "$dir/before.json"
status=0
run --out-dir "$out" --resume --config "$dir/other.yml" 2> "$dir/other.err" || status=$?
[ "$status" -eq 2 ] || fail "resume with another config: exit $status, not 2"
grep -q "was written with other settings" "$dir/other.err" || fail "no message for other settings: $(cat "$dir/other.err")"
cmp -s "$out/summary.json" "$dir/before.json" || fail "the refused resume changed summary.json"
diff -r --exclude=summary.json "$dir/reference" "$out" > /dev/null || fail "the refused resume changed the frames"
echo "cli_batch_resume: all passed"
