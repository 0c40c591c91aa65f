#!/usr/bin/env python3
"""Side-by-side timing of pray builds and render options (A/B), interleaved.

Each repeat runs every (options, binary) pair once, one process each, all at
one view (--stride 0); the first frame of every process (kernel cache, page
faults) is dropped.  Prints, per options string, the minimum, 20th percentile
and median of the render phase (times_ms.render) per binary and their ratios
to the first binary.  On the shared 2-core VM, `--workers 1` (one PoCL worker
thread, POCL_MAX_PTHREAD_COUNT=1) keeps two copies of one binary within 1-2%
where two workers spread them by ~10% (docs/benchmarks/throughput/NOTES.md).

  tools/ab.py --bins build/pray /tmp/pray_old \\
      --configs "--scene shell:32 --tf bands --size 512 --integrator auto" \\
                "--scene shell:32 --tf bands --size 512 --integrator constant" \\
      --repeats 6 --frames 6 --workers 1
"""
import argparse
import os
import statistics
import sys

from bench import render_stats  # tools/bench.py: one render process and its stats


def render_times(binary, args, frames, env):
    """times_ms.render of every frame but the first of one process (args: a list)."""
    frames_out = render_stats(binary, args, frames, env)["frames"]
    return [fr["times_ms"]["render"] for fr in frames_out[1:]]


def low_stats(times):
    """(minimum, 20th percentile, median) of a list of times."""
    v = sorted(times)
    return v[0], v[len(v) // 5], statistics.median(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bins", nargs="+", required=True, help="pray binaries, the first the base")
    ap.add_argument("--configs", nargs="+", required=True, help="render options, one string each")
    ap.add_argument("--repeats", type=int, default=5, help="processes per (binary, options)")
    ap.add_argument("--frames", type=int, default=4, help="frames per process (the first dropped)")
    ap.add_argument("--workers", type=int, default=0,
                    help="PoCL worker threads (POCL_MAX_PTHREAD_COUNT); 0: PoCL's default")
    args = ap.parse_args()
    if args.frames < 2:
        sys.exit("ab.py: --frames must be at least 2 (the first frame is dropped)")
    if len(set(args.bins)) != len(args.bins):
        sys.exit("ab.py: every binary once (copy one to compare it with itself)")
    env = dict(os.environ)
    if args.workers > 0:
        env["POCL_MAX_PTHREAD_COUNT"] = str(args.workers)
    times = {}
    for _ in range(args.repeats):
        for options in args.configs:
            for binary in args.bins:
                times.setdefault((binary, options), []).extend(
                    render_times(binary, options.split(), args.frames, env))
    for options in args.configs:
        print(options)
        base = None
        for binary in args.bins:
            row = low_stats(times[(binary, options)])
            base = base or row
            ratios = " ".join(f"x{a / b:.3f}" for a, b in zip(row, base))
            print(f"  {binary:32s} min {row[0]:8.1f}  p20 {row[1]:8.1f}  median {row[2]:8.1f} ms"
                  f"   {ratios}")


if __name__ == "__main__":
    main()
