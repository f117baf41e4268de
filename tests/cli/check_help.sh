#!/bin/sh
# check_help.sh TRAJRT COMMAND WORD...: `TRAJRT COMMAND --help` exits 0, prints to
# stdout only, and mentions every WORD (the command's flags); `TRAJRT COMMAND
# --no-such-flag` exits non-zero with a message on stderr and nothing on stdout.
# COMMAND "-" checks `TRAJRT --help` (WORDs: the command names).
set -u
trajrt=$1 command=$2
shift 2
out=$(mktemp) err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT
if [ "$command" = "-" ]; then
  "$trajrt" --help >"$out" 2>"$err"
else
  "$trajrt" "$command" --help >"$out" 2>"$err"
fi
rc=$?
[ $rc -eq 0 ] || { echo "FAIL: --help exited $rc"; cat "$err"; exit 1; }
[ -s "$err" ] && { echo "FAIL: --help wrote to stderr:"; cat "$err"; exit 1; }
status=0
for word in "$@"; do
  if ! grep -q -e "$word\([^a-z-]\|\$\)" "$out"; then
    echo "FAIL: '$command --help' does not mention $word"
    status=1
  fi
done
if [ "$command" != "-" ]; then
  "$trajrt" "$command" --no-such-flag >"$out" 2>"$err"
  rc=$?
  [ $rc -ne 0 ] || { echo "FAIL: an unknown flag exited 0"; status=1; }
  [ -s "$err" ] || { echo "FAIL: an unknown flag printed nothing on stderr"; status=1; }
  [ -s "$out" ] && { echo "FAIL: an unknown flag printed on stdout"; status=1; }
fi
[ $status -eq 0 ] && echo "ok: $command --help mentions $*"
exit $status
