#!/bin/sh
# run.sh BUILD_DIR OUT.svg [MODEL]
# Makes the example vehicle scene (make_scene.py) in BUILD_DIR/vehicle_scene, predicts
# it at t = 8 with MODEL (default BUILD_DIR/models/robot.trajrt, which
# tests/convert_all.sh converts) into BUILD_DIR/vehicle_scene/prediction.json
# (`trajrt predict --json`) and draws it to OUT.svg (`trajrt plot`).
set -eu
if [ $# -lt 2 ] || [ $# -gt 3 ]; then
  echo "usage: $0 BUILD_DIR OUT.svg [MODEL]" >&2
  exit 2
fi
build=$1
out=$2
model=${3:-$build/models/robot.trajrt}
scene_dir=$build/vehicle_scene
/usr/bin/python3 "$(dirname "$0")/make_scene.py" "$scene_dir"
"$build/bin/trajrt" predict --model "$model" --data "$scene_dir/scene.json" --t 8 --json > "$scene_dir/prediction.json"
"$build/bin/trajrt" plot --model "$model" --data "$scene_dir/scene.json" --t 8 -o "$out"
