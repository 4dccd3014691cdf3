#!/usr/bin/env python3
"""Speed ratios of contactfuse against its baselines, and the throughput targets of issue 10, from one
Google Benchmark JSON run.

    OMP_WAIT_POLICY=PASSIVE ./build/bench/contactfuse_bench --benchmark_repetitions=3 --benchmark_out=bench.json --benchmark_out_format=json
    python3 bench/ratios.py bench.json                              # as text
    python3 bench/ratios.py bench.json --update docs/benchmarks.md  # the figures of the docs

Prints, per input size, baseline time / contactfuse time for 1 and 2 threads; then each target with
the figure measured in the same run and whether it is met. Ratios from one run are what to compare:
absolute times on a shared 2-core machine drift between runs. With --benchmark_repetitions, each
benchmark's median stands for it: single runs at 1e6 points were seen 1.4-3x off on the 2-core VM
(2026-12-25), enough to turn a ratio around. --update rewrites the part of FILE
between the BEGIN and END lines below with the same tables in Markdown, every benchmark's time,
rate and counters before them: the docs' figures come from a run, none is copied by hand.
"""
import datetime
import json
import re
import sys

BEGIN = "<!-- BEGIN ratios.py: made by `python3 bench/ratios.py bench.json --update docs/benchmarks.md`; edit the script, not this part -->"
END = "<!-- END ratios.py -->"

PAIRS = [
    ("fusion insert", "BM_FusionInsert_Contactfuse", "BM_FusionInsert_SeedOctree", "seed OcTree+list"),
    ("fusion update", "BM_FusionUpdate_Contactfuse", "BM_FusionUpdate_SeedOctree", "seed OcTree+list"),
    ("condensation", "BM_Condense_Contactfuse", "BM_EuclideanCluster_Pcl", "PCL clustering"),
    ("condensation", "BM_Condense_Contactfuse", "BM_SeedCondense_OctreePcl", "seed list+PCL"),
    ("union-find", "BM_UnionFind_Contactfuse", "BM_EuclideanCluster_Pcl", "PCL clustering"),
    ("fusion insert", "BM_FusionInsert_Contactfuse", "BM_FusionInsert_AbslMap", "absl::flat_hash_map"),
    ("fusion insert", "BM_FusionInsert_Contactfuse", "BM_FusionInsert_StdMap", "std::unordered_map"),
    ("fusion update", "BM_FusionUpdate_Contactfuse", "BM_FusionUpdate_AbslMap", "absl::flat_hash_map"),
    ("fusion update", "BM_FusionUpdate_Contactfuse", "BM_FusionUpdate_StdMap", "std::unordered_map"),
]


def medians_as_runs(runs):
    """The runs with each repeated benchmark's median in place of its repetitions (named as a single
    run is, so that every lookup below finds it); complexity fits kept; means and deviations left out."""
    medians = {r["run_name"] for r in runs if r.get("aggregate_name") == "median"}
    if not medians:
        return runs
    out = []
    for r in runs:
        if r.get("run_type", "iteration") == "iteration" and r.get("run_name", r["name"]) in medians:
            continue  # one of its repetitions
        if r.get("aggregate_name") == "median":
            r = dict(r, name=r["run_name"], run_type="iteration")
        elif r.get("aggregate_name") in ("mean", "stddev", "cv"):
            continue
        out.append(r)
    return out


def rates(runs):
    """name -> items/s of the iteration runs (the name as Google Benchmark prints it)."""
    return {r["name"]: r["items_per_second"] for r in runs
            if r.get("run_type", "iteration") == "iteration" and not r.get("error_occurred") and "items_per_second" in r}


