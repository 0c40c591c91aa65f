#!/usr/bin/env python3
"""Checks the study scripts of tools/ (CTest Tools.StudyScriptsStart): each one starts
(`--help` exits 0, its imports of praytools resolved) and none edits sys.path to import
another (they import praytools, tools/'s package).  tools/convert.py, which imports
datasets/prayvtk.py, and tools/peers/, run under VTK's or ParaView's Python, are the
exceptions.

    python3 tools/check_tools.py [ROOT]
"""
import glob
import os
import subprocess
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
# Scripts whose module level needs only the standard library and praytools.
STUDIES = ["ab", "accuracy_study", "balance_study", "bench", "cull_study", "overlap", "path_targets",
           "plot_stats", "reproduce", "scaling", "tolerance_study"]
PATH_EDITS_ALLOWED = {"convert.py", "check_tools.py"}


def main():
    failures = []
    for name in STUDIES:
        script = os.path.join(ROOT, "tools", name + ".py")
        r = subprocess.run([sys.executable, script, "--help"], capture_output=True, text=True, cwd="/")
        if r.returncode != 0:
            failures.append(f"{name}.py --help: exit {r.returncode}: {r.stderr.strip().splitlines()[-1:]}")
    for path in sorted(glob.glob(os.path.join(ROOT, "tools", "*.py")) +
                       glob.glob(os.path.join(ROOT, "tools", "praytools", "*.py"))):
        if os.path.basename(path) in PATH_EDITS_ALLOWED:
            continue
        if "sys.path.insert" in open(path).read():
            failures.append(f"{os.path.relpath(path, ROOT)}: edits sys.path (import praytools instead)")
    for f in failures:
        print("check_tools:", f)
    if failures:
        return 1
    print(f"check_tools: {len(STUDIES)} study scripts start, none edits sys.path")
    return 0


if __name__ == "__main__":
    sys.exit(main())
