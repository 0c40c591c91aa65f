#!/usr/bin/env python3
"""Side-by-side timing of pray builds and render options (A/B), interleaved.

Each repeat runs every (options, binary) pair once, one process each, all at
one view (--stride 0); the first frame of every process (kernel cache, page
faults) is dropped.  Prints, per options string, the minimum, 20th percentile
and median of the render phase (times_ms.render) per binary and their ratios
to the first binary.  With --rate, steps a second instead (maximum, 80th
percentile, median), for options that walk different numbers of steps (a
perspective view against a parallel one); with one binary, each options
string is then compared with the first.  On the shared 2-core VM, `--workers 1` (one PoCL worker
thread, POCL_MAX_PTHREAD_COUNT=1) keeps two copies of one binary within 1-2%
where two workers spread them by ~10% (docs/benchmarks/throughput/NOTES.md).

  tools/ab.py --bins build/pray /tmp/pray_old \\
      --configs "--scene shell:32 --tf bands --size 512 --integrator auto" \\
                "--scene shell:32 --tf bands --size 512 --integrator constant" \\
      --repeats 6 --frames 6 --workers 1
  tools/ab.py --rate --bins build/pray --repeats 5 \
      --configs "--scene cube:32 --size 512 --camera-position 0.6,0.9,4.2 --camera-parallel-scale 1.2" \
                "--scene cube:32 --size 512 --camera-position 0.6,0.9,4.2 --camera-view-angle 30"
"""
import argparse
import os
import sys

from praytools.runs import high_stats, low_stats, render_rates, render_times


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bins", nargs="+", required=True, help="pray binaries, the first the base")
    ap.add_argument("--configs", nargs="+", required=True, help="render options, one string each")
    ap.add_argument("--repeats", type=int, default=5, help="processes per (binary, options)")
    ap.add_argument("--frames", type=int, default=4, help="frames per process (the first dropped)")
    ap.add_argument("--workers", type=int, default=0,
                    help="PoCL worker threads (POCL_MAX_PTHREAD_COUNT); 0: PoCL's default")
    ap.add_argument("--rate", action="store_true",
                    help="Msteps/s of the render phase instead of its ms")
    args = ap.parse_args()
    if args.frames < 2:
        sys.exit("ab.py: --frames must be at least 2 (the first frame is dropped)")
    if len(set(args.bins)) != len(args.bins):
        sys.exit("ab.py: every binary once (copy one to compare it with itself)")
    env = dict(os.environ)
    if args.workers > 0:
        env["POCL_MAX_PTHREAD_COUNT"] = str(args.workers)
    measure, summary = (render_rates, high_stats) if args.rate else (render_times, low_stats)
    *labels, unit = ("max", "p80", "median", "Msteps/s") if args.rate else ("min", "p20", "median", "ms")
    samples = {}
    for _ in range(args.repeats):
        for options in args.configs:
            for binary in args.bins:
                samples.setdefault((binary, options), []).extend(
                    measure(binary, options.split(), args.frames, env))
    first = None  # one binary: every options string against the first
    for options in args.configs:
        print(options)
        base = first if len(args.bins) == 1 else None
        for binary in args.bins:
            row = summary(samples[(binary, options)])
            base = base or row
            first = first or row
            ratios = " ".join(f"x{a / b:.3f}" for a, b in zip(row, base))
            print(f"  {binary:32s} {labels[0]} {row[0]:8.1f}  {labels[1]} {row[1]:8.1f}  "
                  f"{labels[2]} {row[2]:8.1f} {unit}   {ratios}")


if __name__ == "__main__":
    main()
