#!/usr/bin/env bash
# Checks docker/Dockerfile and docker/compose.yaml without a Docker engine (scripts/docker-smoke.sh builds and
# runs the image where there is one):
# - the build stage is Debian 12 and installs and builds through the README's scripts, portable and without
#   MPI (the image has no mpirun), with their --image-build option: no Open MPI, doctest or test packages
#   (install-deps.sh --list says which), and npm's run-time packages only (build.sh run against stubs);
# - the commit reaches CMake: the build refuses to go on without one (its RUN run against stubs), compose
#   and the README's commands pass it;
# - every RUN that installs Debian packages removes apt's lists and caches itself;
# - the runtime stage is Debian 12 slim, installs exactly the Debian packages of the libraries the binary
#   links — those `ldd` names for the binary CI tests, leaving out its MPI libraries and what only they
#   need — copies that binary, its variants and the built-in datasets, runs as a non-root user of uid and gid 10001 with
#   /data a volume, exposes the port, and its HEALTHCHECK and CMD are commands that binary accepts;
# - CMD and HEALTHCHECK both take the address from WSMOE_HOST / WSMOE_PORT: the CMD run here with the image's
#   ENV but another port is healthy by the HEALTHCHECK's command with that ENV;
# - the build context leaves out build folders and node_modules (.dockerignore);
# - compose builds that Dockerfile, takes the token from the environment, gives the container its port and
#   keeps /data in the volume wsmoe-data, the one the README's `docker run` mounts.
#   tests/docker/test_dockerfile.sh path/to/wsmoe        (ctest: docker_dockerfile)
set -euo pipefail
binary=$(realpath "${1:?usage: test_dockerfile.sh path/to/wsmoe}")
cd "$(dirname "$0")/../.."
dockerfile=docker/Dockerfile
compose=docker/compose.yaml
# Scratch space (stubs, a data folder) and the server the CMD check starts, removed however the test ends.
scratch=$(mktemp -d)
server=""
cleanup() {
  if [ -n "$server" ]; then kill "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true; fi
  rm -rf "$scratch"
}
trap cleanup EXIT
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
has "$build" '^RUN bash scripts/install-deps.sh --image-build( |$)' \
  && has "$build" '^RUN bash scripts/build.sh --image-build ' \
  && pass "the build stage installs and builds with --image-build" || fail "install-deps.sh and build.sh need --image-build"
[ "$(grep -E '^RUN ' <<<"$build" | grep -Ec 'apt-get install|install-deps.sh')" -eq 1 ] \
  && pass "the build stage installs through install-deps.sh only" || fail "the build stage installs other packages"
for ignored in 'build*' '**/node_modules' 'frontend/vendor'; do
  grep -qxF "$ignored" .dockerignore && pass ".dockerignore leaves out $ignored" || fail ".dockerignore must list $ignored"
done
[ "$(grep -E '^FROM ' <<<"$instructions" | tail -1)" = "FROM debian:bookworm-slim AS runtime" ] \
  && pass "the last stage is runtime on debian:bookworm-slim" || fail "the last stage is runtime on debian:bookworm-slim"
has "$runtime" '^COPY --from=build /src/build/wsmoe /src/build/wsmoe-x86-64-v3 /src/build/wsmoe-x86-64-v4 /usr/local/bin/$' \
  && pass "runtime copies the built binary and its x86-64-v3 and -v4 variants, side by side" \
  || fail "runtime copies /src/build/wsmoe and /src/build/wsmoe-x86-64-v{3,4} into one folder"
has "$runtime" '^COPY --from=build /src/datasets /usr/share/wsmoe/datasets$' \
  && has "$runtime" '^ENV WSMOE_DATASET_DIR=/usr/share/wsmoe/datasets$' \
  && pass "runtime has the built-in datasets where WSMOE_DATASET_DIR points" || fail "runtime datasets and WSMOE_DATASET_DIR"
user=$(grep -E '^USER ' <<<"$runtime" | tail -1 | awk '{print $2}')
if [ -n "$user" ] && [ "$user" != root ] && [ "$user" != 0 ] && has "$runtime" "^RUN useradd .* $user( |$)"; then
  pass "runs as the non-root user $user"
