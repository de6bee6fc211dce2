#!/usr/bin/env bash
# Checks docker/Dockerfile and docker/compose.yaml without a Docker engine:
# - the build stage is Debian 12 and installs and builds through the README's scripts, portable and without
#   MPI (the image has no mpirun);
# - the runtime stage is Debian 12 slim, installs exactly the Debian packages of the libraries the binary
#   links — those `ldd` names for the binary CI tests, leaving out its MPI libraries and what only they
#   need — copies that binary and the built-in datasets, runs as a non-root user with /data a volume,
#   exposes the port, and its HEALTHCHECK and CMD are commands that binary accepts;
# - the build context leaves out build folders and node_modules (.dockerignore);
# - compose builds that Dockerfile, takes the token from the environment and keeps /data in a named volume.
#   tests/docker/test_dockerfile.sh path/to/wsmoe        (ctest: docker_dockerfile)
set -euo pipefail
binary=$(realpath "${1:?usage: test_dockerfile.sh path/to/wsmoe}")
cd "$(dirname "$0")/../.."
dockerfile=docker/Dockerfile
compose=docker/compose.yaml
passes=0 failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
pass() { echo "ok: $*"; passes=$((passes + 1)); }
expect() {  # expect DESCRIPTION COMMAND...: passes when the command succeeds
  local what=$1; shift
  if "$@" >/dev/null 2>&1; then pass "$what"; else fail "$what"; fi
}

# The instructions, continuation lines joined and comments dropped, one per line.
instructions=$(sed -e '/^[[:space:]]*#/d' "$dockerfile" | sed -e ':a' -e '/\\$/N; s/\\\n[[:space:]]*/ /; ta' | sed -e '/^[[:space:]]*$/d')
# The instructions of the stage named $1.
stage() { awk -v name="$1" 'toupper($1) == "FROM" { inside = (tolower($NF) == name) } inside' <<<"$instructions"; }
build=$(stage build)
runtime=$(stage runtime)
has() { grep -Eq "$2" <<<"$1"; }

# ---- structure ------------------------------------------------------------------
[ "$(grep -Ec '^FROM ' <<<"$instructions")" -eq 2 ] && pass "two stages" || fail "two stages"
has "$build" '^FROM debian:bookworm AS build$' && pass "build stage on debian:bookworm" || fail "build stage on debian:bookworm"
has "$build" '^RUN bash scripts/install-deps.sh' && pass "build installs through scripts/install-deps.sh" \
  || fail "build installs through scripts/install-deps.sh"
has "$build" '^RUN bash scripts/build.sh .*-DWSMOE_NATIVE=OFF' && pass "build through scripts/build.sh, portable" \
  || fail "build through scripts/build.sh with -DWSMOE_NATIVE=OFF"
has "$build" '^RUN bash scripts/build.sh .*-DWSMOE_MPI=OFF' && pass "built without MPI" \
  || fail "build with -DWSMOE_MPI=OFF (the image has no mpirun)"
for ignored in 'build*' '**/node_modules' 'frontend/vendor'; do
  grep -qxF "$ignored" .dockerignore && pass ".dockerignore leaves out $ignored" || fail ".dockerignore must list $ignored"
done
[ "$(grep -E '^FROM ' <<<"$instructions" | tail -1)" = "FROM debian:bookworm-slim AS runtime" ] \
  && pass "the last stage is runtime on debian:bookworm-slim" || fail "the last stage is runtime on debian:bookworm-slim"
has "$runtime" '^COPY --from=build /src/build/wsmoe /usr/local/bin/wsmoe$' && pass "runtime copies the built binary" \
  || fail "runtime copies /src/build/wsmoe"
has "$runtime" '^COPY --from=build /src/datasets /usr/share/wsmoe/datasets$' \
  && has "$runtime" '^ENV WSMOE_DATASET_DIR=/usr/share/wsmoe/datasets$' \
  && pass "runtime has the built-in datasets where WSMOE_DATASET_DIR points" || fail "runtime datasets and WSMOE_DATASET_DIR"
user=$(grep -E '^USER ' <<<"$runtime" | tail -1 | awk '{print $2}')
if [ -n "$user" ] && [ "$user" != root ] && [ "$user" != 0 ] && has "$runtime" "^RUN useradd .* $user( |$)"; then
  pass "runs as the non-root user $user"
else
  fail "runtime needs a USER other than root, created with useradd"
fi
has "$runtime" '^VOLUME /data$' && pass "/data is a volume" || fail "VOLUME /data"
has "$runtime" '^EXPOSE 8080$' && pass "exposes 8080" || fail "EXPOSE 8080"
if grep -q 'WSMOE_TOKEN=' <<<"$(grep -E '^(ENV|ARG) ' <<<"$instructions")"; then
  fail "the token must come from the environment at run time, never from the image"
else
  pass "no token baked into the image"
fi

# ---- every library the binary needs, by the Debian package the runtime stage installs ----
# The image's binary is built without MPI: it links what the binary CI tests links directly (readelf's
# NEEDED) but libmpi*, and whatever those libraries need in turn (ldd of each).
installed=" $(grep -E '^RUN apt-get' <<<"$runtime" | grep -oE 'install [^&]*' | tr -s ' ' | sed -e 's/^install //' \
  | sed -e 's/-y //g; s/-q //g; s/--no-install-recommends //g') "
