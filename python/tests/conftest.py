"""Fixtures: a real `wsmoe serve` on a free port with a temporary data folder, stopped at the end.

The binary is $WSMOE_BIN, else <repo>/build/wsmoe. `server` has no token; `token_server` requires one.
The package is the one the build assembled (<repo>/build/python/wsmoe: the sources and the compiled
engine), unless PYTHONPATH names another.
"""
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BUILT_PACKAGE = REPO / "build" / "python"
if "PYTHONPATH" not in os.environ:
    if not (BUILT_PACKAGE / "wsmoe").is_dir():
        raise RuntimeError(f"no built package at {BUILT_PACKAGE}: build first (bash scripts/build.sh)")
    sys.path.insert(0, str(BUILT_PACKAGE))

import wsmoe  # noqa: E402  (after the path above)

TOKEN = "s3cret-test-token"


def wsmoe_binary() -> str:
    """The wsmoe binary the tests run: $WSMOE_BIN, else <repo>/build/wsmoe."""
    binary = os.environ.get("WSMOE_BIN", str(REPO / "build" / "wsmoe"))
    if not os.access(binary, os.X_OK):
        raise RuntimeError(f"no wsmoe binary at {binary}: build first, or set WSMOE_BIN")
    return binary


class ServeProcess:
    """A running `wsmoe serve --port 0`: its `url` (read from the line it prints) and its process."""

    def __init__(self, data_dir: Path, token=None):
        binary = wsmoe_binary()
        env = {k: v for k, v in os.environ.items() if k not in ("WSMOE_TOKEN", "WSMOE_HOST", "WSMOE_PORT")}
        command = [binary, "serve", "--host", "127.0.0.1", "--port", "0", "--data-dir", str(data_dir)]
        if token:
            env["WSMOE_TOKEN"] = token  # as docs/api.md advises: not on the command line
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        first = self.process.stdout.readline()
        found = re.search(r"listening on (http://\S+?)/?$", first.strip())
        if not found:
            self.process.kill()
            raise RuntimeError(f"wsmoe serve did not start: {first!r} {self.process.stderr.read()!r}")
        self.url = found.group(1)

    def stop(self):
        self.process.send_signal(signal.SIGTERM)
        try:
            code = self.process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.process.kill()
            raise
        self.process.stdout.close()
        self.process.stderr.close()
        assert code == 0, f"wsmoe serve exited {code}"


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    serve = ServeProcess(tmp_path_factory.mktemp("serve-data"))
    yield serve
    serve.stop()


@pytest.fixture(scope="session")
def token_server(tmp_path_factory):
    serve = ServeProcess(tmp_path_factory.mktemp("serve-token-data"), token=TOKEN)
    yield serve
    serve.stop()


@pytest.fixture
def client(server, monkeypatch):
    monkeypatch.delenv("WSMOE_TOKEN", raising=False)
    return wsmoe.Client(server.url, timeout=20)
