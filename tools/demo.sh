#!/usr/bin/env bash
# The main job on a built-in default: convert the released ETH pedestrian model
# from ../shared, show what the file holds, predict the ETH test scene at one
# timestep (most likely path and the top latent modes of every agent present),
# evaluate it on the whole ETH test scene (ML and best-of-20 ADE/FDE against the
# published values) and time predict() (25 modes, 10 agents, two threads).
#   tools/demo.sh [T]          (T: scene timestep, default 137)
# Installs what is missing (tools/bootstrap.sh) and builds in build/ first.
set -euo pipefail
cd "$(dirname "$0")/.."
t=${1:-137}
shared=${TRAJRT_SHARED_DIR:-../shared}
jobs=${TRAJRT_JOBS:-2}

tools/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$jobs" --target trajrt trajrt_schema_generate > /dev/null

model=build/demo/eth_vel.trajrt
mkdir -p build/demo
if [[ ! -d "$shared/trajectron/models/eth_vel" ]]; then
  echo "demo: no released models in $shared/trajectron/models (set TRAJRT_SHARED_DIR)" >&2
  exit 2
fi
build/bin/trajrt-convert "$shared/trajectron/models/eth_vel/model_registrar-100.pt" \
  "$shared/trajectron/models/eth_vel/config.json" --env eth_ucy -o "$model"

echo
echo "== trajrt inspect (head)"
build/bin/trajrt inspect "$model" > build/demo/inspect.txt
head -n 40 build/demo/inspect.txt
echo "..."
echo
echo "== trajrt predict: ETH test scene, t = $t"
build/bin/trajrt predict --model "$model" --data "$shared/trajectron/raw/eth/test/biwi_eth.txt" --t "$t"

echo
echo "== trajrt eval: the whole ETH test scene (published: ML 0.7082 / 1.6596, best-of-20 0.3924 / 0.8282)"
build/bin/trajrt eval --model "$model" --data "$shared/trajectron/raw/eth/test" --derivative central --metrics ml,bo20
echo
echo "== trajrt bench: latency of predict() (25 modes)"
build/bin/trajrt bench --model "$model" --data "$shared/trajectron/raw/eth/test/biwi_eth.txt" --t "$t" --output modes --iterations 200
build/bin/trajrt bench --model "$model" --agents 10 --output modes --threads 2 --iterations 200
