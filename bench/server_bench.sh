#!/usr/bin/env bash
# Server benchmarks on loopback (issue 4): requests per second for GET /api/runs/{id} with wrk, and
# 50 concurrent event streams on a running run, checking that every client receives every curve point.
#   bench/server_bench.sh [path/to/wsmoe]     (needs wrk and curl: apt-get install -y wrk curl)
# Bounded: wrk runs 10 s; the streams follow one run to its end (a few seconds) with a 120 s cap.
set -euo pipefail
bin=${1:-$(dirname "$0")/../build/wsmoe}
port=${PORT:-18931}
streams=${STREAMS:-50}
api=http://127.0.0.1:$port/api
data=$(mktemp -d)
"$bin" serve --port "$port" --data-dir "$data" >"$data/serve.log" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null; wait $server 2>/dev/null; rm -rf "$data"' EXIT
for _ in $(seq 50); do curl -sf "$api/health" >/dev/null && break; sleep 0.1; done

json_field() { python3 -c "import json,sys; print(json.load(sys.stdin)$1)"; }
wait_finished() {
  for _ in $(seq 1200); do
    status=$(curl -sf "$api/runs/$1" | json_field '["status"]')
    [ "$status" = finished ] && return 0
    sleep 0.1
  done
  echo "run $1 did not finish" >&2; return 1
}

echo "== GET /api/runs/{id} (finished run), wrk 2 threads, 50 connections, 10 s"
id=$(curl -sf -X POST "$api/runs" -H 'Content-Type: application/json' -d '{"trials":2,"days":2}' | json_field '["id"]')
wait_finished "$id"
wrk -t2 -c50 -d10s "$api/runs/$id" | sed 's/^/  /'

echo "== $streams concurrent event streams on one running run"
id=$(curl -sf -X POST "$api/runs" -H 'Content-Type: application/json' \
       -d '{"trials":4,"days":10,"optimization":{"iterations":200}}' | json_field '["id"]')
for i in $(seq "$streams"); do
  curl -sN --max-time 120 "$api/runs/$id/events" >"$data/stream-$i.txt" 2>/dev/null &
done
wait_finished "$id"
sleep 1
wait $(jobs -p | grep -v "^$server\$") 2>/dev/null || true
expected=$(curl -sf "$api/runs/$id/curves.csv" | tail -n +2 | wc -l)
complete=0
for i in $(seq "$streams"); do
  got=$(grep -c '^event: curve' "$data/stream-$i.txt" || true)
  [ "$got" -eq "$expected" ] && complete=$((complete + 1))
done
echo "  curve points in the run: $expected; clients that received all of them: $complete of $streams"