else
  fail "runtime needs a USER other than root, created with useradd"
fi
# uid and gid 10001, for volume permissions set by number: a regular account made with its group (useradd
# --system warns above SYS_UID_MAX, and --user-group with it picks a system gid).
option_value() { awk -v name="$2" '{ for (i = 1; i < NF; i++) if ($i == name) print $(i + 1) }' <<<"$1"; }
groupadd=$(grep -E '^RUN groupadd ' <<<"$runtime" | sed -e 's/ && .*//' || true)
useradd=$(grep -E '^RUN useradd ' <<<"$runtime" | sed -e 's/ && .*//' || true)
[ "$(option_value "$groupadd" --gid)" = 10001 ] && [ "$(awk '{ print $NF }' <<<"$groupadd")" = "$user" ] \
  && pass "the group $user has gid 10001" || fail "RUN groupadd --gid 10001 $user (got: $groupadd)"
[ "$(option_value "$useradd" --uid)" = 10001 ] && [[ "$(option_value "$useradd" --gid)" =~ ^(10001|$user)$ ]] \
  && pass "the user $user has uid 10001 and gid 10001" || fail "useradd --uid 10001 --gid 10001 (got: $useradd)"
if grep -Eq -- ' (--system|-r|--user-group|-U)( |$)' <<<"$groupadd $useradd"; then
  fail "no --system or --user-group: they pick system ids (got: $groupadd; $useradd)"
else
  pass "a regular account, ids chosen explicitly"
fi
has "$runtime" "chown (10001:10001|$user:$user) /data( |$)" && pass "/data belongs to 10001:10001" \
  || fail "chown 10001:10001 /data"
has "$runtime" '^VOLUME /data$' && pass "/data is a volume" || fail "VOLUME /data"
has "$runtime" '^EXPOSE 8080$' && pass "exposes 8080" || fail "EXPOSE 8080"
if grep -q 'WSMOE_TOKEN=' <<<"$(grep -E '^(ENV|ARG) ' <<<"$instructions")"; then
  fail "the token must come from the environment at run time, never from the image"
else
  pass "no token baked into the image"
fi

# ---- no layer keeps apt's lists and caches --------------------------------------------
# The RUN that installs cleans up after itself: a later RUN cannot shrink the layer, and the base image's
# apt hook that does it (docker-clean) is not everywhere.
while IFS= read -r run; do
  has "$run" '(apt-get install|install-deps.sh).* && apt-get clean( |$)' \
    && has "$run" '(apt-get install|install-deps.sh).* && rm -rf /var/lib/apt/lists/\*( |$)' \
    && pass "cleans up apt in the RUN that installs: ${run:0:60}…" \
    || fail "apt-get clean && rm -rf /var/lib/apt/lists/* in the same RUN: $run"
done < <(grep -E '^RUN .*(apt-get install|install-deps.sh)' <<<"$instructions")

# ---- the build stage installs what the image's build needs, nothing more ----------------
image_build_packages=$(bash scripts/install-deps.sh --image-build --list || true)
default_packages=$(bash scripts/install-deps.sh --list || true)
unwanted=$(grep -E 'mpi|doctest|chromium|clang|llvm|pybind11|python3|^curl$|^git$' <<<"$image_build_packages" || true)
[ -n "$image_build_packages" ] && [ -z "$unwanted" ] \
  && pass "install-deps.sh --image-build: no Open MPI, doctest, Python module, git or test packages" \
  || fail "install-deps.sh --image-build installs $(tr '\n' ' ' <<<"$unwanted")"
extra=$(comm -23 <(sort <<<"$image_build_packages") <(sort <<<"$default_packages"))
[ -z "$extra" ] && pass "install-deps.sh --image-build is a part of the default" \
  || fail "install-deps.sh --image-build installs what the default does not: $extra"
for package in libopenmpi-dev openmpi-bin doctest-dev git; do
  grep -qxF "$package" <<<"$default_packages" && pass "install-deps.sh still installs $package by default" \
    || fail "install-deps.sh without options lost $package"
