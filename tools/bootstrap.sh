#!/usr/bin/env bash
# Installs the Debian packages trajrt builds and tests with. Idempotent: when
# every package is already installed it only runs dpkg-query (well under a
# second) and never touches the network. Runs as root (CI images have no sudo).
# nodejs and npm run ONNX Runtime (onnxruntime-node, from the npm registry at the version
# pinned in tools/ort/; tools/ort_install.sh puts it into the build tree, tools/test.sh calls it).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libxsimd-dev
  libflatbuffers-dev flatbuffers-compiler
  libbenchmark-dev libgtest-dev
  python3-torch python3-flatbuffers python3-numpy
  python3-dev pybind11-dev python3-pytest python3-distributed
  nlohmann-json3-dev libcli11-dev
  nodejs npm
  clang libclang-rt-14-dev clang-format
)

missing=()
for pkg in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] && continue
  # A machine whose Node.js comes from elsewhere (NodeSource's nodejs bundles npm and
  # conflicts with Debian's npm package) already has what these two packages give.
  [[ ( "$pkg" == nodejs && -n "$(command -v node)" ) || ( "$pkg" == npm && -n "$(command -v npm)" ) ]] && continue
  missing+=("$pkg")
done

if ((${#missing[@]} == 0)); then
  echo "bootstrap: all ${#packages[@]} packages present"
  exit 0
fi

echo "bootstrap: installing ${missing[*]}"
if [[ $(id -u) -ne 0 ]]; then
  echo "bootstrap: must run as root to install packages" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y "${missing[@]}"