def targets(runs, t):
    """Issue 10's table: (what, measured, target, met). t is the (name, size, threads) -> µs map."""
    rate = rates(runs)
    rows = []

    def ns_per(name, n, threads):  # ns an item, times the threads: ns per item and core
        us = t.get((name, n, threads))
        return None if us is None else us * 1e3 / n * threads

    for label, name, goal in (("fusion insert 1e6, ns/hyp/core", "BM_FusionInsert_Contactfuse", 10),
                              ("fusion update 1e6, ns/hyp/core", "BM_FusionUpdate_Contactfuse", 8),
                              ("union-find 1e6 cluttered, ns/voxel/core", "BM_UnionFind_Contactfuse", 10)):
        for threads in (1, 2):
            v = ns_per(name, 1_000_000, threads)
            if v is not None:
                rows.append((f"{label} ({threads}t)", f"{v:.1f}", f"<= {goal}", v <= goal))
    one, two = t.get(("BM_FusionInsert_Contactfuse", 1_000_000, 1)), t.get(("BM_FusionInsert_Contactfuse", 1_000_000, 2))
    if one and two:
        rows.append(("fusion insert 1e6, 2 threads / 1", f"{one / two:.2f}x", ">= 1.7x", one / two >= 1.7))
    seed, ours = t.get(("BM_FusionInsert_SeedOctree", 1_000_000, 0)), t.get(("BM_FusionInsert_Contactfuse", 1_000_000, 2))
    if seed and ours:
        rows.append(("fusion insert 1e6 vs seed OcTree+list (2t)", f"{seed / ours:.0f}x", ">= 60x", seed / ours >= 60))
    pcl, uf = t.get(("BM_EuclideanCluster_Pcl", 1_000_000, 0)), t.get(("BM_UnionFind_Contactfuse", 1_000_000, 2))
    if pcl and uf:
        rows.append(("union-find 1e6 vs PCL (2t)", f"{pcl / uf:.0f}x", ">= 400x", pcl / uf >= 400))
    for label, name, scale, unit, goal in (
            ("in-process stream, frames/s", "BM_Stream_Integrator/threads:{}", 1, "", 100_000),
            ("fuse CLI 5,000 frames, frames/s", "BM_FuseCli_Log/threads:{}/", 1, "", 20_000),
            ("Embree rays/s/core, camera image (packets)", "BM_RayCast_Embree_Image/threads:{}", 1e-6, " M", 25),
            ("run, the experiment's logs as a batch, sensor frames/s", "BM_Batch_ExperimentLogs/{}/", 1, "", 1_000),
            ("run, one long log of repeated touches, sensor frames/s", "BM_Batch_LongLog/{}/", 1, "", 900)):
        for threads in (1, 2):
            prefix = name.format(threads)  # names may go on with /iterations:N, /real_time
            r = next((v for k, v in rate.items() if k == prefix or k.startswith(prefix if prefix.endswith("/") else prefix + "/")), None)
            if r is None:
                continue
            per_core = "Embree" in label
            v = r * scale / (threads if per_core else 1)
            rows.append((f"{label} ({threads}t)", f"{v:,.1f}{unit}", f">= {goal:,}{unit}", v >= goal))
    for threads in (1, 2):
        us = None
        for r in runs:
            if r["name"].startswith(f"BM_Range_FirstView_Dense/{threads}/") and r.get("run_type", "iteration") == "iteration":
                us = r["real_time"] * {"ms": 1e3, "us": 1.0, "ns": 1e-3, "s": 1e6}[r.get("time_unit", "us")]
        if us is not None:
            rows.append((f"range first view, 227k points, s ({threads}t)", f"{us / 1e6:.2f}", "<= 2", us / 1e6 <= 2))
    return rows


def table_times(runs):
    """name -> real time in µs of the iteration runs, keyed as (stage, size, threads) for the ratios."""
    t = {}
    for r in runs:
        if r.get("run_type", "iteration") != "iteration" or r.get("error_occurred"):
            continue
        m = re.match(r"(\w+)/\w+:(\d+)(?:/threads:(\d+))?", r["name"])
        if m:
            t[(m.group(1), int(m.group(2)), int(m.group(3) or 0))] = r["real_time"]  # microseconds
    return t


def ratio_rows(t):
    """(stage, baseline, n, ours 1t µs, ours 2t µs, baseline µs) for every pair measured at a size."""
    rows = []
    for stage, ours, base, label in PAIRS:
        for n in (1_000, 10_000, 100_000, 1_000_000):
            b, o1, o2 = t.get((base, n, 0)), t.get((ours, n, 1)), t.get((ours, n, 2))
            if b is not None and o1 is not None and o2 is not None:
                rows.append((stage, label, n, o1, o2, b))
    return rows


