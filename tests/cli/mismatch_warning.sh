#!/usr/bin/env bash
# mismatch_warning.sh TRAJRT MODEL SCENE_JSON
# `trajrt predict` on SCENE_JSON (dt 0.4, the model's) prints no warning; on a copy at
# dt 0.5 it prints exactly one "warning:" line naming both dts on stderr, and still
# predicts (exit 0, the JSON on stdout).
set -euo pipefail
trajrt=$1 model=$2 scene=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed '1s/"dt": [0-9.]*/"dt": 0.5/' "$scene" > "$tmp/dt05.json"
grep -q '"dt": 0.5,' "$tmp/dt05.json" || { echo "mismatch_warning: could not rewrite the dt of $scene" >&2; exit 1; }

"$trajrt" predict --model "$model" --data "$scene" --t 7 --json > "$tmp/out" 2> "$tmp/err"
if grep -q warning "$tmp/err"; then echo "mismatch_warning: a warning for the model's own dt:" >&2; cat "$tmp/err" >&2; exit 1; fi

"$trajrt" predict --model "$model" --data "$tmp/dt05.json" --t 7 --json > "$tmp/out" 2> "$tmp/err"
grep -q '^{"agents":' "$tmp/out" || { echo "mismatch_warning: no prediction on stdout" >&2; exit 1; }
lines=$(grep -c 'warning' "$tmp/err" || true)
if [[ $lines -ne 1 ]] || ! grep -q "^trajrt predict: warning: the scene's dt is 0.5 s but the model was trained at dt 0.4 s" "$tmp/err"; then
  echo "mismatch_warning: expected one dt warning, stderr was:" >&2; cat "$tmp/err" >&2; exit 1
fi
echo "mismatch_warning: $(cat "$tmp/err")"
