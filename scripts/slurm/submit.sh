#!/usr/bin/env bash
# Submits a sharded reprocessing of logs to Slurm: an N-task job array (contactfuse_array.sbatch),
# then a merge job (merge_shards.py) that runs once every task has ended, whatever their outcome.
#
#   scripts/slurm/submit.sh N CLI ROBOT_DIR OUT LOG_OR_DIR... [-- SBATCH_OPTION...]
#
# e.g. scripts/slurm/submit.sh 8 build/contactfuse data/robot /scratch/out /archive/logs -- --partition=cpu
# Prints the two job ids (array, merge). Paths should be absolute or on a shared file system: the tasks
# run on other nodes. Wait with: squeue -j ARRAY,MERGE; the merged summary is OUT/summary.json.
set -euo pipefail
if [ "$#" -lt 5 ]; then
  sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
count=$1 cli=$2 robot=$3 out=$4
shift 4
logs=() extra=()
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do logs+=("$1"); shift; done
[ "$#" -gt 0 ] && shift && extra=("$@")
case "$count" in '' | *[!0-9]* | 0) echo "submit.sh: N must be a positive integer, got '$count'" >&2; exit 2 ;; esac
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
array=$(sbatch --parsable "${extra[@]}" --array="0-$((count - 1))" --output="$out/contactfuse-%A_%a.log" \
  "$here/contactfuse_array.sbatch" "$cli" "$robot" "$out" "${logs[@]}")
array=${array%%;*}
merge=$(sbatch --parsable "${extra[@]}" --dependency="afterany:$array" --job-name=contactfuse-merge \
  --output="$out/contactfuse-merge-%j.log" --wrap="python3 '$here/merge_shards.py' '$out' $count")
merge=${merge%%;*}
echo "$array $merge"
