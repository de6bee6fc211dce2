#!/usr/bin/env python3
"""A robot arm that learns its inverse dynamics one day at a time and sleeps each night (docs/python.md).

The suite's `arm2` task (docs/continual.md): a two-link arm whose torques follow from its joint angles,
velocities and accelerations, recorded on a different kind of motion each day. Each day the learner sees
only that day's samples (`learn_day`: online learning, then the night's pruning, EM under the KL trust
regions and validation); after each day, the example measures how well the model still knows every day so
far on that day's test motions: its retention. The same days learned by online learning alone (no nights)
show what the nights keep.

    PYTHONPATH=build/python /usr/bin/python3 examples/robot_days.py            # tables
    PYTHONPATH=build/python /usr/bin/python3 examples/robot_days.py --plot retention.png   # with matplotlib

Both learners are the suite's rows `wake_sleep` and `online` (the default profile): each final model is what
`wsmoe run` learns for `{"dataset": "arm2", "split": "column", "profile": "default", "method": …}` with
`trials: 1` and the same seed.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

try:
    import wsmoe
except ImportError:  # run from a built checkout without PYTHONPATH: the package the build assembled
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "build" / "python"))
    import wsmoe


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default="arm2", help="a built-in task with days of its own (default %(default)s)")
    parser.add_argument("--seed", type=int, default=1, help="the data's and the learner's seed (default %(default)s)")
    parser.add_argument("--plot", metavar="PNG", help="plot each day's retention into this file (needs matplotlib)")
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    return parser.parse_args()


def rmse(model, X, Y):
    return model.score(X, Y).rmse


def learn(method, data, seed):
    """Learns the task's days in order; returns the model and its retention: retention[t][d] is the test RMSE
    on day d's motions after day t (d ≤ t)."""
    days = np.unique(data.day)
    model = wsmoe.WakeSleepMoE(profile="default", method=method, seed=seed, days=len(days))
    retention = []
    for t, today in enumerate(days):
        model.learn_day(data.X[data.day == today], data.Y[data.day == today])
        retention.append([rmse(model, data.X_test[data.day_test == d], data.Y_test[data.day_test == d])
                          for d in days[:t + 1]])
        print(f"  {method:10s} day {t + 1}: {model.n_experts:3d} experts, RMSE on all days' test motions "
              f"{rmse(model, data.X_test, data.Y_test):.4f}")
    return model, retention


def print_retention(method, retention):
    print(f"\n{method}: RMSE on each day's test motions (rows: after day t; columns: day d)")
    print("        " + "".join(f"   day {d + 1}" for d in range(len(retention))))
    for t, row in enumerate(retention):
        print(f"day {t + 1:2d}  " + "".join(f"{value:9.4f}" for value in row))
    # Backward transfer: how the earlier days' RMSE moved from when they were learned to the end (docs/continual.md).
    if len(retention) > 1:
        bwt = np.mean([retention[-1][d] - retention[d][d] for d in range(len(retention) - 1)])
        print(f"bwt (mean change of an earlier day's RMSE by the end; > 0 is forgetting): {bwt:+.4f}")


def plot(path, results):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print(f"matplotlib is not installed: no plot (apt-get install python3-matplotlib)", file=sys.stderr)
        return
    figure, axes = plt.subplots(1, len(results), figsize=(5 * len(results), 3.5), sharey=True)
    for axis, (method, retention) in zip(np.atleast_1d(axes), results.items()):
        for d in range(len(retention)):
            axis.plot(range(d + 1, len(retention) + 1), [row[d] for row in retention[d:]], marker="o",
                      label=f"day {d + 1}")
        axis.set(title=method, xlabel="after day", ylabel="test RMSE on the day's motions")
        axis.legend(fontsize="small")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    print(f"plotted {path}")


def main():
    args = parse_args()
    data = wsmoe.dataset(args.task, seed=args.seed)
    if data.day is None:
        sys.exit(f"error: the task {args.task!r} has no days of its own (try arm2 or arm3)")
    print(f"{args.task}: {len(data.X)} training samples over {len(np.unique(data.day))} days, "
          f"inputs {', '.join(data.input_names)}; outputs {', '.join(data.output_names)}")
    results, figures = {}, {}
    for method in ("wake_sleep", "online"):
        model, retention = learn(method, data, args.seed)
        results[method] = retention
        figures[method] = {"retention": retention, "experts": model.n_experts,
                           "rmse": rmse(model, data.X_test, data.Y_test)}
    for method, retention in results.items():
        print_retention(method, retention)
    if args.plot:
        plot(args.plot, results)
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
