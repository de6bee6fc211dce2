"""A client for the REST API of ``wsmoe serve`` (docs/api.md), with the standard library only.

This file is over 500 lines because it is one API's client: the transport and its errors, the event
stream's parser, and the three resources (the server, a run, a sweep) that scripts drive, each thin
over its routes. Splitting it would scatter one table of routes over several files.

    client = Client("http://127.0.0.1:8080")
    run = client.start_run({"dataset": "sine", "trials": 2, "days": 3})
    run.wait(progress=lambda event: print(event.name, event.data))
    run.summary()["rmse_avg"]

Numbers that are not finite arrive as the JSON strings ``"nan"``, ``"inf"`` and ``"-inf"`` (the API's one
rule for them); ``as_number`` turns such a value into a float, and ``Run.summary`` does so for its number
fields. numpy is never imported unless the caller passed numpy arrays.
"""
from __future__ import annotations

import csv
import http.client
import io
import json
import os
import time
import urllib.error
import urllib.parse
import urllib.request
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

__all__ = ["ApiError", "NetworkError", "RunFailed", "Client", "Run", "Sweep", "Event", "as_number"]

#: The statuses after which a run (or a sweep) changes no more.
ENDED = ("finished", "failed", "cancelled", "interrupted")

#: The files GET /api/runs/{id}/{file} serves (backend/experiment/outputs.cpp, run_file_names()).
RUN_FILES = ("config.json", "summary.csv", "trials.csv", "curves.csv", "retention.csv", "predictions.csv",
             "model.json", "output_errors.csv")

_NON_FINITE = {"nan": float("nan"), "inf": float("inf"), "-inf": float("-inf")}


def as_number(value: Any) -> Any:
    """The float of ``"nan"``, ``"inf"`` or ``"-inf"`` (how the API writes numbers that are not finite);
    any other value unchanged."""
    return _NON_FINITE.get(value, value) if isinstance(value, str) else value


# ---- errors ---------------------------------------------------------------------------------------


class ApiError(Exception):
    """An error answer of the server: ``{"error": message, "field": path}``.

    ``status`` is the HTTP status (400, 401, 404, 409, 413, 429, 503, …), ``error`` the server's message,
    ``field`` the config key, query parameter, header or body part it names (None for none), ``line`` and
    ``column`` the place in an uploaded CSV (None otherwise), ``body`` the whole decoded answer.
    ``str()`` reads ``"400 online.window: online.window must be at least 1 (got 0)"``.
    """

    def __init__(self, status: Optional[int], error: str, field: Optional[str] = None,
                 line: Optional[int] = None, column: Optional[int] = None, body: Any = None):
        super().__init__(status, error, field)
        self.status = status
        self.error = error
        self.field = field
        self.line = line
        self.column = column
        self.body = body

    def __str__(self) -> str:
        where = f" {self.field}" if self.field else ""
        if self.line is not None:
            where += f" (line {self.line}" + (f", column {self.column})" if self.column is not None else ")")
        status = "" if self.status is None else str(self.status)
        return f"{status}{where}: {self.error}".lstrip()


class NetworkError(ApiError, ConnectionError):
    """The server could not be reached or the connection failed (refused, reset, timed out).

    An ``ApiError`` with ``status`` None, and a ``ConnectionError``: catch either."""

    def __init__(self, error: str):
        super().__init__(None, error)


class RunFailed(Exception):
    """``Run.wait`` of a run that ended ``failed``: ``run`` (the Run), ``error`` (the server's message)."""

    def __init__(self, run: "Run", error: str):
        super().__init__(f"run {run.id} failed: {error}")
        self.run = run
        self.error = error


def _api_error(status: int, payload: bytes) -> ApiError:
    text = payload.decode("utf-8", "replace")
    try:
        body = json.loads(text)
    except ValueError:
        body = None
    if not isinstance(body, dict) or "error" not in body:
        return ApiError(status, text.strip() or http.client.responses.get(status, "error"), body=body)
    return ApiError(status, str(body["error"]), body.get("field"), body.get("line"), body.get("column"), body)


