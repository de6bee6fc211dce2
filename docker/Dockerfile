# wsmoe serve in a container: the dashboard, the REST API and the SQLite store on a volume.
#
#   docker build -f docker/Dockerfile -t wsmoe --build-arg WSMOE_COMMIT="$(git rev-parse HEAD)" .
#   docker run -d -p 8080:8080 -e WSMOE_TOKEN="$(openssl rand -hex 16)" -v wsmoe-data:/data wsmoe
#
# The build stage installs through scripts/install-deps.sh and builds through scripts/build.sh, as the
# README and CI do, with the portable option (-DWSMOE_NATIVE=OFF: x86-64-v2, not this machine's CPU, with
# its x86-64-v3 and -v4 variants beside it, of which `wsmoe` runs the widest the host's CPU runs) and
# without MPI (-DWSMOE_MPI=OFF): the image serves, its sweeps run in the server's executor, and it has no
# mpirun, so Open MPI's libraries stay out of it (`wsmoe sweep` in the container runs in one process).
# Both scripts' --image-build option installs only what that build needs: no Open MPI, no test packages,
# and of the dashboard's npm packages only Chart.js (npm ci --omit=dev).
# The runtime stage holds the binary and its variants (the dashboard is embedded in each), the built-in datasets and the
# libraries it links; tests/docker/test_dockerfile.sh checks that list against `ldd` of the binary CI
# tests, leaving out what only its MPI libraries need.

FROM debian:bookworm AS build
WORKDIR /src
# The dependencies first, in a layer of their own that later source changes do not invalidate.
COPY scripts/install-deps.sh scripts/
RUN bash scripts/install-deps.sh --image-build && apt-get clean && rm -rf /var/lib/apt/lists/*
COPY . .
# Outside a git checkout CMake cannot find the commit config.json records: it must be passed in
# (--build-arg WSMOE_COMMIT=unknown says so explicitly where there is none).
ARG WSMOE_COMMIT
RUN test -n "${WSMOE_COMMIT}" \
 || { echo 'pass the commit: --build-arg WSMOE_COMMIT="$(git rev-parse HEAD)" (compose: WSMOE_COMMIT=...)' >&2; exit 1; }
RUN bash scripts/build.sh --image-build -DWSMOE_NATIVE=OFF -DWSMOE_MPI=OFF -DWSMOE_BUILD_TESTS=OFF -DWSMOE_PYTHON=OFF \
      -DWSMOE_GIT_COMMIT="${WSMOE_COMMIT}" \
 && ./build/wsmoe --version

FROM debian:bookworm-slim AS runtime
# The libraries the binary links (`ldd`), by Debian package. The clean-up is in the same RUN so that no
# layer keeps apt's lists and caches, whatever the base image's apt configuration.
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends \
      libc6 libstdc++6 libgcc-s1 libgomp1 libcpp-httplib0.11 libsqlite3-0 libssl3 zlib1g libbrotli1 \
 && apt-get clean \
 && rm -rf /var/lib/apt/lists/*
# uid and gid 10001 (a regular account: --system would warn and pick a system gid), for volume permissions
# set by number.
RUN groupadd --gid 10001 wsmoe
RUN useradd --uid 10001 --gid 10001 --no-log-init --home-dir /data --no-create-home --shell /usr/sbin/nologin wsmoe \
 && mkdir -p /data \
 && chown 10001:10001 /data
COPY --from=build /src/build/wsmoe /src/build/wsmoe-x86-64-v3 /src/build/wsmoe-x86-64-v4 /usr/local/bin/
COPY --from=build /src/datasets /usr/share/wsmoe/datasets
ENV WSMOE_DATASET_DIR=/usr/share/wsmoe/datasets
# wsmoe serve listens where WSMOE_HOST and WSMOE_PORT say, and wsmoe healthcheck asks there (the wildcard
# address as loopback): change the port with `docker run -e WSMOE_PORT=9000 -p 9000:9000`.
ENV WSMOE_HOST=0.0.0.0 WSMOE_PORT=8080
USER wsmoe
WORKDIR /data
VOLUME /data
EXPOSE 8080
# wsmoe serve refuses 0.0.0.0 without a token: give WSMOE_TOKEN (docker run -e, or compose's environment).
HEALTHCHECK --interval=30s --timeout=10s --retries=3 \
  CMD ["wsmoe", "healthcheck", "--timeout", "5"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["wsmoe"]
CMD ["serve", "--data-dir", "/data"]
