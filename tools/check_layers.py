#!/usr/bin/env python3
"""The one-way dependency rule of docs/architecture.md, checked.

Reads the layer list from docs/architecture.md (the fenced block after the
line "<!-- layers: top to bottom -->"), then every #include "module/..." of
host/ and kernels/: a file may include its own module and the modules of the
layers below its own, never a module of its own layer or above.  kernels/
(the .cl files and kernels/shared) may include only kernels/shared.
Prints one line per violation ("host/io/stats.h:7: io includes render
(render is above io)") and exits 1 when there is any.

  tools/check_layers.py [ROOT]
"""
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                       os.path.join(os.path.dirname(__file__), ".."))
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def read_layers():
    path = os.path.join(ROOT, "docs", "architecture.md")
    lines = open(path, encoding="utf-8").read().splitlines()
    start = lines.index("<!-- layers: top to bottom -->")
    if not lines[start + 1].startswith("```"):
        sys.exit(f"{path}: the layer list must follow the marker in a fenced block")
    layers = []
    for line in lines[start + 2:]:
        if line.startswith("```"):
            break
        # "render     backends ...": the modules are the first word, "tiling, schedule" a layer
        head = re.split(r"\s{2,}", line.strip())[0]
        layers.append([m.strip() for m in head.split(",") if m.strip()])
    return layers


def main():
    layers = read_layers()
    rank = {}
    for level, mods in enumerate(layers):  # 0 = top
        for m in mods:
            rank[m] = level
    problems = []
    host = os.path.join(ROOT, "host")
    for module in sorted(os.listdir(host)):
        if not os.path.isdir(os.path.join(host, module)):
            continue
        if module not in rank:
            problems.append(f"host/{module}: a module the layer list of docs/architecture.md lacks")
            continue
        for dirpath, _, files in os.walk(os.path.join(host, module)):
            for name in sorted(files):
                if not name.endswith((".h", ".cpp")):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, ROOT)
                for n, line in enumerate(open(path, encoding="utf-8"), 1):
                    m = INCLUDE.match(line)
                    if not m or "/" not in m.group(1):
                        continue
                    target = m.group(1).split("/")[0]
                    if target == module:
                        continue
                    if target not in rank:
                        problems.append(f"{rel}:{n}: includes {m.group(1)}, of no known module")
                    elif rank[target] == rank[module]:
                        problems.append(f"{rel}:{n}: {module} includes {target} "
                                        "(the same layer: neither may include the other)")
                    elif rank[target] < rank[module]:
                        problems.append(f"{rel}:{n}: {module} includes {target} "
                                        f"({target} is above {module})")
    kernels = os.path.join(ROOT, "kernels")
    for dirpath, _, files in os.walk(kernels):
        for name in sorted(files):
            if not name.endswith((".h", ".cl")):
                continue
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, ROOT)
            inside_shared = os.path.basename(dirpath) == "shared"
            for n, line in enumerate(open(path, encoding="utf-8"), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                inc = m.group(1)
                ok = ("/" not in inc) if inside_shared else inc.startswith("shared/")
                if not ok:
                    problems.append(f"{rel}:{n}: kernels include only kernels/shared, not {inc}")
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} include(s) against the layer list of "
              "docs/architecture.md")
        return 1
    print(f"check_layers: every include of host/ and kernels/ points down "
          f"({len(layers)} layers)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
