#!/usr/bin/env bash
# Installs what is missing, fetches the dashboard's npm packages (pinned by frontend/package-lock.json)
# and builds wsmoe into build/. Used by scripts/run.sh, scripts/test.sh and docker/Dockerfile.
#   scripts/build.sh [--test | --image-build] [extra cmake -D options...]
# --test installs the test suite's packages too; --image-build (docker/Dockerfile) installs only what the image's
# build needs and only the dashboard's run-time npm packages (npm ci --omit=dev: Chart.js, no playwright-core).
set -euo pipefail
cd "$(dirname "$0")/.."
install_args=()
npm_args=()
case "${1:-}" in
  --test) install_args+=(--test); shift ;;
  --image-build) install_args+=(--image-build); npm_args+=(--omit=dev); shift ;;
esac
bash scripts/install-deps.sh "${install_args[@]}"
# Chart.js is copied from node_modules into frontend/vendor/ so that the binary embeds it.
(cd frontend && npm ci --no-audit --no-fund --loglevel=error "${npm_args[@]}" && npm run --silent vendor)
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DWSMOE_WERROR="$werror" "$@"
cmake --build build -j"$(nproc)"
