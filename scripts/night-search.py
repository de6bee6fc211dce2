#!/usr/bin/python3
"""The night's check (docs/reliability.md, "A night that cannot blow up").

For each suite task named, runs a configuration twice with the same seeds and data: as `online` and as
`wake_sleep` (the suite's rows of that task on the default profile, `wsmoe suite`, with the keys of
--config laid over them). With --random, every configuration of a random-search spec
(tests/night_search/box.json, the format of `wsmoe sweep --random`) instead of one. A trial fails when
its wake-sleep test RMSE exceeds max(3 × the test outputs' population std, 1.25 × the online RMSE of the
same configuration and trial). With --each (issue 14's check of one configuration) a trial fails above
3 × the outputs' std, and a configuration fails when its average wake-sleep RMSE exceeds 1.25 × its
average online RMSE. Prints one line per task and every failure, with the largest factor by which a night
and a wake after a night raised that trial's test RMSE (curves.csv); exits 1 if any failed.

With --control, each wake-sleep configuration runs a third time with the same wake and seeds but a night
that can hardly move the model (CONTROL_NIGHT: no pruning or validation, a few bounded iterations within
a KL of 1e-9, priors bounded too). A chaotic wake amplifies even that into a failure, so a trial then
counts only when its control trial stays within the same limit: it fails because of its night.
docs/reliability.md has what the control shows on the box.

  /usr/bin/python3 scripts/night-search.py --random tests/night_search/box.json \
      --task cross-4 --task arm2 --out /tmp/night-search
  /usr/bin/python3 scripts/night-search.py --config tests/night_search/issue-14.json --trials 3 \
      --task sine-4 --task arm2 ... --out /tmp/night-check
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
METHODS = ("online", "wake_sleep")
# The control's night: every gate, line and prior within a KL of 1e-9 of the day's model, nothing pruned.
CONTROL_NIGHT = {
    "pruning": {"enabled": False},
    "optimization": {"enabled": True, "bounds": True, "max_bound": 1e-9, "iterations": 5, "bound_priors": True},
    "validation": {"enabled": False},
}


def run(command):
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(command)} failed ({done.returncode}):\n{done.stderr}")


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def trial_rmse(cell_dir):
    return {int(r["trial"]): float(r["rmse"]) for r in read_rows(os.path.join(cell_dir, "trials.csv"))}


def trial_spread(cell_dir):
    """sqrt(mean over outputs of Var(y_m)) per trial, from output_errors.csv (Var = rmse² / nMSE)."""
    variances = {}
    for r in read_rows(os.path.join(cell_dir, "output_errors.csv")):
        if r["nmse"]:
            variances.setdefault(int(r["trial"]), []).append(float(r["rmse"]) ** 2 / float(r["nmse"]))
    return {t: math.sqrt(sum(v) / len(v)) for t, v in variances.items()}


def laid_over(config, keys):
    """`config` with the nested `keys` laid over it (a copy)."""
    merged = dict(config)
    for key, value in keys.items():
        merged[key] = laid_over(merged.get(key, {}), value) if isinstance(value, dict) else value
    return merged


def day_steps(cell_dir, trial):
    """The test RMSE after each day's wake and at the end of its night, from curves.csv: [(day, wake, end)]."""
    steps = {}
    for r in read_rows(os.path.join(cell_dir, "curves.csv")):
        if int(r["trial"]) != trial:
            continue
        day = int(r["day"])
        wake, _ = steps.get(day, (None, None))
        steps[day] = (float(r["rmse"]) if r["phase"] == "wake" else wake, float(r["rmse"]))
    return [(day, wake, end) for day, (wake, end) in sorted(steps.items())]


