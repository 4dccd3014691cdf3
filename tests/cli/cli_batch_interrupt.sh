#!/usr/bin/env bash
# A batch stopped by SIGINT (Ctrl-C) or SIGTERM (a scheduler's): the logs that finished keep their
# frames, byte for byte what `run LOG` writes; the one running and those not started leave nothing
# (no frames file, no partial file); summary.json lists every log with its status; exit status 130.
set -euo pipefail
cli=$1
data=$(cd "$2" && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

mkdir -p "$dir/logs" "$dir/objects"
cp "$data/objects/box.obj" "$dir/objects/"
cp "$data/logs/camera_push_first_view.pcd" "$dir/logs/"
for i in $(seq -w 1 80); do cp "$data/logs/camera_push.jsonl" "$dir/logs/push_$i.jsonl"; done
"$cli" run "$data/logs/camera_push.jsonl" --robot "$data/robot" -o "$dir/reference.frames.jsonl" 2> /dev/null

for signal in INT TERM; do
  out="$dir/out_$signal"
  "$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$out" --threads 1 2> "$dir/err_$signal" &
  pid=$!
  # Stop it once a few logs have finished (each takes a fraction of a second).
  for _ in $(seq 1 200); do
    [ "$(ls "$out" 2> /dev/null | grep -c '\.frames\.jsonl$' || true)" -ge 3 ] && break
    sleep 0.05
  done
  kill -"$signal" "$pid"
  status=0
  wait "$pid" || status=$?
  [ "$status" -eq 130 ] || fail "SIG$signal: exit status $status, not 130: $(tail -3 "$dir/err_$signal")"
  grep -q "interrupted: .* logs finished (their outputs kept)" "$dir/err_$signal" || fail "SIG$signal: no interruption line"
  [ -f "$out/summary.json" ] || fail "SIG$signal: no summary.json"
  ! ls "$out" | grep -q partial || fail "SIG$signal: a partial file was left: $(ls "$out" | grep partial)"
  python3 - "$out" "$dir/reference.frames.jsonl" "$signal" <<'PY'
import json, os, sys
out, reference, signal = sys.argv[1], open(sys.argv[2]).read(), sys.argv[3]
summary = json.load(open(os.path.join(out, "summary.json")))
logs = summary["logs"]
statuses = [l["status"] for l in logs]
assert len(logs) == 80, len(logs)
assert set(statuses) <= {"ok", "interrupted"}, set(statuses)
ok = [l for l in logs if l["status"] == "ok"]
stopped = [l for l in logs if l["status"] == "interrupted"]
assert ok and stopped, f"SIG{signal}: {len(ok)} finished, {len(stopped)} interrupted: the signal came too late or too early"
for l in ok:
    assert open(os.path.join(out, l["output"])).read() == reference, f"{l['log']}: its frames differ from run's"
for l in stopped:
    name = os.path.basename(l["log"])[:-len(".jsonl")] + ".frames.jsonl"
    assert not os.path.exists(os.path.join(out, name)) and l["output"] == "", f"{l['log']} left {name}"
assert summary["totals"]["interrupted"] == len(stopped)
print(f"SIG{signal}: {len(ok)} logs finished and kept, {len(stopped)} interrupted without output")
PY
done
echo "cli_batch_interrupt: all passed"
