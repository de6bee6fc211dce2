#!/usr/bin/env bash
# Installs what is missing, builds wsmoe and runs every test: the C++ suites (ctest), the
# dashboard's unit tests and its browser tests against a real `wsmoe serve`. The README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh --test
ctest --test-dir build --output-on-failure
cd frontend
npm run --silent test:unit
WSMOE_BIN="$PWD/../build/wsmoe" npm run --silent test:e2e
