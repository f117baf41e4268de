#!/usr/bin/env bash
# tools/ort_install.sh [BUILD]   (default BUILD = build)
# Installs onnxruntime-node, at the version pinned in tools/ort/package-lock.json, into BUILD/ort,
# where the converter_onnxruntime test (tests/converter/onnx_runtime_check.py) and
# bench/side_by_side.sh look for it. Idempotent: when BUILD/ort already holds the pinned lock file
# and the package it only compares two files and never touches the network.
# `npm ci --ignore-scripts`: the package ships its CPU library; its install script would only
# fetch the optional CUDA/TensorRT ones. Needs node and npm (Debian nodejs, npm; tools/bootstrap.sh).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build=$(realpath -m "${1:-$repo/build}")
pins=$repo/tools/ort
dest=$build/ort

if cmp -s "$pins/package-lock.json" "$dest/package-lock.json" &&
   [[ -f $dest/node_modules/onnxruntime-node/package.json ]]; then
  echo "ort_install: onnxruntime-node present in $dest"
  exit 0
fi
command -v npm >/dev/null || { echo "ort_install: npm is required (apt-get install nodejs npm)" >&2; exit 1; }
echo "ort_install: installing the pinned onnxruntime-node into $dest"
mkdir -p "$dest"
cp "$pins/package.json" "$pins/package-lock.json" "$dest/"
# npm ci removes BUILD/ort/node_modules first, so a half-finished earlier install cannot linger.
npm ci --prefix "$dest" --ignore-scripts --no-audit --no-fund >/dev/null
version=$(node -p "require('$dest/node_modules/onnxruntime-node/package.json').version")
echo "ort_install: onnxruntime-node $version in $dest"
