#!/usr/bin/env bash
# expect_lines.sh TEXT... -- COMMAND [ARGS...]
# Runs COMMAND; passes (exit 0) when it exits 0 and its standard output has a line
# containing each TEXT (a fixed string), in the order given, each on a later line than
# the one before. Otherwise names the first TEXT not found and exits 1. (CTest's
# PASS_REGULAR_EXPRESSION cannot skip lines of a long output without backtracking for ever.)
set -uo pipefail
expected=()
while [[ $# -gt 0 && "$1" != "--" ]]; do
  expected+=("$1")
  shift
done
if [[ $# -lt 2 || ${#expected[@]} -eq 0 ]]; then
  echo "usage: $0 TEXT... -- COMMAND [ARGS...]" >&2
  exit 2
fi
shift
out=$("$@") || { echo "expect_lines: '$*' exited with $?" >&2; exit 1; }
mapfile -t lines <<< "$out"
at=0
for text in "${expected[@]}"; do
  while [[ $at -lt ${#lines[@]} && "${lines[$at]}" != *"$text"* ]]; do at=$((at + 1)); done
  if [[ $at -ge ${#lines[@]} ]]; then
    echo "expect_lines: no line containing '$text' (after the earlier ones) in the output of '$*'" >&2
    exit 1
  fi
  at=$((at + 1))
done
echo "expect_lines: all ${#expected[@]} lines found in order"