def with_unit(value, unit):
    """A time in its benchmark's unit as the shortest of s, ms, µs, ns that keeps it >= 1."""
    seconds = value * {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[unit]
    for name, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {name}"
    return f"{seconds / 1e-9:.3g} ns"


def rate(value):
    """A rate per second with a k/M/G prefix."""
    for prefix, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if value >= scale:
            return f"{value / scale:.3g} {prefix}/s"
    return f"{value:.3g} /s"


STANDARD = {"name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
            "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit",
            "items_per_second", "bytes_per_second", "label", "aggregate_name", "aggregate_unit",
            "error_occurred", "error_message"}


def markdown(runs, context, t):
    """The Markdown block of --update: when and where, every benchmark, the ratios, the targets."""
    out = []
    cpus, mhz = context.get("num_cpus"), context.get("mhz_per_cpu")
    repeated = max((r.get("repetitions", 1) for r in runs), default=1)
    each = f"medians of {repeated} repetitions" if repeated > 1 else "one run each"
    out.append(f"Run of {context.get('date', '?')}: {cpus} CPUs at {mhz} MHz, {len(runs)} benchmarks ({each}), the "
               "build of scripts/test.sh (Release, GCC). Real (wall-clock) time per "
               "iteration; the rate is items per second (hypotheses, voxels, frames or records: the "
               "benchmark's own unit), the counters are the benchmark's.")
    out += ["", "### Every benchmark", "", "| benchmark | time | rate | counters |", "|---|---:|---:|---|"]
    for r in runs:
        if r.get("run_type", "iteration") != "iteration":
            continue
        if r.get("error_occurred"):
            out.append(f"| `{r['name']}` | error: {r.get('error_message', '')} | | |")
            continue
        speed = rate(r["items_per_second"]) if "items_per_second" in r else ""
        if "bytes_per_second" in r:
            speed = (speed + ", " if speed else "") + f"{r['bytes_per_second'] / 1e6:.3g} MB/s"
        counters = ", ".join(f"{k} {v:.4g}" for k, v in r.items() if k not in STANDARD and isinstance(v, (int, float)))
        out.append(f"| `{r['name']}` | {with_unit(r['real_time'], r.get('time_unit', 'ns'))} | {speed} | {counters} |")
    fits = [r for r in runs if r.get("aggregate_name") == "BigO"]
    if fits:
        rms = {r["name"][:-len("_RMS")]: r for r in runs if r.get("aggregate_name") == "RMS"}
        out += ["", "### Complexity fits", "",
                "Google Benchmark's fit over the sizes: the cost per item (byte) and how far the sizes "
                "stray from the fitted curve (RMS, relative).", "",
                "| benchmark | fit | coefficient | RMS |", "|---|---|---:|---:|"]
        for r in fits:
            base = r["name"][:-len("_BigO")]
            spread = rms.get(base, {}).get("rms", None)
            coefficient = with_unit(r["real_coefficient"], r.get("time_unit", "ns"))
            out.append(f"| `{base}` | O({r.get('big_o', '?')}) | {coefficient} | "
                       f"{'' if spread is None else f'{spread:.0%}'} |")
    rows = ratio_rows(t)
    if rows:
        out += ["", "### Against the baselines", "",
                "Baseline time / contactfuse time, on the same input in the same run.", "",
                "| stage | baseline | n | ×, 1 thread | ×, 2 threads |", "|---|---|---:|---:|---:|"]
        for stage, label, n, o1, o2, b in rows:
            out.append(f"| {stage} | {label} | 1e{len(str(n)) - 1} | {b / o1:.1f} | {b / o2:.1f} |")
    goals = targets(runs, t)
    if goals:
        out += ["", "### Targets", "", "| target | measured | target | met |", "|---|---:|---:|---|"]
        for what, measured, goal, met in goals:
            out.append(f"| {what} | {measured} | {goal.replace('<=', '≤').replace('>=', '≥')} | {'yes' if met else 'no'} |")
    return "\n".join(out)


def update(path, block):
    """Replaces the text between BEGIN and END in the file at path (both lines kept)."""
    text = open(path, encoding="utf-8").read()
    start, end = text.find(BEGIN), text.find(END)
    if start < 0 or end < start:
        sys.exit(f"ratios.py: {path} has no part to update (a line '{BEGIN}' and, after it, '{END}')")
    open(path, "w", encoding="utf-8").write(text[:start + len(BEGIN)] + "\n\n" + block + "\n\n" + text[end:])


def main(args):
    if not args or args[0].startswith("-") or (len(args) not in (1, 3)) or (len(args) == 3 and args[1] != "--update"):
        sys.exit("usage: ratios.py BENCH.json [--update FILE.md]")
    run = json.load(open(args[0]))
    runs = medians_as_runs(run["benchmarks"])
    t = table_times(runs)
    if len(args) == 3:
        update(args[2], markdown(runs, run.get("context", {}), t))
        return
    print(f"{'stage':14} {'baseline':18} {'size':>9} {'ours 1t µs':>11} {'ours 2t µs':>11} {'base µs':>11} {'×1t':>7} {'×2t':>7}")
    for stage, label, n, o1, o2, b in ratio_rows(t):
        print(f"{stage:14} {label:18} {n:>9} {o1:>11.1f} {o2:>11.1f} {b:>11.1f} {b / o1:>7.1f} {b / o2:>7.1f}")
    rows = targets(runs, t)
    if rows:
        print()
        print(f"{'target (issue 10)':58} {'measured':>12} {'target':>12}  met")
        for what, measured, goal, met in rows:
            print(f"{what:58} {measured:>12} {goal:>12}  {'yes' if met else 'no'}")


if __name__ == "__main__":
    main(sys.argv[1:])
