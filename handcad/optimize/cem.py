"""Algorithm 1 of the paper: the cross-entropy method, as printed, seeded.

Maximizes ``objective(W) -> J`` over W in [0, 1]^d, where ``objective``
takes a batch (m, d) and returns (m,).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CEMSettings:
    """The paper's inputs (Section II.B): k, k_e, epsilon, N, Sigma_0 = sigma0_scale * I."""
    k: int = 10
    k_e: int = 3
    epsilon: float = 0.01
    n_iter: int = 100
    sigma0_scale: float = 2.0


@dataclass(frozen=True)
class CEMResult:
    w_best: np.ndarray
    j_best: float
    history: np.ndarray   # J of the evaluated mean W at each iteration, (N,)


def cem(objective, dim: int, rng: np.random.Generator, settings: CEMSettings = CEMSettings(),
        lower=None) -> CEMResult:
    """W_0 ~ U[0,1]^d; each iteration: k samples ~ N(W, Sigma) clipped into [0,1] (into [lower, 1] when a lower
    bound per dimension is given: W_0 and every sample are clipped up to it, the random draws unchanged),
    W = mean of the k_e best, Sigma = eps/(eps+k_e) I + sum_j (W_j - W)^T (W_j - W)
    (a sum, as printed), then W is evaluated and the best W so far kept."""
    s = settings
    lo = np.zeros(dim) if lower is None else np.asarray(lower, dtype=float)
    W = np.maximum(rng.uniform(0.0, 1.0, dim), lo)
    sigma = s.sigma0_scale * np.eye(dim)
    w_best, j_best = W.copy(), float(objective(W[None, :])[0])
    history = np.empty(s.n_iter)
    for i in range(s.n_iter):
        pop = np.clip(rng.multivariate_normal(W, sigma, size=s.k, method="cholesky"), lo, 1.0)
        J = objective(pop)
        elite = pop[np.argsort(-J, kind="stable")[: s.k_e]]
        W = elite.mean(axis=0)
        dev = elite - W
        sigma = s.epsilon / (s.epsilon + s.k_e) * np.eye(dim) + dev.T @ dev
        jw = float(objective(W[None, :])[0])
        history[i] = jw
        if jw > j_best:
            w_best, j_best = W.copy(), jw
    return CEMResult(w_best=w_best, j_best=j_best, history=history)