paths() { ldd "$1" | awk '$2 == "=>" && $3 ~ /^\// { print $3 } $1 ~ /^\// { print $1 }'; }
direct=$(readelf -d "$binary" | sed -n -e 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | grep -v '^libmpi' || true)
libraries=$(
  for name in $direct; do
    library=$(ldd "$binary" | awk -v name="$name" '$1 == name && $3 ~ /^\// { print $3 }')
    [ -n "$library" ] || { echo "unresolved:$name"; continue; }
    echo "$library"
    paths "$library"
  done
  paths "$binary" | grep -F /ld-linux || true
)
libraries=$(sort -u <<<"$libraries")
[ -n "$direct" ] || fail "readelf names no library for $binary"
grep -q '^unresolved:' <<<"$libraries" && fail "ldd cannot resolve $(grep '^unresolved:' <<<"$libraries" | tr '\n' ' ')"
needed_packages=" "
for library in $(grep -v '^unresolved:' <<<"$libraries"); do
  package=""
  real=$(realpath "$library")
  for candidate in "$library" "$real" "/usr$library" "/usr$real" "${library#/usr}" "${real#/usr}"; do
    package=$(dpkg -S "$candidate" 2>/dev/null | head -1 | cut -d: -f1) && [ -n "$package" ] && break
  done
  if [ -z "$package" ]; then
    fail "no Debian package provides $library"
    continue
  fi
  needed_packages+="$package "
  if [[ "$installed" == *" $package "* ]]; then
    pass "$(basename "$library") from $package"
  else
    fail "$(basename "$library") comes from $package, which the runtime stage does not install"
  fi
done
# Slim: nothing else (no MPI, no -dev packages, no tools).
for package in $installed; do
  [[ "$needed_packages" == *" $package "* ]] && pass "the runtime installs $package, which the binary needs" \
    || fail "the runtime installs $package, which no library of the binary comes from"
done

# ---- HEALTHCHECK and CMD are commands the binary accepts ----------------------------
# The words of an exec-form array: ["a", "b"] → a b, one per line.
words() { sed -e 's/^[^[]*\[//' -e 's/\][[:space:]]*$//' <<<"$1" | tr ',' '\n' | sed -e 's/^[[:space:]]*"//' -e 's/"[[:space:]]*$//'; }
mapfile -t entrypoint < <(words "$(grep -E '^ENTRYPOINT ' <<<"$runtime")")
mapfile -t command < <(words "$(grep -E '^CMD ' <<<"$runtime")")
mapfile -t health < <(words "$(grep -E '^HEALTHCHECK ' <<<"$runtime" | sed -e 's/.* CMD //')")
[ "${entrypoint[*]}" = wsmoe ] && pass "the entry point is wsmoe" || fail "ENTRYPOINT [\"wsmoe\"]"
[ "${health[0]:-}" = wsmoe ] && [ "${health[1]:-}" = healthcheck ] && pass "HEALTHCHECK runs wsmoe healthcheck" \
  || fail "HEALTHCHECK CMD [\"wsmoe\", \"healthcheck\", …]"
# Its options must parse: exit 0 or 1 (healthy or not, whatever listens here), never 2 (bad options).
status=0
"$binary" "${health[@]:1}" >/dev/null 2>&1 || status=$?
[ "$status" -eq 1 ] || [ "$status" -eq 0 ] && pass "the HEALTHCHECK command's options parse (exit $status)" \
  || fail "the HEALTHCHECK command exits $status (2: options the binary refuses)"
[ "${command[*]}" = "serve --host 0.0.0.0 --port 8080 --data-dir /data" ] \
  && pass "CMD serves on 0.0.0.0:8080 with the data in /data" || fail "CMD: got '${command[*]}'"
# Without a token the server must refuse 0.0.0.0 with a message saying so (the options themselves parse).
data=$(mktemp -d)
trap 'rm -rf "$data"' EXIT
args=("${command[@]}")
for i in "${!args[@]}"; do [ "${args[$i]}" = /data ] && args[$i]=$data; done
message=$(env -u WSMOE_TOKEN "$binary" "${args[@]}" 2>&1 >/dev/null) && status=0 || status=$?
[ "$status" -eq 2 ] && grep -q 'without a token' <<<"$message" \
  && pass "without WSMOE_TOKEN the CMD refuses to start, saying why" || fail "CMD without a token: exit $status: $message"

# ---- compose ------------------------------------------------------------------------
expect "compose builds docker/Dockerfile from the repository" grep -Eq '^ *dockerfile: docker/Dockerfile$' "$compose"
expect "compose's context is the repository" grep -Eq '^ *context: \.\.$' "$compose"
expect "compose takes WSMOE_TOKEN from the environment" grep -Eq '^ *WSMOE_TOKEN: \$\{WSMOE_TOKEN:\?' "$compose"
expect "compose mounts the named volume wsmoe-data on /data" grep -Eq '^ *- wsmoe-data:/data$' "$compose"
expect "compose declares the volume" grep -Eq '^  wsmoe-data:' "$compose"

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
