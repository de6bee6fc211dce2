#!/usr/bin/env bash
# Installs what is missing, fetches the dashboard's npm packages (pinned by frontend/package-lock.json)
# and builds wsmoe into build/. Used by scripts/run.sh, scripts/test.sh and docker/Dockerfile.
#   scripts/build.sh [--test] [extra cmake -D options...]
set -euo pipefail
cd "$(dirname "$0")/.."
install_args=()
if [ "${1:-}" = "--test" ]; then install_args+=(--test); shift; fi
bash scripts/install-deps.sh "${install_args[@]}"
# Chart.js is copied from node_modules into frontend/vendor/ so that the binary embeds it.
(cd frontend && npm ci --no-audit --no-fund --loglevel=error && npm run --silent vendor)
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DWSMOE_WERROR="$werror" "$@"
cmake --build build -j"$(nproc)"
