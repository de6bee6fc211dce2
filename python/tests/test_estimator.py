"""wsmoe.WakeSleepMoE against `wsmoe run` and `wsmoe predict`, and its handling of bad input (docs/python.md)."""
import copy
import csv
import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import wsmoe
from conftest import wsmoe_binary


def two_output_task(n=300, seed=1):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1, 1, (n, 2))
    Y = np.c_[np.sin(3 * X[:, 0]) * X[:, 1], X[:, 0] ** 2] + 0.05 * rng.normal(size=(n, 2))
    return X, Y


def write_csv(path, columns, header):
    with open(path, "w") as out:
        out.write(",".join(header) + "\n")
        for row in np.column_stack(columns):
            out.write(",".join(repr(float(v)) for v in row) + "\n")


def wsmoe_run(tmp_path, config):
    """Runs `wsmoe run` on `config`; returns its output folder."""
    (tmp_path / "config.json").write_text(json.dumps(config))
    out = tmp_path / "out"
    done = subprocess.run([wsmoe_binary(), "run", "--config", str(tmp_path / "config.json"), "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return out


def read_predictions(path, outputs):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(row[f"pred_{name}"]) for name in outputs] for row in rows])


# ---- the same learning as `wsmoe run` -------------------------------------------------------------

RUN_CASES = {
    # name: (learning keys, fit's keyword arguments beyond the data)
    "default profile, standardized, contiguous days": ({"profile": "default", "days": 3, "seed": 7}, {}),
    "thesis profile, random days, validated on the test set": (
        {"profile": "thesis", "days": 3, "seed": 2}, {"split": "random", "validation": "train"}),
    "online only, holdout validation off": ({"profile": "default", "method": "online", "days": 4, "seed": 5}, {}),
    "plain EM": ({"profile": "default", "method": "em", "em": {"experts": 5}, "seed": 3}, {}),
}


@pytest.mark.parametrize("case", RUN_CASES)
def test_fit_predicts_what_wsmoe_run_predicts(tmp_path, case):
    keys, fit_args = copy.deepcopy(RUN_CASES[case])
    X, Y = two_output_task()
    write_csv(tmp_path / "train.csv", [X, Y], ["x0", "x1", "y0", "y1"])
    split = fit_args.pop("split", "contiguous")
    run_config = dict(keys, dataset={"path": str(tmp_path / "train.csv"), "outputs": 2, "test_fraction": 0},
                      trials=1, split=split)
    if keys.get("method") == "em":
        del run_config["split"]
    out = wsmoe_run(tmp_path, run_config)
    if fit_args.pop("validation", None) == "train":  # a run with test_fraction 0 tests on its training points
        fit_args["validation"] = (X, Y)

    model = wsmoe.WakeSleepMoE(keys).fit(X, Y, split=split, **fit_args)
    expected = read_predictions(out / "predictions.csv", ["y0", "y1"])
    np.testing.assert_array_equal(model.predict(X), expected)  # bitwise: the same learning
    with open(out / "trials.csv", newline="") as f:
        trial = next(csv.DictReader(f))
    assert model.n_experts == int(trial["model_size"])
    assert model.score(X, Y).rmse == pytest.approx(float(trial["rmse"]), rel=1e-12)
    assert model.score(X, Y).log_likelihood == pytest.approx(float(trial["ll"]), rel=1e-12)


def test_fit_with_a_day_column_is_wsmoe_runs_split_column(tmp_path):
    X, Y = two_output_task(240, seed=4)
    day = np.repeat([3.0, 1.0, 2.0], 80)  # days by label, not by row order
    write_csv(tmp_path / "train.csv", [X, day, Y], ["x0", "x1", "session", "y0", "y1"])
    keys = {"profile": "default", "seed": 11}
    out = wsmoe_run(tmp_path, dict(keys, trials=1, split="column", dataset={
        "path": str(tmp_path / "train.csv"), "outputs": 2, "test_fraction": 0, "day_column": "session"}))
    model = wsmoe.WakeSleepMoE(keys).fit(X, Y, split="column", day=day)
    assert model.day == 3
    np.testing.assert_array_equal(model.predict(X), read_predictions(out / "predictions.csv", ["y0", "y1"]))


def test_learning_day_by_day_is_fit_over_those_days():
    X, Y = two_output_task(240, seed=6)
    day = np.repeat([1, 2, 3], 80)
    keys = {"profile": "default", "seed": 4, "days": 3}  # days: the run length online.window "auto" assumes
    fitted = wsmoe.WakeSleepMoE(keys).fit(X, Y, split="column", day=day)

    by_day = wsmoe.WakeSleepMoE(keys)
    for d in (1, 2):
        by_day.learn_day(X[day == d], Y[day == d])
    by_day.wake(X[day == 3], Y[day == 3]).sleep()  # the two halves of learn_day
    assert by_day.day == 3
    np.testing.assert_array_equal(by_day.predict(X), fitted.predict(X))
    np.testing.assert_array_equal(by_day.experts["beta"], fitted.experts["beta"])


