#!/usr/bin/env bash
# Installs what is missing, builds wsmoe and runs every test: the C++ suites (ctest), the Python
# module's (pytest, Debian's python3, against the CLI and a real `wsmoe serve`), the dashboard's unit
# tests and its browser tests against a real `wsmoe serve`; then the suites again under
# AddressSanitizer + UndefinedBehaviorSanitizer and the server's concurrency tests under ThreadSanitizer
# (scripts/test-sanitizers.sh), and the fuzz targets over their corpus and for WSMOE_FUZZ_SECONDS (default
# 60) each (scripts/fuzz.sh). The README's test command; docs/reliability.md describes each stage.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh --test
ctest --test-dir build --output-on-failure
PYTHONPATH="$PWD/build/python" WSMOE_BIN="$PWD/build/wsmoe" /usr/bin/python3 -m pytest -q -p no:cacheprovider python/tests
cd frontend
npm run --silent test:unit
WSMOE_BIN="$PWD/../build/wsmoe" npm run --silent test:e2e
cd ..
bash scripts/test-sanitizers.sh
bash scripts/fuzz.sh "${WSMOE_FUZZ_SECONDS:-60}"
