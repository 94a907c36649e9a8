"""Gusev's SDP approximation of the stabilising solution of the periodic Riccati equation (Hareide 9.3).

Every T-periodic solution H of the Riccati *inequality* R(H, t) >= 0 (132) lies below the
stabilising solution H+ (133); so H+ is the maximiser of int tr H over them (136). With the
Schur complement (134) the inequality is the LMI

    [[H' + A^T H + H A + Q, H B], [B^T H, R]] >= 0,

and restricting H to polynomials of degree M and the LMI to N sample times gives a finite SDP
P_{M,N} whose solution tends to H+ as M -> infinity with N / M^3 -> infinity (140).

For the hybrid gait the cycle has jumps x_perp+ = J_k x_perp- between its phases, so H is one
polynomial per phase (Chebyshev in t on [0, T_k]) joined by the jump inequalities
H_k(T_k) <= J_k^T H_{k+1}(0) J_k + Q_d (the hybrid form of (132)); a single trigonometric
polynomial over the whole period as in (137) cannot jump at the switches. Hareide's (135) also
prints a stray "- H(t)" in the upper-left block; the Schur complement of (130) has none.
Bounds (139) -d I <= H(t_j) <= d I keep the problem bounded. Solved with cvxpy (Clarabel, or SCS).
"""
from __future__ import annotations

import time

import numpy as np
from numpy.polynomial import chebyshev as C

from .riccati import Gain, _weights

__all__ = ["sdp_riccati"]


def _scaling(tab, Q, R):
    """Diagonal S equilibrating the problem: sqrt of the diagonal of the algebraic Riccati solution of
    (A(0) - I, B(0)) (a cheap, independent estimate of H's scale; H is solved as S^-1 H S^-1)."""
    from scipy.linalg import solve_continuous_are
    A, B = tab(0, 0.0)
    try:
        P = solve_continuous_are(A - np.eye(tab.dim), B, Q, R)
        s = np.sqrt(np.maximum(np.diag(P), 1e-12))
    except (np.linalg.LinAlgError, ValueError):
        s = np.ones(tab.dim)
    return s / np.exp(np.mean(np.log(s)))


