#!/usr/bin/env python3
"""Speed ratios of contactfuse against its baselines from one Google Benchmark JSON run.

    OMP_WAIT_POLICY=PASSIVE ./build/bench/contactfuse_bench --benchmark_out=bench.json --benchmark_out_format=json
    python3 bench/ratios.py bench.json

Prints, per input size, baseline time / contactfuse time for 1 and 2 threads. Ratios from one run
are what to compare: absolute times on a shared 2-core machine drift between runs.
"""
import json
import re
import sys

PAIRS = [
    ("fusion insert", "BM_FusionInsert_Contactfuse", "BM_FusionInsert_SeedOctree", "seed OcTree+list"),
    ("fusion update", "BM_FusionUpdate_Contactfuse", "BM_FusionUpdate_SeedOctree", "seed OcTree+list"),
    ("condensation", "BM_Condense_Contactfuse", "BM_EuclideanCluster_Pcl", "PCL clustering"),
    ("condensation", "BM_Condense_Contactfuse", "BM_SeedCondense_OctreePcl", "seed list+PCL"),
    ("union-find", "BM_UnionFind_Contactfuse", "BM_EuclideanCluster_Pcl", "PCL clustering"),
]


def main(path):
    runs = json.load(open(path))["benchmarks"]
    t = {}
    for r in runs:
        if r.get("run_type", "iteration") != "iteration" or r.get("error_occurred"):
            continue
        m = re.match(r"(\w+)/\w+:(\d+)(?:/threads:(\d+))?", r["name"])
        if m:
            t[(m.group(1), int(m.group(2)), int(m.group(3) or 0))] = r["real_time"]  # microseconds
    print(f"{'stage':14} {'baseline':18} {'size':>9} {'ours 1t µs':>11} {'ours 2t µs':>11} {'base µs':>11} {'×1t':>7} {'×2t':>7}")
    for stage, ours, base, label in PAIRS:
        for n in (1_000, 10_000, 100_000, 1_000_000):
            b, o1, o2 = t.get((base, n, 0)), t.get((ours, n, 1)), t.get((ours, n, 2))
            if b is None or o1 is None or o2 is None:
                continue
            print(f"{stage:14} {label:18} {n:>9} {o1:>11.1f} {o2:>11.1f} {b:>11.1f} {b / o1:>7.1f} {b / o2:>7.1f}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "bench.json")
