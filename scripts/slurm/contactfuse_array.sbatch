#!/usr/bin/env bash
# One task of a Slurm job array that reprocesses a log archive with `contactfuse run`: task I of N
# runs shard I/N of the logs (sorted by path, dealt round robin; see docs/batch.md) and writes
# OUT/<log name>.frames.jsonl for each, and OUT/shard-I-of-N.json. merge_shards.py joins the shards.
#
#   sbatch --array=0-3 --cpus-per-task=2 scripts/slurm/contactfuse_array.sbatch CLI ROBOT_DIR OUT LOG_OR_DIR...
#
# (submit.sh does this and queues the merge after it.) Every task sees the same log list, so the
# array must be contiguous: --array=0-(N-1), or any A-B: the shard is TASK_ID - TASK_MIN.
#SBATCH --job-name=contactfuse
#SBATCH --output=contactfuse-%A_%a.log
set -euo pipefail
if [ "$#" -lt 4 ]; then
  echo "usage: sbatch --array=0-(N-1) $0 CLI ROBOT_DIR OUT LOG_OR_DIR..." >&2
  exit 2
fi
cli=$1 robot=$2 out=$3
shift 3
: "${SLURM_ARRAY_TASK_ID:?not a job array task: submit with sbatch --array}"
index=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
count=${SLURM_ARRAY_TASK_COUNT:?}
threads=${SLURM_CPUS_PER_TASK:-1}
echo "contactfuse array task $SLURM_ARRAY_TASK_ID: shard $index/$count on $(hostname), $threads threads"
# Exit 1 (some records rejected or a generator failed) is a result the summary records, not a failed
# task; 2 (a log could not be read or written, bad usage) and 3 are failures.
set +e
"$cli" run "$@" --robot "$robot" --out-dir "$out" --shard "$index/$count" --threads "$threads"
status=$?
set -e
[ "$status" -le 1 ] || exit "$status"
