"""Gusev's SDP approximation of the stabilising solution of the periodic Riccati equation (Hareide 9.3).

Every T-periodic solution H of the Riccati *inequality* R(H, t) >= 0 (132) lies below the
stabilising solution H+ (133); so H+ is the maximiser of int tr H over them (136). With the
Schur complement (134) the inequality is the LMI

    [[H' + A^T H + H A + Q, H B], [B^T H, R]] >= 0,

and restricting H to polynomials of degree M and the LMI to N sample times gives a finite SDP
P_{M,N} whose solution tends to H+ as M -> infinity with N / M^3 -> infinity (140).

For the hybrid gait the cycle has jumps x_perp+ = J_k x_perp- between its phases, so H is
polynomial per phase joined by the jump inequalities H_k(T_k) <= J_k^T H_{k+1}(0) J_k + Q_d (the
hybrid form of (132)); a single trigonometric polynomial over the whole period as in (137) cannot
jump at the switches. Hareide's (135) also prints a stray "- H(t)" in the upper-left block; the
Schur complement of (130) has none. Bounds (139) -d I <= H(t_j) <= d I keep the problem bounded.

Beyond the thesis, H is *piecewise* polynomial within a phase: ``segments`` pieces (Chebyshev of
degree M in t on each), H continuous across them (equality constraints), the N LMI times shared
among them. The stabilising solution grows ~x80 within the phases that end in a touchdown (with
|theta'|), which one polynomial per phase fits badly; so the segments are graded in the phase
variable (:func:`_breakpoints`). The problem is assembled as sparse affine maps of one vector of
Chebyshev coefficients and solved with cvxpy (Clarabel, or SCS).
"""
from __future__ import annotations

import time
import warnings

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


def _breakpoints(tab, segments: int, grading: float):
    """Segment ends of every phase: equal steps of u(t) = (1 - w) t / T_k + w |theta(t) - theta(0)| / |Delta theta|
    with w = ``grading`` (w = 0: equal in time; w = 1: equal in the phase variable, dense where |theta'| is large --
    before the touchdowns, where P grows fastest -- and sparse at the stops theta' = 0, where it is flat)."""
    out = []
    for k, T in enumerate(tab.T):
        ts = np.linspace(0.0, T, 401)
        u = ts / T
        if grading > 0 and segments > 1:
            th = np.array([tab.tg.phases[k].nominal(t)[0] for t in ts])
            v = np.maximum.accumulate(np.abs(th - th[0])) / max(abs(th[-1] - th[0]), 1e-300)
            u = (1 - grading) * u + grading * v
        b = np.interp(np.linspace(0.0, 1.0, segments + 1), u, ts)
        b[0], b[-1] = 0.0, T
        if np.any(np.diff(b) <= 0):
            raise ValueError(f"grading = {grading}: phase {k + 1} has an empty segment; use grading < 1")
        out.append(b)
    return out


