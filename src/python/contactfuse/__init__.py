"""contactfuse: where a robot is being touched, from every cue it has (fusion and condensation of
contact hypotheses).

    import contactfuse as cf
    fuser = cf.Integrator(voxel=0.005, timeout=1.0, method="cluster", events=False, threads=0)
    frame = fuser.add_cloud("tactile", 0.25, points, likelihood)   # points (N, 3), likelihood (N,) or a float
    if frame: [(c.position, c.mass) for c in frame.contacts]
    for record in cf.read_log("clouds.jsonl"): ...                 # or "clouds.cfl"
    result = cf.run("touch.jsonl", robot="data/robot")              # the `run` verb in process
    pipeline = cf.Pipeline("data/robot")                            # the robot's loop, one step a sensor frame
    out = pipeline.step(0.1, joints={"arm_joint_1": 0.8}, wrench=[0, 0, -2, 0, 0, 0])   # out.frames

Importing the package loads the fusion part only (the core and the log formats: no PCL, VTK, Embree
or ROS). `run` and `Pipeline` load the sensor side on their first use.
"""
from ._fusion import Error, FrameError, InputError, Integrator, LogReader, __version__, read_log

__all__ = ["Error", "FrameError", "InputError", "Integrator", "LogReader", "Pipeline", "read_log", "run", "__version__"]


def __getattr__(name):
    # contactfuse.Pipeline is the sensor side's (module _run), loaded when first asked for.
    if name == "Pipeline":
        from ._run import Pipeline

        return Pipeline
    raise AttributeError(f"module 'contactfuse' has no attribute {name!r}")


def run(log, robot, config=None, events=False, threads=None, generate=False, generators=None):
    """`contactfuse run LOG --robot DIR` in process (generate=True: `contactfuse generate`).

    Returns .lines (the CLI's output lines), .text, .messages (one per bad record) and the counts
    (.records, .rejected, .sensor_frames, .clouds, .failures, .frames). config: a run config file
    (None: the defaults); threads: None = the config's. generators={name: fn or (fn, [inputs])}:
    Python generators beside the built-ins, as Pipeline's (fn(frame) returns (points (N, 3),
    likelihood) or None; what it raises is a failure of that frame, in .messages). Raises InputError,
    Error (robot or config files) or OSError. The first call loads the generators and models (PCL,
    Embree, Assimp)."""
    from ._run import run as run_in_process

    return run_in_process(log, robot, config, events, threads, generate, generators)
