#!/usr/bin/env bash
# Regenerates the golden files of tests/golden with build/wsmoe, after a change that moves the output of
# `wsmoe run`, `wsmoe sweep` or `wsmoe reproduce` on purpose (tests/cli/test_golden_outputs.cpp compares
# them). Review `git diff tests/golden` before committing: every moved figure needs its reason in the
# commit message (and, for a thesis row, in docs/reproduction.md).
set -euo pipefail
cd "$(dirname "$0")/.."
wsmoe=build/wsmoe
golden=tests/golden
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

rm -rf "$golden/outputs" "$golden/presets"
mkdir -p "$golden/outputs" "$golden/presets"
for config in "$golden"/configs/*.json; do
  "$wsmoe" run --config "$config" --out "$golden/outputs/$(basename "$config" .json)" >/dev/null
done
"$wsmoe" sweep --config "$golden/sweep-base.json" --grid "$golden/sweep-grid.json" --out "$golden/outputs/sweep" >/dev/null
"$wsmoe" reproduce --table all --out "$scratch/reproduce" >"$golden/reproduce.txt"
for preset in "$scratch"/reproduce/table-*/; do
  cp "$preset/config.json" "$golden/presets/$(basename "$preset").json"
done
echo "update-golden.sh: rewrote $golden; review git diff $golden"
