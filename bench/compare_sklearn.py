#!/usr/bin/env python3
"""scikit-learn's GaussianMixture (full covariance) on the inputs of `wsmoe bench`'s EM case:
seconds per EM iteration, timed as fit() with max_iter = 1 and max_iter = 1 + R from the same
start (the difference over R is the per-iteration cost, without the initialisation).
This is the gating half of the mixture of experts only (no experts, no targets).

    python3 bench/compare_sklearn.py [--n 1000000] [--d 8] [--k 64] [--repeat 3]
"""
import time
import warnings

import numpy as np
import sklearn
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import GaussianMixture

from numpy_moe_em import arguments, data


def main():
    args = arguments(__doc__)
    x, _ = data(args.n, args.d)  # the inputs of numpy_moe_em.py and wsmoe bench's EM case
    rng = np.random.default_rng(5)
    means = x[rng.choice(args.n, size=args.k, replace=False)]
    precisions = np.repeat(np.eye(args.d)[None] * args.k * 3.0, args.k, axis=0)
    warnings.simplefilter("ignore", ConvergenceWarning)

    def fit_seconds(iterations):
        gm = GaussianMixture(n_components=args.k, covariance_type="full", max_iter=iterations, tol=0.0,
                             init_params="random", means_init=means, precisions_init=precisions, weights_init=np.full(args.k, 1.0 / args.k))
        t = time.perf_counter()
        gm.fit(x)
        return time.perf_counter() - t

    per_iteration = []
    for _ in range(args.repeat):
        one = fit_seconds(1)
        three = fit_seconds(3)
        per_iteration.append((three - one) / 2.0)
    print(f"sklearn GaussianMixture full N={args.n} D={args.d} K={args.k}: median {np.median(per_iteration):.3f} s "
          f"per iteration (runs: {', '.join(f'{t:.3f}' for t in per_iteration)}); scikit-learn {sklearn.__version__}, "
          f"numpy {np.__version__}")


if __name__ == "__main__":
    main()
