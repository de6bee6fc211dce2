#!/usr/bin/python3
"""Issue 16's check of the default profile against a random search (tests/defaults_search/).

For each task × method (tests/defaults_search/<task>-<method>.json, 3 trials, seed 1, the default
profile), runs the base config alone (`wsmoe run`, the default run) and a random search of
tests/defaults_search/box.json around it (`wsmoe sweep --random`, 60 cells, the same trials, data and
seed), then prints a markdown table: the default's average test RMSE, the best cell's, their ratio
(the target is ≤ 1.5) and the worst default trial's RMSE over the test outputs' spread (the target is ≤ 1).

The spread is the RMSE of predicting each output's test mean: sqrt(mean over outputs of the population
variance of the test targets), which is the test outputs' population std for one output. It is taken per
trial from output_errors.csv (variance = rmse² / nmse) and checked against the targets in predictions.csv.

  /usr/bin/python3 scripts/defaults-search.py --wsmoe build/wsmoe --out /tmp/defaults-search
  /usr/bin/python3 scripts/defaults-search.py --task arm2 --method online --out /tmp/defaults-search

Runs already complete under --out are read, not run again (their time comes from timings.json there).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HERE = os.path.join(ROOT, "tests", "defaults_search")
TASKS = ("cross-4", "arm2", "arm3", "d8-4", "nelson-2", "tiny1d-4", "wide12-4")
METHODS = ("online", "wake_sleep")
RATIO_TARGET = 1.5


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def run(command):
    """Runs a wsmoe command from the repository root (the base configs' CSV paths are relative to it)."""
    start = time.monotonic()
    done = subprocess.run(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(command)} failed ({done.returncode}):\n{done.stderr}")
    return time.monotonic() - start


def spread_per_trial(run_dir):
    """Per trial: sqrt(mean over outputs of Var(test targets)), from output_errors.csv."""
    variances = {}
    for r in read_rows(os.path.join(run_dir, "output_errors.csv")):
        variance = float(r["rmse"]) ** 2 / float(r["nmse"]) if r["nmse"] else 0.0
        variances.setdefault(int(r["trial"]), []).append(variance)
    return {t: math.sqrt(sum(v) / len(v)) for t, v in variances.items()}


def spread_of_predictions(run_dir):
    """The same spread from predictions.csv's targets (the columns that have a pred_ column)."""
    rows = read_rows(os.path.join(run_dir, "predictions.csv"))
    targets = [c[len("pred_"):] for c in rows[0] if c.startswith("pred_")]
    variances = []
    for name in targets:
        values = [float(r[name]) for r in rows]
        mean = sum(values) / len(values)
        variances.append(sum((v - mean) ** 2 for v in values) / len(values))
    return math.sqrt(sum(variances) / len(variances)), len(rows)


def sweep_complete(out, samples):
    path = os.path.join(out, "sweep.csv")
    return os.path.exists(path) and len(read_rows(path)) == samples


def measure(args, task, method, timings):
    base = os.path.relpath(os.path.join(HERE, f"{task}-{method}.json"), ROOT)
    out = os.path.abspath(os.path.join(args.out, task, method))
    default_dir, search_dir = os.path.join(out, "default"), os.path.join(out, "search")
    key = f"{task}/{method}"
    with open(args.box) as f:
        samples = json.load(f)["samples"]

    if not os.path.exists(os.path.join(default_dir, "summary.csv")):
        timings[key + "/default"] = run([args.wsmoe, "run", "--config", base, "--out", default_dir])
    if not sweep_complete(search_dir, samples):
        if os.path.exists(search_dir):
            sys.exit(f"{search_dir} holds an incomplete sweep: remove it to run it again")
        print(f"{key}: sweeping {samples} cells ...", file=sys.stderr, flush=True)
        timings[key + "/search"] = run([args.wsmoe, "sweep", "--config", base, "--random", args.box,
                                        "--out", search_dir, "--threads", str(args.threads)])
        print(f"{key}: swept in {timings[key + '/search']:.0f} s", file=sys.stderr, flush=True)

    default = float(read_rows(os.path.join(default_dir, "summary.csv"))[0]["rmse_avg"])
    cells = read_rows(os.path.join(search_dir, "sweep.csv"))
    finished = [c for c in cells if c["status"] == "finished" and c["rmse_avg"] not in ("", "nan")]
    best = min(finished, key=lambda c: float(c["rmse_avg"]))
    spread = spread_per_trial(default_dir)
    trials = read_rows(os.path.join(default_dir, "trials.csv"))
    worst = max(float(r["rmse"]) / spread[int(r["trial"])] for r in trials)
    best_trial = min(trials, key=lambda r: float(r["rmse"]))
    check, test_points = spread_of_predictions(default_dir)
    if not math.isclose(check, spread[int(best_trial["trial"])], rel_tol=1e-6):
        print(f"{key}: outputs' spread {check:.6g} from predictions.csv, "
              f"{spread[int(best_trial['trial'])]:.6g} from output_errors.csv", file=sys.stderr)
    return {
        "task": task, "method": method, "default": default, "best": float(best["rmse_avg"]),
        "best_cell": best["cell"], "failed": len(cells) - len(finished), "worst": worst,
        "spread": sorted(set(round(s, 6) for s in spread.values())), "test_points": test_points,
        "size": float(read_rows(os.path.join(default_dir, "summary.csv"))[0]["model_size_avg"]),
        "seconds": timings.get(key + "/search"),
        "best_params": {k[len("param."):]: v for k, v in best.items() if k.startswith("param.")},
    }


def table(results):
    lines = ["| task | method | default RMSE | best of search (cell) | ratio | worst default trial / outputs' std "
             "| outputs' std | default size | search s |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in results:
        ratio = r["default"] / r["best"]
        mark = "" if ratio <= RATIO_TARGET else " ✗"
        worst_mark = "" if r["worst"] <= 1.0 else " ✗"
        seconds = f"{r['seconds']:.0f}" if r["seconds"] is not None else ""
        lines.append(f"| {r['task']} | {r['method']} | {r['default']:.4g} | {r['best']:.4g} ({r['best_cell']}) "
                     f"| {ratio:.2f}{mark} | {r['worst']:.3f}{worst_mark} | "
                     f"{'/'.join(f'{s:.4g}' for s in r['spread'])} | {r['size']:.1f} | {seconds} |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--wsmoe", default=os.path.join(ROOT, "build", "wsmoe"), help="the wsmoe binary")
    parser.add_argument("--out", required=True, help="folder for the runs (<task>/<method>/default, search)")
    parser.add_argument("--task", action="append", choices=TASKS, help="only these tasks (repeatable)")
    parser.add_argument("--method", action="append", choices=METHODS, help="only these methods (repeatable)")
    parser.add_argument("--box", default=os.path.join(HERE, "box.json"), help="the random-search spec")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    args.wsmoe = os.path.abspath(args.wsmoe)
    args.box = os.path.abspath(args.box)
    os.makedirs(args.out, exist_ok=True)

    timings_path = os.path.join(args.out, "timings.json")
    timings = json.load(open(timings_path)) if os.path.exists(timings_path) else {}
    results = []
    for method in args.method or METHODS:  # every task's online first, then wake_sleep
        for task in args.task or TASKS:
            results.append(measure(args, task, method, timings))
            with open(timings_path, "w") as f:
                json.dump(timings, f, indent=1, sort_keys=True)
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    print(table(results))
    failed = [r for r in results if not (r["default"] <= RATIO_TARGET * r["best"] and r["worst"] <= 1.0)]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
