"""The Python module against the CLI: the same frames on the shipped sample and on a random log (fed
from numpy arrays, not through the reader), the CLI's messages as exceptions, and the GIL released
while a cloud is fused. Run by CTest with PYTHONPATH at the build's python/ folder and CF_CLI, CF_DATA
set (tests/CMakeLists.txt)."""
import json
import os
import shutil
import subprocess
import sys
import threading

import numpy as np
import pytest

import contactfuse as cf

CLI = os.environ["CF_CLI"]
DATA = os.environ["CF_DATA"]


def cli_frames(log, tmp_path, events):
    out = tmp_path / "cli.jsonl"
    subprocess.run([CLI, "fuse", str(log), "-o", str(out)] + (["--events"] if events else []), check=True)
    return out.read_text()


def python_frames(log, events):
    fuser = cf.Integrator(events=events)
    text = []
    for r in cf.read_log(str(log)):
        if r.kind == "header":
            fuser.declare_sources(r.sources)
        elif r.kind == "detach":
            fuser.detach(r.source, r.t)
        else:
            frame = fuser.add_cloud(r.source, r.t, r.points, r.likelihood, type=r.type, force=r.force, replace=r.replace)
            if frame is not None:
                text.append(frame.json)
    return "".join(text)


@pytest.mark.parametrize("events", [False, True])
def test_sample_log_gives_the_clis_frames(tmp_path, events):
    log = os.path.join(DATA, "sample_fuse.jsonl")
    want = cli_frames(log, tmp_path, events)
    assert want.count("\n") >= 10
    assert python_frames(log, events) == want


