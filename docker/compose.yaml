# One-command start of wsmoe serve:
#   WSMOE_TOKEN=$(openssl rand -hex 16) docker compose -f docker/compose.yaml up -d --build
# then open http://127.0.0.1:8080/ and give the dashboard the token. Runs, curves, models and uploads
# are kept in the named volume wsmoe-data across restarts and rebuilds.
services:
  wsmoe:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args:
        WSMOE_COMMIT: ${WSMOE_COMMIT:-unknown}
    image: wsmoe:latest
    environment:
      WSMOE_TOKEN: ${WSMOE_TOKEN:?set WSMOE_TOKEN, e.g. WSMOE_TOKEN=$(openssl rand -hex 16)}
    ports:
      - "${WSMOE_PORT:-8080}:8080"
    volumes:
      - wsmoe-data:/data
    restart: unless-stopped
    stop_grace_period: 30s

volumes:
  wsmoe-data:
