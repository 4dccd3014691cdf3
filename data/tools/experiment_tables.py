#!/usr/bin/env python3
"""Runs `contactfuse experiment` on several seeds and prints the Markdown tables of docs/experiment.md.

    python3 data/tools/experiment_tables.py --seeds 1 2 3 [--noise S] [--objects LIST] [--config FILE]
        [--extra="--exact-models ..."] [--cli build/contactfuse] [--out build/tables] [--reuse]

Each cell holds the strict measures of one seed, read from DIR/table.csv (docs/experiment.md, Measures):
contacts matched one-to-one within 2 cm at the hold / true contacts, touches detected / touches, ε cm,
false contacts per touch; then the persistence and latency, and the loose measure for comparison. The
runs go to OUT/seed_N.
"""
import argparse
import csv
import os
import shlex
import subprocess
import sys


def run(args, seed):
    out = os.path.join(args.out, f"seed_{seed}")
    cmd = [args.cli, "experiment", "--seed", str(seed), "--threads", str(args.threads), "--out", out,
           "--noise", str(args.noise)]
    if args.objects:
        cmd += ["--objects", args.objects]
    if args.config:
        cmd += ["--config", args.config]
    cmd += shlex.split(args.extra)
    if not (args.reuse and os.path.exists(os.path.join(out, "table.csv"))):
        subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "table.csv")) as f:
        return list(csv.DictReader(f))


def cell(r):
    touches = int(r["touches_total"]) or 1
    eps = f"{float(r['epsilon_cm']):.2f}" if r["epsilon_cm"] else "–"
    return (f"{r['detected']}/{r['total']}, {r['touches_detected']}/{r['touches_total']}, {eps}, "
            f"{int(r['false_contacts']) / touches:.2f}")


def side(r):
    latency = f"{float(r['latency_s']):.2f}" if r["latency_s"] else "–"
    loose = f"{r['detected_10cm_any_frame']}/{r['total']}"
    return f"{100 * float(r['persistence']):.0f} %, {latency} s, {loose}"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--noise", type=float, default=1.0)
    p.add_argument("--objects")
    p.add_argument("--config")
    p.add_argument("--extra", default="", help="more experiment options, one string: --extra=\"--fixed-object\"")
    p.add_argument("--cli", default="build/contactfuse")
    p.add_argument("--out", default="build/tables")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--reuse", action="store_true", help="print from OUT/seed_N of an earlier run where it exists")
    args = p.parse_args()
    results = [run(args, s) for s in args.seeds]
    names = [r["configuration"] for r in results[0]]
    # The heading: All and Tactile over every seed, then All's matched contacts by approach style.
    totals = []
    for name in ("All", "Tactile"):
        rows = [row for res in results for row in res if row["configuration"] == name]
        if not rows:
            continue
        matched, total = sum(int(r["detected"]) for r in rows), sum(int(r["total"]) for r in rows)
        touches = sum(int(r["touches_detected"]) for r in rows), sum(int(r["touches_total"]) for r in rows)
        false = sum(int(r["false_contacts"]) for r in rows) / max(1, touches[1])
        totals.append(f"{name}: {matched}/{total} ({100 * matched / max(1, total):.1f} %) matched, "
                      f"{touches[0]}/{touches[1]} touches, {false:.2f} false a touch")
    # All's matched contacts by approach style, and by touches of one true contact at the hold
    # against those of two or more (a wrench has one resultant: the second kind is where it is short).
    styles, kinds = {}, {}
    for seed in args.seeds:
        with open(os.path.join(args.out, f"seed_{seed}", "touches.csv")) as f:
            rows = [r for r in csv.DictReader(f) if r["configuration"] == "All" and r["in_last_frame"] == "1"]
        per_touch = {}
        for row in rows:
            key = (row["object"], row["touch"])
            per_touch[key] = per_touch.get(key, 0) + 1
        for row in rows:
            m, t = styles.get(row["style"], (0, 0))
            styles[row["style"]] = (m + (row["matched"] == "1"), t + 1)
            kind = "one" if per_touch[(row["object"], row["touch"])] == 1 else "several"
            m, t = kinds.get(kind, (0, 0))
            kinds[kind] = (m + (row["matched"] == "1"), t + 1)
    by_style = ", ".join(f"{style} {m}/{t}" for style, (m, t) in sorted(styles.items()))
    by_kind = ", ".join(f"{kind} {m}/{t}" for kind, (m, t) in sorted(kinds.items()))
    print(f"({'; '.join(totals)}; All by style: {by_style}; by contacts in the touch: {by_kind})\n")
    print("| configuration | " + " | ".join(f"seed {s}" for s in args.seeds) +
          " | persistence, latency, loose (any frame ≤ 10 cm) |")
    print("|---|" + "---|" * len(args.seeds) + "---|")
    for k, name in enumerate(names):
        cells = [cell(res[k]) for res in results]
        sides = "; ".join(side(res[k]) for res in results)
        print(f"| {name} | " + " | ".join(cells) + f" | {sides} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
