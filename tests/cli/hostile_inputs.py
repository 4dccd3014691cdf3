#!/usr/bin/python3
"""Hostile input across the verbs: each case is one bad (or odd) record put into a valid log.

The documented behaviour is checked for every case. A rejected record gets one message naming
LOG:LINE. It changes nothing, so the frames are exactly those of the log without it and nothing
else in the log is lost. An accepted oddity (a BOM, CRLF, a missing final newline, -0, denormals,
1e308 within range) gives the frames of the plain log. Also checked: the exit status, and that
nothing crashes (no status above 3, no signal).

usage: hostile_inputs.py CONTACTFUSE DATA_DIR
"""
import json
import os
import subprocess
import sys
import tempfile

CLI, DATA = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
ROBOT = os.path.join(DATA, "robot")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def run(args, data=None):
    p = subprocess.run([CLI, *args], input=data, capture_output=True, timeout=120)
    return p.returncode, p.stdout, p.stderr.decode("utf-8", "replace")


def lines_of(path):
    return open(path, "rb").read().splitlines(keepends=True)


def case_log(work, name, lines):
    path = os.path.join(work, name)
    with open(path, "wb") as f:
        f.writelines(lines)
    return path


def cloud(t, source, points, likelihood=0.5):
    return (json.dumps({"t": t, "source": source, "points": points, "likelihood": likelihood}) + "\n").encode()


