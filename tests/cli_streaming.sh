#!/usr/bin/env bash
# A live producer on a pipe: the frame for a record must come out before the next record is written.
set -euo pipefail
cli=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkfifo "$dir/in"
"$cli" fuse "$dir/in" -o "$dir/out" 2>/dev/null &
exec 3>"$dir/in"
echo '{"t":0,"source":"a","points":[[0,0,0]],"likelihood":0.5}' >&3
for _ in $(seq 50); do [ -s "$dir/out" ] && break; sleep 0.1; done
frames=$(wc -l < "$dir/out")
exec 3>&-
wait
if [ "$frames" -ne 1 ]; then echo "want 1 frame while the pipe is open, got $frames"; exit 1; fi
echo "streaming: 1 frame before end of input"
