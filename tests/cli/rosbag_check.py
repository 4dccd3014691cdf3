#!/usr/bin/python3
"""ROS 1 bags end to end, with bags written here by python3-rosbag (not by contactfuse).

Each shipped sensor log is written as a bag of the real message types (JointState, WrenchStamped,
Float32MultiArray, PointCloud2, PoseStamped, Bool) by data/tools/sensor_log_to_bag.py, together with
the JSON Lines log of exactly what the bag holds (tactile values rounded to float32, t = sec + nsec /
1e9). With data/robot/topics.yml:
  - `run` and `generate` on the bag write, byte for byte, what they write on that JSON Lines log;
  - `convert BAG OUT.jsonl` gives a log that `run` turns into the same frames;
  - `run --bag-out` writes a bag that rosbag reads: one MarkerArray and one PointCloud2 per frame, the
    markers at the contacts of the frames written;
  - hostile messages are rejected one by one, named by message number and topic, the rest kept;
    a wrong message type, a truncated bag, a bad topic map and a missing one are refused (exit 2).

usage: rosbag_check.py CONTACTFUSE DATA_DIR
"""
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile

import rosbag
import rospy
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float32MultiArray

CLI, DATA = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
ROBOT = os.path.join(DATA, "robot")
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL:", what)


def run(*args, stdin=None):
    p = subprocess.run([CLI, *args], capture_output=True, text=True, input=stdin)
    return p.returncode, p.stdout, p.stderr


sys.path.insert(0, os.path.join(DATA, "tools"))
from sensor_log_to_bag import cloud_msg as _cloud_msg, log_to_bag, stamp  # noqa: E402


def cloud_msg(points, t, float64=True, frame="camera"):
    return _cloud_msg(points, stamp(t), float64, frame)


def frames(text):
    return [json.loads(l) for l in text.splitlines() if l.strip()]


def main():
    work = tempfile.mkdtemp()
    try:
        for name in ("tactile_touch", "camera_push", "force_touch", "finger_touch"):
            log = os.path.join(DATA, "logs", name + ".jsonl")
            bag, jsonl = (os.path.join(work, name + ext) for ext in (".bag", ".jsonl"))
            topics = os.path.join(ROBOT, "topics.yml")  # the shipped map, which the tool's topics follow
            log_to_bag(log, bag, jsonl)
            for verb in ("run", "generate"):
                a = run(verb, bag, "--robot", ROBOT)  # the topic map by default: ROBOT/topics.yml
                b = run(verb, jsonl, "--robot", ROBOT)
                check(a[0] == b[0], f"{name}: {verb} exit {a[0]} on the bag, {b[0]} on the JSON Lines\n{a[2]}\n{b[2]}")
                check(a[1] == b[1] and a[1], f"{name}: {verb} writes other output on the bag than on its JSON Lines")
            # convert: the bag as a sensor log, which runs to the same frames.
            converted = os.path.join(work, name + ".converted.jsonl")
            c = run("convert", bag, converted, "--topics", topics)
            check(c[0] == 0, f"{name}: convert exit {c[0]}: {c[2]}")
            a = run("run", converted, "--robot", ROBOT)
            b = run("run", jsonl, "--robot", ROBOT)
            check(a[1] == b[1], f"{name}: the converted bag runs to other frames")
            # --bag-out: read back with rosbag.
            out_bag = os.path.join(work, name + ".out.bag")
            a = run("run", bag, "--robot", ROBOT, "--topics", topics, "--bag-out", out_bag)
            written = frames(a[1])
            check(os.path.exists(out_bag) and not any(f.startswith(name + ".out.bag.partial") for f in os.listdir(work)),
                  f"{name}: --bag-out left no bag, or a partial file")
            markers, clouds = [], []
            for topic, msg, t in rosbag.Bag(out_bag).read_messages():
                (markers if topic == "/contactfuse/contacts" else clouds).append((msg, t))
            check(len(markers) == len(written) == len(clouds) and written, f"{name}: {len(markers)} marker arrays, {len(clouds)} clouds, {len(written)} frames")
            for (m, t), f in zip(markers, written):
                spheres = m.markers[1:]
                check(m.markers[0].action == 3, f"{name}: a marker array does not start with DELETEALL")
                check(abs(t.to_sec() - f["t"]) < 1e-6, f"{name}: marker time {t.to_sec()} for frame {f['t']}")
                check(len(spheres) == len(f["contacts"]), f"{name}: {len(spheres)} markers for {len(f['contacts'])} contacts")
                for s, c in zip(spheres, f["contacts"]):
                    p = s.pose.position
                    check(max(abs(p.x - c["position"][0]), abs(p.y - c["position"][1]), abs(p.z - c["position"][2])) < 1e-9,
                          f"{name}: a marker is not at its contact")
                    check(s.scale.x >= 2 * c["sigma"] - 1e-12 and s.header.frame_id, f"{name}: marker size or frame")
            for m, t in clouds:
                check([fl.name for fl in m.fields] == ["x", "y", "z", "likelihood", "candidate"] and m.point_step == 20,
                      f"{name}: the hypotheses cloud's fields")
                check(len(m.data) == m.width * 20, f"{name}: the hypotheses cloud's size")
            if name == "tactile_touch":
                check(any(m.width > 0 for m, _ in clouds), f"{name}: every hypotheses cloud is empty")
        hostile(work)
        robustness(work)
    finally:
        shutil.rmtree(work)
    print("rosbag_check:", "FAILED" if failures else "all passed", f"({len(failures)} failures)")
    return 1 if failures else 0