def where_it_rose(cell_dir, trial):
    """Which step raised the trial's test RMSE most: a night (wake's end to night's end) or a wake after a
    night (the night's end to the next wake's end), each as a factor with its day."""
    steps = day_steps(cell_dir, trial)
    nights = [(end / wake, day) for day, wake, end in steps if wake]
    wakes = [(steps[i][1] / steps[i - 1][2], steps[i][0]) for i in range(1, len(steps)) if steps[i - 1][2]]
    night, wake = max(nights, default=(1.0, 0)), max(wakes, default=(1.0, 0))
    return f"largest rise in a night x{night[0]:.3g} (day {night[1]}), in a wake x{wake[0]:.3g} (day {wake[1]})"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--binary", default=os.path.join(ROOT, "build", "wsmoe"))
    parser.add_argument("--config", help="keys laid over every run (wsmoe suite --config)")
    parser.add_argument("--random", help="a random-search spec: run each of its configurations")
    parser.add_argument("--task", action="append", required=True, help="a suite task (repeatable)")
    parser.add_argument("--each", action="store_true", help="fail above either limit, not only above both")
    parser.add_argument("--control", action="store_true",
                        help="also run each configuration with CONTROL_NIGHT; fail only where that passes")
    parser.add_argument("--trials", type=int, default=2)
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--out", required=True, help="a fresh folder for the runs")
    args = parser.parse_args()

    # The suite's resolved configs of each task's online and wake_sleep rows are the sweeps' bases.
    bases = os.path.join(args.out, "bases")
    command = [args.binary, "suite", "--trials", "1", "--out", bases] + (["--config", args.config] if args.config else [])
    for task in args.task:
        command += ["--task", task]
    for method in METHODS:
        command += ["--method", method]
    run(command)

    failures = 0
    for task in args.task:
        cells = {}
        for method in METHODS:
            with open(os.path.join(bases, task, method, "config.json")) as f:
                base = json.load(f)["config"]  # config.json: {"commit", "config", "version"}
            base["trials"] = args.trials
            base["threads"] = args.threads
            base_path = os.path.join(args.out, f"{task}-{method}.json")
            with open(base_path, "w") as f:
                json.dump(base, f)
            out = os.path.join(args.out, task, method)
            if args.random:
                run([args.binary, "sweep", "--config", base_path, "--random", args.random, "--out", out])
                cells[method] = sorted(d for d in os.listdir(out) if d.startswith("cell-"))
            else:
                run([args.binary, "run", "--config", base_path, "--out", os.path.join(out, "single")])
                cells[method] = ["single"]
        worst, worst_spread, worst_online, failed, excused = 0.0, 0.0, 0.0, [], 0
        for cell in cells["wake_sleep"]:
            online = trial_rmse(os.path.join(args.out, task, "online", cell))
            night_dir = os.path.join(args.out, task, "wake_sleep", cell)
            night, spread = trial_rmse(night_dir), trial_spread(night_dir)
            control = None
            if args.control:
                with open(os.path.join(night_dir, "config.json")) as f:
                    control_config = laid_over(json.load(f)["config"], CONTROL_NIGHT)
                control_path = os.path.join(args.out, task, f"control-{cell}.json")
                with open(control_path, "w") as f:
                    json.dump(control_config, f)
                control_dir = os.path.join(args.out, task, "control", cell)
                run([args.binary, "run", "--config", control_path, "--out", control_dir])
                control = trial_rmse(control_dir)
            mean_night, mean_online = sum(night.values()) / len(night), sum(online.values()) / len(online)
            if args.each and not mean_night <= 1.25 * mean_online:
                failed.append(f"  {cell}: average wake_sleep {mean_night:.4g} > 1.25 x online {mean_online:.4g}")
            for t, rmse in night.items():
                limit = 3.0 * spread[t] if args.each else max(3.0 * spread[t], 1.25 * online[t])
                worst = max(worst, rmse / limit)
                worst_spread = max(worst_spread, rmse / spread[t])
                worst_online = max(worst_online, rmse / online[t])
                if rmse <= limit:
                    continue
                if control is not None and not control[t] <= limit:
                    excused += 1  # the control's near-null night fails as well: the wake's chaos, not this night
                    continue
                failed.append(f"  {cell} trial {t}: wake_sleep {rmse:.4g} > {limit:.4g} "
                              f"(online {online[t]:.4g}, outputs' std {spread[t]:.4g}"
                              + (f", control {control[t]:.4g}" if control is not None else "") + "); "
                              + where_it_rose(night_dir, t))
        print(f"{task}: {len(cells['wake_sleep'])} configurations x {args.trials} trials, "
              f"{len(failed)} trials over the limit"
              + (f" where the control is not ({excused} more where it is too)" if args.control else "")
              + f", largest RMSE / limit {worst:.3f}, "
              f"largest wake_sleep / online {worst_online:.3f}, largest RMSE / outputs' std {worst_spread:.3f}")
        for line in failed:
            print(line)
        failures += len(failed)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
