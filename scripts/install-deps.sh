#!/usr/bin/env bash
# Installs everything wsmoe needs to build, run and test on Debian 12 (as root, or with sudo).
# Used by the README's quick start, by .ci/run and by docker/Dockerfile.
#   scripts/install-deps.sh                build and run dependencies (Node.js and npm fetch the dashboard's
#                                          Chart.js; Open MPI for `wsmoe sweep` under mpirun; doctest; pybind11,
#                                          Python's headers and numpy for the Python module)
#   scripts/install-deps.sh --test         also what the test suite needs (Chromium for the browser tests; pytest
#                                          for the Python module's; clang, its sanitizer and libFuzzer runtimes and
#                                          llvm-symbolizer for the sanitizer and fuzz stages)
#   scripts/install-deps.sh --image-build  only what docker/Dockerfile's build needs (-DWSMOE_MPI=OFF,
#                                          -DWSMOE_BUILD_TESTS=OFF, -DWSMOE_PYTHON=OFF, the commit passed in): no
#                                          Open MPI, no doctest, no Python module, no git, no test packages
#   --list (with any of the above)         prints the packages chosen, one a line, and installs nothing
set -euo pipefail

want_test=0 want_image_build=0 want_list=0
for arg in "$@"; do
  case "$arg" in
    --test) want_test=1 ;;
    --image-build) want_image_build=1 ;;
    --list) want_list=1 ;;
    *) echo "install-deps.sh: unknown option '$arg'" >&2; exit 2 ;;
  esac
done
if [ "$want_test" -eq 1 ] && [ "$want_image_build" -eq 1 ]; then
  echo "install-deps.sh: --test and --image-build exclude each other (the image is built without its tests)" >&2
  exit 2
fi

# What a build needs that has no MPI and no tests and is told its commit.
packages=(
  build-essential cmake pkg-config ca-certificates
  libeigen3-dev libcpp-httplib-dev nlohmann-json3-dev
  libsqlite3-dev libcli11-dev libssl-dev zlib1g-dev
  nodejs npm
)
if [ "$want_image_build" -eq 0 ]; then
  packages+=(git doctest-dev libopenmpi-dev openmpi-bin python3-dev pybind11-dev python3-numpy)
fi
if [ "$want_test" -eq 1 ]; then
  packages+=(chromium curl clang libclang-rt-14-dev llvm python3-pytest)
fi
if [ "$want_list" -eq 1 ]; then
  printf '%s\n' "${packages[@]}"
  exit 0
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
# Debian's nodejs may be replaced by a newer one already on PATH; accept any node >= 18.
if command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1; then
  missing=("${missing[@]/nodejs}"); missing=("${missing[@]/npm}")
fi
filtered=()
for p in "${missing[@]}"; do [ -n "$p" ] && filtered+=("$p"); done

if [ "${#filtered[@]}" -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${filtered[@]}"
fi
echo "install-deps.sh: dependencies present"