def hostile(work):
    topics = os.path.join(work, "h.topics.yml")
    with open(topics, "w") as f:
        f.write("joints: /joint_states\nwrench: /wrench\npoints: {topic: /points, frame: root}\n"
                "tactile:\n  finger_1_tip: {topic: /tactile, rows: 8, cols: 3}\nreorder_s: 0.5\n")
    bag_path = os.path.join(work, "h.bag")
    bag = rosbag.Bag(bag_path, "w")
    js = JointState()
    js.header.stamp = stamp(1.0)
    js.name, js.position = ["arm_joint_1", "arm_joint_2"], [0.1]  # 1: names and positions differ
    bag.write("/joint_states", js, t=stamp(1.0))
    w = WrenchStamped()
    w.header.stamp = stamp(1.01)
    w.wrench.force.x = float("nan")  # 2: NaN force
    bag.write("/wrench", w, t=stamp(1.01))
    nz = cloud_msg([(0.0, 0.0, 1.0)], 1.02)
    nz.fields = nz.fields[:2]  # 3: no z
    bag.write("/points", nz, t=stamp(1.02))
    be = cloud_msg([(0.0, 0.0, 1.0)], 1.1)
    be.is_bigendian = True  # 4: big-endian
    bag.write("/points", be, t=stamp(1.1))
    short = Float32MultiArray()
    short.data = [0.0] * 5  # 5: 5 values for 8 x 3
    bag.write("/tactile", short, t=stamp(1.2))
    good = JointState()
    good.header.stamp = stamp(1.3)
    good.name, good.position = ["arm_joint_1"], [0.2]
    bag.write("/joint_states", good, t=stamp(1.3))  # 6: fine
    holes = cloud_msg([(0.0, 0.0, 1.0), (float("nan"), 0.0, 0.0), (0.1, 0.0, 1.0)], 1.4)
    bag.write("/points", holes, t=stamp(1.4))  # 7: fine, one point without depth
    late = JointState()
    late.header.stamp = stamp(1.35)  # 8: stamped before message 7, read after it: put in order
    late.name, late.position = ["arm_joint_1"], [0.25]
    bag.write("/joint_states", late, t=stamp(1.45))
    later = JointState()
    later.header.stamp = stamp(2.0)  # 9: fine; releases messages stamped up to 1.5
    later.name, later.position = ["arm_joint_1"], [0.3]
    bag.write("/joint_states", later, t=stamp(2.0))
    stale = JointState()
    stale.header.stamp = stamp(0.2)  # 10: more than reorder_s late: time goes backwards
    stale.name, stale.position = ["arm_joint_1"], [0.3]
    bag.write("/joint_states", stale, t=stamp(2.5))
    bag.write("/camera/image", Bool(True), t=stamp(1.0))  # not in the map
    bag.close()

    code, out, err = run("generate", bag_path, "--robot", ROBOT, "--topics", topics)
    check(code == 1, f"hostile bag: generate exit {code}, not 1\n{err}")
    for n, topic, what in [(1, "/joint_states", "1 positions"), (2, "/wrench", "not finite"), (3, "/points", "no field z"),
                           (4, "/points", "big-endian"), (5, "/tactile", "needs 24"), (10, "/joint_states", "time goes backwards")]:
        check(f"h.bag: message {n} on {topic}: " in err and what in err, f"hostile bag: message {n} ({what}) not reported\n{err}")
    for n in (6, 7, 8, 9):
        check(f"message {n} on" not in err, f"hostile bag: good message {n} reported\n{err}")
    check("/camera/image (std_msgs/Bool, 1 messages) is not in the topic map" in err, f"an unmapped topic is not named\n{err}")
    check("10 records read, 6 rejected" in err and "; 1 points without depth (NaN" in err, f"hostile bag: summary\n{err}")

    # rosbag itself will not load a message at bag time 0: said with its words, counted as rejected.
    zero = os.path.join(work, "zero.bag")
    bag = rosbag.Bag(zero, "w")
    bag.write("/joint_states", good, t=rospy.Time(0))
    bag.write("/joint_states", later, t=stamp(2.0))
    bag.close()
    code, _, err = run("run", zero, "--robot", ROBOT, "--topics", topics)
    check(code == 1 and "zero.bag: warning: rosbag: Index entry for topic /joint_states contains invalid time" in err
          and "2 records read, 1 rejected" in err and "\nError:" not in "\n" + err, f"a message at bag time 0: exit {code}\n{err}")

    # Refused outright (exit 2), each with its reason.
    wrong = os.path.join(work, "wrong.yml")
    with open(wrong, "w") as f:
        f.write("wrench: /joint_states\n")
    code, _, err = run("run", bag_path, "--robot", ROBOT, "--topics", wrong)
    check(code == 2 and "topic /joint_states carries sensor_msgs/JointState" in err and "geometry_msgs/WrenchStamped" in err,
          f"a topic of the wrong type: exit {code}\n{err}")
    truncated = os.path.join(work, "truncated.bag")
    with open(bag_path, "rb") as f, open(truncated, "wb") as g:
        g.write(f.read()[: os.path.getsize(bag_path) // 2])
    code, _, err = run("run", truncated, "--robot", ROBOT, "--topics", topics)
    check(code == 2 and "truncated.bag' cannot be read" in err and "rosbag reindex" in err, f"a truncated bag: exit {code}\n{err}")
    typo = os.path.join(work, "typo.yml")
    with open(typo, "w") as f:
        f.write("joints: /joint_states\nwrenches: /wrench\n")
    code, _, err = run("run", bag_path, "--robot", ROBOT, "--topics", typo)
    check(code == 2 and "typo.yml:2: unknown key 'wrenches'" in err, f"a misspelt topic map key: exit {code}\n{err}")
    bare = os.path.join(work, "robot_without_topics")
    shutil.copytree(ROBOT, bare)
    os.remove(os.path.join(bare, "topics.yml"))
    code, _, err = run("run", bag_path, "--robot", bare)
    check(code == 2 and "is a ROS bag: give --topics FILE" in err and "robot_without_topics/topics.yml does not exist" in err,
          f"a bag without a topic map: exit {code}\n{err}")
    code, _, err = run("fuse", bag_path)
    check(code == 2 and "is a ROS bag" in err, f"fuse on a bag: exit {code}\n{err}")
    code, _, err = run("run", "-", "--robot", ROBOT, "--topics", topics, stdin=open(bag_path, "rb").read().decode("latin-1"))
    check(code == 2 and "standard input is a ROS bag: give it as a file" in err, f"a bag on standard input: exit {code}\n{err[:300]}")
    # Looking for a bag on standard input loses nothing of a log whose first line starts with '#'.
    log = os.path.join(DATA, "logs", "tactile_touch.jsonl")
    code, out, err = run("run", "-", "--robot", ROBOT, stdin="#ROSBAG? no: a comment\n" + open(log).read())
    check(code == 1 and "<stdin>:1: " in err and out == run("run", log, "--robot", ROBOT)[1],
          f"a log starting with '#' on standard input: exit {code}\n{err[-300:]}")


def joints_msg(t, value=0.1):
    m = JointState()
    m.header.stamp = stamp(t)
    m.name, m.position = ["arm_joint_1"], [value]
    return m


def corrupt_index(src, dst, offset):
    """Sets the first index entry of the bag's first chunk to `offset` (into the unpacked chunk)."""
    b = rosbag.Bag(src)
    pos = b._chunks[0].pos
    b.close()
    data = bytearray(open(src, "rb").read())
    header_len = struct.unpack_from("<I", data, pos)[0]
    index = pos + 8 + header_len + struct.unpack_from("<I", data, pos + 4 + header_len)[0]  # the index record after the chunk
    index_data = index + 4 + struct.unpack_from("<I", data, index)[0]
    struct.pack_into("<I", data, index_data + 4 + 8, offset)
    open(dst, "wb").write(data)


def robustness(work):
    """What the review of the first version found: each a crash, a lost record or a wrong place."""
    topics = os.path.join(work, "r.topics.yml")
    with open(topics, "w") as f:
        f.write("joints: /joint_states\nwrench: /wrench\npoints: {topic: /points, frame: root}\nreorder_s: 0.1\n")
    for compression in ("none", "lz4", "bz2"):
        good = os.path.join(work, f"good_{compression}.bag")
        bag = rosbag.Bag(good, "w", compression=compression)
        for k in range(5):
            bag.write("/joint_states", joints_msg(1.0 + 0.1 * k), t=stamp(1.0 + 0.1 * k))
        bag.close()
        code, _, err = run("generate", good, "--robot", ROBOT, "--topics", topics)
        check(code == 0 and "5 records read, 0 rejected" in err, f"a {compression} bag: exit {code}\n{err[-400:]}")
        # An index entry pointing past its chunk made rosbag read outside its buffer (a crash).
        bad = os.path.join(work, f"badindex_{compression}.bag")
        corrupt_index(good, bad, 0x7FFFFF00)
        code, _, err = run("convert", bad, os.path.join(work, "bi.jsonl"), "--topics", topics)
        check(code == 2 and "damaged at byte" in err and "where no message record starts" in err, f"a bad index ({compression}): exit {code}\n{err[-400:]}")
        check(not any(n.startswith("bi.jsonl") for n in os.listdir(work)), f"a refused bag left an output ({compression})")
    # The bag header's index_pos pointing into its own padding (where records the walk never saw
    # could hide), and a bz2 chunk that unpacks short of its size (rosbag's bz2 path does not check):
    # both made rosbag read outside its buffers; both are refused now.
    good = os.path.join(work, "good_bz2.bag")
    data = bytearray(open(good, "rb").read())
    header_len = struct.unpack_from("<I", data, 13)[0]
    fields, at = {}, 17
    while at < 17 + header_len:
        n = struct.unpack_from("<I", data, at)[0]
        name, _, value = bytes(data[at + 4: at + 4 + n]).partition(b"=")
        fields[name] = (at + 4 + len(name) + 1, value)
        at += 4 + n
    moved = bytearray(data)
    struct.pack_into("<Q", moved, fields[b"index_pos"][0], 13 + 4 + header_len + 4 + 8)  # inside the padding
    open(os.path.join(work, "moved_index.bag"), "wb").write(moved)
    code, _, err = run("convert", os.path.join(work, "moved_index.bag"), "-", "--topics", topics)
    check(code == 2 and "damaged at byte" in err, f"index_pos into the padding: exit {code}\n{err[-300:]}")
    b = rosbag.Bag(good)
    chunk = b._chunks[0].pos
    b.close()
    chunk_header_len = struct.unpack_from("<I", data, chunk)[0]
    at = chunk + 4
    while at < chunk + 4 + chunk_header_len:
        n = struct.unpack_from("<I", data, at)[0]
        if bytes(data[at + 4: at + 9]) == b"size=":
            struct.pack_into("<I", data, at + 9, struct.unpack_from("<I", data, at + 9)[0] + 64)
        at += 4 + n
    open(os.path.join(work, "bz_short.bag"), "wb").write(data)
    code, _, err = run("convert", os.path.join(work, "bz_short.bag"), "-", "--topics", topics)
    check(code == 2 and "a bz2 chunk unpacks to" in err, f"a bz2 chunk shorter than its size: exit {code}\n{err[-300:]}")
    # A connection record whose first field claims more bytes than its data has: rosbag's header
    # parser read past the record (found by fuzz_ros_bag); refused by the structure check now.
    data = bytearray(open(good, "rb").read())
    index_pos = struct.unpack_from("<Q", data, fields[b"index_pos"][0])[0]
    conn_header_len = struct.unpack_from("<I", data, index_pos)[0]
    conn_data = index_pos + 4 + conn_header_len
    conn_data_len = struct.unpack_from("<I", data, conn_data)[0]
    struct.pack_into("<I", data, conn_data + 4, conn_data_len + 100)
    open(os.path.join(work, "bad_connection.bag"), "wb").write(data)
    code, _, err = run("convert", os.path.join(work, "bad_connection.bag"), "-", "--topics", topics)
    check(code == 2 and "malformed connection fields" in err, f"a connection field past its record: exit {code}\n{err[-300:]}")
    # A message claiming 2^32 names in 24 bytes: rejected by its length, not gigabytes allocated.
    raw = os.path.join(work, "raw.bag")
    bag = rosbag.Bag(raw, "w")
    bag.write("/joint_states", joints_msg(1.0), t=stamp(1.0))
    claim = struct.pack("<III", 0, 1, 100000000) + struct.pack("<I", 0) + struct.pack("<I", 0xFFFFFFFF)
    bag.write("/joint_states", (JointState._type, claim, JointState._md5sum, None, JointState), t=stamp(1.1), raw=True)
    bag.write("/joint_states", joints_msg(1.2), t=stamp(1.2))
    bag.close()
    code, _, err = run("generate", raw, "--robot", ROBOT, "--topics", topics)
    check(code == 1 and "message 2 on /joint_states: joints message: the message claims 4294967295 elements of name" in err
          and "3 records read, 1 rejected" in err, f"a message claiming 2^32 names: exit {code}\n{err[-400:]}")
    # Stamps: a message stamped far in the future does not stop the reordering of the others, and
    # frozen stamps do not hold the whole bag in memory (released by receipt time).
    jitter = os.path.join(work, "jitter.bag")
    bag = rosbag.Bag(jitter, "w")
    bag.write("/joint_states", joints_msg(1.00), t=stamp(1.00))
    w = WrenchStamped()
    w.header.stamp = stamp(5000.0)
    bag.write("/wrench", w, t=stamp(1.01))
    bag.write("/joint_states", joints_msg(1.10), t=stamp(1.05))  # stamped after the next one
    bag.write("/joint_states", joints_msg(1.05), t=stamp(1.10))
    for k in range(10):
        bag.write("/joint_states", joints_msg(1.2 + 0.1 * k), t=stamp(1.2 + 0.1 * k))
    bag.close()
    code, out, err = run("convert", jitter, "-", "--topics", topics)
    ts = [json.loads(l)["t"] for l in out.splitlines()]
    # The jitter is put in order; the far-future stamp leaves once its receipt time is reorder_s old
    # (the buffer holds reorder_s of bag time, whatever the stamps say), and what follows it is late.
    check(code == 0 and len(ts) == 14 and ts[:4] == [1.0, 1.05, 1.1, 1.2] and ts[4] == 5000.0, f"reordering with a future stamp: exit {code}, t = {ts}\n{err[-300:]}")
    code, out, err = run("generate", jitter, "--robot", ROBOT, "--topics", topics)
    check(code == 1 and "time goes backwards" in err and "stamps: bag" in err, f"records after a future stamp: exit {code}\n{err[-300:]}")
    with open(os.path.join(work, "bag_stamps.yml"), "w") as f:
        f.write("joints: /joint_states\nwrench: /wrench\nstamps: bag\n")
    code, out, err = run("generate", jitter, "--robot", ROBOT, "--topics", os.path.join(work, "bag_stamps.yml"))
    check(code == 0, f"the same bag by receipt time: exit {code}\n{err[-300:]}")
    # The object mesh of the shipped map is found from any working folder.
    cp = os.path.join(work, "cp.bag")
    log_to_bag(os.path.join(DATA, "logs", "camera_push.jsonl"), cp)
    rel = subprocess.run([CLI, "run", cp, "--robot", os.path.relpath(ROBOT, work)], capture_output=True, text=True, cwd=work)
    check(rel.returncode == 0 and "cannot read mesh" not in rel.stderr, f"a relative --robot: exit {rel.returncode}\n{rel.stderr[-300:]}")
    # A cloud whose JSON Lines text is over the record limit is left out of a JSONL conversion, with the reason.
    big = os.path.join(work, "big.bag")
    bag = rosbag.Bag(big, "w")
    pts = [(0.1 + 1e-5 * i, 0.2, 1.1) for i in range(40000)]
    bag.write("/points", cloud_msg(pts, 1.0, float64=False), t=stamp(1.0))
    bag.close()
    code, _, err = run("convert", big, os.path.join(work, "big.jsonl"), "--topics", topics, "--max-record-mib", "1")
    check(code == 1 and "over the record limit" in err and "convert to .cfl" in err, f"a cloud over the limit as JSONL: exit {code}\n{err[-300:]}")
    code, _, err = run("convert", big, os.path.join(work, "big.cfl"), "--topics", topics, "--max-record-mib", "1")
    check(code == 0, f"the same cloud to .cfl: exit {code}\n{err[-300:]}")
    # --bag-out: a log starting at t = 0 (ROS time starts at 1 ns), failures that do not abort, and
    # the frames file never overwritten by the bag.
    log = os.path.join(DATA, "logs", "tactile_touch.jsonl")
    zero_out = os.path.join(work, "zero_out.bag")
    code, out, err = run("run", log, "--robot", ROBOT, "--bag-out", zero_out)
    stamps = [t.to_nsec() for _, _, t in rosbag.Bag(zero_out).read_messages(topics=["/contactfuse/contacts"])] if code == 0 else []
    check(code == 0 and stamps and stamps[0] == 1 and len(stamps) == len(frames(out)), f"--bag-out of a log from t = 0: exit {code}\n{err[-300:]}")
    code, _, err = run("run", log, "--robot", ROBOT, "--bag-out", "/dev/full")
    check(code == 2 and "ROS bag '/dev/full'" in err, f"--bag-out /dev/full: exit {code} (134 is an abort)\n{err[-300:]}")
    same = os.path.join(work, "same.out")
    code, _, err = run("run", log, "--robot", ROBOT, "-o", same, "--bag-out", same)
    check(code == 2 and "is where -o writes the frames" in err and not os.path.exists(same), f"-o and --bag-out one file: exit {code}\n{err[-300:]}")
    # Batches take bags given by name, with the topic map; --bag-out is one log's.
    code, _, err = run("run", cp, log, "--robot", ROBOT, "--out-dir", os.path.join(work, "batch"))
    check(code == 0 and os.path.exists(os.path.join(work, "batch", "cp.frames.jsonl")), f"a batch with a bag: exit {code}\n{err[-300:]}")
    code, _, err = run("run", cp, "--robot", ROBOT, "--out-dir", os.path.join(work, "batch2"), "--bag-out", os.path.join(work, "b.bag"))
    check(code == 2 and "--bag-out takes one log" in err, f"--bag-out with --out-dir: exit {code}\n{err[-300:]}")


if __name__ == "__main__":
    sys.exit(main())
