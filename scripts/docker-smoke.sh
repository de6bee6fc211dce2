#!/usr/bin/env bash
# The Docker image built and run as a user would, where a Docker engine runs (Debian: apt-get install docker.io).
# Not part of CI, which has no engine (tests/docker/test_dockerfile.sh checks the files there without one).
#   scripts/docker-smoke.sh [--keep-image]
# Builds docker/Dockerfile with this checkout's commit, checks that the image refuses to start without a token,
# starts it with a fresh token, a volume of its own and a free loopback port, waits for Docker to call it
# healthy, checks the user (uid and gid 10001) and the commit it reports, runs a 2-trial run over REST,
# downloads its summary.csv, and removes the containers, the volume and (without --keep-image) the image,
# however it ends; Docker's build cache stays for the next build (`docker builder prune` frees it). Every wait
# is bounded. Exit 0 when every step passed, 1 when one failed, 2 when a tool or the engine is missing.
# Written where no Docker engine ran: it has not been run against one yet.
set -euo pipefail
cd "$(dirname "$0")/.."

keep_image=0
for arg in "$@"; do
  case "$arg" in
    --keep-image) keep_image=1 ;;
    *) echo "docker-smoke.sh: unknown option '$arg'" >&2; exit 2 ;;
  esac
done
for tool in docker curl openssl timeout; do
  command -v "$tool" >/dev/null || { echo "docker-smoke.sh: needs $tool" >&2; exit 2; }
done
docker info >/dev/null 2>&1 || { echo "docker-smoke.sh: no Docker engine answers (docker info)" >&2; exit 2; }

step() { echo "docker-smoke: $*"; }
die() { echo "docker-smoke: FAILED: $*" >&2; exit 1; }

name="wsmoe-smoke-$$"
image="$name:latest"
container="$name"
volume="$name"
work=$(mktemp -d)
cleanup() {
  local status=$?
  if [ "$status" -ne 0 ] && docker container inspect "$container" >/dev/null 2>&1; then
    echo "docker-smoke: the container's last log lines:" >&2
    docker logs --tail 20 "$container" >&2 2>&1 || true
  fi
  docker rm -f "$container" "$container-refusal" >/dev/null 2>&1 || true
  docker volume rm -f "$volume" >/dev/null 2>&1 || true
  if [ "$keep_image" -eq 0 ]; then docker image rm -f "$image" >/dev/null 2>&1 || true; fi
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

commit=$(git rev-parse HEAD 2>/dev/null || echo unknown)
if [ -n "$(git status --porcelain 2>/dev/null)" ]; then
  step "note: uncommitted changes are built in, but the image records only the commit $commit"
fi
step "building $image at commit $commit (a few minutes)"
timeout 3600 docker build -f docker/Dockerfile -t "$image" --build-arg WSMOE_COMMIT="$commit" . \
  || die "docker build"
step "image size $(docker image inspect --format '{{.Size}}' "$image" | awk '{ printf "%.0f MB", $1 / 1e6 }')"

step "without a token the container refuses to start"
status=0
refusal=$(timeout 60 docker run --rm --name "$container-refusal" "$image" 2>&1) || status=$?
[ "$status" -eq 2 ] && grep -q 'without a token' <<<"$refusal" || die "without a token: exit $status: $refusal"

token=$(openssl rand -hex 16)
step "starting $container"
WSMOE_TOKEN=$token docker run -d --name "$container" -e WSMOE_TOKEN -p 127.0.0.1::8080 -v "$volume:/data" "$image" \
  >/dev/null
address=$(docker port "$container" 8080/tcp | head -1)
[ -n "$address" ] || die "no host port for 8080"
base="http://$address"

step "waiting for healthy (the first check runs after the image's 30 s interval)"
health=""
for _ in $(seq 120); do
  health=$(docker inspect --format '{{if .State.Health}}{{.State.Health.Status}}{{end}}' "$container")
  [ "$health" = healthy ] && break
  [ "$(docker inspect --format '{{.State.Running}}' "$container")" = true ] || die "the container stopped"
  [ "$health" = unhealthy ] && die "unhealthy: $(docker inspect --format '{{json .State.Health.Log}}' "$container")"
  sleep 1
done
[ "$health" = healthy ] || die "not healthy after 120 s (last: '$health')"

identity=$(timeout 30 docker exec "$container" id)
[[ "$identity" == "uid=10001(wsmoe) gid=10001(wsmoe)"* ]] || die "runs as: $identity"
reported=$(curl -sS --max-time 10 "$base/api/health")
grep -q "\"commit\":\"$commit\"" <<<"$reported" || die "health reports another commit: $reported"
step "healthy at $base as $identity, commit $commit"

auth=(-H "Authorization: Bearer $token")
[ "$(curl -sS --max-time 10 -o /dev/null -w '%{http_code}' "$base/api/runs")" = 401 ] \
  || die "/api/runs answers without the token"
created=$(curl -sS --max-time 10 "${auth[@]}" -H 'Content-Type: application/json' -d '{"trials": 2, "days": 2}' \
  "$base/api/runs")
id=$(sed -n -e 's/.*"id":\([0-9]*\).*/\1/p' <<<"$created")
[ -n "$id" ] || die "POST /api/runs answered: $created"
step "run $id started; waiting for it to finish"
status=""
for _ in $(seq 300); do
  run=$(curl -sS --max-time 10 "${auth[@]}" "$base/api/runs/$id")
  status=$(grep -oE '"status":"(queued|running|finished|failed|cancelled|interrupted)"' <<<"$run" | head -1 \
    | cut -d'"' -f4)
  case "$status" in
    finished) break ;;
    queued | running) sleep 1 ;;
    *) die "run $id ended '$status': $run" ;;
  esac
done
[ "$status" = finished ] || die "run $id not finished after 300 s (last: '$status')"

curl -sS --max-time 30 --fail "${auth[@]}" -o "$work/summary.csv" "$base/api/runs/$id/summary.csv" \
  || die "GET /api/runs/$id/summary.csv"
[ "$(wc -l <"$work/summary.csv")" -ge 2 ] && head -1 "$work/summary.csv" | grep -q 'rmse' \
  || die "summary.csv is not a header and a row: $(head -c 400 "$work/summary.csv")"
step "run $id finished; summary.csv:"
cat "$work/summary.csv"
step "passed; removing the container and the volume $name$([ "$keep_image" -eq 1 ] || echo ", and the image")"
