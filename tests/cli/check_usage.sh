#!/usr/bin/env bash
# check_usage.sh TRAJRT TRANSCRIPT [--update]
# TRANSCRIPT (tests/cli/usage/<command>.txt) pins what `trajrt` prints for each
# command line it lists: its --help text and its usage errors (unknown flag,
# missing value, bad number), byte for byte, with the exit status. Each case is
#   $ trajrt ARGS...        (shell words)
#   exit N
#   --- stdout
#   ...
#   --- stderr
#   ...
# Lines starting with "# " are comments, kept as they are. This script reruns every
# "$ trajrt" line with TRAJRT and compares the whole transcript it regenerates
# with TRANSCRIPT (diff on failure). --update rewrites
# TRANSCRIPT from the run instead: that is how the files are made; review the diff.
set -uo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: $0 TRAJRT TRANSCRIPT [--update]" >&2
  exit 2
fi
trajrt=$1 transcript=$2 update=${3:-}
out=$(mktemp) err=$(mktemp) fresh=$(mktemp)
trap 'rm -f "$out" "$err" "$fresh"' EXIT
while IFS= read -r line; do
  if [[ "$line" == '# '* ]]; then
    printf '%s\n' "$line" >>"$fresh"
    continue
  fi
  [[ "$line" == '$ trajrt'* ]] || continue
  eval "args=(${line#\$ trajrt})"
  "$trajrt" "${args[@]}" >"$out" 2>"$err" </dev/null
  rc=$?
  {
    printf '%s\nexit %d\n--- stdout\n' "$line" "$rc"
    cat "$out"
    printf -- '--- stderr\n'
    cat "$err"
  } >>"$fresh"
done <"$transcript"
if [[ "$update" == "--update" ]]; then
  cp "$fresh" "$transcript"
  echo "check_usage: rewrote $transcript"
  exit 0
fi
if ! diff -u "$transcript" "$fresh"; then
  echo "check_usage: $transcript differs from what $trajrt prints (diff above: - expected, + now)"
  exit 1
fi
echo "check_usage: $(grep -c '^\$ trajrt' "$transcript") command lines as pinned in $transcript"
