#!/usr/bin/env bash
# bench/side_by_side.sh [--model eth_vel] [--agents "1 10 50 200"] [--iterations K] [--outputs "modes ml samples"]
#                       [--samples 20] [--build DIR] [--json FILE] [--torch-blas openblas|system]
# One command: trajrt vs ONNX Runtime (gathered, hoisted and plain exports; the table names the
# fastest per agent count) vs PyTorch eager, on the same inputs (trajrt bench --dump-inputs), checked
# against trajrt, as a table and BUILD/side_by_side.json.
# Configures and builds `trajrt` in BUILD (default build/) if missing, installs onnxruntime-node into
# BUILD/ort if missing (tools/ort_install.sh, the version pinned in tools/ort/package-lock.json).
# PyTorch: Debian's torch links libblas.so.3, which is the reference (netlib) BLAS unless OpenBLAS is
# installed system-wide; --torch-blas openblas (default) fetches libopenblas0-pthread with
# `apt-get download` into BUILD/openblas (no system change) and runs torch with it on
# LD_LIBRARY_PATH; the BLAS torch actually loaded is reported either way.
# Timing: K calls for N <= 10 agents, max(10, K*10/N) for more (default K = 200), after a warm-up.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
build=$repo/build
py_args=()
torch_blas=openblas
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build=$(realpath -m "$2"); shift 2 ;;
    --torch-blas) torch_blas=$2; shift 2 ;;
    --model|--agents|--iterations|--outputs|--samples|--json) py_args+=("$1" "$2"); shift 2 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "side_by_side.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
jobs=${TRAJRT_JOBS:-2}
export TRAJRT_SHARED_DIR=${TRAJRT_SHARED_DIR:-$repo/../shared}

if [[ ! -x $build/bin/trajrt || ! -x $build/bin/trajrt-convert ]]; then
  echo "== building trajrt in $build"
  cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" -j"$jobs" --target trajrt >/dev/null
fi
command -v node >/dev/null || { echo "side_by_side.sh: node is required (ONNX Runtime runs under onnxruntime-node)" >&2; exit 1; }
# The pinned onnxruntime-node (tools/ort/package-lock.json) in BUILD/ort, where the
# converter_onnxruntime test finds it too; quick when present.
"$repo/tools/ort_install.sh" "$build"

blas_dir=
if [[ $torch_blas == openblas ]]; then
  blas_dir=$build/openblas/usr/lib/x86_64-linux-gnu/openblas-pthread
  if [[ ! -e $blas_dir/libblas.so.3 ]]; then
    echo "== fetching OpenBLAS for PyTorch into $build/openblas (apt-get download libopenblas0-pthread)"
    mkdir -p "$build/openblas"
    if (cd "$build/openblas" && apt-get download libopenblas0-pthread >/dev/null 2>&1 &&
        dpkg-deb -x libopenblas0-pthread_*.deb .); then :; else
      echo "   (not available: PyTorch runs on the system BLAS)"; blas_dir=
    fi
  fi
elif [[ $torch_blas != system ]]; then
  echo "side_by_side.sh: --torch-blas is openblas or system" >&2; exit 2
fi
[[ -n $blas_dir ]] && export TRAJRT_TORCH_BLAS_DIR=$blas_dir

# Two threads everywhere; the BLAS behind PyTorch reads these at load time.
export OPENBLAS_NUM_THREADS=2 OMP_NUM_THREADS=2 MKL_NUM_THREADS=2
# Debian's OpenBLAS takes Zen 5 for Haswell (AVX2 kernels) unless told its AVX-512 core type.
# A CPU without AVX-512 keeps OpenBLAS's own choice (SkylakeX's kernels would not run there).
if grep -qw avx512f /proc/cpuinfo; then
  export OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-SkylakeX}
fi
export TRAJRT_ORT_DIR=$build/ort
# Only the Python process gets the OpenBLAS path (its trajrt and node children run without it).
[[ -n $blas_dir ]] && export LD_LIBRARY_PATH=$blas_dir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
exec /usr/bin/python3 "$repo/bench/side_by_side.py" --build "$build" "${py_args[@]}"
