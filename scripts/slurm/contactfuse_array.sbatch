#!/usr/bin/env bash
# One task of a Slurm job array that reprocesses a log archive with `contactfuse run`: task I runs
# shard I/N of the logs listed in OUT/logs.txt (one path a line, written once by submit.sh, so every
# task splits the same list even if the archive changes meanwhile) and writes
# OUT/<log name>.frames.jsonl for each and OUT/shard-I-of-N.json. merge_shards.py joins the shards.
#
#   sbatch --array=0-$((N-1)) --cpus-per-task=2 scripts/slurm/contactfuse_array.sbatch CLI ROBOT_DIR OUT N
#
# The shard is the array task id itself, so one failed task can be re-run alone (sbatch --array=5 ...).
# Every task runs with --resume: a task re-queued after a lost node, a time limit or `scontrol
# requeue` (or re-run by hand) keeps the logs it had finished, verified, and runs the rest
# (docs/batch.md, "Resuming"); a first run finds nothing to resume (submit.sh removes old summaries).
#SBATCH --job-name=contactfuse
#SBATCH --requeue
#SBATCH --output=contactfuse-%A_%a.log
set -euo pipefail
if [ "$#" -ne 4 ]; then
  echo "usage: sbatch --array=0-(N-1) $0 CLI ROBOT_DIR OUT N" >&2
  exit 2
fi
cli=$1 robot=$2 out=$3 count=$4
: "${SLURM_ARRAY_TASK_ID:?not a job array task: submit with sbatch --array}"
index=$SLURM_ARRAY_TASK_ID
if [ "$index" -ge "$count" ]; then
  echo "array task $index is not a shard of $count (use --array=0-$((count - 1)))" >&2
  exit 2
fi
mapfile -t logs < "$out/logs.txt"
threads=${SLURM_CPUS_PER_TASK:-1}
echo "contactfuse array task $index: shard $index/$count of ${#logs[@]} logs on $(hostname), $threads threads"
# Exit 1 (some records rejected or a generator failed) is a result the summary records, not a failed
# task; 2 (a log could not be read or written, bad usage) and 3 are failures.
set +e
"$cli" run "${logs[@]}" --robot "$robot" --out-dir "$out" --shard "$index/$count" --threads "$threads" --resume
status=$?
set -e
[ "$status" -le 1 ] || exit "$status"
