#!/usr/bin/env bash
# The project's test command (what CI runs, via .ci/run):
#   1. install missing packages (tools/bootstrap.sh; quick when all are present)
#   2. Release build in build/ and its full ctest
#   3. AddressSanitizer + UBSan build in build-asan/ and its ctest
# Run from anywhere; paths are relative to the repository root.
set -euo pipefail

cd "$(dirname "$0")/.."
jobs=${TRAJRT_JOBS:-2}

step() { printf '\n=== %s\n' "$*"; }

step "bootstrap"
tools/bootstrap.sh

step "Release build (build/)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
step "Release tests"
ctest --test-dir build --output-on-failure -j"$jobs"

step "sanitizer build (build-asan/)"
cmake -S . -B build-asan -DTRAJRT_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build-asan -j"$jobs"
step "sanitizer tests"
# Leak checking stays on; abort on the first report so ctest records a failure.
ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1} \
UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
  ctest --test-dir build-asan --output-on-failure -j"$jobs"

step "all tests passed"