done
# build.sh run against stubs of install-deps.sh, npm and cmake: what it asks of them.
stubs=$scratch/stubs
stub_run() {  # stub_run BUILD.SH-OPTIONS...: build.sh's calls, one a line
  rm -rf "$stubs/tree" && mkdir -p "$stubs/tree/scripts" "$stubs/tree/frontend" "$stubs/tree/bin"
  cp scripts/build.sh "$stubs/tree/scripts/"
  printf '#!/bin/sh\necho "install-deps.sh $*" >>"%s/tree/calls"\n' "$stubs" >"$stubs/tree/scripts/install-deps.sh"
  for tool in npm cmake; do
    printf '#!/bin/sh\necho "%s $*" >>"%s/tree/calls"\n' "$tool" "$stubs" >"$stubs/tree/bin/$tool"
    chmod +x "$stubs/tree/bin/$tool"
  done
  PATH="$stubs/tree/bin:$PATH" bash "$stubs/tree/scripts/build.sh" "$@" >/dev/null && cat "$stubs/tree/calls"
}
calls=$(stub_run --image-build -DWSMOE_STUB=1 || true)
has "$calls" '^install-deps.sh --image-build$' && has "$calls" '^npm ci .*--omit=dev' \
  && has "$calls" '^npm run --silent vendor$' && has "$calls" '^cmake -S \. -B build .*-DWSMOE_STUB=1$' \
  && pass "build.sh --image-build: install-deps.sh --image-build, npm ci --omit=dev, the cmake options" \
  || fail "build.sh --image-build called: $calls"
calls=$(stub_run -DWSMOE_STUB=1 || true)
has "$calls" '^install-deps.sh $' && has "$calls" '^npm ci ' && ! has "$calls" 'omit' \
  && pass "build.sh without options: all dependencies, npm's dev packages too" || fail "build.sh called: $calls"
# npm ci --omit=dev keeps what `npm run vendor` copies (Chart.js) and leaves out playwright-core.
node -e 'const p = require(process.argv[1]).packages;
         process.exit(!p["node_modules/chart.js"].dev && p["node_modules/playwright-core"].dev ? 0 : 1)' \
  "$PWD/frontend/package-lock.json" \
  && pass "the lock file: chart.js a run-time package, playwright-core a dev one" \
  || fail "frontend/package-lock.json: chart.js must not be dev, playwright-core must be"

# ---- the commit config.json records reaches CMake ---------------------------------------
# The build stage's RUNs after `ARG WSMOE_COMMIT` (Docker hands ARGs to RUN through the environment), run in
# order against stubs of build.sh and the built binary.
has "$build" '^ARG WSMOE_COMMIT$' && pass "WSMOE_COMMIT has no default (unknown was one)" \
  || fail "ARG WSMOE_COMMIT without a default"
mapfile -t commit_runs < <(sed -n -e '/^ARG WSMOE_COMMIT/,$ p' <<<"$build" | sed -n -e 's/^RUN //p')
build_stage_with() {  # build_stage_with COMMIT: 0 when the RUNs pass; build.sh's options in $stubs/tree/calls
  rm -rf "$stubs/tree" && mkdir -p "$stubs/tree/scripts" "$stubs/tree/build"
  printf '#!/bin/sh\necho "$*" >"%s/tree/calls"\n' "$stubs" >"$stubs/tree/scripts/build.sh"
  printf '#!/bin/sh\n' >"$stubs/tree/build/wsmoe" && chmod +x "$stubs/tree/build/wsmoe"
  for run in "${commit_runs[@]}"; do
    (cd "$stubs/tree" && WSMOE_COMMIT="$1" sh -c "$run") 2>"$stubs/err" || return 1
  done
}
build_stage_with 0123abc \
  && has "$(cat "$stubs/tree/calls")" '(^| )--image-build .*-DWSMOE_GIT_COMMIT=0123abc( |$)' \
  && pass "the build passes WSMOE_COMMIT to CMake as WSMOE_GIT_COMMIT" || fail "WSMOE_COMMIT=0123abc did not reach CMake"
if ! build_stage_with "" && [ ! -e "$stubs/tree/calls" ] && grep -q -- '--build-arg WSMOE_COMMIT=' "$stubs/err"
then
  pass "without WSMOE_COMMIT the build stops before building, saying how to pass it"
