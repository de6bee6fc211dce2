# Sourced by scripts/test-sanitizers.sh and scripts/fuzz.sh: configures a clang build with sanitizers
# and without OpenMP or MPI (whose runtimes the sanitizers cannot see) or the Python module (which Python
# would load without the sanitizers' runtime), at -O1 with line tables only (-gline-tables-only: the file and
# line of every frame in a sanitizer's report, without the full debug information that made the build slower),
# portable.
#   configure_sanitized <build dir> <sanitizers> [more cmake options...]
# The AddressSanitizer build (build-asan/) also holds the fuzz targets, so that the suite and the
# fuzzers share one instrumented build of the libraries.
configure_sanitized() {
  local dir=$1 sanitizers=$2
  shift 2
  local launcher=()
  command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B "$dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
    -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" \
    -DWSMOE_OPENMP=OFF -DWSMOE_MPI=OFF -DWSMOE_PYTHON=OFF -DWSMOE_NATIVE=OFF -DWSMOE_SANITIZE="$sanitizers" \
    "${launcher[@]}" "$@" \
    >/dev/null
}

# The AddressSanitizer + UndefinedBehaviorSanitizer build, with the libFuzzer targets.
configure_asan() { configure_sanitized build-asan address,undefined -DWSMOE_FUZZ=ON; }