def test_several_wakes_make_one_day():
    X, Y = two_output_task(200)
    model = wsmoe.WakeSleepMoE(profile="default")
    model.wake(X[:100], Y[:100]).wake(X[100:], Y[100:])
    assert model.day == 0 and model.n_experts > 0
    model.sleep()
    assert model.day == 1
    with pytest.raises(RuntimeError, match="no day to end"):
        model.sleep()


# ---- model.json, shared with the CLI ----------------------------------------------------------------

def test_a_model_saved_from_python_predicts_the_same_in_wsmoe_predict(tmp_path):
    X, Y = two_output_task()
    model = wsmoe.WakeSleepMoE(profile="default", days=2).fit(X, Y)
    model.save(tmp_path / "model.json")
    write_csv(tmp_path / "inputs.csv", [X], ["x0", "x1"])
    done = subprocess.run([wsmoe_binary(), "predict", "--model", str(tmp_path / "model.json"), "--input",
                           str(tmp_path / "inputs.csv"), "--out", str(tmp_path / "predictions.csv")],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    np.testing.assert_array_equal(read_predictions(tmp_path / "predictions.csv", ["0", "1"]), model.predict(X))


def test_a_model_from_wsmoe_run_loads_and_learns_on(tmp_path):
    X, Y = two_output_task()
    write_csv(tmp_path / "train.csv", [X, Y], ["x0", "x1", "y0", "y1"])
    out = wsmoe_run(tmp_path, {"profile": "default", "days": 2, "trials": 1, "seed": 9, "dataset": {
        "path": str(tmp_path / "train.csv"), "outputs": 2, "test_fraction": 0}})
    loaded = wsmoe.WakeSleepMoE.load(out / "model.json", profile="default")
    assert loaded.is_fitted and loaded.day == 2
    np.testing.assert_array_equal(loaded.predict(X), read_predictions(out / "predictions.csv", ["y0", "y1"]))
    assert loaded.standardizer is not None and loaded.standardizer["input_mean"].shape == (2,)

    loaded.learn_day(X[:100], Y[:100])  # a continued run's third day
    assert loaded.day == 3
    loaded.save(tmp_path / "again.json")
    again = wsmoe.WakeSleepMoE.load(tmp_path / "again.json")
    np.testing.assert_array_equal(again.predict(X), loaded.predict(X))


def test_a_bad_model_file_names_the_field(tmp_path):
    X, Y = two_output_task()
    wsmoe.WakeSleepMoE(profile="default").fit(X, Y).save(tmp_path / "model.json")
    document = json.loads((tmp_path / "model.json").read_text())
    document["gates"][1]["covariance"][0][0] = -1.0
    (tmp_path / "bad.json").write_text(json.dumps(document))
    with pytest.raises(ValueError, match="gates\\[1\\].covariance") as error:
        wsmoe.WakeSleepMoE.load(tmp_path / "bad.json")
    assert error.value.field == "gates[1].covariance"


# ---- what the model tells ----------------------------------------------------------------------------

def test_predict_gates_experts_and_shapes():
    X, Y = two_output_task()
    model = wsmoe.WakeSleepMoE(profile="default", days=2).fit(X, Y)
    mean, gates = model.predict(X[:7], return_gates=True)
    K = model.n_experts
    assert mean.shape == (7, 2) and gates.shape == (7, K)
    np.testing.assert_allclose(gates.sum(axis=1), 1.0, rtol=0, atol=1e-12)
    experts = model.experts
    assert experts["alpha"].shape == (K,) and experts["mean"].shape == (K, 2)
    assert experts["covariance"].shape == (K, 2, 2) and experts["beta"].shape == (K, 3, 2)
    assert experts["alpha"].sum() == pytest.approx(1.0, abs=1e-12) and (experts["variance"] > 0).all()
    experts["beta"][:] = 0.0  # a copy: the model is untouched
    np.testing.assert_array_equal(model.predict(X[:7]), mean)

    one_output = wsmoe.WakeSleepMoE(profile="default").fit(X, Y[:, 0])
    assert one_output.predict(X).shape == (300,)  # (samples,) for one output
    assert one_output.score(X, Y[:, 0]).rmse < np.std(Y[:, 0])


def test_arrays_of_any_layout_and_numeric_dtype_give_the_same_model():
    X, Y = two_output_task()
    reference = wsmoe.WakeSleepMoE(profile="default").fit(X, Y).predict(X)
    fortran = wsmoe.WakeSleepMoE(profile="default").fit(np.asfortranarray(X), np.asfortranarray(Y))
    np.testing.assert_array_equal(fortran.predict(X), reference)
    as_lists = wsmoe.WakeSleepMoE(profile="default").fit(X.tolist(), Y.tolist())
    np.testing.assert_array_equal(as_lists.predict(X[:, ::-1][:, ::-1]), reference)  # a strided view
    integers = wsmoe.WakeSleepMoE(profile="default").fit(np.round(X * 100).astype(np.int32), Y)
    assert integers.is_fitted


# ---- bad input ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("params, field, message", [
    ({"online": {"window": -1}}, "online.window", "at least 1"),
    ({"no_such_key": 1}, "no_such_key", ""),
    ({"profile": "nope"}, "profile", ""),
    ({"method": "magic"}, "method", ""),
    ({"dataset": "sine"}, "dataset", "fit\\(X, Y\\)"),
    ({"trials": 3}, "trials", "one per seed"),
    ({"split": "random"}, "split", "fit\\(X, Y, days=…, split=…\\)"),
    ({"init_model": "m.json"}, "init_model", "WakeSleepMoE.load"),
])
def test_a_bad_config_raises_value_error_naming_the_key(params, field, message):
    with pytest.raises(ValueError, match=message) as error:
        wsmoe.WakeSleepMoE(params)
    assert isinstance(error.value, wsmoe.ConfigError) and error.value.field == field


