#!/usr/bin/env python3
"""The Python binding's overhead on predict (issue 19's target: within 10 % of the engine's own time).

A model learned on a D-input task, then predictions of N points timed, each the fastest of --repeat runs:
inside the engine (predict_original in C++ on a matrix of the inputs), once per call from Python as a
predict is made, and --repeat times back to back within one call (a loop whose later runs find their
memory already mapped: a floor no single call reaches); through the binding (wsmoe._engine.Learner.predict
on a Fortran-ordered float64 array: read in place); and through wsmoe.WakeSleepMoE.predict on a C-ordered
array (checked and converted once). The binding's overhead is its time against the engine's per call.
Prints the machine beside the figures.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_predict.py [--n 100000] [--d 4] [--repeat 7]
"""
import argparse
import platform
import time
from pathlib import Path

import numpy as np

import wsmoe


def cpu():
    """The CPU's model name and its widest vector extension, from /proc/cpuinfo."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return platform.processor() or "unknown CPU", "unknown"
    name = next((line.split(":", 1)[1].strip() for line in text.splitlines() if line.startswith("model name")), "?")
    flags = next((line.split(":", 1)[1].split() for line in text.splitlines() if line.startswith("flags")), [])
    isa = "AVX-512" if "avx512f" in flags else "AVX2" if "avx2" in flags else "SSE"
    return name, isa


def fastest(function, repeat):
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=100_000, help="points predicted (default %(default)s)")
    parser.add_argument("--d", type=int, default=4, help="inputs (default %(default)s)")
    parser.add_argument("--repeat", type=int, default=7, help="timed runs, the fastest kept (default %(default)s)")
    args = parser.parse_args()

    rng = np.random.default_rng(1)
    train = rng.uniform(-1, 1, (2000, args.d))
    model = wsmoe.WakeSleepMoE(profile="default", days=2).fit(train, np.sin(train.sum(axis=1)))
    X = rng.uniform(-1, 1, (args.n, args.d))
    fortran = np.asfortranarray(X)

    engine = min(model._engine.engine_predict_seconds(fortran, 1) for _ in range(args.repeat))
    engine_loop = model._engine.engine_predict_seconds(fortran, args.repeat)
    binding = fastest(lambda: model._engine.predict(fortran), args.repeat)
    estimator = fastest(lambda: model.predict(X), args.repeat)
    name, isa = cpu()
    print(f"{name} ({isa}), wsmoe {wsmoe._engine.__version__}, N = {args.n}, D = {args.d}, "
          f"K = {model.n_experts}, fastest of {args.repeat}")
    print(f"  engine (C++ predict_original), a call  {engine * 1e3:8.2f} ms")
    print(f"  engine, back to back in one call       {engine_loop * 1e3:8.2f} ms")
    print(f"  binding (_engine.Learner.predict, F)   {binding * 1e3:8.2f} ms   {binding / engine:.3f}× the engine")
    print(f"  WakeSleepMoE.predict (C-ordered)       {estimator * 1e3:8.2f} ms   {estimator / engine:.3f}× the engine")


if __name__ == "__main__":
    main()
