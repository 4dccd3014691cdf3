#!/usr/bin/python3
"""Peak memory under hostile sizes, each run as its own process. Its peak resident memory is read
through GNU time (getrusage of that child alone), and must stay under the documented bound
(RELIABILITY.md, "Bounded memory and time"):

  - a 1.5 M-point cloud (a .cfl log, near the 64 MiB record limit): fused, under 1.5 GB;
  - a cloud of 1 M points spread over the whole +-5 km space (1 M distinct voxels): under 1.5 GB;
  - a source flooding 10 000 clouds before the other sources report: the frame rule waits, and the
    space holds one cloud a source, so the peak is within 64 MB of the peak after 1 000 clouds;
  - a first view of 1.2 M points (the range generator's OGM): under 600 MB, as docs/generators.md
    measures;
  - a record over the limit (a 100 MB line) is rejected without being held: under 200 MB.

The bounds are about twice what was measured on 2026-12-16 (printed by this test), so that a
regression that doubles memory fails. They are not tuned.

usage: memory_limits.py CONTACTFUSE DATA_DIR
"""
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile

CLI, DATA = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def peak_mb(args):
    """Runs CLI args; returns (exit status, peak RSS in MB, stderr). The child is started by GNU time
    (a small process), not forked from this Python one: Linux keeps a forked child's peak from before
    its exec, which would count this script's own memory."""
    with tempfile.NamedTemporaryFile("r") as rss:
        p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", rss.name, CLI, *args], stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE)
        kb = int(open(rss.name).read().split()[-1])
    return p.returncode, kb / 1024.0, p.stderr.decode("utf-8", "replace")


def write_cloud_log(path, clouds):
    with open(path, "w") as f:
        for t, source, points in clouds:
            f.write(json.dumps({"t": t, "source": source, "points": points, "likelihood": 0.5}) + "\n")


def main():
    work = tempfile.mkdtemp()
    rng = random.Random(7)
    try:
        # A 1.5 M-point cloud, as .cfl (JSON Lines could not hold it under the record limit much longer).
        big = os.path.join(work, "big.jsonl")
        write_cloud_log(big, [(0.0, "a", [[round(rng.uniform(0, 0.5), 4), round(rng.uniform(0, 0.5), 4), 0.3] for _ in range(1500000)])])
        code = subprocess.run([CLI, "convert", big, big + ".cfl"], capture_output=True).returncode
        check(code == 0, f"converting the 1.5 M-point cloud: exit {code}")
        code, mb, err = peak_mb(["fuse", big + ".cfl"])
        print(f"1.5 M-point cloud: exit {code}, peak {mb:.0f} MB")
        check(code == 0 and mb < 1500, f"a 1.5 M-point cloud: exit {code}, {mb:.0f} MB (bound 1500)\n{err[-300:]}")
        os.remove(big)

        # 1 M points over the whole +-5 km space: each its own voxel.
        wide = os.path.join(work, "wide.jsonl")
        write_cloud_log(wide, [(0.0, "a", [[round(rng.uniform(-4999, 4999), 3) for _ in range(3)] for _ in range(1000000)])])
        code, mb, err = peak_mb(["fuse", wide])
        print(f"1 M points over +-5 km: exit {code}, peak {mb:.0f} MB")
        check(code == 0 and mb < 1500, f"a cloud over +-5 km: exit {code}, {mb:.0f} MB (bound 1500)\n{err[-300:]}")
        os.remove(wide)

        # One source floods while the other says nothing: 1 000 and 10 000 clouds of 100 points.
        peaks = {}
        for n in (1000, 10000):
            flood = os.path.join(work, f"flood_{n}.jsonl")
            with open(flood, "w") as f:
                f.write(json.dumps({"sources": ["fast", "slow"]}) + "\n")
                for k in range(n):
                    pts = [[0.1 + 0.005 * (i % 10), 0.1 + 0.005 * (i // 10), 0.3] for i in range(100)]
                    f.write(json.dumps({"t": 0.001 * k, "source": "fast", "points": pts, "likelihood": 0.5}) + "\n")
                f.write(json.dumps({"t": 0.001 * n, "source": "slow", "points": [[0.1, 0.1, 0.3]], "likelihood": 0.5}) + "\n")
            code, peaks[n], err = peak_mb(["fuse", flood])
            check(code == 0, f"a flood of {n} clouds: exit {code}\n{err[-300:]}")
        print(f"a source flooding 1 000 / 10 000 clouds: peak {peaks[1000]:.0f} / {peaks[10000]:.0f} MB")
        check(peaks[10000] < peaks[1000] + 64, f"10 000 flooding clouds take {peaks[10000]:.0f} MB, 1 000 take {peaks[1000]:.0f}")

        # A first view of 1.2 M points: the shipped view, each point spread into a 21 x 21 patch.
        logs = os.path.join(work, "logs")
        os.makedirs(logs)
        shutil.copytree(os.path.join(DATA, "objects"), os.path.join(work, "objects"))
        lines = open(os.path.join(DATA, "logs", "camera_push_first_view.pcd")).read().splitlines()
        pts = [tuple(map(float, l.split())) for l in lines[lines.index("DATA ascii") + 1:] if l.strip()]
        k, px = 21, 0.0065
        with open(os.path.join(logs, "dense.pcd"), "w") as f:
            n = len(pts) * k * k
            f.write(f"# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {n}\nHEIGHT 1\n"
                    f"VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA ascii\n")
            for x, y, z in pts:
                for i in range(k):
                    for j in range(k):
                        f.write(f"{x + ((i + 0.5) / k - 0.5) * px:.6f} {y + ((j + 0.5) / k - 0.5) * px:.6f} {z:.6f}\n")
        first = open(os.path.join(DATA, "logs", "camera_push.jsonl")).read().splitlines()[:5]
        with open(os.path.join(logs, "dense.jsonl"), "w") as f:
            f.write("\n".join(l.replace("camera_push_first_view.pcd", "dense.pcd") for l in first) + "\n")
        code, mb, err = peak_mb(["generate", os.path.join(logs, "dense.jsonl"), "--robot", os.path.join(DATA, "robot"), "-o", "/dev/null"])
        print(f"a first view of {n} points: exit {code}, peak {mb:.0f} MB")
        check(code == 0 and mb < 600, f"a 1.2 M-point first view: exit {code}, {mb:.0f} MB (bound 600)\n{err[-300:]}")

        # A 100 MB line: rejected unparsed, never held whole.
        long_line = os.path.join(work, "long.jsonl")
        with open(long_line, "w") as f:
            f.write('{"t": 0, "source": "a", "points": [' + "[0.1, 0.1, 0.3]," * 7000000 + '[0, 0, 0]], "likelihood": 0.5}\n')
        code, mb, err = peak_mb(["fuse", long_line])
        print(f"a 100 MB line: exit {code}, peak {mb:.0f} MB")
        check(code == 1 and "the limit is" in err and mb < 200, f"a 100 MB line: exit {code}, {mb:.0f} MB (bound 200)\n{err[-300:]}")
    finally:
        shutil.rmtree(work)
    print("memory_limits:", "FAILED" if failures else "all passed", f"({len(failures)} failures)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