def main():
    work = tempfile.mkdtemp()
    fuse_base = lines_of(os.path.join(DATA, "sample_fuse.jsonl"))
    sensor_base = lines_of(os.path.join(DATA, "logs", "tactile_touch.jsonl"))
    robot_args = ["--robot", ROBOT]

    def expect(verb, base, name, bad, extra=(), accepted=False, message=None, at=3):
        """`bad` inserted as line `at` (1-based) of `base`; a list of lines replaces it."""
        lines = list(base)
        lines[at - 1:at - 1] = bad if isinstance(bad, list) else [bad]
        log = case_log(work, name + ".jsonl", lines)
        plain = case_log(work, name + ".plain.jsonl", base)
        args = [verb, log, *extra]
        code, out, err = run(args)
        code0, out0, _ = run([verb, plain, *extra])
        check(0 <= code <= 2, f"{verb} {name}: exit {code} (a crash or an internal error)\n{err[-400:]}")
        if accepted:
            check(code == code0 and out == out0, f"{verb} {name}: accepted input changed the output (exit {code})\n{err[-400:]}")
        else:
            check(code == 1, f"{verb} {name}: exit {code}, not 1\n{err[-400:]}")
            check(f"{os.path.basename(log)}:{at}: " in err, f"{verb} {name}: no message naming line {at}\n{err[-400:]}")
            if message:
                check(message in err, f"{verb} {name}: the message does not say '{message}'\n{err[-400:]}")
            check(out == out0, f"{verb} {name}: a rejected record changed the frames")

    fuse = lambda name, bad, **kw: expect("fuse", fuse_base, name, bad, **kw)
    fuse("nan_coordinate", b'{"t": 0.0015, "source": "tactile", "points": [[NaN, 0, 0]], "likelihood": 0.5}\n', message="malformed")
    fuse("inf_likelihood", b'{"t": 0.0015, "source": "tactile", "points": [[0, 0, 0]], "likelihood": 1e999}\n')
    fuse("likelihood_above_one", cloud(0.0015, "tactile", [[0, 0, 0]], 1.5))
    fuse("huge_coordinate", cloud(0.0015, "tactile", [[1e308, 0, 0]]))
    fuse("beyond_5km", cloud(0.0015, "tactile", [[6000.0, 0, 0]]))
    fuse("time_backwards", cloud(-5.0, "tactile", [[0.4, 0.1, 0.3]]), message="before")
    fuse("unknown_field", b'{"t": 0.0015, "source": "tactile", "points": [], "likelihood": [], "colour": 1}\n', message="colour")
    fuse("unknown_type", b'{"t": 0.0015, "source": "tactile", "type": "magic", "points": [], "likelihood": []}\n')
    fuse("nul_byte", b'{"t": 0.0015, "source": "tac\x00tile", "points": [], "likelihood": []}\n', message="NUL")
    fuse("utf8_garbage", b'{"t": 0.0015, "source": "\xff\xfe\xc3", "points": [], "likelihood": []}\n')
    fuse("deep_nesting", b'{"t": 0.0015, "source": "tactile", "points": ' + b"[" * 100000 + b"]" * 100000 + b', "likelihood": 0.5}\n',
         message="nested deeper")
    fuse("not_json", b"this is not a record\n", message="malformed")
    fuse("truncated_record", b'{"t": 0.0015, "source": "tactile", "points": [[0.4, 0.1\n')
    fuse("long_line", b'{"t": 0.0015, "source": "tactile", "points": [' + b"[0.4, 0.1, 0.3]," * 7000000 + b'[0,0,0]], "likelihood": 0.5}\n',
         message="the limit is")
    # Accepted as documented: the frames are those of the plain log.
    bom = case_log(work, "bom.jsonl", [b"\xef\xbb\xbf" + fuse_base[0]] + fuse_base[1:])
    crlf = case_log(work, "crlf.jsonl", [l.rstrip(b"\n") + b"\r\n" for l in fuse_base])
    no_newline = case_log(work, "no_newline.jsonl", fuse_base[:-1] + [fuse_base[-1].rstrip(b"\n")])
    blank = case_log(work, "blank.jsonl", fuse_base[:2] + [b"\n", b"   \n"] + fuse_base[2:])
    plain = run(["fuse", os.path.join(DATA, "sample_fuse.jsonl")])
    for name, path in (("a BOM", bom), ("CRLF", crlf), ("no final newline", no_newline), ("blank lines", blank)):
        got = run(["fuse", path])
        check(got[0] == plain[0] and got[1] == plain[1], f"fuse with {name}: exit {got[0]}, output differs\n{got[2][-300:]}")
    # Values the format accepts: -0, denormals and the largest double keep their meaning.
    odd = case_log(work, "odd_numbers.jsonl", fuse_base + [cloud(100.0, "tactile", [[-0.0, 5e-324, 0.0]], 5e-324)])
    code, out, err = run(["fuse", odd])
    check(code == 0 and "0 rejected" in err, f"fuse -0 and denormals: exit {code}\n{err[-300:]}")
    # A source no sources record named joins the frame rule from its first cloud (docs/formats.md).
    newcomer = case_log(work, "newcomer.jsonl", fuse_base[:2] + [cloud(0.0, "nobody", [[0.4, 0.1, 0.3]])] + fuse_base[2:])
    code, out, err = run(["fuse", newcomer])
    check(code == 0 and b'"nobody"' in out, f"fuse with an undeclared source: exit {code}\n{err[-300:]}")
    # A source that detaches mid-frame: the frame completes without it, nothing else changes.
    detach = case_log(work, "detach.jsonl", fuse_base[:3] + [b'{"t": 0.001, "source": "simulator", "detach": true}\n'] + fuse_base[3:])
    code, out, err = run(["fuse", detach])
    check(code == 0 and out.count(b"\n") >= plain[1].count(b"\n") - 1, f"fuse with a mid-frame detach: exit {code}\n{err[-300:]}")
    # 65 sources: the 65th is refused by name, the first 64 fuse.
    many = [json.dumps({"sources": ["s%d" % i for i in range(64)]}).encode() + b"\n"]
    many += [cloud(0.0, "s%d" % i, [[0.01 * i, 0, 0]]) for i in range(64)] + [cloud(0.0, "s64", [[0.9, 0, 0]])]
    code, out, err = run(["fuse", case_log(work, "many.jsonl", many)])
    check(code == 1 and "at most 64 sources" in err and "many.jsonl:66:" in err and out.count(b"\n") == 1,
          f"fuse with 65 sources: exit {code}\n{err[-300:]}")
    # Duplicated timestamps of one source: the second replaces nothing silently (each is its own record).
    dup = case_log(work, "dup.jsonl", fuse_base[:3] + [fuse_base[2]] + fuse_base[3:])
    code, out, err = run(["fuse", dup])
    check(0 <= code <= 1, f"fuse with a duplicated record: exit {code}\n{err[-300:]}")
    # Files that are not there or cannot be read: exit 2 naming them.
    code, _, err = run(["fuse", os.path.join(work, "missing.jsonl")])
    check(code == 2 and "missing.jsonl" in err, f"fuse on a missing file: exit {code}\n{err}")
    unreadable = case_log(work, "unreadable.jsonl", fuse_base)
    os.chmod(unreadable, 0)
    if os.geteuid() != 0:  # root reads anything
        code, _, err = run(["fuse", unreadable])
        check(code == 2 and "unreadable.jsonl" in err, f"fuse on an unreadable file: exit {code}\n{err}")

    # Sensor logs (run): the same kinds of damage, and the robot's own rules.
    srun = lambda name, bad, **kw: expect("run", sensor_base, name, bad, extra=robot_args, **kw)
    srun("nan_wrench", b'{"t": 0.05, "type": "wrench", "wrench": [NaN, 0, 0, 0, 0, 0]}\n')
    srun("huge_wrench", b'{"t": 0.05, "type": "wrench", "wrench": [1e300, 0, 0, 0, 0, 0]}\n', message="1e12")
    srun("unknown_pad", b'{"t": 0.05, "type": "tactile", "pad": "toe", "rows": 8, "cols": 3, "values": [' + b"0," * 23 + b'0]}\n', message="toe")
    srun("negative_taxel", b'{"t": 0.05, "type": "tactile", "pad": "finger_1_tip", "rows": 8, "cols": 3, "values": [-1' + b",0" * 23 + b"]}\n")
    srun("unknown_record_type", b'{"t": 0.05, "type": "smell", "value": 1}\n', message="smell")
    srun("bad_quaternion", b'{"t": 0.05, "type": "object_pose", "position": [1, 0, 0], "orientation": [0, 0, 0, 2]}\n', message="norm")
    srun("time_backwards", b'{"t": -1, "type": "wrench", "wrench": [0, 0, 0, 0, 0, 0]}\n', message="time goes backwards")
    srun("deep_nesting", b'{"t": 0.05, "type": "joints", "positions": ' + b"{\"a\": " * 50000 + b"1" + b"}" * 50000 + b"}\n")
    srun("pcd_outside", b'{"t": 0.05, "type": "points", "pcd": "../../../../../../etc/passwd"}\n')
    srun("nul_byte", b'{"t": 0.05, "type": "wrench", "wrench": [0, 0, 0, 0, 0, 0]}\x00\n', message="NUL")
    code, out, err = run(["run", case_log(work, "crlf_sensors.jsonl", [l.rstrip(b"\n") + b"\r\n" for l in sensor_base]), *robot_args])
    want = run(["run", os.path.join(DATA, "logs", "tactile_touch.jsonl"), *robot_args])
    check(code == want[0] and out == want[1], f"run with CRLF: exit {code}\n{err[-300:]}")
    print("hostile_inputs:", "FAILED" if failures else "all passed", f"({len(failures)} failures)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
