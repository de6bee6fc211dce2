#!/usr/bin/env bash
# Installs what is missing, builds wsmoe and runs every test. The README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --test
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DWSMOE_WERROR="$werror"
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure
