#!/usr/bin/env python3
"""Joins the per-shard summaries of a sharded `contactfuse run --out-dir OUT --shard I/N` batch.

    python3 scripts/slurm/merge_shards.py OUT N

Reads OUT/shard-I-of-N.json for I = 0 .. N-1 (docs/batch.md), checks that every shard is there, that
every log of OUT/logs.txt (when submit.sh wrote it) was run exactly once and that every log's frames
file exists, and writes OUT/summary.json: the logs of all shards sorted by path, with the totals. Prints one line per problem and a summary. Exit status 0
when every log is "ok", 1 when some were "rejected" or "failed" (their records are in the summary),
2 when a shard is missing or broken, a log ran twice, a frames file is missing, a log is "error", or
the shards ran with different settings (their "fingerprint").
"""
import json
import os
import sys


def main(argv):
    if len(argv) != 3 or not argv[2].isdigit() or int(argv[2]) < 1:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    out, count = argv[1], int(argv[2])
    problems, logs, fingerprints = [], [], {}
    for index in range(count):
        path = os.path.join(out, f"shard-{index}-of-{count}.json")
        try:
            with open(path, encoding="utf-8") as f:
                shard = json.load(f)
        except FileNotFoundError:
            problems.append(f"{path}: missing (did task {index} run?)")
            continue
        except (OSError, json.JSONDecodeError) as e:
            problems.append(f"{path}: cannot be read: {e}")
            continue
        if not isinstance(shard, dict) or not isinstance(shard.get("logs"), list):
            problems.append(f"{path}: not a shard summary (an object with a list of logs)")
            continue
        fingerprints.setdefault(shard.get("fingerprint"), []).append(index)
        if shard.get("shard") != [index, count]:
            problems.append(f"{path}: says shard {shard.get('shard')}, expected [{index}, {count}]")
        for entry in shard["logs"]:
            if isinstance(entry, dict) and isinstance(entry.get("log"), str):
                logs.append(entry)
            else:
                problems.append(f"{path}: an entry without a log path: {entry!r}")
    if len(fingerprints) > 1:  # shards run with different settings are not one batch
        groups = "; ".join(f"shards {ids} with {fp!r}" for fp, ids in fingerprints.items())
        problems.append(f"the shards ran with different settings (config, robot, options or version): {groups}")
    seen = {}
    for entry in logs:
        log = entry.get("log")
        if log in seen:
            problems.append(f"{log}: run by two shards")
        seen[log] = entry
        if entry.get("status") == "error":
            problems.append(f"{log}: not processed: {entry.get('error')}")
        elif not entry.get("output") or not os.path.isfile(os.path.join(out, str(entry.get("output")))):
            problems.append(f"{log}: its frames file {entry.get('output')!r} is missing")
    listed = os.path.join(out, "logs.txt")
    if os.path.isfile(listed):
        with open(listed, encoding="utf-8") as f:
            expected = {line.rstrip("\n") for line in f if line.strip()}
        for log in sorted(expected - seen.keys()):
            problems.append(f"{log}: listed in logs.txt but in no shard's summary")
        for log in sorted(seen.keys() - expected):
            problems.append(f"{log}: in a shard's summary but not listed in logs.txt")
    merged = sorted(seen.values(), key=lambda e: e["log"])
    keys = ("records", "rejected", "sensor_frames", "frames", "failures")
    totals = {"logs": len(merged), **{k: sum(e.get(k, 0) for e in merged) for k in keys},
              "errors": sum(e.get("status") == "error" for e in merged)}
    summary = {"shards": count, "logs": merged, "totals": totals, "problems": problems}
    tmp = os.path.join(out, "summary.json.partial")
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(summary, f)
        f.write("\n")
    os.replace(tmp, os.path.join(out, "summary.json"))
    for p in problems:
        print(f"merge_shards: {p}", file=sys.stderr)
    print(f"merge_shards: {count} shards, {totals['logs']} logs, {totals['sensor_frames']} sensor frames, "
          f"{totals['frames']} frames, {totals['rejected']} rejected records, {totals['failures']} failures, "
          f"{len(problems)} problems; {os.path.join(out, 'summary.json')}")
    if problems:
        return 2
    return 1 if any(e.get("status") != "ok" for e in merged) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
