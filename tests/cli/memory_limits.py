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
  - a .cfl log of 200 clouds (128 MB) piped into `fuse -`, and given by name: read chunk by chunk,
    under half its size;
  - a record over the limit (a 100 MB line) is rejected without being held: under 200 MB;
  - the voxel limit's worst case: a cloud of 2^22 isolated voxels (the default max_voxels), each
    its own cluster: the frame reports the 1024 most massive (max_contacts) and counts the rest, and
    the summary line counts them too,
    under 2.2 GB (6 GB and 3.1 GB measured before max_contacts, every voxel a contact);
  - a 10,000-link chain with 1e6 spheres (a 40 MB sphere file): refused before it is parsed, under
    200 MB (the chain's URDF takes 85); with 100 000 spheres (the limit) it loads, under 1 GB; a
    camera of 100 000 x 100 000 pixels is refused when sensors.yml is read, under 200 MB;
  - through the Python module (when built): a 1e7-point cloud in a 10 cm cube, fused, and the same
    between small clouds, after which its scratch is given back (resident set within 64 MB of
    before it); the same
    spread over +-4 km, refused by max_voxels; one over max_cloud_points, refused before it is
    copied; and a stream of clouds filling the space to max_voxels, the next one refused.

The bounds are about twice what was measured on 2026-12-16 (printed by this test), so that a
regression that doubles memory fails. They are not tuned.

usage: memory_limits.py CONTACTFUSE DATA_DIR [PYTHON_MODULE_DIR]
"""
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile

CLI, DATA = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
MODULE = os.path.abspath(sys.argv[3]) if len(sys.argv) > 3 else None
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def peak_mb(args, program=None, env=None):
    """Runs CLI args (or the program given); returns (exit status, peak RSS in MB, stderr), and the
    standard output when a program is given. The child is started by GNU time (a small process), not
    forked from this Python one: Linux keeps a forked child's peak from before its exec, which would
    count this script's own memory."""
    with tempfile.NamedTemporaryFile("r") as rss:
        p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", rss.name, *(program or [CLI]), *args],
                           stdout=subprocess.PIPE if program else subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
        kb = int(open(rss.name).read().split()[-1])
    result = (p.returncode, kb / 1024.0, p.stderr.decode("utf-8", "replace"))
    return result + (p.stdout.decode("utf-8", "replace"),) if program else result


# The Python module's cases, each run as its own python3 process: argv[1] is the case.
MODULE_CASE = r"""
import sys
import numpy as np
import contactfuse as cf
case = sys.argv[1]
rng = np.random.default_rng(11)
n = 10_000_000
if case == "compact":      # 1e7 points in a 10 cm cube: 8 000 voxels
    fuser, pts = cf.Integrator(threads=2), rng.uniform(-0.05, 0.05, size=(n, 3))
elif case == "spread":     # 1e7 points over +-4 km: a voxel each, past the default max_voxels
    fuser, pts = cf.Integrator(threads=2), rng.uniform(-4000, 4000, size=(n, 3))
elif case == "points":     # past max_cloud_points: refused before the module copies the array
    fuser, pts = cf.Integrator(threads=2, max_cloud_points=1_000_000), rng.uniform(-0.05, 0.05, size=(n, 3))
if case in ("compact", "spread", "points"):
    try:
        fuser.add_cloud("a", 0.0, pts, 0.5)
        print("accepted", fuser.voxel_count)
    except cf.InputError as e:
        print("refused", fuser.voxel_count, e)
elif case == "release":    # a 1e7-point cloud between small ones: its scratch (~1.45 GB) is given back
    def rss_mb(field):
        with open("/proc/self/status") as status:
            return next(int(line.split()[1]) for line in status if line.startswith(field + ":")) / 1024.0
    fuser, small = cf.Integrator(threads=2), rng.uniform(-0.05, 0.05, size=(1000, 3))
    fuser.add_cloud("a", 0.0, small, 0.5)
    before = rss_mb("VmRSS")
    pts = rng.uniform(-0.05, 0.05, size=(n, 3))
    fuser.add_cloud("a", 1.0, pts, 0.5)
    del pts
    for k in range(10):
        fuser.add_cloud("a", 2.0 + k, small, 0.5)
    print(f"released before {before:.0f} peak {rss_mb('VmHWM'):.0f} after {rss_mb('VmRSS'):.0f}")
elif case == "fill":       # clouds of 100 000 new voxels each, until max_voxels (2^20) refuses one
    fuser = cf.Integrator(threads=2, max_voxels=1 << 20, timeout=1e9)
    fuser.declare_sources(["a", "quiet"])   # "quiet" never reports: no frame, only the space grows
    x = np.arange(100_000) * 0.005 + 0.0025
    for k in range(12):
        pts = np.column_stack([x, np.full_like(x, 0.005 * k + 0.0025), np.full_like(x, 0.0025)])
        try:
            fuser.add_cloud("a", float(k), pts, 0.5)
        except cf.InputError as e:
            print("refused", k, fuser.voxel_count, e)
            break
    else:
        print("accepted all", fuser.voxel_count)
"""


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
        # A .cfl log on standard input is read chunk by chunk: 200 clouds of 20 000 points (128 MB),
        # piped, take what one cloud does, not the whole log.
        piped = os.path.join(work, "piped.jsonl")
        points = ",".join(f"[{rng.uniform(0, 0.2):.4f},{rng.uniform(0, 0.2):.4f},0.3]" for _ in range(20000))
        with open(piped, "w") as f:
            for k in range(200):
                f.write(f'{{"t": {k * 0.01:.2f}, "source": "a", "likelihood": 0.5, "points": [{points}]}}\n')
        code = subprocess.run([CLI, "convert", piped, piped + ".cfl"], capture_output=True).returncode
        check(code == 0, f"converting the piped log: exit {code}")
        size_mb = os.path.getsize(piped + ".cfl") / 2**20
        os.remove(piped)
        with tempfile.NamedTemporaryFile("r") as rss, open(piped + ".cfl", "rb") as stdin:
            p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", rss.name, CLI, "fuse", "-", "-o", "/dev/null"],
                               stdin=stdin, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            code, mb, err = p.returncode, int(open(rss.name).read().split()[-1]) / 1024.0, p.stderr.decode()
        print(f"a {size_mb:.0f} MB .cfl log on standard input: exit {code}, peak {mb:.0f} MB")
        check(code == 0 and "200 records read" in err and mb < size_mb / 2,
              f"a {size_mb:.0f} MB .cfl log on standard input: exit {code}, {mb:.0f} MB (bound {size_mb / 2:.0f})\n{err[-300:]}")
        # The same log by name: read chunk by chunk too, not mapped (82 MB when it was).
        code, mb, err = peak_mb(["fuse", piped + ".cfl", "-o", "/dev/null"])
        print(f"the same .cfl log as a file: exit {code}, peak {mb:.0f} MB")
        check(code == 0 and "200 records read" in err and mb < size_mb / 2,
              f"a {size_mb:.0f} MB .cfl log as a file: exit {code}, {mb:.0f} MB (bound {size_mb / 2:.0f})\n{err[-300:]}")
        os.remove(piped + ".cfl")

        code, mb, err = peak_mb(["fuse", long_line])
        print(f"a 100 MB line: exit {code}, peak {mb:.0f} MB")
        check(code == 1 and "the limit is" in err and mb < 200, f"a 100 MB line: exit {code}, {mb:.0f} MB (bound 200)\n{err[-300:]}")

        # The default voxel limit's worst case: 2^22 isolated voxels, each a cluster of the frame; the
        # frame reports the 1024 most massive (--max-contacts) and counts the rest.
        n = 1 << 22
        wide = os.path.join(work, "widest.jsonl")
        with open(wide, "w") as f:
            f.write('{"t": 0, "source": "a", "likelihood": 0.5, "points": [')
            f.write(",".join(f"[{rng.uniform(-4999, 4999):.3f},{rng.uniform(-4999, 4999):.3f},{rng.uniform(-4999, 4999):.3f}]"
                             for _ in range(n)))
            f.write("]}\n")
        code = subprocess.run([CLI, "convert", "--max-record-mib", "512", wide, wide + ".cfl"], capture_output=True).returncode
        check(code == 0, f"converting the 2^22-voxel cloud: exit {code}")
        os.remove(wide)
        code, mb, err = peak_mb(["fuse", "--max-record-mib", "512", wide + ".cfl", "-o", os.path.join(work, "widest.frames")])
        frames = open(os.path.join(work, "widest.frames")).read() if code == 0 else ""
        print(f"2^22 isolated voxels (the default max_voxels), each a cluster: exit {code}, peak {mb:.0f} MB")
        reported = frames.count('"position"')
        dropped = json.loads(frames.splitlines()[0]).get("contacts_dropped") if frames else None
        check(code == 0 and reported == 1024 and dropped == n - 1024 and mb < 2200,
              f"2^22 isolated voxels: exit {code}, {reported} contacts, {dropped} dropped, {mb:.0f} MB (bound 2200)\n{err[-300:]}")
        check(f"1 frames had more than 1024 contacts and left out their {n - 1024} least massive" in err,
              f"2^22 isolated voxels: the summary line does not count the dropped contacts\n{err[-300:]}")
        os.remove(wide + ".cfl")
        frames = None

        # A 10,000-link chain: 1e6 spheres, then 100 000 (the limit), then a 100 000 x 100 000 camera.
        robot = os.path.join(work, "chain")
        os.makedirs(robot)
        with open(os.path.join(robot, "robot.urdf"), "w") as f:
            f.write('<robot name="chain">\n' + "".join(f'<link name="l{i}"/>\n' for i in range(10000)))
            f.write("".join(f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
                            f'<origin xyz="0 0 0.01"/><axis xyz="0 0 1"/>'
                            f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n' for i in range(1, 10000)))
            f.write("</robot>\n")

        def spheres(per_link):
            with open(os.path.join(robot, "spheres.yml"), "w") as f:
                f.write("collision_spheres:\n")
                for i in range(10000):
                    f.write(f"  l{i}:\n" + "    - {center: [0, 0, 0.005], radius: 0.01}\n" * per_link)

        spheres(100)
        code, mb, err = peak_mb(["robot", robot])
        print(f"a 10,000-link chain with 1e6 spheres: exit {code}, peak {mb:.0f} MB")
        check(code != 0 and "8 MiB limit" in err and mb < 200, f"1e6 spheres: exit {code}, {mb:.0f} MB (bound 200)\n{err[-300:]}")
        spheres(10)
        code, mb, err = peak_mb(["robot", robot])
        print(f"a 10,000-link chain with 100 000 spheres: exit {code}, peak {mb:.0f} MB")
        check(code == 0 and mb < 1000, f"100 000 spheres: exit {code}, {mb:.0f} MB (bound 1000)\n{err[-300:]}")
        spheres(1)
        with open(os.path.join(robot, "sensors.yml"), "w") as f:
            f.write("depth_camera: {link: l0, width: 100000, height: 100000, fx: 500, fy: 500, cx: 50000, cy: 50000}\n")
        code, mb, err = peak_mb(["robot", robot])
        print(f"a camera of 100 000 x 100 000 pixels: exit {code}, peak {mb:.0f} MB")
        check(code != 0 and "sensors.yml:1: depth_camera: 100000 x 100000 pixels is too many" in err and mb < 200,
              f"a 100 000 x 100 000 camera: exit {code}, {mb:.0f} MB (bound 200)\n{err[-300:]}")

        if MODULE:
            case_script = os.path.join(work, "module_case.py")
            with open(case_script, "w") as f:
                f.write(MODULE_CASE)
            env = dict(os.environ, PYTHONPATH=MODULE)
            expected = {  # case: (first word of the output, a text it must contain, bound in MB)
                "compact": ("accepted", "accepted 8000", 3600),
                "spread": ("refused", "over the limit of 4194304 voxels (max_voxels)", 4000),
                "points": ("refused", "cloud of 10000000 points is over the limit of 1000000 points a cloud", 500),
                "fill": ("refused", "refused 10 1000000 cloud would add 100000 voxels to the 1000000 held", 400),
            }
            # The scratch a 1e7-point cloud took (past kept_scratch_points) is given back: the resident
            # set after it and ten small clouds is within 64 MB of the set before it.
            code, mb, err, out = peak_mb([case_script, "release"], program=[sys.executable], env=env)
            print(f"Python module, release: exit {code}, peak {mb:.0f} MB: {out.strip()[:120]}")
            words = out.split()
            released = code == 0 and len(words) == 7 and words[0] == "released"
            before, peak, after = (float(words[k]) for k in (2, 4, 6)) if released else (0, 0, 0)
            check(released and peak - before > 1000 and after - before < 64,
                  f"Python module, release: exit {code}: {out.strip()[:200]}\n{err[-300:]}")
            for case, (word, text, bound) in expected.items():
                code, mb, err, out = peak_mb([case_script, case], program=[sys.executable], env=env)
                print(f"Python module, {case}: exit {code}, peak {mb:.0f} MB: {out.strip()[:120]}")
                check(code == 0 and out.startswith(word) and text in out and mb < bound,
                      f"Python module, {case}: exit {code}, {mb:.0f} MB (bound {bound}): {out.strip()[:200]}\n{err[-300:]}")
        else:
            print("Python module cases: the module is not built (no pybind11)")
    finally:
        shutil.rmtree(work)
    print("memory_limits:", "FAILED" if failures else "all passed", f"({len(failures)} failures)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
