#!/usr/bin/env python3
"""tools/reliability_tables.py — regenerates the "Bad inputs tried" tables of
docs/reliability.md from the hostile-input tests themselves: runs
build/tests/unit_tests --gtest_filter='Hostile*' with PRAY_HOSTILE_REPORT
(each case appends a row: suite, input, exit code, the error line) and
replaces the text between the markers <!-- hostile tables --> and
<!-- end hostile tables -->.

  tools/reliability_tables.py [build-dir]      (default: build)
"""
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOC = os.path.join(ROOT, "docs", "reliability.md")
TITLES = [
    ("HostileOff", "`.off` (`pray render --mesh`)"),
    ("HostileVtk", "VTK legacy, ASCII and BINARY (`pray render --mesh`; `_bin` = BINARY)"),
    ("HostileVtu", "VTK XML `.vtu` (`pray render --mesh`)"),
    ("HostileTetGen", "TetGen `.node` + `.ele` (`pray render --mesh X.node`)"),
    ("HostileTransferFunction", "Transfer functions (`pray render --scene cube:2 --tf`)"),
    ("HostileFiles", "Devices, FIFOs, directories and inputs too large for memory"),
    ("HostileImage", "Images (`pray compare X X`)"),
    ("HostileMessages", "Control bytes from a file in the error line"),
    ("HostileRender", "Renders under an address-space limit (`ulimit -v`)"),
    ("HostileView", "Views and ranges that lost every ray (`pray render --scene cube:8`)"),
    ("HostilePieces", "`.pvtu` pieces and `.pvd` series that disagree"),
]


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build")
    with tempfile.NamedTemporaryFile(suffix=".md", delete=False) as f:
        report = f.name
    env = dict(os.environ, PRAY_HOSTILE_REPORT=report)
    env.setdefault("PRAY_BINARY", os.path.join(build, "pray"))
    run = subprocess.run([os.path.join(build, "tests", "unit_tests"), "--gtest_filter=Hostile*"],
                         env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if run.returncode != 0:
        sys.stderr.write(run.stdout[-4000:])
        sys.exit("reliability_tables: the hostile-input tests failed; tables not written")
    rows = {}
    with open(report, encoding="utf-8", errors="replace") as f:
        for line in f:
            suite, rest = line.split(" | ", 1)
            # the tests' scratch folder itself (a directory given as a file)
            rest = re.sub(r"/[^\s`|]*pray-test-hostile-[A-Za-z0-9]{6}", "DIR", rest.rstrip("\n"))
            rest = rest.replace("`DIR`", "`(a directory)`", 1)
            rows.setdefault(suite.lstrip("| "), []).append("| " + rest)
    os.unlink(report)
    out = []
    for suite, title in TITLES:
        got = rows.get(suite, [])
        out += ["### %s (%d cases)" % (title, len(got)), "",
                "| input | exit | the one stderr line (after `pray: error: `; warnings as printed) |", "|---|---|---|"]
        out += [r.replace("pray: error: ", "", 1) for r in got] + [""]
    missing = sorted(set(rows) - {suite for suite, _ in TITLES})
    if missing:
        sys.exit("reliability_tables: no table for " + ", ".join(missing) + " (add it to TITLES)")
    total = sum(len(v) for v in rows.values())
    text = open(DOC, encoding="utf-8").read()
    start, end = "<!-- hostile tables -->", "<!-- end hostile tables -->"
    a, b = text.index(start) + len(start), text.index(end)
    text = text[:a] + "\n\n" + "\n".join(out) + "\n" + text[b:]
    open(DOC, "w", encoding="utf-8").write(text)
    print("reliability_tables: %d cases in %d tables" % (total, len(TITLES)))


if __name__ == "__main__":
    main()
