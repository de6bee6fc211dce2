"""wsmoe.Client against a real `wsmoe serve` (conftest.py): runs, their events and files, datasets,
sweeps, errors and the token; and the event stream's resumption against a server that drops it."""
import csv
import json
import math
import socket
import threading

import pytest

import wsmoe
from conftest import TOKEN

SMALL = {"dataset": "sine", "trials": 2, "days": 3, "threads": 1}
# Long enough to be cancelled while it runs (about 6 s uncancelled in a native build on a 2-core EPYC:
# four trials, since a night stops computing once its model settles), one thread so it leaves a core free.
LONG = {"dataset": "sine", "trials": 4, "threads": 1, "days": 500, "optimization": {"iterations": 200}}


def read_csv(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, list(reader)


@pytest.fixture(scope="module")
def small_run(server):
    """A finished run of SMALL and the events its wait() saw."""
    run = wsmoe.Client(server.url).start_run(SMALL)
    events = []
    state = run.wait(progress=events.append, timeout=60)
    return run, state, events


def test_health(client):
    health = client.health()
    assert health["status"] == "ok"
    assert set(health["runs"]) == {"queued", "running"}


def test_wait_follows_the_run_with_its_events(small_run):
    run, state, events = small_run
    assert state["status"] == "finished" and run.status == "finished"
    names = [event.name for event in events]
    assert names[-1] == "status" and events[-1].data["status"] == "finished"
    assert {"status", "curve", "model"} <= set(names)
    curves = [event for event in events if event.name == "curve"]
    assert [int(event.id) for event in curves] == list(range(1, len(curves) + 1))
    assert all(event.data["seq"] == int(event.id) for event in curves)
    assert {event.data["trial"] for event in curves} == {0, 1}
    models = [event.data for event in events if event.name == "model"]
    assert {m["trial"] for m in models} == {0, 1} and all("gates" in m["model"] for m in models)
    # The stored points are the streamed ones.
    assert [p["seq"] for p in run.curves()] == [int(event.id) for event in curves]
    assert run.curves(after=len(curves) - 3) == [event.data for event in curves[-3:]]


def test_summary_and_trials(small_run, client):
    run, _, _ = small_run
    summary = run.summary()
    assert list(summary) != [] and set(summary) == {f["name"] for f in client.summary_fields()}
    assert (summary["dataset"], summary["trials"], summary["days"], summary["method"]) == ("sine", 2, 3, "wake_sleep")
    assert 0 < summary["rmse_best"] <= summary["rmse_avg"] < 0.5
    trials = run.trials()
    assert [t["trial"] for t in trials] == [0, 1] and [t["seed"] for t in trials] == [1, 2]
    assert min(t["rmse"] for t in trials) == pytest.approx(summary["rmse_best"], rel=1e-12)
    assert client.run(run.id).state["summary"] == run.state["summary"]


def test_download_writes_every_documented_file(small_run, client, tmp_path):
    run, _, _ = small_run
    paths = run.download(tmp_path / "out")
    assert [p.name for p in paths] == list(wsmoe.client.RUN_FILES)
    header, rows = read_csv(tmp_path / "out" / "summary.csv")
    assert header == [f["name"] for f in client.summary_fields()]
    assert len(rows) == 1 and rows[0]["dataset"] == "sine" and float(rows[0]["rmse_avg"]) == run.summary()["rmse_avg"]
    header, rows = read_csv(tmp_path / "out" / "trials.csv")
    assert header[:7] == ["trial", "seed", "model_size", "ll", "rmse", "mse", "seconds"]
    assert [int(r["trial"]) for r in rows] == [0, 1]
    header, rows = read_csv(tmp_path / "out" / "curves.csv")
    assert header[:9] == ["trial", "step", "day", "phase", "iteration", "model_size", "ll", "rmse", "accepted"]
    assert len(rows) == len(run.curves())
    assert {r["phase"] for r in rows} >= {"wake", "optimize"}
    header, _ = read_csv(tmp_path / "out" / "retention.csv")
    assert header == ["trial", "after_day", "region_day", "rmse"]
    header, rows = read_csv(tmp_path / "out" / "predictions.csv")
    assert header == ["x", "y", "pred_y"] and len(rows) == 200
    header, _ = read_csv(tmp_path / "out" / "output_errors.csv")
    assert header == ["trial", "output", "rmse", "nmse"]
    assert json.loads((tmp_path / "out" / "config.json").read_text())["config"]["trials"] == 2
    model = json.loads((tmp_path / "out" / "model.json").read_text())
    assert model == run.model()
    assert model["input_dim"] == 1 and len(model["gates"]) == len(model["experts"]) > 0


def test_predict_and_model(small_run):
    run, _, _ = small_run
    y = run.predict([[1.0], [2.5]])
    assert len(y) == 2 and all(len(row) == 1 for row in y)
    assert y == run.predict([1.0, 2.5])  # a flat list is one column
    assert abs(y[0][0] - math.sin(1.0)) < 0.3 and abs(y[1][0] - math.sin(2.5)) < 0.3
    assert run.model(trial=1)["input_dim"] == 1
    with pytest.raises(wsmoe.ApiError) as error:
        run.predict([[1.0, 2.0]])
    assert error.value.status == 400 and error.value.field == "x[0]"


def test_events_after_a_point_and_of_an_ended_run(small_run):
    run, _, events = small_run
    curves = [event for event in events if event.name == "curve"]
    replay = list(run.events(after=5))
    replayed = [event for event in replay if event.name == "curve"]
    assert [event.data for event in replayed] == [event.data for event in curves[5:]]
    assert replay[-1].name == "status" and replay[-1].data == {"id": run.id, "status": "finished", "error": None}
    with pytest.raises(wsmoe.ApiError) as error:
        list(run.events(after=-1))
    assert (error.value.status, error.value.field) == (400, "Last-Event-ID")


def test_cancel_a_running_run_then_retry(client):
    run = client.start_run(LONG)
    seen = []
    for event in run.events(timeout=60):
        seen.append(event)
        if event.name == "curve":  # it streams while it runs
            assert run.cancel()["status"] in ("running", "cancelled")
            break
    state = run.wait(timeout=60)
    assert state["status"] == "cancelled" and "summary" not in state
    with pytest.raises(wsmoe.ApiError) as error:
        run.cancel()
    assert error.value.status == 409
    with pytest.raises(wsmoe.ApiError) as error:
        run.summary()
    assert error.value.status == 409
    with pytest.raises(wsmoe.ApiError) as error:
        run.download("unused")
    assert error.value.status == 409
    again = run.retry()
    assert again.id != run.id and again.refresh()["retry_of"] == run.id
    again.cancel()
    assert again.wait(timeout=60)["status"] == "cancelled"
    assert again.id in [r.id for r in client.runs(status="cancelled")]


def test_wait_gives_up_at_its_timeout_while_events_flow(client):
    run = client.start_run(LONG)
    with pytest.raises(TimeoutError):
        run.wait(timeout=0.5)
    run.cancel()
    assert run.wait(timeout=60)["status"] == "cancelled"


def test_one_client_from_several_threads(client):
    results, errors = {}, []

    def follow(seed):
        try:
            run = client.start_run({"trials": 1, "days": 2, "threads": 1, "seed": seed})
            results[seed] = (run.wait(timeout=60)["status"], run.summary()["trials"], run.config["seed"])
        except Exception as e:  # reported below, in the test's thread
            errors.append(e)

    threads = [threading.Thread(target=follow, args=(seed,)) for seed in (11, 12, 13)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(90)
    assert errors == [] and results == {seed: ("finished", 1, seed) for seed in (11, 12, 13)}


def test_upload_numpy_arrays_and_run_on_them(client, tmp_path):
    numpy = pytest.importorskip("numpy")
    rng = numpy.random.default_rng(5)
    X = numpy.sort(rng.uniform(-1.0, 1.0, size=(120, 1)), axis=0)
    Y = 2.0 * X + 1.0 + rng.normal(0.0, 0.01, size=X.shape)
    described = client.upload_dataset("py-line", X, Y)
    assert (described["name"], described["rows"], described["columns"], described["outputs"]) == (
        "py-line", 120, ["x", "y"], 1)
    assert "py-line" in [d["name"] for d in client.datasets()]
    stored = client.dataset("py-line")
    # Every float reads back exactly.
    assert stored["train"]["inputs"] == X.tolist() and stored["train"]["targets"] == Y.tolist()

    run = client.start_run({"dataset": "py-line", "trials": 1, "days": 2, "threads": 1})
    run.wait(timeout=60)
    assert run.summary()["dataset"] == "py-line"
    predicted = run.predict(numpy.array([[-0.5], [0.5]]))
    assert isinstance(predicted, numpy.ndarray) and predicted.shape == (2, 1)
    assert numpy.allclose(predicted[:, 0], [0.0, 2.0], atol=0.1)
    with pytest.raises(wsmoe.ApiError) as error:
        client.upload_dataset("py-line", X, Y)
    assert error.value.status == 409


def test_upload_lists_with_a_day_column(client):
    xs = [i / 10 for i in range(40)]
    ys = [[x * x, -x] for x in xs]
    days = [1 + i // 20 for i in range(40)]
    described = client.upload_dataset("py-days", xs, ys, day=days, output_names=["sq", "neg"])
    assert described["columns"] == ["x", "day", "sq", "neg"] and described["day_column"] == "day"
    assert described["outputs"] == 2
    assert client.dataset("py-days")["days"] == [1, 2]
    run = client.start_run({"dataset": "py-days", "split": "column", "trials": 1, "threads": 1})
    assert run.wait(timeout=60)["config"]["days"] == 2
    client.delete_dataset("py-days")
    with pytest.raises(wsmoe.ApiError) as error:
        client.delete_dataset("py-days")
    assert error.value.status == 404
    with pytest.raises(ValueError, match="day has 3 values"):
        client.upload_dataset("short", xs, ys, day=[1, 2, 3])
    with pytest.raises(ValueError, match=r"X\[1\] has 2 values"):
        client.upload_dataset("ragged", [[1.0], [2.0, 3.0]], [1.0, 2.0])
    with pytest.raises(ValueError, match=r"Y\[1\] is an empty row"):
        client.upload_dataset("empty", [1.0, 2.0], [[1.0], []])
    with pytest.raises(ValueError, match=r"X\[0\] holds a value that is not a number"):
        client.upload_dataset("words", [["one"]], [1.0])


def test_bad_config_is_a_400_naming_the_key(client):
    with pytest.raises(wsmoe.ApiError) as error:
        client.start_run({"online": {"window": 0}})
    e = error.value
    assert (e.status, e.field) == (400, "online.window")
    assert str(e).startswith("400 online.window: ") and e.error in str(e)
    with pytest.raises(wsmoe.ApiError) as error:
        client.start_run({"online": {"windw": 3}})
    assert error.value.field == "online.windw" and "did you mean 'online.window'" in error.value.error


def test_bad_csv_is_a_400_with_line_and_column(client):
    with pytest.raises(wsmoe.ApiError) as error:
        client.upload_csv("bad", "a,b\n1,2\n3\n")
    e = error.value
    assert (e.status, e.field, e.line, e.column) == (400, "body", 3, 2)
    assert str(e).startswith("400 body (line 3, column 2): ")


def test_unknown_things_are_404(client):
    for call in (lambda: client.run(999999), lambda: client.sweep(999999), lambda: client.dataset("nothing-here"),
                 lambda: client.delete_dataset("nothing-here")):
        with pytest.raises(wsmoe.ApiError) as error:
            call()
        assert error.value.status == 404 and error.value.error


def test_an_unreachable_server_is_a_network_error():
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(wsmoe.NetworkError) as error:
        wsmoe.Client(f"http://127.0.0.1:{port}", timeout=5).health()
    assert error.value.status is None and isinstance(error.value, ConnectionError)
    assert f"127.0.0.1:{port}" in str(error.value)


def test_token(token_server, monkeypatch):
    monkeypatch.delenv("WSMOE_TOKEN", raising=False)
    anonymous = wsmoe.Client(token_server.url)
    assert anonymous.health()["status"] == "ok"  # the one open route
    for client in (anonymous, wsmoe.Client(token_server.url, token="wrong")):
        with pytest.raises(wsmoe.ApiError) as error:
            client.runs()
        assert error.value.status == 401 and "token" in error.value.error
    monkeypatch.setenv("WSMOE_TOKEN", TOKEN)  # taken from the environment when not given
    client = wsmoe.Client(token_server.url)
    run = client.start_run({"trials": 1, "days": 1, "threads": 1})
    events = []
    assert run.wait(progress=events.append, timeout=60)["status"] == "finished"
    assert any(event.name == "curve" for event in events)


def test_sweep_started_followed_and_downloaded(client, tmp_path):
    sweep = client.start_sweep(config={"dataset": "sine", "trials": 1, "threads": 1},
                               grid={"days": [1, 2], "optimization.iterations": [5, 10]})
    assert sweep.state["cells"] == 4
    seen = []
    state = sweep.wait(progress=seen.append, timeout=60, interval=0.1)
    assert state["status"] == "finished" and state["progress"]["finished"] == 4 and seen
    cells = sweep.cells()
    assert [c["values"] for c in cells] == [{"days": d, "optimization.iterations": i} for d in (1, 2) for i in (5, 10)]
    ranked = sweep.ranked()
    assert [c["summary"]["rmse_avg"] for c in ranked] == sorted(c["summary"]["rmse_avg"] for c in cells)
    assert sweep.best() == ranked[0] and state["best"]["run"] == ranked[0]["run"]
    runs = sweep.runs()
    assert [r.refresh()["sweep"] for r in runs] == [{"id": sweep.id, "cell": n} for n in (1, 2, 3, 4)]
    paths = sweep.download(tmp_path / "sweep", cells=True)
    header, rows = read_csv(tmp_path / "sweep" / "sweep.csv")
    assert header[:3] == ["cell", "param.days", "param.optimization.iterations"]
    assert [int(r["cell"]) for r in rows] == [1, 2, 3, 4] and {r["status"] for r in rows} == {"finished"}
    assert [float(r["rmse_avg"]) for r in rows] == [c["summary"]["rmse_avg"] for c in cells]
    assert (tmp_path / "sweep" / "cell-0003" / "summary.csv") in paths
    assert sweep.id in [s.id for s in client.sweeps()]
    with pytest.raises(wsmoe.ApiError) as error:
        sweep.cancel()
    assert error.value.status == 409
    sweep.delete()
    with pytest.raises(wsmoe.ApiError) as error:
        sweep.refresh()
    assert error.value.status == 404


def test_bad_sweep_names_the_part_of_the_spec(client):
    with pytest.raises(wsmoe.ApiError) as error:
        client.start_sweep({"grid": {"days": [1, -3]}})
    assert (error.value.status, error.value.field) == (400, "grid.days[1]")


def test_cancel_a_sweep(client):
    sweep = client.start_sweep(config=LONG, grid={"seed": [1, 2, 3]})
    assert sweep.cancel()["status"] in ("running", "cancelled")
    state = sweep.wait(timeout=60, interval=0.1)
    assert state["status"] == "cancelled" and state["progress"]["cancelled"] >= 1


# ---- the event stream's resumption, against a server that drops the connection ----------------


class DroppingServer:
    """Serves /api/runs/1/events twice: the first answer breaks off after point 2 (no end chunk); the
    second, asked with Last-Event-ID, sends point 3 and the final status."""

    def __init__(self):
        self.listener = socket.socket()
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(4)
        self.url = "http://127.0.0.1:%d" % self.listener.getsockname()[1]
        self.requests = []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    @staticmethod
    def _chunk(text):
        data = text.encode()
        return b"%x\r\n%s\r\n" % (len(data), data)

    def _serve(self):
        for answer in range(2):
            connection, _ = self.listener.accept()
            with connection:
                request = b""
                while b"\r\n\r\n" not in request:
                    request += connection.recv(4096)
                self.requests.append(request.decode())
                connection.sendall(b"HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\n"
                                   b"Transfer-Encoding: chunked\r\n\r\n")
                if answer == 0:
                    connection.sendall(self._chunk("retry: 3000\n\nevent: status\ndata: {\"id\":1,\"status\":\"running\","
                                                   "\"error\":null}\n\n: heartbeat\n\n"))
                    for seq in (1, 2):
                        connection.sendall(self._chunk(f"event: curve\nid: {seq}\ndata: {{\"seq\": {seq}}}\n\n"))
                    connection.sendall(self._chunk("event: curve\nid: 3\ndata: {\"seq\""))  # cut mid-event
                else:
                    connection.sendall(self._chunk("event: curve\nid: 3\ndata: {\"seq\": 3}\n\n"
                                                   "event: status\ndata: {\"id\":1,\"status\":\"finished\","
                                                   "\"error\":null}\n\n"))
                    connection.sendall(b"0\r\n\r\n")


def test_events_resume_with_last_event_id_after_a_dropped_connection():
    fake = DroppingServer()
    events = list(wsmoe.Run(wsmoe.Client(fake.url), 1).events(timeout=20))
    assert [(e.name, e.id) for e in events] == [("status", None), ("curve", "1"), ("curve", "2"), ("curve", "3"),
                                                ("status", None)]
    assert [e.data["seq"] for e in events if e.name == "curve"] == [1, 2, 3]
    assert "last-event-id" not in fake.requests[0].lower()
    assert "last-event-id: 2\r\n" in fake.requests[1].lower()  # point 3 was cut before its end
    fake.thread.join(5)
    fake.listener.close()
