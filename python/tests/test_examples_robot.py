"""examples/robot_days.py as a user runs it: its final models are `wsmoe run`'s for the suite's rows."""
import csv
import json
import subprocess
import sys

import pytest

from conftest import REPO, wsmoe_binary

EXAMPLE = REPO / "examples" / "robot_days.py"


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    folder = tmp_path_factory.mktemp("robot")
    done = subprocess.run([sys.executable, str(EXAMPLE), "--seed", "2", "--json", str(folder / "figures.json")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "wake_sleep: RMSE on each day's test motions" in done.stdout and "bwt" in done.stdout
    return json.loads((folder / "figures.json").read_text())


@pytest.mark.parametrize("method", ["wake_sleep", "online"])
def test_each_learner_ends_where_wsmoe_run_ends(figures, method, tmp_path):
    config = {"profile": "default", "method": method, "dataset": "arm2", "split": "column", "trials": 1, "seed": 2}
    (tmp_path / "config.json").write_text(json.dumps(config))
    done = subprocess.run([wsmoe_binary(), "run", "--config", str(tmp_path / "config.json"), "--out",
                           str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "out" / "trials.csv", newline="") as f:
        trial = next(csv.DictReader(f))
    assert figures[method]["experts"] == int(trial["model_size"])
    assert figures[method]["rmse"] == pytest.approx(float(trial["rmse"]), rel=1e-12)
    with open(tmp_path / "out" / "retention.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    retention = figures[method]["retention"]  # retention[t][d]: after day t + 1, on day d + 1's test rows
    assert sum(len(row) for row in retention) == len(rows)
    for row in rows:
        after, region = int(row["after_day"]), int(row["region_day"])
        assert retention[after - 1][region - 1] == pytest.approx(float(row["rmse"]), rel=1e-12)


def test_the_nights_keep_what_the_days_taught(figures):
    # The suite's claim on arm2 (docs/continual.md): wake-sleep ends at or below online learning alone.
    assert figures["wake_sleep"]["rmse"] <= figures["online"]["rmse"]
