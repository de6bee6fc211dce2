# One-command start of wsmoe serve, from the repository's root:
#   WSMOE_COMMIT=$(git rev-parse HEAD) WSMOE_TOKEN=$(openssl rand -hex 16) docker compose -f docker/compose.yaml up -d --build
# then open http://127.0.0.1:8080/ and give the dashboard the token. Runs, curves, models and uploads
# are kept in the volume wsmoe-data across restarts and rebuilds: the same volume as the README's
# `docker run -v wsmoe-data:/data` (its name is fixed below, else compose would prefix the project's,
# docker_wsmoe-data).
# WSMOE_COMMIT is the commit config.json records (the build stops without it; WSMOE_COMMIT=unknown outside a
# git checkout). WSMOE_PORT is the port on the host and in the container, where wsmoe serve listens and
# its health check asks.
services:
  wsmoe:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args:
        WSMOE_COMMIT: ${WSMOE_COMMIT:-}
    image: wsmoe:latest
    environment:
      WSMOE_TOKEN: ${WSMOE_TOKEN:?set WSMOE_TOKEN, e.g. WSMOE_TOKEN=$(openssl rand -hex 16)}
      WSMOE_PORT: ${WSMOE_PORT:-8080}
    ports:
      - "${WSMOE_PORT:-8080}:${WSMOE_PORT:-8080}"
    volumes:
      - wsmoe-data:/data
    restart: unless-stopped
    stop_grace_period: 30s

volumes:
  wsmoe-data:
    name: wsmoe-data