# ---- the event stream -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Event:
    """One Server-Sent Event: ``name`` (``status``, ``progress``, ``curve`` or ``model``), ``data`` (the
    decoded JSON, or the text when it is not JSON) and ``id`` (a curve point's seq as text, else None)."""

    name: str
    data: Any
    id: Optional[str] = None


class _SseParser:
    """The event-stream format of the HTML standard: ``event:``, ``data:``, ``id:``, ``retry:`` and comments."""

    def __init__(self) -> None:
        self.last_id: Optional[str] = None
        self.retry_ms: Optional[int] = None
        self._reset()

    def _reset(self) -> None:
        self._name, self._data, self._id = "", [], None

    def discard(self) -> None:
        """Forgets the event being read (its connection dropped); ``last_id`` stays."""
        self._reset()

    def feed(self, line: str) -> Optional[Event]:
        """One line without its end; returns the event a blank line completes."""
        if line == "":
            if not self._data:
                self._reset()
                return None
            text = "\n".join(self._data)
            try:
                data = json.loads(text)
            except ValueError:
                data = text
            event = Event(self._name or "message", data, self._id)
            if self._id is not None:
                self.last_id = self._id  # only a dispatched event's id counts for Last-Event-ID
            self._reset()
            return event
        if line.startswith(":"):
            return None  # a comment: the server's heartbeat
        field, _, value = line.partition(":")
        value = value[1:] if value.startswith(" ") else value
        if field == "event":
            self._name = value
        elif field == "data":
            self._data.append(value)
        elif field == "id" and "\0" not in value:
            self._id = value
        elif field == "retry" and value.isdigit():
            self.retry_ms = int(value)
        return None


# ---- the client -----------------------------------------------------------------------------------


def _rows(values: Any, name: str) -> list:
    """A table as a list of rows of floats: a numpy array (duck-typed by ``tolist``) or nested lists;
    a flat sequence is one column."""
    if hasattr(values, "tolist"):
        values = values.tolist()
    rows = []
    width = None
    for n, row in enumerate(values):
        cells = list(row) if isinstance(row, (list, tuple)) else [row]
        if width is None:
            width = len(cells)
        if not cells:
            raise ValueError(f"{name}[{n}] is an empty row")
        if len(cells) != width:
            raise ValueError(f"{name}[{n}] has {len(cells)} values; the rows before it have {width}")
        try:
            rows.append([float(cell) for cell in cells])
        except (TypeError, ValueError):
            raise ValueError(f"{name}[{n}] holds a value that is not a number: {cells!r}") from None
    return rows


def _json_default(value: Any) -> Any:
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serializable")


class Client:
    """A connection to ``wsmoe serve`` at ``url`` (e.g. ``http://127.0.0.1:8080``).

    ``token`` is sent as ``Authorization: Bearer <token>``; without one, the environment's ``WSMOE_TOKEN``
    (the variable the server reads too) is used when set. ``timeout`` (seconds) bounds each request; the
    event stream waits up to ``stream_timeout`` for its next line (the server sends a heartbeat every 15 s).

    A Client holds no connection between requests (each opens its own), so one Client may be used from
    several threads at once.
    """

    def __init__(self, url: str = "http://127.0.0.1:8080", token: Optional[str] = None, timeout: float = 30.0,
                 stream_timeout: float = 45.0):
        self.url = url.rstrip("/")
        self.token = token if token is not None else (os.environ.get("WSMOE_TOKEN") or None)
        self.timeout = timeout
        self.stream_timeout = stream_timeout
        self._summary_fields: Optional[list] = None

    def __repr__(self) -> str:
        return f"Client({self.url!r})"

    # ---- transport ----

    def _open(self, method: str, path: str, *, query: Optional[dict] = None, body: Optional[bytes] = None,
              content_type: Optional[str] = None, headers: Optional[dict] = None, timeout: Optional[float] = None):
        """The open response of a request; ApiError for an error status, NetworkError when it fails."""
        url = self.url + path
        if query:
            url += "?" + urllib.parse.urlencode({k: v for k, v in query.items() if v is not None})
        request = urllib.request.Request(url, data=body, method=method)
        if method == "POST" and body is None:
            request.data = b""  # the server refuses a POST without Content-Length
        if content_type:
            request.add_header("Content-Type", content_type)
        if self.token:
            request.add_header("Authorization", f"Bearer {self.token}")
        for key, value in (headers or {}).items():
            request.add_header(key, value)
        try:
            return urllib.request.urlopen(request, timeout=self.timeout if timeout is None else timeout)
        except urllib.error.HTTPError as e:
            with e:
                raise _api_error(e.code, e.read()) from None
        except urllib.error.URLError as e:
            raise NetworkError(f"cannot reach {self.url}: {e.reason}") from None
        except (OSError, http.client.HTTPException) as e:
            raise NetworkError(f"{method} {url} failed: {e!r}") from None

    def _bytes(self, method: str, path: str, **kwargs) -> bytes:
        response = self._open(method, path, **kwargs)
        with response:
            try:
                return response.read()
            except (OSError, http.client.HTTPException) as e:
                raise NetworkError(f"{method} {path}: the answer broke off: {e!r}") from None

    def _json(self, method: str, path: str, payload: Any = None, **kwargs) -> Any:
        if payload is not None:
            kwargs["body"] = json.dumps(payload, allow_nan=False, default=_json_default).encode()
            kwargs["content_type"] = "application/json"
        text = self._bytes(method, path, **kwargs)
        return json.loads(text) if text else None

    def _events(self, path: str, deadline: Optional[float] = None, last_id: Optional[str] = None,
                max_reconnects: int = 5) -> Iterator[Event]:
        """The events of one stream until it ends, reconnecting with Last-Event-ID when it drops."""
        parser = _SseParser()
        parser.last_id = last_id
        failures = 0
        while True:
            headers = {"Accept": "text/event-stream"}
            if parser.last_id is not None:
                headers["Last-Event-ID"] = parser.last_id
            timeout = self.stream_timeout
            if deadline is not None:
                timeout = max(0.05, min(timeout, deadline - time.monotonic()))
            try:
                response = self._open("GET", path, headers=headers, timeout=timeout)
                with response:
                    ended = False
                    while True:
                        raw = response.readline()
                        if not raw.endswith(b"\n"):
                            if ended:
                                return  # the server ends the stream after the run's final status
                            raise ConnectionResetError("the stream broke off before the run's final status")
                        failures = 0
                        if deadline is not None and time.monotonic() >= deadline:
                            raise TimeoutError  # an OSError: the handler below raises it with its message
                        event = parser.feed(raw.decode("utf-8").rstrip("\r\n"))
                        if event is not None:
                            ended = event.name == "status" and isinstance(event.data, dict) \
                                and event.data.get("status") in ENDED
                            yield event
            except (NetworkError, OSError, http.client.HTTPException) as e:
                parser.discard()  # an event cut in two is not dispatched (the HTML standard's rule)
                if deadline is not None and time.monotonic() >= deadline:
                    raise TimeoutError(f"GET {path}: no end before the deadline") from None
                failures += 1
                if failures > max_reconnects:
                    raise NetworkError(f"GET {path}: the stream dropped {failures} times in a row: {e}") from None
                time.sleep((parser.retry_ms or 3000) / 1000.0 if failures > 1 else 0.1)

    # ---- the server ----

    def health(self) -> dict:
        """GET /api/health (needs no token): ``{"status": "ok", "version", "commit", "runs", "event_streams"}``."""
        return self._json("GET", "/api/health")

    def presets(self) -> list:
        """GET /api/presets: the thesis' tables' configs and the continual-learning suite's, each
        ``{"name", "title", "table", "config", "published"}`` (suite ones with ``suite``)."""
        return self._json("GET", "/api/presets")

    def preset(self, name: str) -> dict:
        """The preset named ``name`` of ``presets()``; KeyError when there is none."""
        for preset in self.presets():
            if preset["name"] == name:
                return preset
        raise KeyError(f"no preset {name!r}")

    def schema(self) -> dict:
        """GET /api/config/schema: the run config's keys, types, defaults per profile and bounds."""
        return self._json("GET", "/api/config/schema")

    def summary_fields(self) -> list:
        """GET /api/summary/fields: a run summary's fields in summary.csv's column order (cached)."""
        if self._summary_fields is None:
            self._summary_fields = self._json("GET", "/api/summary/fields")
        return self._summary_fields

    # ---- datasets ----

    def datasets(self) -> list:
        """GET /api/datasets: the built-in tasks, then the uploads, each described."""
        return self._json("GET", "/api/datasets")

    def dataset(self, name: str, seed: Optional[int] = None) -> dict:
        """GET /api/datasets/{name}: its description with its ``train`` and ``test`` points."""
        return self._json("GET", f"/api/datasets/{urllib.parse.quote(name, safe='')}", query={"seed": seed})

    def upload_csv(self, name: str, text: str | bytes, outputs: int = 1, day_column: Optional[str] = None) -> dict:
        """POST /api/datasets?name=…&outputs=…&day_column=…: a CSV as it is (header row, the last ``outputs``
        columns the targets). Returns the stored dataset's description (201)."""
        body = text.encode("utf-8") if isinstance(text, str) else text
        query = {"name": name, "outputs": outputs, "day_column": day_column}
        return self._json("POST", "/api/datasets", query=query, body=body, content_type="text/csv")

    def upload_dataset(self, name: str, X: Any, Y: Any, day: Any = None, *, input_names: Optional[list] = None,
                       output_names: Optional[list] = None, day_name: str = "day") -> dict:
        """Uploads inputs ``X`` (N×D, or N values for D = 1) and targets ``Y`` (N×M, or N) as dataset ``name``
        (POST /api/datasets), numpy arrays or lists. ``day`` (N values) labels each row's day, stored as the
        dataset's day column ``day_name`` (a run's ``split: column`` learns one day per value).

        Columns are named ``x``/``y`` (one of each) or ``x1…xD``/``y1…yM`` unless ``input_names`` /
        ``output_names`` say; every number is written as ``repr`` writes it, so the server reads back
        exactly the same floats. Returns the stored dataset's description; ValueError for ragged or
        mismatched arrays, ApiError for what the server refuses (with ``line`` and ``column``).
        """
        x, y = _rows(X, "X"), _rows(Y, "Y")
        if len(x) != len(y):
            raise ValueError(f"X has {len(x)} rows but Y has {len(y)}")
        if not x:
            raise ValueError("X and Y have no rows")
        days = [row[0] for row in _rows(day, "day")] if day is not None else None
        if days is not None and len(days) != len(x):
            raise ValueError(f"day has {len(days)} values but X has {len(x)} rows")

        def names(given, prefix, count, argument):
            if given is None:
                return [prefix] if count == 1 else [f"{prefix}{i + 1}" for i in range(count)]
            if len(given) != count:
                raise ValueError(f"{argument} has {len(given)} names for {count} columns")
            return [str(n) for n in given]

        header = names(input_names, "x", len(x[0]), "input_names")
        if days is not None:
            header.append(day_name)
        header += names(output_names, "y", len(y[0]), "output_names")
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(header)
        for n, (inputs, targets) in enumerate(zip(x, y)):
            writer.writerow([repr(v) for v in inputs] + ([repr(days[n])] if days is not None else [])
                            + [repr(v) for v in targets])
        return self.upload_csv(name, out.getvalue(), outputs=len(y[0]),
                               day_column=day_name if days is not None else None)

    def delete_dataset(self, name: str) -> None:
        """DELETE /api/datasets/{name} (204); 409 for a built-in or one a queued or running run uses."""
        self._bytes("DELETE", f"/api/datasets/{urllib.parse.quote(name, safe='')}")

    # ---- runs ----

    def start_run(self, config: Optional[dict] = None) -> "Run":
        """POST /api/runs with a run config (docs/config.md; every key optional): the queued Run.
        ApiError 400 names the bad key in ``field``."""
        answer = self._json("POST", "/api/runs", config or {})
        return Run(self, answer["id"], answer)

    def run(self, run_id: int) -> "Run":
        """GET /api/runs/{id}: the Run with its current state; ApiError 404 when there is none."""
        return Run(self, run_id, self._json("GET", f"/api/runs/{int(run_id)}"))

    def runs(self, limit: int = 50, offset: int = 0, status: Optional[str] = None,
             sweep: Optional[int | str] = None) -> list:
        """GET /api/runs: Runs newest first (``status`` one of the six; ``sweep`` ``"none"`` or a sweep id)."""
        answer = self._json("GET", "/api/runs", query={"limit": limit, "offset": offset, "status": status,
                                                      "sweep": sweep})
        return [Run(self, state["id"], state) for state in answer["runs"]]

    # ---- sweeps ----

    def start_sweep(self, spec: Optional[dict] = None, *, config: Optional[dict] = None, grid: Optional[dict] = None,
                    random: Optional[dict] = None, rank: Optional[str] = None) -> "Sweep":
        """POST /api/sweeps with ``spec`` (``{"config", "grid" | "random", "rank"}``) or its parts as keywords:
        the queued Sweep. ApiError 400 names the bad part of the spec (``grid.days[1]``)."""
        if spec is None:
            parts = {"config": config, "grid": grid, "random": random, "rank": rank}
            spec = {key: value for key, value in parts.items() if value is not None}
        answer = self._json("POST", "/api/sweeps", spec)
        return Sweep(self, answer["id"], answer)

    def sweep(self, sweep_id: int) -> "Sweep":
        """GET /api/sweeps/{id}: the Sweep with its current state; ApiError 404 when there is none."""
        return Sweep(self, sweep_id, self._json("GET", f"/api/sweeps/{int(sweep_id)}"))

    def sweeps(self, limit: int = 50, offset: int = 0) -> list:
        """GET /api/sweeps: Sweeps newest first (their states without ``cells`` and ``ranked``)."""
        answer = self._json("GET", "/api/sweeps", query={"limit": limit, "offset": offset})
        return [Sweep(self, state["id"], state) for state in answer["sweeps"]]


class _Handle:
    """What a run and a sweep share: ``client``, ``id``, ``state`` (the last answer of GET <route>/{id},
    ``refresh()`` asks again) and ``status``. A handle holds no lock: several may name one run or sweep."""

    _route = ""

    def __init__(self, client: Client, resource_id: int, state: Optional[dict] = None):
        self.client = client
        self.id = int(resource_id)
        self.state = dict(state or {"id": self.id})

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.id}, status={self.status!r})"

    @property
    def _path(self) -> str:
        return f"{self._route}/{self.id}"

    @property
    def status(self) -> Optional[str]:
        """The status at the last ``refresh()`` (or start): queued, running, finished, failed (runs only),
        cancelled or interrupted."""
        return self.state.get("status")

    def refresh(self) -> dict:
        """GET <route>/{id}: the current state, kept as ``state``."""
        self.state = self.client._json("GET", self._path)
        return self.state

    def cancel(self) -> dict:
        """POST <route>/{id}/cancel: ``{"id", "status"}`` (``cancelled`` when nothing was running, ``running``
        when a run was asked to stop); ApiError 409 when nothing is queued or running."""
        return self.client._json("POST", self._path + "/cancel")

    def delete(self) -> None:
        """DELETE <route>/{id}: cancels it if needed and deletes it with everything it produced (204)."""
        self.client._bytes("DELETE", self._path)