else
  fail "the build must refuse an empty WSMOE_COMMIT: $(cat "$stubs/err")"
fi
# Compose passes it without a default, and every documented command that builds the image gives it.
expect "compose passes WSMOE_COMMIT without a default" \
  grep -Eq '^ *WSMOE_COMMIT: "?\$\{WSMOE_COMMIT(:?-|:\?.*)?\}"?$' "$compose"
while IFS= read -r line; do
  [[ "$line" == *WSMOE_COMMIT=* ]] && pass "gives the commit: ${line:0:70}…" || fail "builds without WSMOE_COMMIT: $line"
done < <(grep -hE 'docker build |docker compose .*--build' README.md docs/*.md docker/*)

# ---- every library the binary needs, by the Debian package the runtime stage installs ----
# The image's binary is built without MPI: it links what the binary CI tests links directly (readelf's
# NEEDED) but libmpi*, and whatever those libraries need in turn (ldd of each).
installed=" $(grep -E '^RUN apt-get' <<<"$runtime" | grep -oE 'install [^&]*' | tr -s ' ' | sed -e 's/^install //' \
  | sed -e 's/-y //g; s/-q //g; s/--no-install-recommends //g') "
paths() { ldd "$1" | awk '$2 == "=>" && $3 ~ /^\// { print $3 } $1 ~ /^\// { print $1 }'; }
direct=$(readelf -d "$binary" | sed -n -e 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | grep -v '^libmpi' || true)
libraries=$(
  for name in $direct; do
    # "name => /path (address)", or "/path/name (address)" for the dynamic loader, which position-independent
    # code with thread-local variables names directly.
    library=$(ldd "$binary" | awk -v name="$name" '$1 == name && $3 ~ /^\// { print $3 }
      $1 ~ /^\// && substr($1, length($1) - length(name)) == "/" name { print $1 }')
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
# The variables the image sets (ENV K=V …), as `env` arguments; its datasets where the COPY takes them from.
image_env=()
for assignment in $(grep -E '^ENV ' <<<"$runtime" | sed -e 's/^ENV //' || true); do
  [[ "$assignment" == *=* ]] || fail "ENV needs the K=V form: $assignment"
  image_env+=("$assignment")
done
image_env+=(WSMOE_DATASET_DIR="$PWD/datasets")
image_value() { { grep -E '^ENV ' <<<"$runtime" || true; } | tr ' ' '\n' | sed -n -e "s/^$1=//p" | tail -1; }
exposed=$(grep -E '^EXPOSE ' <<<"$runtime" | awk '{print $2}' || true)
[ "${command[*]}" = "serve --data-dir /data" ] && [ "$(image_value WSMOE_HOST)" = 0.0.0.0 ] \
  && [ "$(image_value WSMOE_PORT)" = 8080 ] && [ "$exposed" = 8080 ] \
  && pass "CMD serves on 0.0.0.0:8080 (WSMOE_HOST and WSMOE_PORT) with the data in /data" \
  || fail "CMD: got '${command[*]}', WSMOE_HOST=$(image_value WSMOE_HOST), WSMOE_PORT=$(image_value WSMOE_PORT)"
# Neither names the address itself: both follow the variables, so the check asks where the server listens.
if grep -Eq -- '--(host|port)' <<<"${command[*]} ${health[*]}"; then
  fail "CMD and HEALTHCHECK must take the address from WSMOE_HOST / WSMOE_PORT, not --host / --port"
else
  pass "CMD and HEALTHCHECK take the address from WSMOE_HOST / WSMOE_PORT"
fi
data=$scratch/data
mkdir -p "$data"
args=("${command[@]}")
for i in "${!args[@]}"; do [ "${args[$i]}" = /data ] && args[$i]=$data; done
# Without a token the server must refuse 0.0.0.0 with a message saying so (the options themselves parse).
message=$(env -u WSMOE_TOKEN "${image_env[@]}" timeout 20 "$binary" "${args[@]}" 2>&1 >/dev/null) && status=0 \
  || status=$?
[ "$status" -eq 2 ] && grep -q 'without a token' <<<"$message" \
  && pass "without WSMOE_TOKEN the CMD refuses to start, saying why" || fail "CMD without a token: exit $status: $message"
# A container given another port (docker run -e WSMOE_PORT=…): the CMD listens there and the HEALTHCHECK
# command asks there.
free_port() {  # with Node.js, which the build needs anyway
  node -e 'const s = require("net").createServer();
           s.listen(0, "0.0.0.0", () => { console.log(s.address().port); s.close(); })'
}
port=$(free_port)
container_env=("${image_env[@]}" WSMOE_PORT="$port" WSMOE_TOKEN=docker-test-token)
env "${container_env[@]}" timeout 60 "$binary" "${args[@]}" >"$data/serve.out" 2>&1 &
server=$!
healthy=0
for _ in $(seq 100); do
  if env "${container_env[@]}" "$binary" "${health[@]:1}" >/dev/null 2>&1; then healthy=1; break; fi
  kill -0 "$server" 2>/dev/null || break
  sleep 0.1
done
[ "$healthy" -eq 1 ] && grep -q "listening on http://0.0.0.0:$port/" "$data/serve.out" \
  && pass "with WSMOE_PORT=$port the CMD listens on 0.0.0.0:$port and the HEALTHCHECK finds it healthy" \
  || fail "with WSMOE_PORT=$port: healthy=$healthy, serve said: $(cat "$data/serve.out")"
status=0
env "${container_env[@]}" WSMOE_PORT="$(free_port)" "$binary" "${health[@]:1}" >/dev/null 2>&1 || status=$?
[ "$status" -eq 1 ] && pass "the HEALTHCHECK asks the port WSMOE_PORT names (another: unhealthy)" \
  || fail "the HEALTHCHECK with another WSMOE_PORT exits $status"
kill -TERM "$server" 2>/dev/null || true
status=0
wait "$server" || status=$?
server=""
[ "$status" -eq 0 ] && pass "the CMD stops on SIGTERM with status 0" || fail "the CMD exits $status on SIGTERM"

# ---- compose ------------------------------------------------------------------------
expect "compose builds docker/Dockerfile from the repository" grep -Eq '^ *dockerfile: docker/Dockerfile$' "$compose"
expect "compose's context is the repository" grep -Eq '^ *context: \.\.$' "$compose"
expect "compose takes WSMOE_TOKEN from the environment" grep -Eq '^ *WSMOE_TOKEN: \$\{WSMOE_TOKEN:\?' "$compose"
expect "compose mounts the named volume wsmoe-data on /data" grep -Eq '^ *- wsmoe-data:/data$' "$compose"
expect "compose declares the volume" grep -Eq '^  wsmoe-data:' "$compose"
# Its name, else compose prefixes its project's (docker_wsmoe-data), which `docker run -v wsmoe-data` does not see.
volume_name=$(awk '/^[^ #]/ { top = ($0 ~ /^volumes:/) } top && /^  [^ ]/ { ours = ($0 ~ /^  wsmoe-data:/) }
                   top && ours && /^    name:/ { print $2 }' "$compose")
[ "$volume_name" = wsmoe-data ] && pass "compose's volume is named wsmoe-data, whatever the project" \
  || fail "compose's volume wsmoe-data needs 'name: wsmoe-data' (got '$volume_name')"
expect "the README's docker run mounts that volume" grep -Eq 'docker run .*-v wsmoe-data:/data( |$)' README.md
# One WSMOE_PORT for the host's port, the container's and its health check's.
port_default=$(sed -n -e 's/^ *WSMOE_PORT: \${WSMOE_PORT:-\([0-9]*\)}$/\1/p' "$compose")
[ -n "$port_default" ] && [ "$port_default" = "$(image_value WSMOE_PORT)" ] \
  && pass "compose gives the container WSMOE_PORT (default as the image's)" \
  || fail "compose's environment needs WSMOE_PORT: \${WSMOE_PORT:-$(image_value WSMOE_PORT)}"
expect "compose publishes WSMOE_PORT on the same port" \
  grep -Eq '^ *- "\$\{WSMOE_PORT:-([0-9]+)\}:\$\{WSMOE_PORT:-\1\}"$' "$compose"

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
