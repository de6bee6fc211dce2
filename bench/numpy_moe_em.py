#!/usr/bin/env python3
"""A straightforward numpy implementation of one plain EM iteration of the wsmoe mixture of experts
(docs/design.md §2, §4 with bounds off), timed on the same data and model sizes as `wsmoe bench`.

E-step (2.12): h_nk ∝ α_k N(x_n; μ_k, Σ_k) N(y_n; β_kᵀx̃_n, σ_k²), log-sum-exp over k.
M-step (2.14)–(2.17): α_k = N_k/N, μ_k, Σ_k weighted, β_k by weighted least squares.
This is what a user would write with numpy: one vectorised pass per expert over all N points.

    python3 bench/numpy_moe_em.py [--n 1000000] [--d 8] [--k 64] [--repeat 3]
prints the median seconds of one iteration (E + M) and the figures of every run.
"""
import argparse
import time

import numpy as np


def data(n, d, seed=21):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-1.0, 1.0, size=(n, d))
    y = np.sin(np.pi * x[:, 0]) + x[:, 1] * x[:, 2] + 0.5 * x[:, d - 1] + 0.1 * rng.standard_normal(n)
    return x, y[:, None]


def start_model(x, k, seed=5):
    rng = np.random.default_rng(seed)
    n, d = x.shape
    means = x[rng.choice(n, size=k, replace=False)]
    covs = np.repeat((np.var(x, axis=0) / k)[None, :] * np.eye(d)[None], k, axis=0)
    betas = rng.uniform(-1.0, 1.0, size=(k, d + 1, 1))
    return np.full(k, 1.0 / k), means, covs, betas, np.full(k, 0.1)


def em_iteration(x, y, alpha, means, covs, betas, var):
    n, d = x.shape
    k = len(alpha)
    xt = np.hstack([x, np.ones((n, 1))])
    log_terms = np.empty((n, k))
    for j in range(k):  # E-step, log space, through the Cholesky factor of Σ_j
        chol = np.linalg.cholesky(covs[j])
        z = np.linalg.solve(chol, (x - means[j]).T)  # triangular system solved as a general one, as most users do
        log_det = 2.0 * np.log(np.diag(chol)).sum()
        r = y - xt @ betas[j]
        log_terms[:, j] = (np.log(alpha[j]) - 0.5 * (d * np.log(2 * np.pi) + log_det + (z * z).sum(axis=0))
                           - 0.5 * (np.log(2 * np.pi * var[j]) + (r * r).sum(axis=1) / var[j]))
    top = log_terms.max(axis=1, keepdims=True)
    lse = top + np.log(np.exp(log_terms - top).sum(axis=1, keepdims=True))
    h = np.exp(log_terms - lse)
    nk = h.sum(axis=0)
    alpha = nk / n
    for j in range(k):  # M-step
        w = h[:, j]
        means[j] = w @ x / nk[j]
        diff = x - means[j]
        covs[j] = (diff * w[:, None]).T @ diff / nk[j]
        betas[j] = np.linalg.solve((xt * w[:, None]).T @ xt, (xt * w[:, None]).T @ y)
    return lse.sum(), alpha, means, covs, betas, var


def arguments(description):
    """--n, --d, --k, --repeat with the sizes of wsmoe bench's large EM case."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--n", type=int, default=1000000)
    parser.add_argument("--d", type=int, default=8)
    parser.add_argument("--k", type=int, default=64)
    parser.add_argument("--repeat", type=int, default=3)
    return parser.parse_args()


def main():
    args = arguments(__doc__)
    x, y = data(args.n, args.d)
    model = start_model(x, args.k)
    em_iteration(x, y, *[m.copy() for m in model])  # warm-up: the same starting point every run
    times = []
    for _ in range(args.repeat):
        copy = [m.copy() for m in model]
        t = time.perf_counter()
        em_iteration(x, y, *copy)
        times.append(time.perf_counter() - t)
    print(f"numpy MoE EM N={args.n} D={args.d} K={args.k}: median {np.median(times):.3f} s per iteration "
          f"(runs: {', '.join(f'{t:.3f}' for t in times)}); numpy {np.__version__}")


if __name__ == "__main__":
    main()
