#!/usr/bin/env bash
# tools/fuzz.sh [SECONDS] [TARGET...]: runs each libFuzzer target (fuzz/) for SECONDS
# (default 60) and fails on any crash, leak, timeout or sanitizer report.
#   * builds build-fuzz/ (clang, -fsanitize=fuzzer,address,undefined) unless
#     TRAJRT_FUZZ_SKIP_BUILD=1 (the `fuzz` CMake target sets it);
#   * seed corpora from ../shared and the converted models, made fresh under
#     build-fuzz/corpus/seeds (fuzz/make_seeds.py); new inputs go to
#     build-fuzz/corpus/<target>, kept between runs;
#   * models: $TRAJRT_FUZZ_MODELS, default build/models (the Release build's; run
#     tools/test.sh or the convert_models test there first).
# A crash leaves its input as build-fuzz/artifacts/<target>/crash-*; replay it with
#   build-fuzz/bin/<target> FILE
# Prints each target's executions, exec/s and coverage, and a summary line.
# TRAJRT_FUZZ_TIMEOUT: seconds of wall clock one input may take (default 25); raise it
# for long runs at low priority on a busy machine, where a starved process hits it.
set -euo pipefail

cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(fuzz_model_load fuzz_model_mutate fuzz_eth_ucy fuzz_json_scene fuzz_online_step fuzz_trajectron_pickle)
build=$(realpath -m "${TRAJRT_FUZZ_BUILD_DIR:-build-fuzz}")
shared=${TRAJRT_SHARED_DIR:-../shared}
export TRAJRT_FUZZ_MODELS=${TRAJRT_FUZZ_MODELS:-$PWD/build/models}
jobs=${TRAJRT_JOBS:-2}

if [[ "${TRAJRT_FUZZ_SKIP_BUILD:-0}" != 1 ]]; then
  cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DTRAJRT_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DTRAJRT_SHARED_DIR="$shared" >/dev/null
  cmake --build "$build" --target trajrt_fuzzers -j"$jobs"
fi
[[ -f "$TRAJRT_FUZZ_MODELS/eth_vel.trajrt" ]] || {
  echo "fuzz.sh: no converted models in $TRAJRT_FUZZ_MODELS (set TRAJRT_FUZZ_MODELS)" >&2; exit 1; }

corpus=$build/corpus
# TRAJRT_FUZZ_REUSE_SEEDS=1 keeps existing seeds (another fuzz.sh may be running on them).
if [[ "${TRAJRT_FUZZ_REUSE_SEEDS:-0}" != 1 || ! -d "$corpus/seeds" ]]; then
  rm -rf "$corpus/seeds"
  /usr/bin/python3 fuzz/make_seeds.py "$corpus/seeds" "$shared" "$TRAJRT_FUZZ_MODELS" >/dev/null
fi
export TRAJRT_FUZZ_JSON_DIR=$corpus/seeds/json_maps
# Leaks are reported at exit and fail the run; UBSan reports abort (-fno-sanitize-recover).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

failed=()
summary=()
for t in "${targets[@]}"; do
  seeds=$corpus/seeds/${t#fuzz_}
  work=$corpus/$t
  artifacts=$build/artifacts/$t
  mkdir -p "$work" "$artifacts"
  log=$build/artifacts/$t.log
  # Model files are ~0.5-1.2 MB: libFuzzer's default max_len is the largest seed.
  extra=()
  [[ $t == fuzz_model_load ]] && extra+=(-rss_limit_mb=4096 -max_len=1500000)
  [[ $t == fuzz_model_mutate ]] && extra+=(-max_len=49)  # byte 0 + 8 edit records of 6 bytes
  printf '\n=== %s for %ss\n' "$t" "$seconds"
  rc=0
  "$build/bin/$t" "$work" "$seeds" -max_total_time="$seconds" -timeout="${TRAJRT_FUZZ_TIMEOUT:-25}" -print_final_stats=1 \
      -artifact_prefix="$artifacts/" "${extra[@]}" >"$log" 2>&1 || rc=$?
  grep -E '^#[0-9]+.*(INITED|DONE)' "$log" | tail -2 || true
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 || true)
  if ((rc != 0)) || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:' "$log"; then
    echo "fuzz.sh: $t FAILED (exit $rc); log $log, inputs in $artifacts/:" >&2
    grep -E 'ERROR|runtime error|SUMMARY' "$log" | head -5 >&2 || true
    failed+=("$t")
  fi
  summary+=("$t: ${execs:-?} runs in ${seconds}s, ${rate:-?} exec/s, ${cov:-cov ?}")
done
printf '\n=== fuzz summary\n'
printf '%s\n' "${summary[@]}"
if ((${#failed[@]})); then
  echo "fuzz.sh: failed: ${failed[*]}" >&2
  exit 1
fi
