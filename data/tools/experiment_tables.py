#!/usr/bin/env python3
"""Runs `contactfuse experiment` on several seeds and prints the Markdown tables of docs/experiment.md.

    python3 data/tools/experiment_tables.py --seeds 1 2 3 [--objects LIST] [--config FILE] [--pose-error M]
        [--cli build/contactfuse] [--out build/tables]

Each cell is "detected/total, ε ±σ cm, false contacts" of one seed (read from DIR/table.csv), then the
counts within 2 cm and the split by touch kind (read from DIR/table.md). The runs go to OUT/seed_N.
"""
import argparse
import csv
import os
import re
import subprocess
import sys


def run(args, seed):
    out = os.path.join(args.out, f"seed_{seed}")
    cmd = [args.cli, "experiment", "--seed", str(seed), "--threads", str(args.threads), "--out", out]
    if args.objects:
        cmd += ["--objects", args.objects]
    if args.config:
        cmd += ["--config", args.config]
    if args.pose_error is not None:
        cmd += ["--pose-error", str(args.pose_error)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "table.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(out, "table.md")) as f:
        md = f.read()
    within = dict(re.findall(r" ([^;:]+?) (\d+)/\d+;", md.split("Detected within 2 cm", 1)[1].split("\n", 1)[0]))
    kinds = dict((name.strip(), (one, more)) for name, one, more in
                 re.findall(r" ([^;:]+?) (\d+/\d+), (\d+/\d+);", md.split("By touch:", 1)[1].split("\n", 1)[0]))
    return rows, within, kinds


def cell(r):
    if int(r["detected"]) == 0:
        return f"0/{r['total']}, {r['false_contacts']} false"
    return f"{r['detected']}/{r['total']}, {float(r['epsilon_cm']):.2f} ±{float(r['sigma_cm']):.2f}, {r['false_contacts']}"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--objects")
    p.add_argument("--config")
    p.add_argument("--pose-error", type=float)
    p.add_argument("--cli", default="build/contactfuse")
    p.add_argument("--out", default="build/tables")
    p.add_argument("--threads", type=int, default=2)
    args = p.parse_args()
    results = [run(args, s) for s in args.seeds]
    names = [r["configuration"] for r in results[0][0]]
    seeds = args.seeds
    print("| configuration | " + " | ".join(f"seed {s}" for s in seeds) + " | within 2 cm | one-contact / multi-contact touches |")
    print("|---|" + "---|" * len(seeds) + "---|---|")
    for k, name in enumerate(names):
        cells = [cell(res[0][k]) for res in results]
        within = ", ".join(res[1].get(name, "?") for res in results)
        kinds = ", ".join("{} / {}".format(*res[2].get(name, ("?", "?"))) for res in results)
        print(f"| {name} | " + " | ".join(cells) + f" | {within} | {kinds} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
