#!/usr/bin/env bash
# The project's test command (what CI runs, via .ci/run):
#   1. install missing packages (tools/bootstrap.sh; quick when all are present)
#   2. Release build in build/, onnxruntime-node into build/ort (tools/ort_install.sh; quick
#      when present) so the converter_onnxruntime test runs, and the full ctest
#   3. install into a temporary prefix; check it holds the API only (no flatbuffers in
#      include/, no internal header, libtrajrt.so exports no FlatBuffers, nlohmann, xsimd
#      or Eigen symbol); build and run examples/cpp_consumer (also with only -I<prefix>/include)
#      and examples/c_consumer against it; check pkg-config trajrt
#   4. AddressSanitizer + UBSan build in build-asan/ (no benchmarks) and its ctest (without
#      the labels long, converter and lint)
#   5. ThreadSanitizer build of the threaded tests in build-tsan/ (only those targets)
#   6. libFuzzer targets (clang, build-fuzz/), each run TRAJRT_FUZZ_SECONDS (default 30 s);
#      any crash, leak or sanitizer report fails (tools/fuzz.sh, docs/robustness.md)
# Run from anywhere; paths are relative to the repository root.
set -euo pipefail

cd "$(dirname "$0")/.."
jobs=${TRAJRT_JOBS:-2}

# Each step's heading says how long the run has taken so far (what to trim when CI grows).
step() { printf '\n=== %s  [%dm%02ds]\n' "$*" $((SECONDS / 60)) $((SECONDS % 60)); }

step "bootstrap"
tools/bootstrap.sh

step "Release build (build/)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
tools/ort_install.sh build
step "Release tests"
ctest --test-dir build --output-on-failure -j"$jobs"

step "install + example consumers"
prefix=$(mktemp -d /tmp/trajrt-install.XXXXXX)
trap 'rm -rf "$prefix"' EXIT
cmake --install build --prefix "$prefix" >/dev/null
# The installed headers are the API only: nothing flatc generated, no graph internals,
# no third-party header; libtrajrt.so exports only what TRAJRT_API marks.
if grep -rIil flatbuffers "$prefix/include"; then
  echo "installed headers mention flatbuffers" >&2; exit 1
fi
for internal in trajrt_generated model_graph model_file arena_planner graph_rewrites scene_inputs inspect; do
  [[ ! -e "$prefix/include/trajrt/$internal.h" ]] || { echo "internal header $internal.h installed" >&2; exit 1; }
done
if nm -D --defined-only -C "$prefix/lib/libtrajrt.so" | grep -Ei 'flatbuffers|nlohmann|xsimd|Eigen'; then
  echo "libtrajrt.so exports third-party symbols" >&2; exit 1
fi
if nm -D --defined-only -C "$prefix/lib/libtrajrt.so" | grep -E '::Impl\b'; then
  echo "libtrajrt.so exports a public class's private Impl (TRAJRT_HIDDEN, export.h)" >&2; exit 1
fi
echo "libtrajrt.so exports $(nm -D --defined-only "$prefix/lib/libtrajrt.so" | wc -l) symbols"
# A C++ consumer with only trajrt's include directory on its path.
c++ -std=c++17 -I"$prefix/include" -o "$prefix/cpp_consumer_bare" examples/cpp_consumer/main.cpp \
    -L"$prefix/lib" -ltrajrt -lpthread
LD_LIBRARY_PATH="$prefix/lib" "$prefix/cpp_consumer_bare" build/models/eth_vel.trajrt >/dev/null
for example in cpp_consumer c_consumer; do
  cmake -S "examples/$example" -B "$prefix/build-$example" -DCMAKE_PREFIX_PATH="$prefix" \
        -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$prefix/build-$example" -j"$jobs" >/dev/null
  "$prefix/build-$example/$example" build/models/eth_vel.trajrt
