"""Algorithm 2 of the paper: a genetic algorithm, as printed, seeded, vectorized.

Works in the unit box [0, 1]^d (each parameter normalised by its bounds), so
the exploration step alpha * N(0, 1) is a fraction of every parameter's range.
There is no elitism in the printed algorithm: each generation is replaced by
k children; the best member ever seen is the result.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from handcad.core.errors import HandcadError


@dataclass(frozen=True)
class GASettings:
    """The paper's inputs (Section II.C.3)."""
    k: int = 30
    k_p: int = 9
    alpha: float = 0.2
    crossover: float = 0.2   # C
    mutation: float = 0.3    # mu
    n_iter: int = 100
    max_attempts_per_child: int = 2000   # "while constraints not met": give up after this many
    n_ranked: int = 12                   # not the paper's: how many distinct good members the result keeps
    ranked_spacing: float = 0.3          # ... each this far (unit-box distance) from every better one kept


@dataclass(frozen=True)
class GAResult:
    u_best: np.ndarray
    j_best: float
    history: np.ndarray      # best J of each generation, (N + 1,)
    attempts: int            # children generated, rejected ones included
    ranked: np.ndarray = None    # (n, d): the best members seen, best first (u_best), mutually ranked_spacing apart
    ranked_j: np.ndarray = None  # (n,): their J


def _ranked(U, J, s: GASettings):
    """The best members of U by J (stable: the first seen wins a tie), each ``ranked_spacing`` from the better ones."""
    keep = []
    for i in np.argsort(-J, kind="stable"):
        if all(np.linalg.norm(U[i] - U[k]) > s.ranked_spacing for k in keep):
            keep.append(i)
            if len(keep) >= s.n_ranked:
                break
    return U[keep].copy(), J[keep].copy()


def _children(parents, n, rng, s: GASettings, feasible):
    """n feasible children; each attempt starts afresh from two distinct parents."""
    kp, d = parents.shape
    out, attempts, batch = [], 0, max(2 * n, 16)
    while len(out) < n:
        if attempts > s.max_attempts_per_child * n:
            raise HandcadError(f"genetic algorithm: no feasible child after {attempts} attempts; "
                               "the constraints and bounds leave (almost) no room")
        i1 = rng.integers(0, kp, batch)
        i2 = (i1 + rng.integers(1, kp, batch)) % kp          # distinct from i1
        child = parents[i1].copy()
        cross = rng.random((batch, d)) < s.crossover
        child[cross] = parents[i2][cross]
        mut = rng.random((batch, d)) < s.mutation
        child = child + np.where(mut, s.alpha * rng.standard_normal((batch, d)), 0.0)
        ok = np.all((child >= 0.0) & (child <= 1.0), axis=1) & feasible(child)
        out.extend(child[ok][: n - len(out)])
        attempts += batch
    return np.array(out), attempts


def ga(objective, feasible, P0, rng: np.random.Generator, settings: GASettings = GASettings(), progress=None) -> GAResult:
    """Maximize ``objective(U) -> (m,)`` over feasible U in [0,1]^d from the initial population P0 (k, d)."""
    s = settings
    P = np.asarray(P0, dtype=float)
    J = objective(P)
    order = np.argsort(-J, kind="stable")
    P, J = P[order], J[order]
    u_best, j_best = P[0].copy(), float(J[0])
    history, attempts = [j_best], 0
    seen_u, seen_j = [P], [J]
    for i in range(s.n_iter):
        P, n_att = _children(P[: s.k_p], s.k, rng, s, feasible)
        attempts += n_att
        J = objective(P)
        seen_u.append(P)
        seen_j.append(J)
        order = np.argsort(-J, kind="stable")
        P, J = P[order], J[order]
        if J[0] > j_best:
            u_best, j_best = P[0].copy(), float(J[0])
        history.append(float(J[0]))
        if progress:
            progress(i + 1, s.n_iter, j_best)
    ranked, ranked_j = _ranked(np.vstack(seen_u), np.concatenate(seen_j), s)
    return GAResult(u_best=u_best, j_best=j_best, history=np.array(history), attempts=attempts,
                    ranked=ranked, ranked_j=ranked_j)
