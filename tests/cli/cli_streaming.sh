#!/usr/bin/env bash
# A live producer on a pipe: the frame for a record must come out before the next record is written.
set -euo pipefail
cli=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkfifo "$dir/in"
# Streamed to standard output (-o FILE appears only once complete: written as FILE.partial-PID).
"$cli" fuse "$dir/in" > "$dir/out" 2>/dev/null &
exec 3>"$dir/in"
echo '{"t":0,"source":"a","points":[[0,0,0]],"likelihood":0.5}' >&3
for _ in $(seq 50); do [ -s "$dir/out" ] && break; sleep 0.1; done
frames=$(wc -l < "$dir/out")
exec 3>&-
wait
if [ "$frames" -ne 1 ]; then echo "want 1 frame while the pipe is open, got $frames"; exit 1; fi
echo "streaming: 1 frame before end of input"

# The same when the records are long enough to be pipelined (>= 4 KiB each after the first 64, on
# 2 threads): each frame is out before the next record goes in.
mkfifo "$dir/in2"
"$cli" fuse "$dir/in2" --threads 2 > "$dir/out2" 2>/dev/null &
exec 3>"$dir/in2"
points=$(awk 'BEGIN { for (i = 0; i < 300; ++i) printf "%s[0.5,%.4f,0.1]", (i ? "," : ""), i * 0.0001 }')
for k in $(seq 0 79); do
  echo "{\"t\":$k,\"source\":\"a\",\"likelihood\":0.6,\"points\":[$points]}" >&3
  for _ in $(seq 50); do [ "$(wc -l < "$dir/out2")" -gt "$k" ] && break; sleep 0.1; done
  if [ "$(wc -l < "$dir/out2")" -ne $((k + 1)) ]; then echo "pipelined: frame $k not out before the next record"; exit 1; fi
done
exec 3>&-
wait
echo "streaming: 80 long records, each frame before the next record"

# A reader that goes away (| head) is a write error: exit 2 with a message, not death by SIGPIPE.
awk 'BEGIN { for (i = 0; i < 20000; ++i) printf "{\"t\":%d,\"source\":\"a\",\"points\":[[0,0,0]],\"likelihood\":0.5}\n", i }' > "$dir/many.jsonl"
set +e
"$cli" fuse "$dir/many.jsonl" 2> "$dir/err" | head -c 100 > /dev/null
status=${PIPESTATUS[0]}
set -e
if [ "$status" -ne 2 ] || ! grep -q "write error" "$dir/err"; then
  echo "closed pipe: want exit 2 and a write error, got $status: $(cat "$dir/err")"; exit 1
fi
echo "closed pipe: exit 2 with a message"
