#!/usr/bin/env bash
# Builds the test suite with clang and sanitizers, without OpenMP (whose runtime the sanitizers cannot
# see), each into a build folder of its own (scripts/sanitized-build.sh), and runs it. Part of
# scripts/test.sh; runs alone too.
#   scripts/test-sanitizers.sh [asan|tsan]...   default: both
#     asan  every test, AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/)
#     tsan  the server's concurrency tests, ThreadSanitizer (build-tsan/)
set -euo pipefail
cd "$(dirname "$0")/.."
stages=("$@")
[ "${#stages[@]}" -eq 0 ] && stages=(asan tsan)

# The server tests whose threads race if anything does: executor, event hub, streams, cancellation, load.
tsan_tests=(server_event_hub server_events server_queue server_cancel server_delete server_flow server_load)

# shellcheck source=scripts/sanitized-build.sh
source scripts/sanitized-build.sh

for stage in "${stages[@]}"; do
  case "$stage" in
    asan)
      configure_asan
      cmake --build build-asan -j"$(nproc)"
      # docker_dockerfile checks the release binary's packaging (its libraries, OpenMP's among them), not code.
      # cli_golden_outputs compares with figures the release build (GCC, -O2) wrote: clang at -O1 rounds
      # differently, and EM carries a last-bit difference into the third digit over a run.
      # cli_run_kill checks that SIGKILL at any moment leaves each output file absent or complete: the
      # write-and-rename protocol, the same in every build; its 17 runs took 300 s here, and cli_run runs the
      # same command (trials, days, snapshots) under the sanitizers.
      ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1 \
      UBSAN_OPTIONS=print_stacktrace=1 \
        ctest --test-dir build-asan --output-on-failure -j"$(nproc)" \
          -E '^(docker_|cli_golden_outputs$|cli_run_kill$)'
      ;;
    tsan)
      configure_sanitized build-tsan thread
      cmake --build build-tsan -j"$(nproc)" --target "${tsan_tests[@]}"
      regex="^($(IFS='|'; echo "${tsan_tests[*]}"))\$"
      TSAN_OPTIONS="second_deadlock_stack=1 suppressions=$PWD/scripts/tsan.supp" ctest --test-dir build-tsan --output-on-failure -R "$regex"
      ;;
    *) echo "test-sanitizers.sh: unknown stage '$stage' (asan or tsan)" >&2; exit 2 ;;
  esac
done
