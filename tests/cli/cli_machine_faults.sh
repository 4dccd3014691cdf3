#!/usr/bin/env bash
# Faults of the machine, not of the data: a full disk, an output folder made read-only mid-batch, a
# read error in the middle of a log, a log still growing while it is read, a disk that cannot flush. Each must end with a message
# naming the file and what happened, exit status 2, the outputs finished before it intact (byte for
# byte a clean run's), no partial file, and a batch that --resume finishes once the fault is gone.
#   cli_machine_faults.sh CLI DATA_DIR FAULT_LIBRARY
# Needs root (to mount a small tmpfs and to run the CLI as nobody, for whom permissions hold); skipped
# (77) otherwise.
set -euo pipefail
cli=$1
data=$(cd "$2" && pwd)
faults=$3
[ "$(id -u)" -eq 0 ] || { echo "skip: needs root (a tmpfs mount; running as nobody)"; exit 77; }
dir=$(mktemp -d)
chmod 755 "$dir"
mnt=$dir/small
mkdir -p "$mnt"
cleanup() { umount "$mnt" 2> /dev/null || true; rm -rf "$dir"; }
trap cleanup EXIT
[ -z "${KEEP:-}" ] || trap "umount $mnt 2>/dev/null; echo kept $dir" EXIT
mount -t tmpfs -o size=48k,mode=0777 tmpfs "$mnt" 2> /dev/null || { echo "skip: cannot mount a tmpfs here"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
no_partials() { ! ls "$1" | grep -q partial || fail "a partial file stays in $1: $(ls "$1" | grep partial)"; }
same_as_reference() {  # every frames file in $1 equals the clean run's
  local n=0
  for f in "$1"/*.frames.jsonl; do
    [ -e "$f" ] || continue
    cmp -s "$f" "$dir/reference/$(basename "$f")" || fail "$(basename "$f") differs from the clean run's"
    n=$((n + 1))
  done
  echo "$n"
}

mkdir -p "$dir/logs"
for i in $(seq -w 1 40); do cp "$data/logs/force_touch.jsonl" "$dir/logs/force_$i.jsonl"; done
chmod -R a+rX "$dir/logs"
"$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$dir/reference" 2> /dev/null

# 1. A full disk: 48 KiB hold a few frames files (4 KiB blocks), then every write fails.
status=0
"$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$mnt" --threads 1 2> "$dir/full.err" || status=$?
[ "$status" -eq 2 ] || fail "full disk: exit $status, not 2"
grep -q "force_[0-9]*.jsonl: write error on '$mnt/force_[0-9]*.frames.jsonl.partial-[0-9]*': No space left on device" "$dir/full.err" \
  || fail "full disk: a log's write error does not say why: $(grep -v ETA "$dir/full.err" | head -3)"
grep -q "cannot write '$mnt/summary.json'" "$dir/full.err" || fail "full disk: the summary's failure is not named"
kept=$(same_as_reference "$mnt")
[ "$kept" -ge 1 ] && [ "$kept" -lt 40 ] || fail "full disk: $kept frames files kept, expected some of 40"
no_partials "$mnt"
mount -o remount,size=16m "$mnt"  # space again: the batch is finished by --resume
"$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$mnt" --threads 1 --resume 2> "$dir/full_resume.err" \
  || fail "full disk, resumed: $(tail -3 "$dir/full_resume.err")"
[ "$(same_as_reference "$mnt")" -eq 40 ] || fail "full disk, resumed: not every frames file"
echo "full disk: exit 2 naming it, $kept finished outputs kept; --resume finished the other $((40 - kept))"
status=0
"$cli" run "$data/logs/force_touch.jsonl" --robot "$data/robot" -o /dev/full 2> "$dir/devfull.err" || status=$?
[ "$status" -eq 2 ] && grep -q "write error on '/dev/full'" "$dir/devfull.err" || fail "-o /dev/full: exit $status, $(cat "$dir/devfull.err")"
umount "$mnt"

# 2. The output folder made read-only in the middle of a batch (run as nobody: root ignores modes).
out=$dir/readonly
mkdir -p "$out"
chown nobody "$out"
as_nobody() { setpriv --reuid=nobody --regid=nogroup --clear-groups "$@"; }
as_nobody "$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$out" --threads 1 2> "$dir/ro.err" &
pid=$!
for _ in $(seq 1 200); do
  [ "$(ls "$out" | grep -c '\.frames\.jsonl$' || true)" -ge 3 ] && break
  sleep 0.02
done
chmod 555 "$out"
status=0
wait "$pid" || status=$?
[ "$status" -eq 2 ] || fail "read-only folder: exit $status, not 2"
grep -q "Permission denied" "$dir/ro.err" || fail "read-only folder: no 'Permission denied': $(tail -5 "$dir/ro.err")"
kept=$(same_as_reference "$out")
[ "$kept" -ge 3 ] && [ "$kept" -lt 40 ] || fail "read-only folder: $kept frames files kept"
# The log being written when the folder turned read-only cannot take its name, nor be removed: it
# stays under its partial name, and the message says so.
for p in $(ls "$out" | grep partial || true); do
  grep -q "'$out/$p' stays (it cannot be removed either: Permission denied; run --resume removes a batch's)" "$dir/ro.err" \
    || fail "read-only folder: $p stays without a word: $(grep -v ETA "$dir/ro.err" | head -3)"
done
chmod 755 "$out"
as_nobody "$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$out" --threads 1 --resume 2> "$dir/ro_resume.err" \
  || fail "read-only folder, resumed: $(tail -3 "$dir/ro_resume.err")"
[ "$(same_as_reference "$out")" -eq 40 ] || fail "read-only folder, resumed: not every frames file"
no_partials "$out"
echo "read-only folder: exit 2 naming it, $kept finished outputs kept; --resume finished the rest"

# 3. A read error (EIO) 2,000 bytes into one log of a batch, and into a single run.
log=$dir/logs/force_17.jsonl
status=0
CF_FAULT="eio:force_17.jsonl:2000" LD_PRELOAD=$faults "$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$dir/eio" \
  2> "$dir/eio.err" || status=$?
[ "$status" -eq 2 ] || fail "read error in a batch: exit $status, not 2"
grep -q "$log: read error after record" "$dir/eio.err" || fail "read error in a batch: not named: $(tail -3 "$dir/eio.err")"
[ ! -e "$dir/eio/force_17.frames.jsonl" ] || fail "read error in a batch: the log's frames were kept"
[ "$(same_as_reference "$dir/eio")" -eq 39 ] || fail "read error in a batch: the other logs' frames"
python3 -c 'import json, sys; s = {e["log"].rsplit("/", 1)[1]: e for e in json.load(open(sys.argv[1]))["logs"]}; assert s["force_17.jsonl"]["status"] == "error", s["force_17.jsonl"]' \
  "$dir/eio/summary.json" || fail "read error in a batch: the summary"
status=0
CF_FAULT="eio:force_17.jsonl:2000" LD_PRELOAD=$faults "$cli" run "$log" --robot "$data/robot" -o "$dir/eio_single.jsonl" \
  2> "$dir/eio_single.err" || status=$?
[ "$status" -eq 2 ] && grep -q "read error on '$log' after record" "$dir/eio_single.err" \
  || fail "read error, single run: exit $status, $(tail -2 "$dir/eio_single.err")"
[ ! -e "$dir/eio_single.jsonl" ] || fail "read error, single run: the output was kept"
no_partials "$dir/eio"
! grep -q "malformed" "$dir/eio_single.err" || fail "read error, single run: the line it cut was refused as a record"
no_partials "$dir"
echo "read error: exit 2 naming the log and the record, its output not kept, the other logs' kept"

# 4. A log that grows while it is read (a recorder still writing it).
cp "$data/logs/force_touch.jsonl" "$dir/growing.jsonl"
status=0
CF_FAULT="grow:growing.jsonl:1000" LD_PRELOAD=$faults "$cli" run "$dir/growing.jsonl" --robot "$data/robot" \
  -o "$dir/growing.frames.jsonl" 2> "$dir/grow.err" || status=$?
[ "$status" -eq 2 ] && grep -q "'$dir/growing.jsonl' changed while it was read ([0-9]* bytes when opened, [0-9]* at the end)" "$dir/grow.err" \
  || fail "growing log: exit $status, $(tail -2 "$dir/grow.err")"
[ ! -e "$dir/growing.frames.jsonl" ] || fail "growing log: the output was kept"
cp "$data/logs/force_touch.jsonl" "$dir/logs/force_05.jsonl"  # the batch case: that log only
status=0
CF_FAULT="grow:force_05.jsonl:1000" LD_PRELOAD=$faults "$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$dir/grow" \
  2> "$dir/grow_batch.err" || status=$?
[ "$status" -eq 2 ] && grep -q "force_05.jsonl: '.*force_05.jsonl' changed while it was read" "$dir/grow_batch.err" \
  || fail "growing log in a batch: exit $status, $(tail -2 "$dir/grow_batch.err")"
[ ! -e "$dir/grow/force_05.frames.jsonl" ] && [ "$(same_as_reference "$dir/grow")" -eq 39 ] \
  || fail "growing log in a batch: the outputs"
no_partials "$dir/grow"
echo "growing log: exit 2 naming it, its output not kept"

# 5. fsync fails (a disk that cannot flush what was written): one log's frames in a batch, a single
# run's output over an earlier file, the batch journal.
status=0
CF_FAULT="fsync:force_09.frames.jsonl.partial:0" LD_PRELOAD=$faults "$cli" run "$dir/logs" --robot "$data/robot" \
  --out-dir "$dir/fsync" 2> "$dir/fsync.err" || status=$?
[ "$status" -eq 2 ] || fail "failing fsync in a batch: exit $status, not 2"
grep -q "force_09.jsonl: cannot flush output '$dir/fsync/force_09.frames.jsonl.partial-[0-9]*' to disk: Input/output error" \
  "$dir/fsync.err" || fail "failing fsync in a batch: not named: $(grep -v ETA "$dir/fsync.err" | head -3)"
[ ! -e "$dir/fsync/force_09.frames.jsonl" ] && [ "$(same_as_reference "$dir/fsync")" -eq 39 ] \
  || fail "failing fsync in a batch: the outputs"
no_partials "$dir/fsync"
"$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$dir/fsync" --resume 2> /dev/null \
  && [ "$(same_as_reference "$dir/fsync")" -eq 40 ] || fail "failing fsync in a batch, resumed: not every frames file"
echo "an earlier output" > "$dir/flushed.jsonl"
status=0
CF_FAULT="fsync:flushed.jsonl.partial:0" LD_PRELOAD=$faults "$cli" run "$data/logs/force_touch.jsonl" --robot "$data/robot" \
  -o "$dir/flushed.jsonl" 2> "$dir/fsync_single.err" || status=$?
[ "$status" -eq 2 ] && grep -q "cannot flush output '$dir/flushed.jsonl.partial-[0-9]*' to disk: Input/output error" "$dir/fsync_single.err" \
  || fail "failing fsync, single run: exit $status, $(tail -2 "$dir/fsync_single.err")"
[ "$(cat "$dir/flushed.jsonl")" = "an earlier output" ] || fail "failing fsync, single run: the earlier output was replaced"
# The journal: its first line cannot be flushed, so the batch could not be resumed: refused before
# any log runs. Flushed three times, then failing: the batch runs on and its summary makes the
# journal needless, so it ends well with a warning.
status=0
CF_FAULT="fsync:summary.journal:0" LD_PRELOAD=$faults "$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$dir/fsync_journal" \
  2> "$dir/fsync_journal.err" || status=$?
[ "$status" -eq 2 ] && grep -q "^contactfuse run: cannot flush the batch journal '$dir/fsync_journal/summary.journal' to disk: Input/output error$" \
  "$dir/fsync_journal.err" || fail "failing journal fsync: exit $status, $(grep -v ETA "$dir/fsync_journal.err" | head -3)"
! grep -q -- "--help" "$dir/fsync_journal.err" || fail "failing journal fsync: a machine's fault is not a usage error"
[ "$(same_as_reference "$dir/fsync_journal")" -eq 0 ] || fail "failing journal fsync: logs ran without a journal"
status=0
CF_FAULT="fsync:summary.journal:3" LD_PRELOAD=$faults "$cli" run "$dir/logs" --robot "$data/robot" --out-dir "$dir/fsync_journal" \
  2> "$dir/fsync_journal.err" || status=$?
[ "$status" -eq 0 ] && grep -q "warning: cannot flush the batch journal '$dir/fsync_journal/summary.journal' to disk: Input/output error" \
  "$dir/fsync_journal.err" || fail "journal fsync failing mid-batch: exit $status, $(grep -v ETA "$dir/fsync_journal.err" | head -3)"
[ "$(same_as_reference "$dir/fsync_journal")" -eq 40 ] && [ -s "$dir/fsync_journal/summary.json" ] \
  || fail "journal fsync failing mid-batch: the batch did not run on"
no_partials "$dir/fsync_journal"
no_partials "$dir"
echo "failing fsync: exit 2 naming the file, the earlier output intact, the other logs' kept"
echo "cli_machine_faults: all passed"
