"""scripts/night-search.py, the night's check of docs/reliability.md: its pieces on hand-made files, and
whole runs on sine-4 that pass and fail (with --control and --each)."""
import csv
import importlib.util
import json
import subprocess
import sys

from conftest import REPO, wsmoe_binary

SCRIPT = REPO / "scripts" / "night-search.py"


def night_search():
    spec = importlib.util.spec_from_file_location("night_search", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write_curves(folder, rows):
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "curves.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["trial", "step", "day", "phase", "iteration", "model_size", "ll", "rmse"])
        for step, (trial, day, phase, rmse) in enumerate(rows):
            writer.writerow([trial, step, day, phase, 1, 3, -1.0, rmse])


def test_laid_over_merges_nested_keys_and_keeps_the_rest():
    ns = night_search()
    base = {"trials": 2, "optimization": {"bounds": False, "iterations": 40}, "pruning": {"rule": "merge"}}
    merged = ns.laid_over(base, {"optimization": {"bounds": True}, "validation": {"enabled": False}})
    assert merged == {"trials": 2, "optimization": {"bounds": True, "iterations": 40}, "pruning": {"rule": "merge"},
                      "validation": {"enabled": False}}
    assert base["optimization"]["bounds"] is False  # a copy


def test_where_it_rose_names_the_night_or_the_wake_that_raised_the_rmse_most(tmp_path):
    ns = night_search()
    write_curves(tmp_path, [
        (0, 1, "wake", 1.0), (0, 1, "optimize", 1.1), (0, 1, "validate", 1.2),  # night 1: x1.2
        (0, 2, "wake", 6.0), (0, 2, "prune", 6.0),                              # wake 2: x5 from 1.2
        (0, 3, "wake", 6.0), (0, 3, "optimize", 18.0),                          # night 3: x3
        (1, 1, "wake", 2.0), (1, 1, "optimize", 2.0),                           # another trial
    ])
    assert ns.day_steps(tmp_path, 0) == [(1, 1.0, 1.2), (2, 6.0, 6.0), (3, 6.0, 18.0)]
    assert ns.where_it_rose(tmp_path, 0) == "largest rise in a night x3 (day 3), in a wake x5 (day 2)"
    assert ns.where_it_rose(tmp_path, 1) == "largest rise in a night x1 (day 1), in a wake x1 (day 0)"


def run_search(tmp_path, *arguments):
    return subprocess.run([sys.executable, str(SCRIPT), "--binary", wsmoe_binary(), "--task", "sine-4",
                           "--threads", "1", "--out", str(tmp_path / "out"), *arguments],
                          capture_output=True, text=True, timeout=300)


def test_a_random_box_with_its_control_passes_on_the_default_night(tmp_path):
    box = tmp_path / "box.json"
    box.write_text(json.dumps({"samples": 2, "ranges": {"optimization.max_bound": {"log_uniform": [0.01, 1.0]}}}))
    done = run_search(tmp_path, "--random", str(box), "--control")
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.startswith("sine-4: 2 configurations x 2 trials, 0 trials over the limit where the control is not")
    control = json.loads((tmp_path / "out" / "sine-4" / "control-cell-0001.json").read_text())
    assert control["optimization"]["max_bound"] == 1e-9 and control["optimization"]["bound_priors"] is True
    assert control["pruning"]["enabled"] is False and control["validation"]["enabled"] is False
    assert (tmp_path / "out" / "sine-4" / "control" / "cell-0002" / "trials.csv").is_file()


def test_a_night_that_forgets_fails_and_its_control_does_not_excuse_it(tmp_path):
    # swa with a high threshold deletes the earlier days' experts of a contiguous split: forgetting by design.
    overlay = tmp_path / "swa.json"
    overlay.write_text(json.dumps({"pruning": {"rule": "swa", "threshold": 0.5}}))
    done = run_search(tmp_path, "--config", str(overlay), "--each", "--control")
    assert done.returncode == 1, done.stdout + done.stderr
    lines = done.stdout.splitlines()
    assert "(0 more where it is too)" in lines[0]
    assert any(line.startswith("  single: average wake_sleep") for line in lines)
    trial_lines = [line for line in lines if line.startswith("  single trial")]
    assert trial_lines and all("control" in line and "largest rise in a night" in line for line in trial_lines)
