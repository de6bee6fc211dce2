#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, AddressSanitizer + UndefinedBehaviorSanitizer, no OpenMP)
# in build-asan/ (scripts/sanitized-build.sh), replays the seed corpus fuzz/corpus/<target>/ and then
# fuzzes each target for a bounded time. New inputs go to build-fuzz/corpus-<target>/, crashes to
# build-fuzz/artifacts/, logs to build-fuzz/fuzz-<target>.log.
# Part of scripts/test.sh; runs alone too.
#   scripts/fuzz.sh [seconds per target]     default 60 (0: replay the corpus only)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
targets=(config csv model_json)

# shellcheck source=scripts/sanitized-build.sh
source scripts/sanitized-build.sh
configure_asan
cmake --build build-asan -j"$(nproc)" --target "${targets[@]/#/fuzz_}"

mkdir -p build-fuzz/artifacts
for target in "${targets[@]}"; do
  binary=build-asan/fuzz/fuzz_$target
  echo "fuzz.sh: $target: replaying fuzz/corpus/$target"
  "$binary" -runs=0 "fuzz/corpus/$target" 2>&1 | tail -n 1
  [ "$seconds" -eq 0 ] && continue
  work=build-fuzz/corpus-$target
  mkdir -p "$work"
  echo "fuzz.sh: $target: fuzzing for $seconds s"
  "$binary" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 -dict="fuzz/$target.dict" \
    -artifact_prefix="build-fuzz/artifacts/$target-" -print_final_stats=1 "$work" "fuzz/corpus/$target" \
    >"build-fuzz/fuzz-$target.log" 2>&1 || { tail -n 60 "build-fuzz/fuzz-$target.log"; exit 1; }
  grep -E '^stat::number_of_executed_units|^stat::new_units_added' "build-fuzz/fuzz-$target.log" | tr '\n' ' '
  echo
done
