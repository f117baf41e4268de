#!/usr/bin/env bash
# convert_all.sh BUILD_DIR SHARED_DIR
# Converts the 14 released Trajectron++ models into BUILD_DIR/models/<name>.trajrt
# (+ <name>.dump, every tensor, for the bit-exactness test), every model of
# SHARED_DIR/trajectron/goldens_config into BUILD_DIR/models/<variant>.trajrt (except
# those tests/golden_pending.txt lists), and the synthetic configs of tests/data. The CTest fixture
# `convert_models` runs this before every test that reads a model.
# A model is reconverted only when its output is older than its checkpoint,
# config, the schema or any converter source, so repeated ctest runs are quick.
set -euo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: $0 BUILD_DIR SHARED_DIR" >&2
  exit 2
fi
build_dir=$(cd "$1" && pwd)
models_src="$2/trajectron/models"
repo_dir=$(cd "$(dirname "$0")/.." && pwd)
convert="$build_dir/bin/trajrt-convert"
out_dir="$build_dir/models"

[[ -x "$convert" ]] || { echo "convert_all: $convert missing (configure the build first)" >&2; exit 1; }
[[ -d "$models_src" ]] || { echo "convert_all: no models in $models_src (set TRAJRT_SHARED_DIR)" >&2; exit 1; }
mkdir -p "$out_dir"

pedestrian_models=()
for scene in eth hotel univ zara1 zara2; do
  pedestrian_models+=("${scene}_vel" "${scene}_attention_radius_3")
done
nuscenes_models=(vel_ee int_ee int_ee_me robot)

# Newest converter input besides the checkpoint itself.
newest_tool=$(find "$repo_dir/converter" "$repo_dir/schema" "$convert" -type f \
                \( -name '*.py' -o -name '*.fbs' -o -name trajrt-convert \) -printf '%T@\n' |
              sort -n | tail -1)

up_to_date() {  # name ckpt config
  local out="$out_dir/$1.trajrt" dump="$out_dir/$1.dump"
  [[ -f "$out" && -f "$dump" && "$out" -nt "$2" && "$out" -nt "$3" && "$dump" -nt "$2" ]] || return 1
  local out_time
  out_time=$(stat -c '%Y' "$out")
  # Whole-second resolution: reconvert when in doubt.
  [[ "$out_time" -gt "${newest_tool%.*}" ]]
}

convert_one() {  # name env checkpoint_file [source_dir]
  local name=$1 env=$2 src=${4:-$models_src}
  local ckpt="$src/$1/$3" config="$src/$1/config.json"
  if up_to_date "$name" "$ckpt" "$config"; then
    echo "convert_all: $name up to date"
    return 0
  fi
  # Write to temporaries so an interrupted run never leaves a half file that looks current.
  "$convert" "$ckpt" "$config" --env "$env" -o "$out_dir/$name.trajrt.tmp" \
    --dump-tensors "$out_dir/$name.dump.tmp" -q
  mv "$out_dir/$name.dump.tmp" "$out_dir/$name.dump"
  mv "$out_dir/$name.trajrt.tmp" "$out_dir/$name.trajrt"
  echo "convert_all: $name converted"
}

failed=0
for name in "${pedestrian_models[@]}"; do
  convert_one "$name" eth_ucy model_registrar-100.pt || { echo "convert_all: $name FAILED" >&2; failed=1; }
done
for name in "${nuscenes_models[@]}"; do
  convert_one "$name" nuscenes model_registrar-12.pt || { echo "convert_all: $name FAILED" >&2; failed=1; }
done
# The config variants: pedestrian ones were made on the eth environment, vehicle ones
# on the nuScenes-like synthetic environment (../shared/trajectron/GOLDEN_FORMAT_CONFIG.md).
config_src="$2/trajectron/goldens_config"
pending="$repo_dir/tests/golden_pending.txt"
for dir in "$config_src"/*/; do
  name=$(basename "$dir")
  if grep -qx "goldens_config/$name" "$pending"; then
    echo "convert_all: $name pending (tests/golden_pending.txt)"
    continue
  fi
  env=eth_ucy
  [[ "$name" == veh_* ]] && env=nuscenes
  convert_one "$name" "$env" model_registrar-0.pt "$config_src" || { echo "convert_all: $name FAILED" >&2; failed=1; }
done
# Synthetic models (seeded random weights) for what no released or golden model has:
# tests/data/<name>/config.json + env.json. birnn_two_edge_types: a bi-rnn influence over
# two edge types (the incremental online mode's edge-type order, online_birnn_test).
for name in birnn_two_edge_types; do
  src="$repo_dir/tests/data/$name" out="$out_dir/$name.trajrt"
  if [[ -f "$out" && -f "$out_dir/$name.dump" && "$out" -nt "$src/config.json" && "$out" -nt "$src/env.json" &&
        "$(stat -c '%Y' "$out")" -gt "${newest_tool%.*}" ]]; then
    echo "convert_all: $name up to date"
    continue
  fi
  # With its tensor dump, like every converted model (the bit-exactness test reads them all).
  if "$convert" "$src/config.json" --env "$src/env.json" --random-init --seed 7 -o "$out.tmp" \
       --dump-tensors "$out_dir/$name.dump.tmp" -q; then
    mv "$out_dir/$name.dump.tmp" "$out_dir/$name.dump"
    mv "$out.tmp" "$out"
    echo "convert_all: $name converted"
  else
    echo "convert_all: $name FAILED" >&2
    failed=1
  fi
done
exit $failed
