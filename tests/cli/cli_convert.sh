#!/usr/bin/env bash
# `convert` and .cfl logs end to end: every shipped log and a generated one round-trip (JSONL -> .cfl
# -> JSONL with every record the same, .cfl -> JSONL -> .cfl byte for byte); fuse, run, generate, the
# batch and standard input give on a .cfl log what they give on its JSONL; damage is reported with its
# byte offset and chunk (exit 1) after everything before it, a newer version is refused (exit 2).
set -euo pipefail
cli=$1
data=$(cd "$2" && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# The same records: fields and every double bit for bit (a likelihood given once stands for one a
# point; "type" and "replace" have their defaults). A fuse record's numbers are all doubles, so 1 and
# 1.0 are one value there; in a sensor record integers and floats stay what they were.
same_records() {
  python3 - "$1" "$2" <<'EOF'
import json, struct, sys
def canon(v, doubles):
    if isinstance(v, bool) or v is None or isinstance(v, str): return v
    if isinstance(v, int) and doubles: v = float(v)
    if isinstance(v, float): return ("f", struct.pack("<d", v))
    if isinstance(v, int): return ("i", v)
    if isinstance(v, list): return [canon(x, doubles) for x in v]
    return {k: canon(x, doubles) for k, x in sorted(v.items())}
def records(path):
    out = []
    for line in open(path):
        if not line.strip(): continue
        r = json.loads(line)
        fuse = "source" in r or "sources" in r
        if "points" in r and fuse:
            if not isinstance(r["likelihood"], list): r["likelihood"] = [r["likelihood"]] * len(r["points"])
            r.setdefault("type", "regular")
            if not r.get("replace", False): r.pop("replace", None)
        out.append(canon(r, fuse))
    return out
a, b = records(sys.argv[1]), records(sys.argv[2])
if a != b:
    for i, (x, y) in enumerate(zip(a, b)):
        if x != y: sys.exit(f"record {i + 1} differs:\n{x}\n{y}")
    sys.exit(f"{len(a)} records against {len(b)}")
print(f"{len(a)} records the same")
EOF
}

# A folder like data/logs, so that the logs' relative paths (PCD files, ../objects) resolve.
mkdir -p "$dir/logs"
cp "$data"/logs/*.pcd "$dir/logs/"
ln -s "$data/objects" "$dir/objects"
"$cli" generate "$data/logs/force_touch.jsonl" --robot "$data/robot" -o "$dir/generated.jsonl" 2>/dev/null
for log in "$data/sample_fuse.jsonl" "$data"/logs/*.jsonl "$dir/generated.jsonl"; do
  name=$(basename "$log" .jsonl)
  "$cli" convert "$log" "$dir/logs/$name.cfl" 2>/dev/null || fail "convert $log"
  "$cli" convert "$dir/logs/$name.cfl" "$dir/$name.back.jsonl" 2>/dev/null || fail "convert $name.cfl back"
  "$cli" convert "$dir/$name.back.jsonl" "$dir/$name.again.cfl" --zstd 0 2>/dev/null
  cmp -s "$dir/logs/$name.cfl" "$dir/$name.again.cfl" || fail "$name: .cfl -> JSONL -> .cfl is not the same file"
  same_records "$log" "$dir/$name.back.jsonl" > /dev/null || fail "$name: JSONL -> .cfl -> JSONL changed a record"
  # Compressed chunks decode to the same records.
  "$cli" convert "$log" "$dir/$name.z.cfl" --zstd 9 2>/dev/null
  "$cli" convert "$dir/$name.z.cfl" "$dir/$name.z.jsonl" 2>/dev/null
  cmp -s "$dir/$name.back.jsonl" "$dir/$name.z.jsonl" || fail "$name: zstd chunks read back differently"
done
echo "round trips: every shipped log and a generated one"

# fuse on .cfl (a file, and standard input) = fuse on JSONL; run on .cfl = run on JSONL.
for name in sample_fuse generated; do
  src=$([ "$name" = generated ] && echo "$dir/generated.jsonl" || echo "$data/sample_fuse.jsonl")
  "$cli" fuse "$src" --events -o "$dir/$name.want" 2>/dev/null
  "$cli" fuse "$dir/logs/$name.cfl" --events -o "$dir/$name.got" 2>/dev/null
  cmp -s "$dir/$name.want" "$dir/$name.got" || fail "fuse $name.cfl differs from fuse $name.jsonl"
  cat "$dir/logs/$name.cfl" | "$cli" fuse - --events > "$dir/$name.stdin" 2>/dev/null
  cmp -s "$dir/$name.want" "$dir/$name.stdin" || fail "fuse - from a pipe of $name.cfl differs"
  "$cli" fuse "$dir/$name.z.cfl" --events -o "$dir/$name.zgot" 2>/dev/null
  cmp -s "$dir/$name.want" "$dir/$name.zgot" || fail "fuse of zstd $name.cfl differs"
done
for name in camera_push finger_touch force_touch tactile_touch; do
  "$cli" run "$data/logs/$name.jsonl" --robot "$data/robot" -o "$dir/$name.want" 2>/dev/null
  "$cli" run "$dir/logs/$name.cfl" --robot "$data/robot" -o "$dir/$name.got" 2>/dev/null
  cmp -s "$dir/$name.want" "$dir/$name.got" || fail "run $name.cfl differs from run $name.jsonl"
done
echo "fuse, fuse - and run: the same frames from .cfl"

# generate -o X.cfl writes what convert makes of its JSONL output.
"$cli" generate "$data/logs/force_touch.jsonl" --robot "$data/robot" -o "$dir/generated2.cfl" 2>/dev/null
cmp -s "$dir/generated2.cfl" "$dir/logs/generated.cfl" || fail "generate -o .cfl differs from convert of its JSONL"

# The batch takes .cfl logs; its frames files are those of single runs.
mkdir -p "$dir/batch_in"
cp "$dir/logs/force_touch.cfl" "$dir/batch_in/"
cp "$data/logs/tactile_touch.jsonl" "$dir/batch_in/"
"$cli" run --robot "$data/robot" --out-dir "$dir/batch_out" "$dir/batch_in" 2>/dev/null || fail "batch over a .cfl and a .jsonl log"
cmp -s "$dir/batch_out/force_touch.frames.jsonl" "$dir/force_touch.want" || fail "batch frames of force_touch.cfl"
echo "generate -o .cfl and the batch"

# Damage: a truncated log is fused up to the cut, a flipped byte up to its chunk; exit 1 with the place.
size=$(stat -c %s "$dir/logs/sample_fuse.cfl")
head -c $((size * 2 / 3)) "$dir/logs/sample_fuse.cfl" > "$dir/cut.cfl"
set +e
"$cli" fuse "$dir/cut.cfl" -o "$dir/cut.frames" 2> "$dir/cut.err"
status=$?
set -e
[ "$status" -eq 1 ] || fail "a truncated log: want exit 1, got $status"
grep -Eq "cut.cfl: byte [0-9]+, chunk [0-9]+: truncated" "$dir/cut.err" || fail "truncation not located: $(cat "$dir/cut.err")"
frames=$(wc -l < "$dir/cut.frames")
[ "$frames" -gt 0 ] || fail "nothing fused before the damage"
"$cli" fuse "$data/sample_fuse.jsonl" -o "$dir/full.frames" 2>/dev/null
cmp -s "$dir/cut.frames" <(head -n "$frames" "$dir/full.frames") || fail "frames before the damage differ"
cp "$dir/logs/sample_fuse.cfl" "$dir/flip.cfl"
printf '\x40' | dd of="$dir/flip.cfl" bs=1 seek=$((size / 2)) conv=notrunc 2>/dev/null
set +e
"$cli" fuse "$dir/flip.cfl" -o /dev/null 2> "$dir/flip.err"
status=$?
set -e
[ "$status" -eq 1 ] || fail "a corrupted log: want exit 1, got $status"
grep -Eq "flip.cfl: byte [0-9]+, chunk [0-9]+: checksum mismatch" "$dir/flip.err" || fail "corruption not located: $(cat "$dir/flip.err")"
"$cli" convert "$dir/cut.cfl" "$dir/cut.jsonl" 2> "$dir/convert.err" && fail "convert of a truncated log exited 0"
grep -q "truncated" "$dir/convert.err" || fail "convert does not report the truncation"
head -c 5000 "$dir/logs/force_touch.cfl" > "$dir/batch_in/force_touch.cfl"
set +e
"$cli" run --robot "$data/robot" --out-dir "$dir/batch_out2" "$dir/batch_in" 2>/dev/null
status=$?
set -e
[ "$status" -eq 1 ] || fail "a batch with a damaged log: want exit 1, got $status"
grep -q '"status": "damaged"' "$dir/batch_out2/summary.json" || fail "the batch summary does not say damaged"
echo "damage: located, everything before it fused, exit 1"

# A newer format version is refused; so is an output whose format cannot be told.
# Version 2.0 with its header checksum recomputed (XXH3-64 through the system's libxxhash), as a newer
# writer would leave it; the same byte changed without the checksum is header damage (exit 1).
python3 - "$dir/logs/sample_fuse.cfl" "$dir/newer.cfl" "$dir/flipped.cfl" <<'EOF2'
import ctypes, struct, sys
xxh = ctypes.CDLL("libxxhash.so.0")
xxh.XXH3_64bits.restype, xxh.XXH3_64bits.argtypes = ctypes.c_uint64, [ctypes.c_char_p, ctypes.c_size_t]
data = bytearray(open(sys.argv[1], "rb").read())
data[8] = 2
open(sys.argv[3], "wb").write(data)
data[24:32] = struct.pack("<Q", xxh.XXH3_64bits(bytes(data[:24]), 24))
open(sys.argv[2], "wb").write(data)
EOF2
set +e
"$cli" fuse "$dir/newer.cfl" -o /dev/null 2> "$dir/newer.err"
status=$?
"$cli" convert "$data/sample_fuse.jsonl" "$dir/out.bin" 2> "$dir/ext.err"
ext_status=$?
"$cli" fuse "$dir/logs/camera_push.cfl" -o /dev/null 2> "$dir/kind.err"
kind_status=$?
"$cli" fuse "$dir/flipped.cfl" -o /dev/null 2> "$dir/flipped.err"
flipped_status=$?
set -e
[ "$status" -eq 2 ] && grep -q "version 2.0; this contactfuse reads version 1.0" "$dir/newer.err" || fail "newer version: $status $(cat "$dir/newer.err")"
[ "$flipped_status" -eq 1 ] && grep -q "byte 0, the file header: the file header is damaged" "$dir/flipped.err" ||
  fail "a damaged version field: $flipped_status $(cat "$dir/flipped.err")"
[ "$ext_status" -eq 2 ] && grep -q "output-format" "$dir/ext.err" || fail "unknown extension: $ext_status $(cat "$dir/ext.err")"
[ "$kind_status" -eq 2 ] && grep -q "not a hypothesis-cloud log" "$dir/kind.err" || fail "fuse of a sensor log: $(cat "$dir/kind.err")"

# A bad JSONL record is reported by line and left out; the others are converted.
{ head -n 3 "$data/sample_fuse.jsonl"; echo '{"t": 1, "source": "a", "points": [[1, 2]], "likelihood": 0.5}'; } > "$dir/bad.jsonl"
set +e
"$cli" convert "$dir/bad.jsonl" "$dir/bad.cfl" 2> "$dir/bad.err"
status=$?
set -e
[ "$status" -eq 1 ] && grep -q "bad.jsonl:4: points\[0\]" "$dir/bad.err" && grep -q "4 records .* 3 written" "$dir/bad.err" ||
  fail "a bad record: $status $(cat "$dir/bad.err")"
echo "refusals and bad records: clear messages"

# A record over --max-record-mib in a .cfl log is rejected unread, like an over-long line, and the
# records after it are fused; a likelihood outside [0, 1] given as an array stays an array.
python3 -c "
import json
print(json.dumps({'sources': ['a']}))
print(json.dumps({'t': 0.0, 'source': 'a', 'points': [[0.1, 0.2, 0.3]] * 40000, 'likelihood': 0.5}))
print(json.dumps({'t': 0.1, 'source': 'a', 'points': [[0.1, 0.2, 0.3]], 'likelihood': 0.5}))
print(json.dumps({'t': 0.2, 'source': 'a', 'points': [[0.1, 0.2, 0.3]] * 2, 'likelihood': [1.5, 1.5]}))
" > "$dir/limit.jsonl"
"$cli" convert "$dir/limit.jsonl" "$dir/limit.cfl" 2>/dev/null
"$cli" convert "$dir/limit.cfl" "$dir/limit.back.jsonl" 2>/dev/null
"$cli" convert "$dir/limit.back.jsonl" "$dir/limit.again.cfl" 2>/dev/null || fail "[1.5, 1.5] did not survive the round trip"
cmp -s "$dir/limit.cfl" "$dir/limit.again.cfl" || fail "limit.cfl round trip"
set +e
"$cli" fuse "$dir/limit.cfl" --max-record-mib 1 -o "$dir/limit.frames" 2> "$dir/limit.err"
status=$?
set -e
[ "$status" -eq 1 ] && grep -q "limit.cfl: chunk 2 (byte 80): record is 1280032 bytes; the limit is 1048576" "$dir/limit.err" &&
  ! grep -q damaged "$dir/limit.err" && [ "$(wc -l < "$dir/limit.frames")" -eq 1 ] ||
  fail "a record over the limit: $status $(cat "$dir/limit.err")"
echo "over the limit: rejected unread, the rest fused"

# A device is not a log: /dev/zero would be read for ever. /dev/null is an empty log.
for verb in "fuse /dev/zero -o /dev/null" "fuse - -o /dev/null" "convert /dev/zero $dir/z.cfl" "run /dev/zero --robot $data/robot -o /dev/null"; do
  set +e
  # shellcheck disable=SC2086
  timeout 20 "$cli" $verb < /dev/zero > /dev/null 2> "$dir/device.err"
  status=$?
  set -e
  [ "$status" -eq 2 ] && grep -q "is a device, not a log" "$dir/device.err" || fail "$verb: $status $(cat "$dir/device.err")"
done
"$cli" fuse /dev/null -o /dev/null 2>/dev/null || fail "fuse /dev/null: an empty log is fine"
echo "devices refused, /dev/null empty"

# -o FILE is whole or absent: written as FILE.partial-PID and renamed when complete. A run killed on
# the way leaves no FILE; a finished one leaves no partial file; an earlier FILE stays until replaced.
mkdir -p "$dir/atomic"
echo "old frames" > "$dir/atomic/frames.jsonl"
mkfifo "$dir/atomic/in"
"$cli" fuse "$dir/atomic/in" -o "$dir/atomic/frames.jsonl" 2>/dev/null &
pid=$!
exec 4>"$dir/atomic/in"
echo '{"t":0,"source":"a","points":[[0,0,0]],"likelihood":0.5}' >&4
for _ in $(seq 50); do ls "$dir/atomic"/frames.jsonl.partial-* > /dev/null 2>&1 && break; sleep 0.1; done
ls "$dir/atomic"/frames.jsonl.partial-* > /dev/null 2>&1 || fail "no partial file while fuse runs"
[ "$(cat "$dir/atomic/frames.jsonl")" = "old frames" ] || fail "the earlier output was replaced before the new one was whole"
kill -9 "$pid"
wait "$pid" 2>/dev/null || true
exec 4>&-
[ "$(cat "$dir/atomic/frames.jsonl")" = "old frames" ] || fail "a killed run replaced the earlier output"
rm -f "$dir/atomic"/frames.jsonl.partial-*
for verb in "fuse $data/sample_fuse.jsonl" "convert $data/sample_fuse.jsonl" "run $data/logs/force_touch.jsonl --robot $data/robot" \
            "generate $data/logs/force_touch.jsonl --robot $data/robot" "robot $data/robot"; do
  rm -f "$dir/atomic/out.jsonl"
  # shellcheck disable=SC2086
  case $verb in convert*) "$cli" $verb "$dir/atomic/out.jsonl" 2>/dev/null ;; *) "$cli" $verb -o "$dir/atomic/out.jsonl" 2>/dev/null ;; esac ||
    fail "$verb -o"
  [ -s "$dir/atomic/out.jsonl" ] || fail "$verb: no output"
  ! ls "$dir/atomic"/*.partial-* > /dev/null 2>&1 || fail "$verb left a partial file"
done
echo "-o: whole or absent"
# Outputs that are not regular files are written in place, never replaced by a file: /dev/null stays a
# device. Through a symlink the target is replaced and the link stays a link.
"$cli" fuse "$data/sample_fuse.jsonl" -o /dev/null 2>/dev/null
[ -c /dev/null ] || fail "/dev/null is no longer a device"
echo old > "$dir/atomic/target.jsonl"
ln -s target.jsonl "$dir/atomic/link.jsonl"
"$cli" fuse "$data/sample_fuse.jsonl" -o "$dir/atomic/link.jsonl" 2>/dev/null
[ -L "$dir/atomic/link.jsonl" ] && [ "$(wc -l < "$dir/atomic/target.jsonl")" -gt 5 ] || fail "-o through a symlink"
echo "devices written in place, symlinks kept"
# Descriptor aliases and dangling symlinks are written in place too: /dev/stdout appends to the shell's
# file (renaming onto it would drop what the file held), a dangling link stays a link.
echo "kept" > "$dir/atomic/shell.log"
"$cli" fuse "$data/sample_fuse.jsonl" -o /dev/stdout >> "$dir/atomic/shell.log" 2>/dev/null
[ "$(head -n 1 "$dir/atomic/shell.log")" = "kept" ] && [ "$(wc -l < "$dir/atomic/shell.log")" -gt 5 ] || fail "-o /dev/stdout >> FILE"
ln -s nowhere.jsonl "$dir/atomic/dangling.jsonl"
"$cli" fuse "$data/sample_fuse.jsonl" -o "$dir/atomic/dangling.jsonl" 2>/dev/null
[ -L "$dir/atomic/dangling.jsonl" ] || fail "a dangling symlink was replaced by a file"
echo "aliases and dangling links written in place"