def sdp_riccati(tab, Q=None, R=None, Qd=None, *, degree: int = 4, samples: int = 40, segments: int = 4,
                grading: float = 0.5, bound: float = 1e6, solver: str | None = None, verbose: bool = False,
                scale=True, gap: float = 5e-3) -> Gain:
    """The SDP P_{M,N} with M = ``degree``, N = ``samples`` LMI times per phase (ceil(N / S) Chebyshev times on
    each segment), H piecewise polynomial on
    ``segments`` segments per phase (:func:`_breakpoints` with ``grading``; ``segments=1`` is one polynomial per
    phase) and continuous across them; returns the gain K = -R^-1 B^T H on the tabulated times, with H per phase in
    ``gain.H`` and the solver's report in ``gain.info``: ``status`` ("optimal", or "optimal_inaccurate" when
    Clarabel stalls within a relative duality gap ``gap``), and ``lmi_residual``, the largest violation
    -lambda_min(L) of the sampled LMIs (134), jump LMIs and bounds at the returned H, relative to the size of
    L's terms. ``gain.H_at(k, t, segment=None)`` evaluates H anywhere; ``gain.breakpoints`` and
    ``gain.lmi_times`` are the segment ends and the LMI times per phase.
    ``scale`` equilibrates the coordinates first (True: :func:`_scaling`; an array: the diagonal; False: none)."""
    try:
        import cvxpy as cp
    except ImportError as exc:                   # pragma: no cover - cvxpy is a dependency of this room
        raise ImportError(f"the SDP controller needs cvxpy (pip install cvxpy): {exc}") from None
    import scipy.sparse as sp
    if not isinstance(degree, (int, np.integer)) or degree < 1:
        raise ValueError(f"degree must be a positive integer, got {degree!r}")
    if not isinstance(segments, (int, np.integer)) or segments < 1:
        raise ValueError(f"segments must be a positive integer, got {segments!r}")
    if not isinstance(samples, (int, np.integer)) or samples < segments * (degree + 1):
        raise ValueError(f"samples must be an integer >= segments * (degree + 1) = {segments * (degree + 1)} "
                         f"(at least degree + 1 LMI times per segment), got {samples!r}")
    if not 0.0 <= grading <= 1.0:
        raise ValueError(f"grading must lie in [0, 1], got {grading!r}")
    if not 0.0 < gap < 1.0:
        raise ValueError(f"gap must lie in (0, 1), got {gap!r}")
    Q, R = _weights(tab, Q, R)
    t0, c0 = time.perf_counter(), time.process_time()       # the whole solve: assembly, compilation, solver
    d, m, K = tab.dim, tab.m, len(tab.T)
    p, M, S = d + m, int(degree), int(segments)
    Qd = np.zeros((d, d)) if Qd is None else np.asarray(Qd, dtype=float)
    sv = _scaling(tab, Q, R) if scale is True else (np.ones(d) if scale is False else np.asarray(scale, float))
    Sc, Si = np.diag(sv), np.diag(1 / sv)
    # in x~ = S x: A~ = S A S^-1, B~ = S B, J~ = S J S^-1, Q~ = S^-1 Q S^-1, H = S H~ S
    Qs, Qds = Si @ Q @ Si, Si @ Qd @ Si
    iu = np.triu_indices(d)
    ne = iu[0].size                              # H~ = sum_i h_i E_i, E_i symmetric with ones at (a, b), (b, a)
    E = np.zeros((ne, d, d))
    E[np.arange(ne), iu[0], iu[1]] = E[np.arange(ne), iu[1], iu[0]] = 1.0
    Evec = E.reshape(ne, d * d).T                # row-major vec(H~) from h
    nper = (M + 1) * ne                          # unknowns per segment: M + 1 Chebyshev coefficients
    nx = K * S * nper
    br = _breakpoints(tab, S, float(grading))
    per = -(-samples // S)                       # LMI times per segment (Chebyshev points)
    cheb = (1 - np.cos(np.pi * (np.arange(per) + 0.5) / per)) / 2
    dcheb = [C.chebder(np.eye(M + 1)[j]) for j in range(M + 1)]

    def seg(k, t):
        return int(np.clip(np.searchsorted(br[k], t, side="right") - 1, 0, S - 1))

    def basis(k, s, t):
        a, b = br[k][s], br[k][s + 1]
        u = 2 * (t - a) / (b - a) - 1
        V = C.chebvander(np.atleast_1d(u), M)[0]
        D = np.array([C.chebval(u, c) for c in dcheb]) * 2 / (b - a)
        return V, D

    def hmap(k, s, t):
        """(ne, nx): the coefficients h of H~_k(t) on segment s."""
        V, _ = basis(k, s, t)
        cols = (k * S + s) * nper + np.arange(nper)
        return sp.csr_matrix((np.repeat(V, ne), (np.tile(np.arange(ne), M + 1), cols)), shape=(ne, nx))

    def lmi_map(k, s, t):
        """(p*p, nx) and (p*p,): row-major vec of the LMI (134) at t, affine in the unknowns."""
        V, D = basis(k, s, t)
        A, B = tab(k, t)
        A, B = Sc @ A @ Si, Sc @ B
        blk0 = np.zeros((ne, p, p))
        blk0[:, :d, :d] = np.einsum("ba,ibc->iac", A, E) + E @ A             # A^T E_i + E_i A
        blk0[:, :d, d:] = E @ B
        blk0[:, d:, :d] = np.transpose(blk0[:, :d, d:], (0, 2, 1))
        blk1 = np.zeros((ne, p, p))
        blk1[:, :d, :d] = E                                                  # H~' term
        full = (V[:, None, None, None] * blk0 + D[:, None, None, None] * blk1).reshape(nper, p * p).T
        cols = (k * S + s) * nper + np.arange(nper)
        Amap = sp.csr_matrix((full.ravel(), (np.repeat(np.arange(p * p), nper), np.tile(cols, p * p))),
                             shape=(p * p, nx))
        c = np.zeros((p, p))
        c[:d, :d], c[d:, d:] = Qs, R
        return Amap, c.ravel()

    x = cp.Variable(nx)
    checks = []                                  # (map, constant, order) of every LMI, for the residual check

    def psd(Amap, c, n):
        Amap = sp.csr_matrix(Amap)
        checks.append((Amap, c, n))
        Z = cp.reshape(Amap @ x + c, (n, n), order="C")
        return (Z + Z.T) / 2 >> 0

    cons, q, eye = [], np.zeros(nx), np.eye(d).ravel()
    w = np.array([2.0 / (1 - j * j) if j % 2 == 0 else 0.0 for j in range(M + 1)])   # int T_j over [-1, 1]
    diag = (iu[0] == iu[1]).astype(float)
    for k in range(K):
        for s in range(S):
            a, b = br[k][s], br[k][s + 1]
            cons += [psd(*lmi_map(k, s, t), p) for t in a + (b - a) * cheb]
            for t in (a, (a + b) / 2) + ((b,) if s == S - 1 else ()):    # (139): it only bounds
                Hm = Evec @ hmap(k, s, t)
                cons += [psd(-Hm, bound * eye, d), psd(Hm, bound * eye, d)]
            if s < S - 1:                        # H continuous inside a phase
                cons.append((hmap(k, s, b) - hmap(k, s + 1, b)) @ x == 0)
            # int tr H~ dt exactly on the segment
            q[(k * S + s) * nper:(k * S + s + 1) * nper] = np.kron(w * (b - a) / 2, diag)
    for k in range(K):                           # jumps: H_k(T_k) <= J_k^T H_{k+1}(0) J_k + Q_d
        nxt = (k + 1) % K
        J = Sc @ tab.J[k] @ Si
        Jm = np.kron(J.T, J.T) @ Evec @ hmap(nxt, 0, 0.0) - Evec @ hmap(k, S - 1, tab.T[k])
        cons.append(psd(sp.csr_matrix(Jm), Qds.ravel(), d))
    prob = cp.Problem(cp.Maximize(q @ x), cons)
    tried = [solver] if solver else [s for s in ("CLARABEL", "SCS") if s in cp.installed_solvers()]
    chosen, errors = None, []
    for name in tried:                       # Clarabel first; SCS if it breaks down
        opts = {"reduced_tol_gap_rel": gap} if name == "CLARABEL" else {}
        try:
            with warnings.catch_warnings():         # "may be inaccurate": the status says so, in gain.info
                warnings.filterwarnings("ignore", "Solution may be inaccurate", UserWarning)
                prob.solve(solver=name, verbose=verbose, **opts)
            chosen = name
            if prob.status in ("optimal", "optimal_inaccurate"):
                break
        except cp.error.SolverError as exc:
            errors.append(f"{name}: {exc}")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    tag = f"SDP P_(M={degree}, N={samples}, segments={segments})"
    if chosen is None:
        raise RuntimeError(f"{tag}: every solver failed ({'; '.join(errors)})")
    if prob.status not in ("optimal", "optimal_inaccurate"):
        raise RuntimeError(f"{tag} is {prob.status} ({chosen}): no stabilising approximation found; "
                           "the transverse system may not be stabilisable")
    xv = np.asarray(x.value)
    resid = 0.0                              # independent of the solver's report: the LMIs at the returned H
    for Amap, c, n in checks:
        L = (Amap @ xv + c).reshape(n, n)
        L = (L + L.T) / 2
        size = max(1.0, np.max(abs(Amap) @ np.abs(xv) + np.abs(c)))      # the size of its terms
        resid = max(resid, -np.min(np.linalg.eigvalsh(L)) / size)

    def H_at(k, t, segment=None):
        """H_k(t) of the SDP, from ``segment`` (default: the one holding t; its polynomial extends beyond it)."""
        s = seg(k, t) if segment is None else int(segment)
        return Sc @ (Evec @ (hmap(k, s, t) @ xv)).reshape(d, d) @ Sc

    Rinv = np.linalg.inv(R)
    sched, Hs = [], []
    for k in range(K):
        ts = tab.t[k]
        Hv = np.array([H_at(k, t) for t in ts])
        Hv = (Hv + np.transpose(Hv, (0, 2, 1))) / 2
        Ks = np.array([-Rinv @ tab(k, t)[1].T @ Hh for t, Hh in zip(ts, Hv)])
        sched.append((ts, Ks))
        Hs.append((ts, Hv))
    g = Gain("sdp", sched, {"degree": int(degree), "samples": int(samples), "segments": S,
                            "grading": float(grading), "status": prob.status, "solver": chosen,
                            "wall_time": wall, "cpu_time": cpu, "objective": float(prob.value),
                            "solver_time": float(prob.solver_stats.solve_time or 0.0),
                            "lmi_residual": float(resid)})
    g.H = Hs
    g.H_at = H_at
    g.breakpoints = br                      # per phase: the segment ends
    g.lmi_times = [np.concatenate([b0 + (b1 - b0) * cheb for b0, b1 in zip(b[:-1], b[1:])]) for b in br]
    return g