def sdp_riccati(tab, Q=None, R=None, Qd=None, *, degree: int = 6, samples: int = 40, bound: float = 1e6,
                solver: str | None = None, verbose: bool = False, scale=True) -> Gain:
    """The SDP P_{M,N} with M = ``degree`` and N = ``samples`` per phase; returns the gain K = -R^-1 B^T H
    on the tabulated times, with H per phase in ``gain.H`` and the solver's report in ``gain.info``.
    ``scale`` equilibrates the coordinates first (True: :func:`_scaling`; an array: the diagonal; False: none);
    the answer is the same H, the solver's conditioning is not."""
    try:
        import cvxpy as cp
    except ImportError as exc:                   # pragma: no cover - cvxpy is a dependency of this room
        raise ImportError(f"the SDP controller needs cvxpy (pip install cvxpy): {exc}") from None
    if not isinstance(degree, (int, np.integer)) or degree < 1:
        raise ValueError(f"degree must be a positive integer, got {degree!r}")
    if not isinstance(samples, (int, np.integer)) or samples < degree + 1:
        raise ValueError(f"samples must be an integer >= degree + 1 = {degree + 1}, got {samples!r}")
    Q, R = _weights(tab, Q, R)
    d, m, K = tab.dim, tab.m, len(tab.T)
    Qd = np.zeros((d, d)) if Qd is None else np.asarray(Qd, dtype=float)
    sv = _scaling(tab, Q, R) if scale is True else (np.ones(d) if scale is False else np.asarray(scale, float))
    S, Si = np.diag(sv), np.diag(1 / sv)
    # in x~ = S x: A~ = S A S^-1, B~ = S B, J~ = S J S^-1, Q~ = S^-1 Q S^-1, H = S H~ S
    Qs, Qds = Si @ Q @ Si, Si @ Qd @ Si
    coef = [[cp.Variable((d, d), symmetric=True) for _ in range(degree + 1)] for _ in range(K)]

    def basis(k, t):
        T = tab.T[k]
        s = 2 * t / T - 1
        V = C.chebvander(np.atleast_1d(s), degree)[0]
        D = np.array([C.chebval(s, C.chebder(np.eye(degree + 1)[j])) for j in range(degree + 1)]) * 2 / T
        return V, D

    def H(k, t):
        V, _ = basis(k, t)
        return sum(V[j] * coef[k][j] for j in range(degree + 1))

    cons, obj = [], 0
    for k in range(K):
        ts = tab.T[k] * (1 - np.cos(np.pi * (np.arange(samples) + 0.5) / samples)) / 2   # Chebyshev points
        for t in ts:
            V, D = basis(k, t)
            Hk = sum(V[j] * coef[k][j] for j in range(degree + 1))
            dH = sum(D[j] * coef[k][j] for j in range(degree + 1))
            A, B = tab(k, t)
            A, B = S @ A @ Si, S @ B
            top = dH + A.T @ Hk + Hk @ A + Qs
            lmi = cp.bmat([[top, Hk @ B], [B.T @ Hk, R]])
            cons.append((lmi + lmi.T) / 2 >> 0)
        for t in np.linspace(0.0, tab.T[k], 5):                 # (139), at a few times: it only bounds
            Hk = H(k, t)
            cons += [Hk << bound * np.eye(d), Hk >> -bound * np.eye(d)]
        # int_0^T tr H dt exactly: int T_j(s) ds over [-1, 1] is 2/(1 - j^2) for even j, 0 for odd j
        w = np.array([2.0 / (1 - j * j) if j % 2 == 0 else 0.0 for j in range(degree + 1)]) * tab.T[k] / 2
        obj = obj + sum(w[j] * cp.trace(coef[k][j]) for j in range(degree + 1))
    for k in range(K):
        nxt = (k + 1) % K
        J = S @ tab.J[k] @ Si
        gap = J.T @ H(nxt, 0.0) @ J + Qds - H(k, tab.T[k])
        cons.append((gap + gap.T) / 2 >> 0)
    prob = cp.Problem(cp.Maximize(obj), cons)
    t0 = time.perf_counter()
    tried = [solver] if solver else [s for s in ("CLARABEL", "SCS") if s in cp.installed_solvers()]
    chosen, errors = None, []
    for name in tried:                       # Clarabel first; SCS if it breaks down (badly scaled problems)
        try:
            prob.solve(solver=name, verbose=verbose)
            chosen = name
            if prob.status in ("optimal", "optimal_inaccurate"):
                break
        except cp.error.SolverError as exc:
            errors.append(f"{name}: {exc}")
    wall = time.perf_counter() - t0
    if chosen is None:
        raise RuntimeError(f"SDP P_(M={degree}, N={samples}): every solver failed ({'; '.join(errors)})")
    if prob.status not in ("optimal", "optimal_inaccurate"):
        raise RuntimeError(f"SDP P_(M={degree}, N={samples}) is {prob.status} ({chosen}): no stabilising "
                           "approximation found; the transverse system may not be stabilisable")
    Rinv = np.linalg.inv(R)
    sched, Hs = [], []
    for k in range(K):
        ts = tab.t[k]
        Hv = np.array([S @ np.asarray(H(k, t).value) @ S for t in ts])
        Hv = (Hv + np.transpose(Hv, (0, 2, 1))) / 2
        Ks = np.array([-Rinv @ tab(k, t)[1].T @ Hh for t, Hh in zip(ts, Hv)])
        sched.append((ts, Ks))
        Hs.append((ts, Hv))
    g = Gain("sdp", sched, {"degree": int(degree), "samples": int(samples), "status": prob.status,
                            "solver": chosen, "wall_time": wall, "objective": float(prob.value)})
    g.H = Hs
    return g
