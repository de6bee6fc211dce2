#!/usr/bin/env python3
"""A random search over three hyperparameters of the wake-sleep method, driven from Python against a
running `wsmoe serve` (docs/python.md, "The REST client").

    ./build/wsmoe serve &                                   # http://127.0.0.1:8080
    PYTHONPATH=build/python /usr/bin/python3 examples/sweep_from_python.py --task sine --samples 12

It starts the sweep, prints its progress until it ends, prints the cells ranked by the sweep's metric and
the best cell's config (the base config with the best values, ready for `wsmoe run --config` or
POST /api/runs), and saves sweep.csv into --out.
"""
import argparse
import json
import os
import sys
from pathlib import Path

try:
    import wsmoe
except ImportError:  # run from a built checkout without PYTHONPATH: the package the build assembled
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "build" / "python"))
    import wsmoe

# The three keys searched and their ranges (the spec's `random.ranges`, docs/api.md "POST /api/sweeps").
RANGES = {
    "online.splitting_threshold": {"log_uniform": [1e-4, 0.5]},
    "optimization.max_bound": {"uniform": [0.1, 2.0]},
    "optimization.iterations": {"int_uniform": [5, 60]},
}


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--url", default=os.environ.get("WSMOE_URL", "http://127.0.0.1:8080"),
                        help="the server (default $WSMOE_URL, else %(default)s)")
    parser.add_argument("--token", default=None, help="the server's token (default $WSMOE_TOKEN)")
    parser.add_argument("--task", default="sine", help="a built-in task or uploaded dataset (default %(default)s)")
    parser.add_argument("--samples", type=int, default=12, help="random points searched (default %(default)s)")
    parser.add_argument("--trials", type=int, default=3, help="trials per point (default %(default)s)")
    parser.add_argument("--days", type=int, default=4, help="days each trial learns over (default %(default)s)")
    parser.add_argument("--seed", type=int, default=1, help="fixes the points and the trials (default %(default)s)")
    parser.add_argument("--rank", default="rmse_avg", help="the summary field ranking the cells (default %(default)s)")
    parser.add_argument("--out", default=".", help="the folder sweep.csv is saved in (default %(default)s)")
    return parser.parse_args()


def with_values(config, values):
    """`config` with each dotted key path of `values` set, as a sweep's cell sets it."""
    merged = json.loads(json.dumps(config))
    for path, value in values.items():
        *parents, last = path.split(".")
        node = merged
        for key in parents:
            node = node.setdefault(key, {})
        node[last] = value
    return merged


def print_progress(state):
    progress = state["progress"]
    done = progress["finished"] + progress["failed"]
    print(f"  {state['status']:<9} {done}/{progress['cells']} cells done, {progress['running']} running "
          f"({100 * progress['fraction']:.0f} %)", flush=True)


def print_ranked(sweep, rank):
    keys = sweep.state["keys"]
    print(f"\nranked by {rank} ({sweep.state['rank_order']}):")
    print(f"  {'rank':>4} {'cell':>4}  " + "  ".join(f"{key:>26}" for key in keys) + f"  {rank:>12}  {'model_size_avg':>14}")
    for place, cell in enumerate(sweep.ranked(), start=1):
        values = "  ".join(f"{cell['values'][key]:>26.6g}" for key in keys)
        summary = cell["summary"]
        print(f"  {place:>4} {cell['cell']:>4}  {values}  {wsmoe.client.as_number(summary[rank]):>12.6g}  "
              f"{summary['model_size_avg']:>14.4g}")
    failed = [cell for cell in sweep.cells() if cell["status"] == "failed"]
    for cell in failed:
        print(f"  cell {cell['cell']} failed: {cell['error']}")


def main():
    args = parse_args()
    client = wsmoe.Client(args.url, token=args.token)
    base = {"dataset": args.task, "trials": args.trials, "days": args.days, "seed": args.seed}
    try:
        sweep = client.start_sweep(config=base, random={"samples": args.samples, "ranges": RANGES}, rank=args.rank)
        print(f"sweep {sweep.id}: {sweep.state['cells']} cells on {args.task} at {args.url}", flush=True)
        state = sweep.wait(progress=print_progress)
        if state["status"] != "finished":
            print(f"sweep {sweep.id} ended {state['status']}", file=sys.stderr)
            return 1
        print_ranked(sweep, args.rank)
        best = state["best"]
        if best is None:
            print("no cell finished", file=sys.stderr)
            return 1
        cell = next(c for c in sweep.cells() if c["cell"] == best["cell"])
        print(f"\nbest: cell {best['cell']} (run {best['run']}), {args.rank} = {best['value']}")
        print("best config:", json.dumps(with_values(base, cell["values"]), indent=2))
        saved = sweep.download(args.out)[0]
        print(f"saved {saved}")
    except wsmoe.ApiError as e:  # NetworkError too
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
