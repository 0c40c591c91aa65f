#!/usr/bin/env bash
# tools/check_format.sh — the C++ and OpenCL sources of the tree are as
# clang-format (the repository's .clang-format) writes them.  Lists the files
# that differ and exits 1; `tools/check_format.sh --fix` rewrites them.
set -euo pipefail
cd "$(dirname "$0")/.."
fmt="${CLANG_FORMAT:-clang-format}"
if ! command -v "$fmt" >/dev/null; then
  echo "check_format: $fmt not found (Debian package clang-format)" >&2
  exit 1
fi
mapfile -t files < <(git ls-files --cached --others --exclude-standard -- \
  'host/*.h' 'host/*.cpp' 'kernels/*.h' 'kernels/*.cl' 'tests/*.h' 'tests/*.cpp' \
  'fuzz/*.h' 'fuzz/*.cpp' 'python/*.h' 'python/*.cpp' | while read -r f; do [[ -f $f ]] && echo "$f"; done)
if [[ ${1:-} == --fix ]]; then
  "$fmt" -i "${files[@]}"
  exit 0
fi
differ=()
for f in "${files[@]}"; do
  "$fmt" --dry-run --Werror "$f" >/dev/null 2>&1 || differ+=("$f")
done
if ((${#differ[@]})); then
  printf '%s\n' "${differ[@]}"
  echo "check_format: ${#differ[@]} of ${#files[@]} files differ from clang-format ($("$fmt" --version | head -1)); tools/check_format.sh --fix"
  exit 1
fi
echo "check_format: ${#files[@]} files as clang-format writes them"