def test_the_messages_are_wsmoe_runs(tmp_path):
    (tmp_path / "config.json").write_text(json.dumps({"online": {"window": 0}}))
    done = subprocess.run([wsmoe_binary(), "run", "--config", str(tmp_path / "config.json")], capture_output=True,
                          text=True, timeout=60)
    with pytest.raises(ValueError) as error:
        wsmoe.WakeSleepMoE(online={"window": 0})
    assert str(error.value) in done.stderr


def test_set_params_validates_and_get_params_round_trips():
    model = wsmoe.WakeSleepMoE({"profile": "default"}, online={"splitting_threshold": 0.2})
    assert model.get_params() == {"profile": "default", "online": {"splitting_threshold": 0.2}}
    clone = type(model)(**model.get_params(deep=False))  # how scikit-learn's clone makes one
    assert clone.config == model.config
    model.set_params(online__window=50, seed=3)
    assert model.config["online"]["window"] == 50 and model.config["online"]["splitting_threshold"] == 0.2
    with pytest.raises(ValueError) as error:
        model.set_params(online__window=0)
    assert error.value.field == "online.window"
    assert model.config["online"]["window"] == 50  # a refused change leaves the estimator as it was


@pytest.mark.parametrize("X, Y, field", [
    (np.ones(10), np.ones(10), "X"),                         # 1-D inputs
    (np.ones((10, 2)), np.ones(9), "Y"),                     # rows that do not match
    (np.array([["a", "b"]] * 5), np.ones(5), "X"),           # not numbers
    (np.ones((5, 2), dtype=complex), np.ones(5), "X"),
    (np.ones((5, 2)), np.array([True] * 5), "Y"),
    (np.ones((0, 2)), np.ones(0), "X"),                      # no rows
    (np.array([[1.0, np.nan]] * 5), np.ones(5), "X[0]"),     # not finite, row named
    (np.ones((5, 2)), np.array([1, 2, np.inf, 4, 5.0]), "Y[2]"),
    (np.ones((5, 2, 1)), np.ones(5), "X"),
])
def test_bad_arrays_raise_value_error_naming_the_argument(X, Y, field):
    with pytest.raises(ValueError) as error:
        wsmoe.WakeSleepMoE(profile="default").fit(X, Y)
    assert error.value.field == field and str(error.value).startswith(field)


def test_arrays_that_do_not_fit_the_model_are_refused():
    X, Y = two_output_task()
    model = wsmoe.WakeSleepMoE(profile="default").fit(X, Y)
    with pytest.raises(ValueError, match="3 column\\(s\\), the model has 2") as error:
        model.predict(np.ones((4, 3)))
    assert error.value.field == "X"
    with pytest.raises(ValueError) as error:
        model.learn_day(X, Y[:, :1])
    assert error.value.field == "Y"
    before = model.predict(X)
    with pytest.raises(ValueError) as error:
        model.fit(X, Y, days=10_000)
    assert error.value.field == "days"
    np.testing.assert_array_equal(model.predict(X), before)  # a refused fit loses nothing
    with pytest.raises(ValueError) as error:
        model.fit(X, Y, split="column")
    assert error.value.field == "day"
    with pytest.raises(RuntimeError, match="learned nothing yet"):
        wsmoe.WakeSleepMoE().predict(X)


