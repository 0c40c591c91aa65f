"""A study's command line: its docstring as the help, the pray binary, its output folder."""
import argparse
import os

from praytools import ROOT


def study_parser(doc, study=None, out=None):
    """An ArgumentParser with `doc` (the script's __doc__) as its help, --pray (default
    build/pray) and, when given, --out: `out`, or docs/benchmarks/<study>, the folder of the
    study's notebook and reports."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pray", default=os.path.join(ROOT, "build", "pray"), help="the pray binary")
    if study or out:
        ap.add_argument("--out", default=out or os.path.join(ROOT, "docs", "benchmarks", study),
                        help="where the reports go (default: %(default)s)")
    return ap
