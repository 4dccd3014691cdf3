#!/usr/bin/env python3
"""Memory over long runs (RELIABILITY.md, "Long runs"): the in-process stream and `contactfuse run` on a
long sensor log with every generator, the resident set size sampled; each must stay flat once warm
(no growth between 10 % and 100 % of the run, beyond 2 MiB and 2 %), and the stream's frames must not
depend on the thread count.

    python3 scripts/soak.py [BUILD_DIR]          test size (CTest soak.memory_is_flat, about 6 s): 3 x 10^4
                                                 stream frames at 1 and 2 threads, a log of 30 rounds
    python3 scripts/soak.py --full [BUILD_DIR]   10^7 stream frames at 1 and 2 threads (about 16 min),
                                                 and a log of 2,512 rounds: 108,000 sensor frames, an
                                                 hour's worth at 30 Hz (about 4 min)

The long log is the four shipped sample logs (data/logs: a camera push with a depth view and the
object's pose, a force, a tactile and a finger touch) one after the other, round after round, each
record's time shifted so that time only grows. Prints one line per part and exits 1 when memory grew
or the digests differ.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(os.path.dirname(HERE), "data")
SAMPLES = ["camera_push", "force_touch", "tactile_touch", "finger_touch"]


def flat(rss_10, rss_end):
    return rss_end - rss_10 <= max(2048, 0.02 * rss_10)  # KiB


def stream(build, frames):
    tool = os.path.join(build, "bench", "contactfuse_soak_stream")
    digests = []
    for threads in (1, 2):
        out = subprocess.run([tool, str(frames), str(threads)], capture_output=True, text=True)
        verdict = out.stdout.strip().splitlines()[-1] if out.stdout.strip() else out.stderr.strip()
        print(f"stream, {threads} thread{'s' if threads > 1 else ''}: {verdict}")
        if out.returncode != 0:
            return False
        digests.append(verdict.rsplit(" ", 1)[-1])
    if digests[0] != digests[1]:
        print(f"stream: FAILED: the frames differ between 1 and 2 threads ({digests[0]} vs {digests[1]})")
        return False
    return True


def long_log(folder, rounds):
    """The sample logs, round after round, into folder/logs/long.jsonl; returns its path and sensor frames."""
    os.makedirs(os.path.join(folder, "logs"))
    os.makedirs(os.path.join(folder, "objects"))
    shutil.copy(os.path.join(DATA, "logs", "camera_push_first_view.pcd"), os.path.join(folder, "logs"))
    shutil.copy(os.path.join(DATA, "objects", "box.obj"), os.path.join(folder, "objects"))
    records = {}
    for sample in SAMPLES:
        with open(os.path.join(DATA, "logs", sample + ".jsonl"), encoding="utf-8") as f:
            records[sample] = [json.loads(line) for line in f if line.strip()]
    path = os.path.join(folder, "logs", "long.jsonl")
    offset, sensor_frames = 0.0, 0
    with open(path, "w", encoding="utf-8") as out:
        for _ in range(rounds):
            for sample in SAMPLES:
                times = set()
                for r in records[sample]:
                    shifted = dict(r, t=r["t"] + offset)
                    if r["type"] == "scene" and offset > 0:
                        continue  # a scene comes before the first points only
                    times.add(shifted["t"])
                    out.write(json.dumps(shifted) + "\n")
                sensor_frames += len(times)
                offset = max(times) + 1.0  # a second between touches
    return path, sensor_frames


def run(build, rounds):
    cli = os.path.join(build, "contactfuse")
    with tempfile.TemporaryDirectory() as folder:
        log, sensor_frames = long_log(folder, rounds)
        start = time.monotonic()
        err_file = open(os.path.join(folder, "run.err"), "w+", encoding="utf-8")  # a pipe left unread could fill
        process = subprocess.Popen([cli, "run", log, "--robot", os.path.join(DATA, "robot"), "-o",
                                    os.path.join(folder, "frames.jsonl")], stderr=err_file, text=True)
        samples = []  # (seconds, RSS KiB)
        while process.poll() is None:
            try:
                with open(f"/proc/{process.pid}/status", encoding="utf-8") as f:
                    rss = next((int(line.split()[1]) for line in f if line.startswith("VmRSS:")), None)
                if rss is not None:
                    samples.append((time.monotonic() - start, rss))
            except (OSError, StopIteration):
                pass
            time.sleep(0.02)
        seconds = time.monotonic() - start
        err_file.seek(0)
        err = err_file.read()
        err_file.close()
        if process.returncode != 0:
            print(f"run: FAILED: exit {process.returncode}: {err.strip().splitlines()[-1] if err.strip() else ''}")
            return False
    if len(samples) < 10:
        print(f"run: FAILED: only {len(samples)} samples of its memory; make the log longer")
        return False
    rss_10 = next(rss for t, rss in samples if t >= 0.1 * seconds)
    # The largest sample after 10 %: the last one may be taken while the process exits and frees.
    rss_end = max(rss for t, rss in samples if t >= 0.1 * seconds)
    peak = max(rss for _, rss in samples)
    ok = flat(rss_10, rss_end)
    print(f"run: {rounds} rounds, {sensor_frames} sensor frames in {seconds:.1f} s "
          f"({sensor_frames / seconds:.0f} sensor frames/s), RSS at 10 % {rss_10 / 1024:.1f} MiB, at the end "
          f"{rss_end / 1024:.1f} MiB (the largest after 10 %), peak {peak / 1024:.1f} MiB, growth {(rss_end - rss_10) / 1024:.2f} MiB"
          + ("" if ok else "; FAILED: memory grew after the warm-up"))
    return ok


def main(argv):
    full = "--full" in argv
    rest = [a for a in argv[1:] if a != "--full"]
    if len(rest) > 1 or any(a.startswith("-") for a in rest):
        print(__doc__.strip().splitlines()[4].strip(), file=sys.stderr)
        return 2
    build = rest[0] if rest else os.path.join(os.path.dirname(HERE), "build")
    ok = stream(build, 10_000_000 if full else 30_000)
    ok = run(build, 2512 if full else 30) and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