def test_cfl_log_reads_as_its_jsonl(tmp_path):
    log = os.path.join(DATA, "sample_fuse.jsonl")
    binary = tmp_path / "sample.cfl"
    subprocess.run([CLI, "convert", log, str(binary)], check=True, capture_output=True)
    assert binary.read_bytes()[:4] == b"\x89CFL"
    want = cli_frames(log, tmp_path, True)
    assert python_frames(binary, True) == want
    text, cfl = list(cf.read_log(log)), list(cf.read_log(str(binary)))
    assert len(text) == len(cfl) > 10
    for a, b in zip(text, cfl):
        assert a.kind == b.kind
        if a.kind == "cloud":
            assert a.source == b.source and a.t == b.t and np.array_equal(a.points, b.points)
            assert np.array_equal(a.likelihood, b.likelihood)
    cut = tmp_path / "cut.cfl"
    cut.write_bytes(binary.read_bytes()[: binary.stat().st_size // 2])
    records = cf.read_log(str(cut))
    with pytest.raises(cf.InputError, match=r"cut.cfl: byte \d+, chunk \d+: truncated"):
        for _ in records:
            pass
    assert next(records, None) is None  # the damage is reported once, then the log ends


def test_random_log_from_numpy_gives_the_clis_frames(tmp_path):
    rng = np.random.default_rng(5)
    sources = [("tactile", "regular"), ("force_torque", "regular"), ("simulator", "support"), ("free_space", "null")]
    clouds, lines = [], [json.dumps({"sources": [s for s, _ in sources]})]
    t = 0.0
    for frame in range(60):
        for name, kind in sources:
            t += 0.001
            n = int(rng.integers(1, 60))
            points = rng.normal([0.4 + 0.001 * frame, 0.1, 0.3], 0.01, size=(n, 3))
            likelihood = rng.uniform(0.0, 1.0, size=n)
            force = rng.normal(0.0, 2.0, size=(n, 3)) if name == "force_torque" else None
            replace = name == "tactile" and frame % 7 == 3
            clouds.append((name, t, points, likelihood, kind, force, replace))
            record = {"t": t, "source": name, "type": kind, "points": points.tolist(), "likelihood": likelihood.tolist()}
            if force is not None:
                record["force"] = force.tolist()
            if replace:
                record["replace"] = True
            lines.append(json.dumps(record))  # repr of a double round-trips exactly
    log = tmp_path / "random.jsonl"
    log.write_text("\n".join(lines) + "\n")
    want = cli_frames(log, tmp_path, True)
    fuser = cf.Integrator(events=True)
    fuser.declare_sources([s for s, _ in sources])
    got = []
    for name, t, points, likelihood, kind, force, replace in clouds:
        frame = fuser.add_cloud(name, t, points, likelihood, type=kind, force=force, replace=replace)
        if frame is not None:
            got.append(frame.json)
            for c in frame.contacts:
                assert c.position.shape == (3,) and c.mass > 0 and c.id is not None
    assert "".join(got) == want
    # Arrays whose columns are contiguous (Fortran order) are fused in place, others are copied into
    # columns: every layout gives the same frames.
    layouts = [np.asfortranarray, lambda a: a.T.copy().T, lambda a: a.tolist(), lambda a: a[::1]]
    fuser = cf.Integrator(events=True)
    fuser.declare_sources([s for s, _ in sources])
    again = []
    for k, (name, t, points, likelihood, kind, force, replace) in enumerate(clouds):
        layout = layouts[k % len(layouts)]
        frame = fuser.add_cloud(name, t, layout(points), likelihood if k % 2 else likelihood.tolist(), type=kind,
                                force=None if force is None else layout(force), replace=replace)
        if frame is not None:
            again.append(frame.json)
    assert "".join(again) == want


def test_merge_radius_merges_as_fuse_does_and_is_checked(tmp_path):
    # Two blobs 2 cm apart: two contacts by default, one with merge_radius 0.03, as `fuse --merge-radius`.
    lines = [json.dumps({"sources": ["a"]})]
    points = [[0.40, 0.1, 0.3], [0.401, 0.1, 0.3], [0.42, 0.1, 0.3], [0.421, 0.1, 0.3]]
    lines.append(json.dumps({"t": 0.0, "source": "a", "points": points, "likelihood": 0.5}))
    log = tmp_path / "two.jsonl"
    log.write_text("\n".join(lines) + "\n")
    for radius, count in ((0.0, 2), (0.03, 1)):
        out = tmp_path / f"cli_{radius}.jsonl"
        subprocess.run([CLI, "fuse", str(log), "-o", str(out), "--merge-radius", str(radius)], check=True)
        fuser = cf.Integrator(merge_radius=radius)
        fuser.declare_sources(["a"])
        frame = fuser.add_cloud("a", 0.0, np.array(points), 0.5)
        assert frame is not None and len(frame.contacts) == count
        assert frame.json == out.read_text()
    with pytest.raises(cf.InputError, match="merge_radius"):
        cf.Integrator(merge_radius=-1.0)


def test_a_frame_past_its_contact_limit_counts_what_it_left_out():
    # 1,100 isolated voxels, a contact each: the frame keeps the 1,024 most massive (max_contacts).
    i = np.arange(1100)
    points = np.stack([0.01 * (i % 100) + 0.0025, 0.01 * (i // 100) + 0.0025, np.full(1100, 0.0025)], axis=1)
    fuser = cf.Integrator()
    fuser.declare_sources(["a"])
    frame = fuser.add_cloud("a", 0.0, points, 0.5 + 0.0001 * i)
    assert len(frame.contacts) == 1024 and frame.contacts_dropped == 76
    assert json.loads(frame.json)["contacts_dropped"] == 76
    assert frame.contacts[0].likelihood == pytest.approx(0.5 + 0.0001 * 1099)
    few = cf.Integrator(max_contacts=10)
    few.declare_sources(["a"])
    frame = few.add_cloud("a", 0.0, points, 0.5 + 0.0001 * i)
    assert len(frame.contacts) == 10 and frame.contacts_dropped == 1090
    with pytest.raises(cf.InputError, match="max_contacts"):
        cf.Integrator(max_contacts=0)


def test_bad_input_raises_the_clis_message(tmp_path):
    log = tmp_path / "bad.jsonl"
    log.write_text('{"t": 1.0, "source": "a", "points": [[0.1, 0.2, NaN]], "likelihood": 0.5}\n'
                   '{"t": 1.0, "source": "a", "points": [[0.1, 0.2, 1e9]], "likelihood": 0.5}\n')
    cli = subprocess.run([CLI, "fuse", str(log), "-o", str(tmp_path / "out.jsonl")], capture_output=True, text=True)
    assert cli.returncode != 0
    messages = [line for line in cli.stderr.splitlines() if line.startswith(str(log) + ":")]
    assert len(messages) == 2
    records = cf.read_log(str(log))
    with pytest.raises(cf.InputError) as first:
        next(records)
    assert str(first.value) == messages[0]  # the reader reports PATH:LINE: reason, as the CLI does
    second = next(records)  # the reader goes on after a bad record
    fuser = cf.Integrator()
    with pytest.raises(cf.InputError) as far:
        fuser.add_cloud(second.source, second.t, second.points, second.likelihood)
    assert messages[1].endswith(": " + str(far.value))
    with pytest.raises(cf.InputError):
        fuser.add_cloud("a", 1.0, np.zeros((4, 2)), 0.5)  # points of two coordinates
    with pytest.raises(cf.InputError):
        fuser.add_cloud("a", 1.0, np.zeros((4, 3)), np.ones(3))  # 3 likelihoods for 4 points
    with pytest.raises(cf.InputError):
        fuser.add_cloud("a", 1.0, np.asfortranarray(np.zeros((4, 3))), 0.5, force=np.zeros((3, 3), order="F"))
    with pytest.raises(cf.InputError):
        cf.Integrator(voxel=0.0)
    with pytest.raises(OSError, match="cannot open"):
        cf.read_log(str(tmp_path / "missing.jsonl"))
    assert fuser.voxel_count == 0  # nothing of it was fused


def test_add_cloud_releases_the_gil():
    rng = np.random.default_rng(1)
    points = rng.uniform(0.0, 0.5, size=(2_000_000, 3))
    fuser = cf.Integrator(threads=1)
    ticks = 0
    done = threading.Event()

    def fuse():
        fuser.add_cloud("a", 0.0, points, 0.1)
        done.set()

    worker = threading.Thread(target=fuse)
    worker.start()
    while not done.is_set():  # runs only while the worker's call has let go of the GIL
        ticks += 1
    worker.join()
    assert fuser.voxel_count > 0
    assert ticks > 1000


@pytest.mark.parametrize("name", ["camera_push", "finger_touch", "force_touch", "tactile_touch"])
def test_run_and_generate_give_the_clis_output(tmp_path, name):
    log, robot = os.path.join(DATA, "logs", name + ".jsonl"), os.path.join(DATA, "robot")
    for verb, extra in (("run", []), ("run", ["--events"]), ("generate", [])):
        out = tmp_path / f"{verb}.jsonl"
        subprocess.run([CLI, verb, log, "--robot", robot, "-o", str(out)] + extra, check=True)
        got = cf.run(log, robot, events=bool(extra), generate=verb == "generate")
        assert got.text == out.read_text(), f"{name}: {verb} {extra}"
        assert len(got.lines) == got.text.count("\n") and got.records > 0 and got.messages == ""


def test_run_reports_a_robot_folder_that_cannot_be_used(tmp_path):
    with pytest.raises(cf.Error):
        cf.run(os.path.join(DATA, "logs", "force_touch.jsonl"), str(tmp_path))
    with pytest.raises(OSError):
        cf.run(str(tmp_path / "missing.jsonl"), os.path.join(DATA, "robot"))


def test_run_raises_the_packages_input_error(tmp_path):
    # _run's errors are the package's exception types, not copies of their own.
    config = tmp_path / "bad.yml"
    config.write_text("integrator: {voxel_size_m: -1}\n")
    with pytest.raises(cf.InputError):
        cf.run(os.path.join(DATA, "logs", "force_touch.jsonl"), os.path.join(DATA, "robot"), config=str(config))


def test_import_loads_only_the_fusion_part():
    # In a fresh interpreter: fusing a cloud maps no PCL, VTK, Embree or ROS library; run does.
    probe = r"""
import re, os, contactfuse as cf
def heavy():
    maps = open("/proc/self/maps").read()
    return sorted(set(re.findall(r"lib(?:pcl|vtk|embree|assimp|rosbag|octo)\w*", maps)))
fuser = cf.Integrator(threads=1)
fuser.declare_sources(["tactile"])
assert fuser.add_cloud("tactile", 0.1, [[0.1, 0.2, 0.3]], 0.9) is not None
print(heavy())
cf.run(os.path.join(os.environ["CF_DATA"], "logs", "force_touch.jsonl"), os.path.join(os.environ["CF_DATA"], "robot"))
print(heavy())
"""
    out = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True, text=True).stdout.splitlines()
    assert out[0] == "[]", f"import contactfuse and a fused cloud loaded {out[0]}"
    assert "libpcl" in out[1] and "libembree" in out[1], f"run loaded {out[1]}"


def read_pcd_ascii(path):
    """The x y z of an ASCII PCD file, as float32 like the PCL reader keeps them (TYPE F, SIZE 4)."""
    lines = open(path).read().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("DATA")) + 1
    assert lines[start - 1].split()[1] == "ascii"
    return np.array([[float(v) for v in line.split()[:3]] for line in lines[start:] if line.strip()], dtype=np.float32)


def steps_of_sensor_log(path):
    """A sensor log's records grouped into steps by t: the keyword arguments of Pipeline.step, read
    here with json from docs/sensor_log.md's record types, not through the library's reader."""
    folder = os.path.dirname(path)
    steps = {}
    for line in open(path):
        if not line.strip():
            continue
        r = json.loads(line)
        s = steps.setdefault(r["t"], {"t": r["t"]})
        kind = r["type"]
        if kind == "joints":
            s["joints"] = r["positions"]
        elif kind == "hand":
            for flag in ("commanded", "actuated"):
                if flag in r:
                    s["hand_" + flag] = r[flag]
        elif kind == "wrench":
            s["wrench"] = r["wrench"]
        elif kind == "tactile":
            s.setdefault("tactile", {})[r["pad"]] = r["values"]
        elif kind == "points":
            s["points_frame"] = r.get("frame", "camera")
            pts = read_pcd_ascii(os.path.join(folder, r["pcd"])) if "pcd" in r else np.array(r["points"], dtype=float)
            s["points"] = pts.astype(np.float64)
        elif kind == "object_pose":
            obj = {"position": r["position"], "orientation": r["orientation"]}
            if "mesh" in r:
                obj["mesh"] = os.path.join(folder, r["mesh"])
            s["object"] = obj
        else:
            raise AssertionError(f"{path}: record type {kind} not handled by this test")
    return [steps[t] for t in sorted(steps)]


@pytest.mark.parametrize("name", ["camera_push", "finger_touch", "force_touch", "tactile_touch"])
def test_pipeline_steps_give_what_run_writes(tmp_path, name):
    # The shipped sensor logs, one step a sensor frame: the frames are run's output, byte for byte,
    # with one thread and with two.
    log, robot = os.path.join(DATA, "logs", name + ".jsonl"), os.path.join(DATA, "robot")
    config = os.path.join(DATA, "config", "defaults.yml")
    for events in (False, True):
        out = tmp_path / "run.jsonl"
        subprocess.run([CLI, "run", log, "--robot", robot, "--config", config, "-o", str(out)] + (["--events"] if events else []),
                       check=True)
        for threads in (1, 2):
            pipeline = cf.Pipeline(robot, config=config, threads=threads, events=events)
            text, clouds = [], 0
            for step in steps_of_sensor_log(log):
                result = pipeline.step(**step)
                clouds += result.clouds
                assert result.failures == [] and result.fusion_failures == [], f"{name} t = {step['t']}"
                text += [f.json for f in result.frames]
            assert clouds > 0
            assert "".join(text) == out.read_text(), f"{name}: events {events}, threads {threads}"


def test_pipeline_refuses_bad_readings_and_goes_on():
    robot = os.path.join(DATA, "robot")
    pipeline = cf.Pipeline(robot, threads=1)
    first = steps_of_sensor_log(os.path.join(DATA, "logs", "tactile_touch.jsonl"))[0]
    pipeline.step(**first)
    with pytest.raises(cf.InputError, match="not after the previous step"):
        pipeline.step(first["t"], wrench=[0, 0, 0, 0, 0, 0])
    with pytest.raises(cf.InputError, match="wrench"):
        pipeline.step(first["t"] + 0.1, wrench=[0, 0, float("nan"), 0, 0, 0])
    with pytest.raises(cf.InputError, match="is not in the sensor model"):
        pipeline.step(first["t"] + 0.1, tactile={"no_such_pad": [0.0]})
    with pytest.raises(cf.InputError, match="taxels"):
        pad = next(iter(first["tactile"]))
        pipeline.step(first["t"] + 0.1, tactile={pad: [0.0, 1.0]})
    with pytest.raises(cf.InputError, match="not finite"):
        pipeline.step(first["t"] + 0.1, joints={"arm_joint_1": float("inf")})
    with pytest.raises(cf.InputError, match="shape"):
        pipeline.step(first["t"] + 0.1, points=np.zeros((4, 2)))
    with pytest.raises(cf.InputError, match="norm"):
        pipeline.step(first["t"] + 0.1, object={"position": [0, 0, 0], "orientation": [0, 0, 0, 2]})
    # Nothing of those was taken: the next good step is a step like any other.
    assert pipeline.step(first["t"] + 0.1, wrench=first["wrench"]).clouds > 0
    with pytest.raises(cf.Error):
        cf.Pipeline(os.path.join(DATA, "no_such_robot"))


def test_pipeline_set_scene_is_the_logs_scene_record(tmp_path):
    robot = os.path.join(DATA, "robot")
    log = os.path.join(DATA, "logs", "camera_push.jsonl")
    steps = steps_of_sensor_log(log)

    def frames(scene):
        pipeline = cf.Pipeline(robot, config=os.path.join(DATA, "config", "defaults.yml"), threads=1)
        if scene is not None:
            pipeline.set_scene(**scene)
        text = [f.json for step in steps for f in pipeline.step(**step).frames]
        with pytest.raises(cf.InputError, match="first view"):
            pipeline.set_scene(table_height_m=0.1)
        return "".join(text)

    scene = {"table_height_m": 0.04, "boxes": [[[0.2, -0.6, 0.0], [0.3, -0.5, 0.4]]]}
    with_scene = frames(scene)
    record = ('{"t": 0, "type": "scene", "table_height_m": 0.04, '
              '"boxes": [{"min": [0.2, -0.6, 0.0], "max": [0.3, -0.5, 0.4]}]}\n')
    copy = tmp_path / "camera_push.jsonl"
    mesh = os.path.join(DATA, "objects") + "/"  # the log's mesh path is relative to its folder
    copy.write_text(record + open(log).read().replace('"../objects/', '"' + mesh))
    shutil.copy(os.path.join(DATA, "logs", "camera_push_first_view.pcd"), tmp_path)
    out = tmp_path / "out.jsonl"
    subprocess.run([CLI, "run", str(copy), "--robot", robot, "--config", os.path.join(DATA, "config", "defaults.yml"),
                    "-o", str(out)], check=True)
    assert with_scene == out.read_text()
    assert with_scene != frames(None), "the scene changed something"
    pipeline = cf.Pipeline(robot, threads=1)
    with pytest.raises(cf.InputError, match="boxes"):
        pipeline.set_scene(boxes=[[[0, 0, 0]]])
    with pytest.raises(cf.InputError):
        pipeline.set_scene(boxes=[[[0.3, 0, 0], [0.2, 1, 1]]])


def test_python_generators_join_the_pipeline():
    # A Python function beside the built-ins: its clouds carry its name into the frames; what it
    # raises fails it for that step only; it sees the step's readings.
    robot = os.path.join(DATA, "robot")
    seen = []

    def at_the_wrist(frame):
        seen.append((frame.t, frame.wrench is not None, sorted(frame.joints)[:1]))
        return np.array([[0.55, 0.0, 0.35]]), 0.5

    def broken(frame):
        raise RuntimeError("no sensor here")

    pipeline = cf.Pipeline(robot, threads=2, generators={"wrist": (at_the_wrist, ["wrench"]), "broken": broken})
    sources, failures = set(), []
    for step in steps_of_sensor_log(os.path.join(DATA, "logs", "force_touch.jsonl")):
        out = pipeline.step(**step)
        failures += out.failures
        for frame in out.frames:
            for c in frame.contacts:
                sources.update(c.sources)
    assert "wrist" in sources and "force_torque" in sources
    assert seen and all(has_wrench for _, has_wrench, _ in seen) and seen[0][2] == ["arm_joint_1"]
    assert failures and all(g == "broken" and "no sensor here" in m for g, m in failures)
    # The same generators join a whole log's run: their name in its frames, what they raise in its messages.
    seen.clear()
    ran = cf.run(os.path.join(DATA, "logs", "force_touch.jsonl"), robot, threads=2,
                 generators={"wrist": (at_the_wrist, ["wrench"]), "broken": broken})
    assert '"wrist"' in ran.text and '"force_torque"' in ran.text
    assert seen and all(has_wrench for _, has_wrench, _ in seen)
    assert ran.failures > 0 and "broken generator: Python: RuntimeError: no sensor here" in ran.messages
    with pytest.raises(cf.InputError, match="not callable"):
        cf.run(os.path.join(DATA, "logs", "force_touch.jsonl"), robot, generators={"x": 3})
    with pytest.raises(cf.InputError, match="not callable"):
        cf.Pipeline(robot, generators={"x": 3})
    with pytest.raises(cf.InputError, match="not one of"):
        cf.Pipeline(robot, generators={"x": (broken, ["smell"])})
    with pytest.raises(cf.InputError, match="built-in"):
        cf.Pipeline(robot, generators={"tactile": broken})