def test_validation_points_are_asked_for_exactly_when_the_config_validates_on_a_test_set():
    X, Y = two_output_task()
    with pytest.raises(ValueError, match="validation=\\(X, Y\\)") as error:
        wsmoe.WakeSleepMoE(profile="thesis").learn_day(X, Y)
    assert error.value.field == "validation"
    with pytest.raises(ValueError) as error:
        wsmoe.WakeSleepMoE(profile="default").learn_day(X, Y, validation=(X, Y))
    assert error.value.field == "validation"
    assert wsmoe.WakeSleepMoE(profile="thesis").learn_day(X, Y, validation=(X, Y)).day == 1


def test_method_em_learns_with_fit_only():
    X, Y = two_output_task()
    with pytest.raises(ValueError) as error:
        wsmoe.WakeSleepMoE(profile="default", method="em").learn_day(X, Y)
    assert error.value.field == "method"


# ---- threads ------------------------------------------------------------------------------------------

def test_learning_releases_the_gil():
    rng = np.random.default_rng(3)
    X = rng.uniform(-1, 1, (4000, 3))  # about half a second of learning
    Y = np.sin(X.sum(axis=1, keepdims=True))
    model = wsmoe.WakeSleepMoE(profile="default", days=4)
    learner = threading.Thread(target=model.fit, args=(X, Y))
    ticks = 0
    learner.start()
    started = time.perf_counter()
    while learner.is_alive():
        ticks += 1
        time.sleep(0.001)
    elapsed = time.perf_counter() - started
    learner.join()
    assert model.day == 4 and elapsed > 0.05  # long enough to tell
    # A thread that held the GIL would leave this loop one tick per switch interval (5 ms) at best.
    assert ticks > elapsed / 0.005, (ticks, elapsed)


def test_threads_may_share_an_estimator():
    X, Y = two_output_task()
    model = wsmoe.WakeSleepMoE(profile="default", days=2).fit(X, Y)
    expected = model.predict(X)
    results, errors = [], []

    def predict_and_learn(i):
        try:
            if i == 0:
                model.learn_day(X[:50], Y[:50])
            results.append(model.predict(X).shape)
        except Exception as error:  # noqa: BLE001 (reported below)
            errors.append(error)

    threads = [threading.Thread(target=predict_and_learn, args=(i,)) for i in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors and results == [(300, 2)] * 4
    assert model.day == 3 and not np.array_equal(model.predict(X), expected)


# ---- built-in data ------------------------------------------------------------------------------------

def test_builtin_datasets_are_the_runs_points(tmp_path):
    assert {"sine", "nelson", "arm2"} <= set(wsmoe.dataset_names())
    arm = wsmoe.dataset("arm2", seed=3)
    assert arm.X.shape[1] == len(arm.input_names) == 6 and arm.Y.shape[1] == len(arm.output_names) == 2
    assert arm.day is not None and len(arm.day) == len(arm.X) and len(set(arm.day)) > 1
    out = wsmoe_run(tmp_path, {"profile": "default", "dataset": "arm2", "split": "column", "trials": 1,
                               "seed": 3})
    with open(out / "predictions.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    test_inputs = np.array([[float(row[name]) for name in arm.input_names] for row in rows])
    np.testing.assert_array_equal(test_inputs, arm.X_test)
    with pytest.raises(ValueError, match="unknown dataset"):
        wsmoe.dataset("no-such-task")


def test_ctrl_c_stops_learning_and_keeps_a_model_to_go_on_from():
    script = """
import os, signal, threading
import numpy as np
import wsmoe
# Python's own Ctrl-C handler, whatever the disposition inherited (a shell's background job ignores SIGINT).
signal.signal(signal.SIGINT, signal.default_int_handler)
rng = np.random.default_rng(3)
X = rng.uniform(-1, 1, (20000, 3)); Y = np.sin(X.sum(axis=1))
# A night of up to 3 cycles of 400 EM iterations on 20000 points: seconds, polled for signals every iteration.
model = wsmoe.WakeSleepMoE(profile="default", days=3, optimization={"iterations": 400})
model.learn_day(X[:500], Y[:500])
threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT)).start()  # in the wake (40 ms here) or the night
try:
    model.learn_day(X, Y)
    print("finished")
except KeyboardInterrupt:
    print("interrupted", model.day, bool(np.isfinite(model.predict(X)).all()))
model.learn_day(X[:500], Y[:500])  # the open day goes on, and its night ends it
print("went on", model.day)
"""
    package = str(Path(wsmoe.__file__).resolve().parents[1])
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300,
                          env=dict(os.environ, PYTHONPATH=package))
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["interrupted 1 True", "went on 2"]
