"""examples/sweep_from_python.py as a user runs it, against the fixture server (conftest.py)."""
import csv
import json
import subprocess
import sys

from conftest import REPO

EXAMPLE = REPO / "examples" / "sweep_from_python.py"


def run_example(server, *args):
    return subprocess.run([sys.executable, str(EXAMPLE), "--url", server.url, *args], capture_output=True,
                          text=True, timeout=120)


def test_sweep_from_python_ranks_the_cells_and_saves_sweep_csv(server, tmp_path):
    done = run_example(server, "--samples", "3", "--trials", "1", "--days", "2", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert "3 cells on sine" in out and "finished  3/3 cells done" in out
    ranked = out.split("ranked by rmse_avg (ascending):\n")[1].split("\n\n")[0].splitlines()[1:]
    assert [int(line.split()[0]) for line in ranked] == [1, 2, 3]

    with open(tmp_path / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["cell"]) for r in rows] == [1, 2, 3] and {r["status"] for r in rows} == {"finished"}
    by_rmse = sorted(rows, key=lambda r: float(r["rmse_avg"]))
    assert [int(line.split()[1]) for line in ranked] == [int(r["cell"]) for r in by_rmse]

    best = by_rmse[0]
    assert f"best: cell {best['cell']} " in out and f"rmse_avg = {float(best['rmse_avg'])!r}" in out
    config = json.loads(out.split("best config: ")[1].split("\nsaved ")[0])
    assert (config["dataset"], config["trials"], config["days"]) == ("sine", 1, 2)
    assert config["online"]["splitting_threshold"] == float(best["param.online.splitting_threshold"])
    assert config["optimization"]["max_bound"] == float(best["param.optimization.max_bound"])
    assert config["optimization"]["iterations"] == int(best["param.optimization.iterations"])
    assert f"saved {tmp_path / 'sweep.csv'}" in out


def test_sweep_from_python_reports_the_server_error(server, tmp_path):
    done = run_example(server, "--samples", "2", "--task", "no-such-task", "--out", str(tmp_path))
    assert done.returncode == 1
    assert "error: 400 config.dataset.name: unknown dataset 'no-such-task'" in done.stderr
    assert not (tmp_path / "sweep.csv").exists()