# ---- a run ----------------------------------------------------------------------------------------


class Run(_Handle):
    """A run on the server (its routes: /api/runs/{id}/…). ``state`` is the last answer of GET
    /api/runs/{id}: config, times, progress, error; once finished ``summary``, ``best_trial`` and
    ``trials``. ``status``, ``config`` and ``error`` read it."""

    _route = "/api/runs"

    @property
    def config(self) -> dict:
        """The run's resolved config (every key), as of the last ``refresh()``."""
        if "config" not in self.state:
            self.refresh()
        return self.state["config"]

    @property
    def error(self) -> Optional[str]:
        """The server's message for a failed run, as of the last ``refresh()``."""
        return self.state.get("error")

    def events(self, after: Optional[int] = None, timeout: Optional[float] = None) -> Iterator[Event]:
        """GET /api/runs/{id}/events: the run's Server-Sent Events as ``Event``s, until the stream ends after
        the run's final ``status`` event (for an ended run: its points replayed, its final models, its status).

        ``after``: start after curve point ``after`` (sent as ``Last-Event-ID``). A dropped connection is
        resumed with ``Last-Event-ID`` = the last point's seq, so no point is missed or repeated (the
        ``status``, ``progress`` and ``model`` snapshot are sent again); after 5 failures in a row it raises
        NetworkError. ``timeout``: TimeoutError when the stream has not ended within that many seconds.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        last_id = None if after is None else str(int(after))
        for event in self.client._events(self._path + "/events", deadline, last_id):
            if event.name == "status" and isinstance(event.data, dict):
                self.state.update(status=event.data.get("status"), error=event.data.get("error"))
            yield event

    def wait(self, progress: Optional[Callable[[Event], Any]] = None, timeout: Optional[float] = None) -> dict:
        """Follows the run to its end over its event stream, calling ``progress(event)`` for each event;
        returns the final state (GET /api/runs/{id}). Raises RunFailed (with the server's message) when the
        run failed, TimeoutError when it has not ended within ``timeout`` seconds. A cancelled or
        interrupted run returns normally: look at ``status``."""
        for event in self.events(timeout=timeout):
            if progress is not None:
                progress(event)
        state = self.refresh()
        if state["status"] not in ENDED:  # the stream ended early: the server is stopping
            raise NetworkError(f"the event stream of run {self.id} ended while it was {state['status']}")
        if state["status"] == "failed":
            raise RunFailed(self, state.get("error") or "")
        return state

    def _finished_state(self) -> dict:
        state = self.state if self.state.get("status") == "finished" and "summary" in self.state else self.refresh()
        if state["status"] != "finished":
            raise ApiError(409, f"run {self.id} is {state['status']}; its results exist once it has finished")
        return state

    def summary(self) -> dict:
        """The finished run's summary (GET /api/runs/{id}: the columns of summary.csv), number fields as
        floats (``"nan"`` too). ApiError 409 for a run that has not finished."""
        summary = dict(self._finished_state()["summary"])
        for field in self.client.summary_fields():
            if field["type"] == "number" and field["name"] in summary:
                summary[field["name"]] = as_number(summary[field["name"]])
        return summary

    def trials(self) -> list:
        """The finished run's per-trial figures (the rows of trials.csv, GET /api/runs/{id})."""
        return self._finished_state()["trials"]

    def curves(self, after: int = 0) -> list:
        """GET /api/runs/{id}/curves, every page: the curve points after seq ``after`` in arrival order."""
        points = []
        while True:
            answer = self.client._json("GET", self._path + "/curves", query={"after": after})
            points += answer["points"]
            after = answer["last_seq"]
            if not answer["more"]:
                return points

    def file(self, name: str) -> bytes:
        """GET /api/runs/{id}/{name}: one output file (``RUN_FILES``) as bytes; 409 until the run finished."""
        return self.client._bytes("GET", f"{self._path}/{name}")

    def download(self, directory: str | os.PathLike) -> list:
        """Every output file of the finished run (GET /api/runs/{id}/{file} for each of ``RUN_FILES``) into
        ``directory`` (made if missing), named as ``wsmoe run --out`` names them; returns their paths.
        A file a run stored before it existed (404) is left out."""
        folder = Path(directory)
        folder.mkdir(parents=True, exist_ok=True)
        paths = []
        for name in RUN_FILES:
            try:
                content = self.file(name)
            except ApiError as e:
                if e.status == 404:
                    continue
                raise
            path = folder / name
            path.write_bytes(content)
            paths.append(path)
        return paths

    def retry(self) -> "Run":
        """POST /api/runs/{id}/retry: the new Run with the same config (of a failed, cancelled or interrupted run)."""
        answer = self.client._json("POST", self._path + "/retry")
        return Run(self.client, answer["id"], answer)

    def model(self, trial: Optional[int] = None) -> dict:
        """GET /api/runs/{id}/model?trial=T: a trial's model in model.json's schema (live while running;
        without ``trial``: trial 0 while running, the best trial once finished)."""
        return self.client._json("GET", self._path + "/model", query={"trial": trial})

    def predict(self, X: Any, trial: Optional[int] = None) -> Any:
        """POST /api/runs/{id}/predict: the mean predictions for the rows of ``X`` (N×D, or N values for
        D = 1), in the data's units, from ``trial`` (default as for ``model``). A list of rows, or a numpy
        array when ``X`` is one."""
        payload = {"x": _rows(X, "x")}
        if trial is not None:
            payload["trial"] = trial
        y = self.client._json("POST", self._path + "/predict", payload)["y"]
        if hasattr(X, "tolist"):
            import numpy

            return numpy.asarray(y, dtype=float)
        return y


# ---- a sweep --------------------------------------------------------------------------------------


class Sweep(_Handle):
    """A sweep on the server (its routes: /api/sweeps/{id}/…). ``state`` is the last answer of GET
    /api/sweeps/{id}: status, spec, keys, rank, progress, ``best``, ``cells`` and ``ranked``; each cell is
    a run of its own (``runs()``)."""

    _route = "/api/sweeps"

    def wait(self, progress: Optional[Callable[[dict], Any]] = None, timeout: Optional[float] = None,
             interval: float = 0.5) -> dict:
        """Polls GET /api/sweeps/{id} every ``interval`` seconds until the sweep has ended, calling
        ``progress(state)`` whenever its progress changed; returns the final state. TimeoutError after
        ``timeout`` seconds. A failed cell does not fail the sweep (it is a ``failed`` row of sweep.csv)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        seen = None
        while True:
            state = self.refresh()
            if progress is not None and state.get("progress") != seen:
                seen = state.get("progress")
                progress(state)
            if state["status"] in ENDED:
                return state
            if deadline is not None and time.monotonic() >= deadline:
                raise TimeoutError(f"sweep {self.id} still {state['status']} after {timeout} s")
            time.sleep(interval)

    def cells(self) -> list:
        """The cells (GET /api/sweeps/{id}), each ``{"cell", "run", "status", "values", "progress", "error",
        "summary"}`` (``summary`` once the cell finished)."""
        return self.refresh()["cells"]

    def ranked(self) -> list:
        """The finished cells best first by the sweep's ``rank`` field."""
        state = self.refresh()
        by_number = {cell["cell"]: cell for cell in state["cells"]}
        return [by_number[number] for number in state["ranked"]]

    def best(self) -> Optional[dict]:
        """The best finished cell (as in ``cells()``), or None before one has finished."""
        ranked = self.ranked()
        return ranked[0] if ranked else None

    def runs(self) -> list:
        """The cells' Runs, in cell order (each supports everything a Run does)."""
        return [Run(self.client, cell["run"]) for cell in self.cells()]

    def csv(self) -> str:
        """GET /api/sweeps/{id}/sweep.csv: the rows of the cells that finished or failed so far."""
        return self.client._bytes("GET", self._path + "/sweep.csv").decode("utf-8")

    def download(self, directory: str | os.PathLike, cells: bool = False) -> list:
        """sweep.csv into ``directory`` (made if missing), and with ``cells`` each finished cell's files into
        ``cell-NNNN/`` as ``wsmoe sweep --out`` lays them out; returns the paths written."""
        folder = Path(directory)
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / "sweep.csv"
        path.write_bytes(self.client._bytes("GET", self._path + "/sweep.csv"))
        paths = [path]
        if cells:
            for cell in self.cells():
                if cell["status"] == "finished":
                    paths += Run(self.client, cell["run"]).download(folder / f"cell-{cell['cell']:04d}")
        return paths
