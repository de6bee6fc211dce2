# wsmoe serve in a container: the dashboard, the REST API and the SQLite store on a volume.
#
#   docker build -f docker/Dockerfile -t wsmoe --build-arg WSMOE_COMMIT="$(git rev-parse HEAD)" .
#   docker run -d -p 8080:8080 -e WSMOE_TOKEN="$(openssl rand -hex 16)" -v wsmoe-data:/data wsmoe
#
# The build stage installs through scripts/install-deps.sh and builds through scripts/build.sh, as the
# README and CI do, with the portable option (-DWSMOE_NATIVE=OFF: x86-64-v2, not this machine's CPU) and
# without MPI (-DWSMOE_MPI=OFF): the image serves, its sweeps run in the server's executor, and it has no
# mpirun, so Open MPI's libraries stay out of it (`wsmoe sweep` in the container runs in one process).
# The runtime stage holds the binary (the dashboard is embedded in it), the built-in datasets and the
# libraries it links; tests/docker/test_dockerfile.sh checks that list against `ldd` of the binary CI
# tests, leaving out what only its MPI libraries need.

FROM debian:bookworm AS build
WORKDIR /src
# The dependencies first, in a layer of their own that later source changes do not invalidate.
COPY scripts/install-deps.sh scripts/
RUN bash scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
# Outside a git checkout CMake cannot find the commit config.json records: pass it in.
ARG WSMOE_COMMIT=unknown
RUN bash scripts/build.sh -DWSMOE_NATIVE=OFF -DWSMOE_MPI=OFF -DWSMOE_BUILD_TESTS=OFF -DWSMOE_GIT_COMMIT="${WSMOE_COMMIT}" \
 && ./build/wsmoe --version

FROM debian:bookworm-slim AS runtime
# The libraries the binary links (`ldd`), by Debian package.
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends \
      libc6 libstdc++6 libgcc-s1 libgomp1 libcpp-httplib0.11 libsqlite3-0 libssl3 zlib1g libbrotli1 \
 && rm -rf /var/lib/apt/lists/*
RUN useradd --system --uid 10001 --user-group --home-dir /data --no-create-home --shell /usr/sbin/nologin wsmoe \
 && mkdir -p /data \
 && chown wsmoe:wsmoe /data
COPY --from=build /src/build/wsmoe /usr/local/bin/wsmoe
COPY --from=build /src/datasets /usr/share/wsmoe/datasets
ENV WSMOE_DATASET_DIR=/usr/share/wsmoe/datasets
USER wsmoe
WORKDIR /data
VOLUME /data
EXPOSE 8080
# wsmoe serve refuses 0.0.0.0 without a token: give WSMOE_TOKEN (docker run -e, or compose's environment).
HEALTHCHECK --interval=30s --timeout=10s --retries=3 \
  CMD ["wsmoe", "healthcheck", "--host", "127.0.0.1", "--port", "8080", "--timeout", "5"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["wsmoe"]
CMD ["serve", "--host", "0.0.0.0", "--port", "8080", "--data-dir", "/data"]