done
# The C consumer once more against the static library.
cmake -S examples/c_consumer -B "$prefix/build-c_static" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_BUILD_TYPE=Release -DTRAJRT_USE_STATIC_LIBS=ON >/dev/null
cmake --build "$prefix/build-c_static" -j"$jobs" >/dev/null
"$prefix/build-c_static/c_consumer" build/models/eth_vel.trajrt >/dev/null
flags=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs trajrt)
echo "pkg-config --cflags --libs trajrt: $flags"
[[ "$flags" == *-ltrajrt* && "$flags" == *-I* ]]
# shellcheck disable=SC2086  # $flags is a list of words
cc -std=c99 -o "$prefix/c_consumer_pc" examples/c_consumer/main.c $flags -lm
LD_LIBRARY_PATH="$prefix/lib" "$prefix/c_consumer_pc" build/models/eth_vel.trajrt >/dev/null
"$prefix/bin/trajrt" --help >/dev/null
"$prefix/bin/trajrt-convert" --help >/dev/null
# The Python package from the prefix (P/lib/python3/dist-packages), with its converter.
PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 - build/models/eth_vel.trajrt "$prefix" <<'PY'
import os, sys
import trajrt
assert trajrt.__file__.startswith(sys.argv[2]), trajrt.__file__
model = trajrt.Model.load(sys.argv[1])
track = [[0.1 * i, 0.0, 0.25, 0.0, 0.0, 0.0] for i in range(8)]
out = trajrt.Predictor(model).predict([("ped", "PEDESTRIAN", 0, track)], 7, all_modes=True, dt=model.dt)
assert out.ml.shape == (1, 12, 2) and out.modes.shape[:2] == (1, out.num_modes)
assert any(os.path.isdir(os.path.join(p, "trajrt_convert")) for p in trajrt._converter_pythonpath())
print("python: trajrt from", os.path.dirname(trajrt.__file__))
PY

step "sanitizer build (build-asan/)"
# -g1: line tables only (file:line in every report, no variable info). A test TU compiles in about
# 27 % less time than with RelWithDebInfo's -g, and this build is CI's longest step.
sanitizer_build_flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DTRAJRT_BUILD_BENCH=OFF
                       "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG")
cmake -S . -B build-asan -DTRAJRT_SANITIZE=ON "${sanitizer_build_flags[@]}"
cmake --build build-asan -j"$jobs"
# The ONNX Runtime test looks in build-asan/ort: the Release stage's install (no second one).
[[ -e build-asan/ort ]] || ln -sfn "$PWD/build/ort" build-asan/ort
step "sanitizer tests"
# Leak checking stays on; abort on the first report so ctest records a failure.
# -LE: the tests labelled unit_long (the univ, zara1 and zara2 ML table checks, the whole-scene
# window streams, the zero-allocation stream: ~60 CPU-minutes under ASan, the same code as the
# shorter tests it does run) and cli_long (the hotel evaluation through the CLI; the eth one
# runs), the Python converter tests (label converter: Python, and the trajrt
# commands they call run in the C++ tests here too) and the format check run in the Release stage
# only. convert_models still runs: ctest adds a fixture's setup test to the tests that need it.
# The golden files run on one kernel path here, the fastest this CPU has (tests/golden_suite.cmake):
# avx512, and on a CPU without AVX-512 (whose avx512 tests skip) avx2.
sanitizer_exclude='long|converter|lint'
grep -qw avx512f /proc/cpuinfo && sanitizer_exclude+='|golden_avx2'
ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1} \
UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
  ctest --test-dir build-asan --output-on-failure -j"$jobs" -LE "$sanitizer_exclude"

step "ThreadSanitizer build of the threaded tests (build-tsan/)"
cmake -S . -B build-tsan -DTRAJRT_SANITIZE_THREAD=ON "${sanitizer_build_flags[@]}" >/dev/null
tsan_tests=(prediction_outputs_test no_allocation_test threads_stress_test determinism_test online_predictor_test
            worker_pool_test)
cmake --build build-tsan -j"$jobs" --target "${tsan_tests[@]}"
# The models the Release tests converted (no second conversion).
[[ -e build-tsan/models && ! -L build-tsan/models ]] || ln -sfn "$PWD/build/models" build-tsan/models
step "ThreadSanitizer tests"
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:second_deadlock_stack=1}
build-tsan/bin/prediction_outputs_test --gtest_filter='Threads*' --gtest_brief=1
build-tsan/bin/no_allocation_test --gtest_brief=1
build-tsan/bin/threads_stress_test --gtest_brief=1
build-tsan/bin/worker_pool_test --gtest_brief=1
build-tsan/bin/determinism_test --gtest_filter='Determinism.TwoPredictors*' --gtest_brief=1
build-tsan/bin/online_predictor_test --gtest_filter='OnlinePredictor.TwoThreads*' --gtest_brief=1

step "fuzz targets (build-fuzz/, ${TRAJRT_FUZZ_SECONDS:-30} s each)"
TRAJRT_FUZZ_MODELS="$PWD/build/models" tools/fuzz.sh "${TRAJRT_FUZZ_SECONDS:-30}"

step "all tests passed"
