#!/usr/bin/env bash
# Installs what is missing, builds wsmoe and starts the dashboard on http://127.0.0.1:8080
# with the built-in datasets. The README's run command. Extra arguments go to `wsmoe serve`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
exec ./build/wsmoe serve "$@"
