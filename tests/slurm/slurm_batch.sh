#!/usr/bin/env bash
# scripts/slurm/ proven on a real, single-node Slurm started by this test: munged, slurmctld and slurmd
# with a private config in a temporary folder (nothing under /etc is changed), the shipped logs split
# into 3 shards by submit.sh, the merge job after them; the merged frames must equal one unsharded
# `run --out-dir` of the same logs, and the merged summary must list each log once.
# Skips (exit 77) where Slurm or munge is not installed, or not as root (the daemons' users).
#   tests/slurm/slurm_batch.sh CLI DATA_DIR SCRIPTS_DIR
set -euo pipefail
cli=$(realpath "$1") data=$(realpath "$2") scripts=$(realpath "$3")
for tool in munged mungekey slurmctld slurmd sbatch squeue scontrol; do
  command -v "$tool" > /dev/null || { echo "skip: $tool is not installed (scripts/setup.sh installs slurm-wlm and munge)"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "skip: the test starts Slurm's daemons as root"; exit 77; }

dir=$(mktemp -d /tmp/contactfuse-slurm.XXXXXX)
chmod 755 "$dir"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2> /dev/null || true; done
  if [ "${keep:-0}" = 1 ]; then echo "kept $dir"; else rm -rf "$dir"; fi
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  for f in "$dir"/*.log "$dir"/out/*.log; do [ -f "$f" ] && { echo "== $f"; tail -n 20 "$f"; }; done
  keep=1
  exit 1
}

# munge: a private key and socket.
mkdir -p "$dir/munge" && chmod 711 "$dir/munge"
mungekey --create --keyfile="$dir/munge/munge.key" > /dev/null
munged --force --foreground --socket="$dir/munge/socket" --key-file="$dir/munge/munge.key" \
  --pid-file="$dir/munge/pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/seed" > "$dir/munged.out" 2>&1 &
pids+=($!)

# Free ports for the controller and the node daemon.
read -r ctl_port node_port < <(python3 -c 'import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$dir/state" "$dir/spool"
cat > "$dir/slurm.conf" << CONF
ClusterName=contactfuse-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$node_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$dir/slurm.conf
for _ in $(seq 50); do [ -S "$dir/munge/socket" ] && break; sleep 0.1; done
[ -S "$dir/munge/socket" ] || fail "munged did not start"
slurmctld -D -i -f "$SLURM_CONF" > "$dir/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$dir/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  state=$(sinfo -h -n "$host" -o %T 2> /dev/null || true)
  case "$state" in idle*) break ;; esac
  sleep 0.2
done
case "$state" in idle*) ;; *) fail "the node never became idle (state '$state')" ;; esac
echo "slurm: controller and node up ($host, $cpus CPUs)"

# The logs: the shipped samples (each with what it references).
logs=$dir/logs
mkdir -p "$logs"
cp "$data"/logs/*.jsonl "$data"/logs/*.pcd "$logs"/
n_logs=$(ls "$logs"/*.jsonl | wc -l)

out=$dir/out
read -r array merge < <("$scripts/slurm/submit.sh" 3 "$cli" "$data/robot" "$out" "$logs" -- --cpus-per-task=1)
echo "slurm: array job $array, merge job $merge"
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$array,$merge" 2> /dev/null)" ] && break
  sleep 0.2
done
[ -z "$(squeue -h -j "$array,$merge" 2> /dev/null)" ] || fail "the jobs did not finish in 120 s"
[ -f "$out/summary.json" ] || fail "no merged summary"
for i in 0 1 2; do [ -f "$out/shard-$i-of-3.json" ] || fail "shard $i wrote no summary"; done
grep -q "3 shards, $n_logs logs" "$out"/contactfuse-merge-*.log || fail "merge: $(cat "$out"/contactfuse-merge-*.log)"

# The same logs unsharded, in one process: the same frames, byte for byte.
"$cli" run "$logs" --robot "$data/robot" --out-dir "$dir/single" --threads 2 2> "$dir/single.err" || true
for f in "$dir/single"/*.frames.jsonl; do
  cmp -s "$f" "$out/$(basename "$f")" || fail "$(basename "$f") differs between the sharded and the single run"
done
python3 - "$out/summary.json" "$dir/single/summary.json" "$n_logs" << 'PY' || fail "summaries differ"
import json, sys
merged, single = (json.load(open(p)) for p in sys.argv[1:3])
assert merged["problems"] == [], merged["problems"]
assert len(merged["logs"]) == int(sys.argv[3])
strip = lambda logs: sorted((e["log"], e["status"], e["frames"], e["records"]) for e in logs)
assert strip(merged["logs"]) == strip(single["logs"])
assert merged["totals"]["frames"] == single["totals"]["frames"]
PY
echo "slurm: 3 shards of $n_logs logs merged; frames identical to the unsharded run"

# A finished task re-queued (as after a lost node) resumes: it keeps its verified logs and rebuilds the
# frames file that went missing.
shard1=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["logs"][0]["output"])' "$out/shard-1-of-3.json")
rm "$out/$shard1"
scontrol requeue "${array}_1" || fail "scontrol requeue ${array}_1 refused"
# A re-queued job is held until a begin time Slurm sets some time ahead; start it now.
scontrol update JobId="${array}_1" StartTime=now || fail "cannot move the re-queued task's start to now"
for _ in $(seq 600); do
  [ -f "$out/$shard1" ] && [ -z "$(squeue -h -j "$array" 2> /dev/null)" ] && break
  sleep 0.2
done
[ -f "$out/$shard1" ] || fail "the re-queued task did not rebuild $shard1"
cmp -s "$out/$shard1" "$dir/single/$shard1" || fail "the re-queued task's $shard1 differs from the single run's"
grep -q "its earlier output is not kept (its frames file .* is gone)" "$out"/contactfuse-"$array"_1.log \
  || fail "the re-queued task did not resume: $(cat "$out"/contactfuse-"$array"_1.log)"
echo "slurm: a re-queued task resumed and rebuilt only its missing frames file"

# Shards run with different settings are not merged as one batch.
python3 - "$out/shard-2-of-3.json" << 'PY'
import json, sys
shard = json.load(open(sys.argv[1]))
shard["fingerprint"] = "0" * 16
json.dump(shard, open(sys.argv[1], "w"))
PY
status=0
python3 "$scripts/slurm/merge_shards.py" "$out" 3 2> "$dir/merge.err" || status=$?
[ "$status" -eq 2 ] && grep -q "ran with different settings" "$dir/merge.err" \
  || fail "merge of shards with different settings: exit $status, $(cat "$dir/merge.err")"
echo "slurm: shards with different settings refused by the merge"
