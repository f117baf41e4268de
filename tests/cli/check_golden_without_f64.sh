#!/bin/sh
# check_golden_without_f64.sh PYTHON TRAJRT MODEL GOLDEN: a copy of the Unicycle golden
# GOLDEN without its float64 twins (ml_f64, modes_f64, ml_gmm_f64, offline_*_f64) is
# unusable input for `check-golden`: exit 2 with a message naming them, not a pass.
set -u
python=$1 trajrt=$2 model=$3 golden=$4
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$python" - "$golden" "$dir/stripped.json" <<'PY' || exit 1
import json, sys
g = json.load(open(sys.argv[1]))
records = g.get("cases") or [n for s in g.get("steps", []) for n in s["nodes"]]
stripped = 0
for r in records:
    for key in [k for k in r if k.endswith("_f64")]:
        del r[key]
        stripped += 1
if not stripped:
    sys.exit("no *_f64 fields in " + sys.argv[1])
json.dump(g, open(sys.argv[2], "w"))
PY
"$trajrt" check-golden --model "$model" --golden "$dir/stripped.json" >"$dir/out" 2>"$dir/err"
rc=$?
[ $rc -eq 2 ] || { echo "FAIL: exit $rc, expected 2"; cat "$dir/out" "$dir/err"; exit 1; }
grep -q "float64 twins" "$dir/err" || { echo "FAIL: stderr does not name the float64 twins:"; cat "$dir/err"; exit 1; }
echo "ok: $(cat "$dir/err")"
