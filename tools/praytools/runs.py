"""`pray render` and `pray compare` processes, and the JSON they write."""
import json
import os
import shutil
import statistics
import subprocess
import tempfile


def mpi_env():
    """The environment with what Open MPI needs to run as root (CI runs as root)."""
    env = dict(os.environ)
    env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return env


def render(pray, args, ranks=0, env=None, keep=None, mpi_args=()):
    """The --stats JSON of one `pray render` (args: a list), `_command` added; under
    `mpirun -np ranks` when ranks > 0 (mpi_args before -np).  `keep`: a path the stats
    file is also copied to."""
    with tempfile.TemporaryDirectory() as d:
        stats = os.path.join(d, "s.json")
        cmd = [pray, "render", "--quiet", "--stats", stats] + list(args)
        if ranks:
            cmd = ["mpirun", "--oversubscribe", *mpi_args, "-np", str(ranks)] + cmd
            env = env or mpi_env()
        subprocess.run(cmd, check=True, env=env)
        with open(stats) as f:
            s = json.load(f)
        if keep:
            shutil.copyfile(stats, keep)
    s["_command"] = (f"mpirun -np {ranks} " if ranks else "") + "pray render " + " ".join(args)
    return s


def render_stats(pray, args, frames, env=None):
    """The --stats JSON of one `pray render` process of `frames` frames at one view
    (--stride 0)."""
    return render(pray, list(args) + ["--frames", str(frames), "--stride", "0"], env=env)


def render_times(pray, args, frames, env=None):
    """times_ms.render of every frame but the first of one process (args: a list)."""
    frames_out = render_stats(pray, args, frames, env)["frames"]
    return [fr["times_ms"]["render"] for fr in frames_out[1:]]


def render_rates(pray, args, frames, env=None):
    """Msteps/s of the render phase of every frame but the first of one process."""
    frames_out = render_stats(pray, args, frames, env)["frames"]
    return [fr["steps"] / fr["times_ms"]["render"] / 1e3 for fr in frames_out[1:]]


def low_stats(times):
    """(minimum, 20th percentile, median) of a list of times."""
    v = sorted(times)
    return v[0], v[len(v) // 5], statistics.median(v)


def high_stats(rates):
    """(maximum, 80th percentile, median) of a list of rates."""
    v = sorted(rates, reverse=True)
    return v[0], v[len(v) // 5], statistics.median(v)


def compare(pray, a, b):
    """`pray compare a b`'s JSON: RMSE, max error, PSNR."""
    out = subprocess.run([pray, "compare", a, b], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def chosen_path(stats):
    """The path a render ran: the raced or cached choice of --backend auto
    (cpu, opencl-lanes, opencl-ray), else the backend asked for."""
    path = stats["config"].get("path") or {}
    return path.get("chosen") or stats["config"]["backend"]


def source_args(spec):
    """'scene:cube:32' -> --scene cube:32; a path -> --mesh PATH."""
    return ["--scene", spec[6:]] if spec.startswith("scene:") else ["--mesh", spec]
