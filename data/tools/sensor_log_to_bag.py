#!/usr/bin/python3
"""Writes a contactfuse sensor log (JSON Lines, docs/sensor_log.md) as a ROS 1 bag, with python3-rosbag.

The topics are those of data/robot/topics.yml: JointState on /joint_states, WrenchStamped on
/wrist_ft/wrench, Float32MultiArray on /tactile/<pad> (with its rows x cols layout), PointCloud2 on
/object/points (float64 x, y, z for inline points; float32 for a PCD file's), PoseStamped on
/object/pose, Bool on /hand/commanded and /hand/actuated. Header stamps and bag times are the log's
t + --offset seconds (rosbag cannot hold time 0). With --jsonl, also writes the JSON Lines log of
exactly what the bag holds (tactile values rounded to float32, t = sec + nsec / 1e9 as contactfuse
reads it), which `contactfuse run` turns into the same frames as the bag.

usage: sensor_log_to_bag.py LOG OUT.bag [--jsonl OUT.jsonl] [--offset 100]
"""
import argparse
import json
import math
import os
import struct

import numpy as np
import rosbag
import rospy
from geometry_msgs.msg import PoseStamped, WrenchStamped
from sensor_msgs.msg import JointState, PointCloud2, PointField
from std_msgs.msg import Bool, Float32MultiArray, MultiArrayDimension


def stamp(t):
    whole = math.floor(t)
    nsec = int(round((t - whole) * 1e9))
    if nsec == 1000000000:
        whole, nsec = whole + 1, 0
    return rospy.Time(int(whole), nsec)


def seconds(s):
    """What contactfuse reads as t: sec + nsec / 1e9, in doubles (docs/ros.md)."""
    return float(s.secs) + float(s.nsecs) / 1e9


def cloud_msg(points, s, float64=True, frame="camera"):
    m = PointCloud2()
    m.header.stamp = s
    m.header.frame_id = frame
    m.height, m.width = 1, len(points)
    kind, size, code = (PointField.FLOAT64, 8, "d") if float64 else (PointField.FLOAT32, 4, "f")
    m.fields = [PointField(n, i * size, kind, 1) for i, n in enumerate("xyz")]
    m.point_step, m.row_step = 3 * size, 3 * size * len(points)
    m.is_bigendian, m.is_dense = False, True
    m.data = b"".join(struct.pack("<3" + code, *p) for p in points)
    return m


def read_pcd(path):
    """The points of an ASCII PCD file with fields x y z."""
    lines = open(path).read().splitlines()
    header = {l.split()[0]: l.split()[1:] for l in lines if l and l[0].isalpha()}
    if header.get("FIELDS") != ["x", "y", "z"] or header.get("DATA") != ["ascii"]:
        raise SystemExit(f"{path}: only ASCII PCD files with fields x y z are converted")
    start = next(i for i, l in enumerate(lines) if l.startswith("DATA")) + 1
    return [tuple(float(v) for v in l.split()) for l in lines[start:] if l.strip()]


def log_to_bag(log, bag_path, jsonl_path=None, offset=100.0):
    records = [json.loads(l) for l in open(log) if l.strip()]
    folder = os.path.dirname(os.path.abspath(log))
    bag = rosbag.Bag(bag_path, "w")
    out = []
    try:
        for r in records:
            s = stamp(r["t"] + offset)
            t = seconds(s)
            kind = r["type"]
            if kind == "joints":
                m = JointState()
                m.header.stamp = s
                m.name = list(r["positions"].keys())
                m.position = [float(v) for v in r["positions"].values()]
                bag.write("/joint_states", m, t=s)
                out.append({"t": t, "type": "joints", "positions": dict(zip(m.name, m.position))})
            elif kind == "hand":
                for flag in ("commanded", "actuated"):
                    if flag in r:
                        bag.write("/hand/" + flag, Bool(r[flag]), t=s)
                        out.append({"t": t, "type": "hand", flag: r[flag]})
            elif kind == "wrench":
                m = WrenchStamped()
                m.header.stamp = s
                w = m.wrench
                w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z = r["wrench"]
                bag.write("/wrist_ft/wrench", m, t=s)
                out.append({"t": t, "type": "wrench", "wrench": r["wrench"]})
            elif kind == "tactile":
                m = Float32MultiArray()
                rows, cols = r["rows"], r["cols"]
                m.layout.dim = [MultiArrayDimension("rows", rows, rows * cols), MultiArrayDimension("cols", cols, cols)]
                m.data = r["values"]
                bag.write("/tactile/" + r["pad"], m, t=s)
                values = [float(v) for v in np.asarray(r["values"], dtype=np.float32)]
                out.append({"t": t, "type": "tactile", "pad": r["pad"], "rows": rows, "cols": cols, "values": values})
            elif kind == "points":
                frame = r.get("frame", "camera")
                if frame != "camera":
                    raise SystemExit(f"{log}: a points record in frame {frame}; /object/points is in the camera frame")
                if "pcd" in r:  # float32 in the file: float32 in the bag
                    pts = read_pcd(os.path.join(folder, r["pcd"]))
                    m = cloud_msg(pts, s, float64=False)
                    pts = [tuple(float(v) for v in np.asarray(p, dtype=np.float32)) for p in pts]
                else:
                    pts = [tuple(p) for p in r["points"]]
                    m = cloud_msg(pts, s)
                bag.write("/object/points", m, t=s)
                out.append({"t": t, "type": "points", "frame": "camera", "points": [list(p) for p in pts]})
            elif kind == "object_pose":
                m = PoseStamped()
                m.header.stamp = s
                p, q = m.pose.position, m.pose.orientation
                p.x, p.y, p.z = r["position"]
                q.x, q.y, q.z, q.w = r["orientation"]
                bag.write("/object/pose", m, t=s)
                record = {"t": t, "type": "object_pose", "position": r["position"], "orientation": r["orientation"]}
                if "mesh" in r:
                    record["mesh"] = os.path.normpath(os.path.join(folder, r["mesh"]))
                out.append(record)
            else:
                raise SystemExit(f"{log}: unknown record type {kind!r}")
    finally:
        bag.close()
    if jsonl_path:
        with open(jsonl_path, "w") as f:
            for r in out:
                f.write(json.dumps(r) + "\n")
    return len(out)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log")
    ap.add_argument("bag")
    ap.add_argument("--jsonl", help="also write the JSON Lines log of what the bag holds")
    ap.add_argument("--offset", type=float, default=100.0, help="seconds added to every t (default 100)")
    a = ap.parse_args()
    n = log_to_bag(a.log, a.bag, a.jsonl, a.offset)
    print(f"wrote {a.bag}: {n} messages")
