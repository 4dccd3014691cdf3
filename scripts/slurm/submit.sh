#!/usr/bin/env bash
# Submits a sharded reprocessing of logs to Slurm: the log list written once to OUT/logs.txt, an
# N-task job array (contactfuse_array.sbatch), then a merge job (merge_shards.py) that runs once every
# task has ended, whatever their outcome.
#
#   scripts/slurm/submit.sh N CLI ROBOT_DIR OUT LOG_OR_DIR... [-- SBATCH_OPTION...]
#
# e.g. scripts/slurm/submit.sh 8 build/contactfuse data/robot /scratch/out /archive/logs -- --partition=cpu
# A folder stands for its *.jsonl files (not *.frames.jsonl), as for `contactfuse run`. Earlier
# summaries in OUT are removed. Prints the two job ids (array, merge). Paths should be absolute or on
# a shared file system: the tasks run on other nodes. The merged summary is OUT/summary.json.
set -euo pipefail
if [ "$#" -lt 5 ]; then
  sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
count=$1 cli=$2 robot=$3 out=$4
shift 4
logs=() extra=()
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do logs+=("$1"); shift; done
if [ "$#" -gt 0 ]; then shift; extra=("$@"); fi
case "$count" in '' | *[!0-9]* | 0) echo "submit.sh: N must be a positive integer, got '$count'" >&2; exit 2 ;; esac
[ "${#logs[@]}" -gt 0 ] || { echo "submit.sh: no log or folder given before --" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
rm -f "$out"/shard-*-of-*.json "$out"/shard-*-of-*.journal "$out/summary.json"  # a new batch: nothing to resume
# The list, once: the same rule and byte order (LC_ALL=C) as contactfuse run's own listing.
for input in "${logs[@]}"; do
  if [ -d "$input" ]; then
    find "$input" -maxdepth 1 -type f -name '*.jsonl' ! -name '*.frames.jsonl'
  elif [ -e "$input" ]; then
    printf '%s\n' "$input"
  else
    echo "submit.sh: '$input' does not exist" >&2
    exit 2
  fi
done | LC_ALL=C sort -u > "$out/logs.txt"
[ -s "$out/logs.txt" ] || { echo "submit.sh: no *.jsonl log in ${logs[*]}" >&2; exit 2; }
array=$(sbatch --parsable ${extra[@]+"${extra[@]}"} --array="0-$((count - 1))" --output="$out/contactfuse-%A_%a.log" \
  "$here/contactfuse_array.sbatch" "$cli" "$robot" "$out" "$count")
array=${array%%;*}
merge_command=$(printf '%q ' python3 "$here/merge_shards.py" "$out" "$count")
merge=$(sbatch --parsable ${extra[@]+"${extra[@]}"} --dependency="afterany:$array" --job-name=contactfuse-merge \
  --output="$out/contactfuse-merge-%j.log" --wrap="$merge_command")
merge=${merge%%;*}
echo "$array $merge"
