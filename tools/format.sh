#!/usr/bin/env bash
# Formats the C and C++ sources with the repository's .clang-format (clang-format 14,
# Debian's clang-format package):
#   tools/format.sh          rewrite the files in place
#   tools/format.sh --check  list the files that differ and exit 1 (the `format` test)
# The files are the tracked *.c, *.cc, *.cpp and *.h ones; without git (an exported tree)
# the same extensions under the source folders.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-}
folders=(bench examples fuzz graph kernels ops python runtime schema tests tools)
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -- '*.c' '*.cc' '*.cpp' '*.h')
else
  mapfile -t files < <(find "${folders[@]}" -name '*.c' -o -name '*.cc' -o -name '*.cpp' -o -name '*.h' | sort)
fi
if [[ "$mode" == --check ]]; then
  # One clang-format for all the files; only when it finds something, one per file to name them.
  if clang-format --dry-run -Werror "${files[@]}" >/dev/null 2>&1; then
    echo "format: ${#files[@]} files formatted"
    exit 0
  fi
  bad=()
  for f in "${files[@]}"; do
    clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
  done
  if ((${#bad[@]})); then
    printf 'not formatted (run tools/format.sh): %s\n' "${bad[@]}" >&2
    exit 1
  fi
  echo "format: ${#files[@]} files formatted"
else
  clang-format -i "${files[@]}"
fi
