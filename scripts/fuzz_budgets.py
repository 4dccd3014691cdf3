#!/usr/bin/python3
"""How each libFuzzer target's coverage grows with time: the measurement that CI's per-target
budgets (tests/fuzz/budgets.txt) are chosen on (RELIABILITY.md, "Parsers under fuzzing").

    scripts/fuzz_budgets.py [--seconds 60] [--tree build-fuzz-coverage] [TARGET ...]
    scripts/fuzz_budgets.py --logs build-fuzz-coverage/findings     the same table from the logs of a
                                                                     scripts/fuzz.sh run (the nightly's)

Runs each target (two at a time, one a core) on a copy of its seed corpus for --seconds, stamps
every line libFuzzer prints with the time since the fuzzing began (after the corpus replay), and
prints a table: executions a second, the features (ft: libFuzzer's edges with hit counts) at the end,
and the seconds after which 90 %, 99 % and all of them had been found. A target whose last feature
came early has reached a plateau for this tree; one still finding features at the end has not.
--tree: build-fuzz-coverage (the default: counters in the libraries' code, so the features measure
the code under fuzz; what the budgets are chosen on) or build-fuzz (what CI fuzzes in: counters in
the harnesses only, whose few features say little). The tree must be built: scripts/fuzz.sh builds build-fuzz/ below 60 s a
target and build-fuzz-coverage/ from 60 s on. --propose TOTAL_SECONDS prints the lines of tests/fuzz/budgets.txt: each target its time to
90 % of its features, at least 2 s, scaled so that the budgets add up to TOTAL_SECONDS. Run it as
scripts/fuzz_budgets.py (Debian's python3): fuzz_python's embedded interpreter finds its prefix
through PATH, which another Python's launcher may have changed.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LINE = re.compile(r"^#(\d+)\s+(INITED|NEW|REDUCE|pulse|DONE)\s.*?cov: (\d+) ft: (\d+)")


def measure(tree, target, seconds):
    """(executions, [(t, ft)], replay seconds) of one run of `target`."""
    exe = os.path.join(ROOT, tree, "tests", "fuzz", "fuzz_" + target)
    work = tempfile.mkdtemp()
    shutil.copytree(os.path.join(ROOT, "tests", "fuzz", "corpus", target), work, dirs_exist_ok=True)
    env = dict(os.environ)
    extra = []
    if target == "python":  # as scripts/fuzz.sh: LeakSanitizer cannot follow the interpreter's objects
        extra = ["-detect_leaks=0"]
        env["ASAN_OPTIONS"] = (env.get("ASAN_OPTIONS", "") + ":detect_leaks=0").lstrip(":")
    env.setdefault("LSAN_OPTIONS", f"suppressions={ROOT}/tests/fuzz/lsan.supp:print_suppressions=0")
    findings = os.path.join(ROOT, tree, "findings", target)
    os.makedirs(findings, exist_ok=True)
    start = time.monotonic()
    p = subprocess.Popen([exe, *extra, f"-max_total_time={seconds}", "-timeout=10", "-rss_limit_mb=2048",
                          "-max_len=65536", "-print_final_stats=1", f"-artifact_prefix={findings}/", work],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    points, inited, runs = [], None, 0
    for line in p.stderr:
        now = time.monotonic() - start
        m = LINE.match(line)
        if m:
            if m.group(2) == "INITED":
                inited = now
            if inited is not None:
                points.append((now - inited, int(m.group(4))))
        s = re.search(r"stat::number_of_executed_units:\s*(\d+)", line)
        if s:
            runs = int(s.group(1))
    p.wait()
    shutil.rmtree(work, ignore_errors=True)
    if p.returncode != 0:  # not a measure of the target's coverage: left out of the table
        print(f"{target}: exit {p.returncode}: a finding, its input in {findings}/", file=sys.stderr)
        return runs, [], inited or 0.0
    return runs, points, inited or 0.0


def from_log(path):
    """(executions, [(t, ft)], 0) of a scripts/fuzz.sh log: the run after its corpus replay, each line's
    time from its count of inputs and libFuzzer's running rate (whole seconds: early lines are rough)."""
    lines = open(path, encoding="utf-8", errors="replace").read().splitlines()
    starts = [k for k, line in enumerate(lines) if (m := LINE.match(line)) and m.group(2) == "INITED"]
    points, runs = [], 0
    for line in lines[starts[-1] if starts else 0:]:
        m = LINE.match(line)
        rate = re.search(r"exec/s: (\d+)", line)
        if m and rate:  # a rate of 0: within the first second
            r = int(rate.group(1))
            points.append((int(m.group(1)) / r if r else 0.0, int(m.group(4))))
        s = re.search(r"stat::number_of_executed_units:\s*(\d+)", line)
        if s:
            runs = int(s.group(1))
    return runs, points, 0.0


def first_time(points, fraction):
    final = points[-1][1]
    return next(t for t, ft in points if ft >= fraction * final)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("targets", nargs="*")
    ap.add_argument("--seconds", type=int, default=60)
    ap.add_argument("--tree", default="build-fuzz-coverage")
    ap.add_argument("--propose", type=float, help="total fuzzing seconds to share out (CI's budget)")
    ap.add_argument("--logs", help="a scripts/fuzz.sh findings folder to read instead of running targets")
    args = ap.parse_args()
    targets = args.targets or sorted(f[5:-4] for f in os.listdir(os.path.join(ROOT, "tests", "fuzz"))
                                     if f.startswith("fuzz_") and f.endswith(".cpp"))
    results = {}

    def one(t):
        try:
            results[t] = measure(args.tree, t, args.seconds)
        except OSError as e:  # not built
            print(f"{t}: cannot run it: {e}", file=sys.stderr)
            results[t] = (0, [], 0.0)

    seconds = {t: args.seconds for t in targets}
    if args.logs:
        targets = [t for t in targets if os.path.exists(os.path.join(args.logs, t + ".log"))]
        for t in targets:
            results[t] = from_log(os.path.join(args.logs, t + ".log"))
            budget = re.search(r"executions in (\d+) s", open(os.path.join(args.logs, t + ".result")).read())
            seconds[t] = int(budget.group(1)) if budget else args.seconds
    for k in range(0, len(targets) if not args.logs else 0, 2):  # two at a time, one a core
        threads = [threading.Thread(target=one, args=(t,)) for t in targets[k:k + 2]]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
    print(f"{args.logs or args.tree}, {sorted(set(seconds.values()))} s a target after the corpus replay")
    print(f"{'target':<14} {'replay s':>8} {'exec/s':>8} {'ft':>7} {'90% at s':>9} {'99% at s':>9} {'last at s':>9}")
    rows = {}
    for t in targets:
        runs, points, replay = results[t]
        if not points:
            print(f"{t:<14} no measure (not built, a finding, or no coverage lines)")
            continue
        rate = runs / seconds[t]
        rows[t] = (rate, first_time(points, 0.9))
        print(f"{t:<14} {replay:8.1f} {rate:8.0f} {points[-1][1]:7d} {first_time(points, 0.9):9.1f} "
              f"{first_time(points, 0.99):9.1f} {first_time(points, 1.0):9.1f}")
    if args.propose:
        # Each target its time to 90 % of the features found in the run, at least 2 s; scaled so that
        # the budgets add up to the total.
        want = {t: max(2.0, t90) for t, (_, t90) in rows.items()}
        scale = args.propose / sum(want.values())
        print(f"budgets for a total of {args.propose:.0f} s (scale {scale:.2f}):")
        for t, w in want.items():
            print(f"{t} {max(2, round(w * scale))}")


if __name__ == "__main__":
    main()
