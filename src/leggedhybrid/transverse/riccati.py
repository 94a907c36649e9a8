"""Linear controllers for the transverse system of a hybrid gait (Hareide ch. 9).

All act on x_perp' = A(t) x_perp + B(t) v per phase with the jumps x_perp+ = J_k x_perp- of
:class:`~leggedhybrid.transverse.TransverseGait`, through v = K(k, t) x_perp (118):

* :func:`pole_placement` -- one constant K by pole placement on A(0), B(0) of the first phase (9.2.1);
* :func:`pointwise_lqr` -- K(t) = -R^-1 B^T P(t) with P(t) the stabilising solution of the
  algebraic Riccati equation of (A(t), B(t)) at each instant (9.2.2, "care" at every step);
* :func:`periodic_riccati` -- the periodic solution of the *hybrid* Riccati differential equation
  (130): -P' = A^T P + P A - P B R^-1 B^T P + Q along each phase and P- = J^T P+ J + Q_d at each
  switch, by backward integration over cycles until P at the start repeats (the stabilising
  solution when (A, B, J) is stabilisable and Q > 0);
* :func:`~leggedhybrid.transverse.sdp.sdp_riccati` -- Gusev's SDP approximation (9.3).

The matrices are tabulated once per phase (:class:`Tabulated`) and interpolated by cubic splines.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline
from scipy.linalg import solve_continuous_are
from scipy.signal import place_poles

__all__ = ["Tabulated", "Gain", "pole_placement", "pointwise_lqr", "periodic_riccati"]


class Tabulated:
    """A(t), B(t) of every phase on ``samples`` equally spaced times, cubic-spline interpolated."""

    def __init__(self, tg, samples: int = 101):
        if samples < 4:
            raise ValueError(f"samples must be at least 4, got {samples}")
        self.tg = tg
        self.samples = int(samples)
        self.T = tg.durations()
        self.t, self.A, self.B, self._sA, self._sB = [], [], [], [], []
        for k, T in enumerate(self.T):
            ts = np.linspace(0.0, T, samples)
            AB = [tg.matrices(k, t) for t in ts]
            A = np.array([a for a, _ in AB])
            B = np.array([b for _, b in AB])
            self.t.append(ts)
            self.A.append(A)
            self.B.append(B)
            self._sA.append(CubicSpline(ts, A, axis=0))
            self._sB.append(CubicSpline(ts, B, axis=0))
        self.J = [tg.jump(k) for k in range(len(self.T))]
        self.dim, self.m = self.A[0].shape[1], self.B[0].shape[2]

    def __call__(self, k, t):
        t = min(max(float(t), 0.0), self.T[k])
        return self._sA[k](t), self._sB[k](t)

    def monodromy(self, gain, rtol: float = 1e-10):
        """The closed-loop monodromy with v = gain(k, t) x_perp (on the interpolated matrices)."""
        from .linearization import hybrid_monodromy
        return hybrid_monodromy(self.T, self, self.J, gain, rtol=rtol)


@dataclass
class Gain:
    """v = K(k, t) x_perp: a named gain schedule over the phases, and what it took to compute."""

    name: str
    schedule: list                      # per phase: (times, K of shape (len(times), m, dim)) or one constant K
    info: dict = field(default_factory=dict)

    def __call__(self, k, t):
        s = self.schedule[k]
        if isinstance(s, np.ndarray):
            return s
        ts, K = s
        t = min(max(float(t), ts[0]), ts[-1])
        j = int(np.clip(np.searchsorted(ts, t), 1, len(ts) - 1))
        w = (t - ts[j - 1]) / (ts[j] - ts[j - 1])
        return (1 - w) * K[j - 1] + w * K[j]


def _weights(tab, Q, R):
    Q = np.eye(tab.dim) if Q is None else np.asarray(Q, dtype=float)
    R = np.eye(tab.m) if R is None else np.asarray(R, dtype=float)
    if Q.shape != (tab.dim, tab.dim) or np.min(np.linalg.eigvalsh((Q + Q.T) / 2)) <= 0:
        raise ValueError(f"Q must be a symmetric positive definite {tab.dim} x {tab.dim} matrix")
    if R.shape != (tab.m, tab.m) or np.min(np.linalg.eigvalsh((R + R.T) / 2)) <= 0:
        raise ValueError(f"R must be a symmetric positive definite {tab.m} x {tab.m} matrix")
    return Q, R


def pole_placement(tab: Tabulated, poles=None) -> Gain:
    """One constant K with eig(A(0) + B(0) K) = ``poles`` (default -6 ... -10, Hareide 9.2.1)."""
    if poles is None:
        poles = np.linspace(-6.0, -10.0, tab.dim)
    poles = np.asarray(poles)
    if poles.size != tab.dim:
        raise ValueError(f"poles must hold {tab.dim} values, got {poles.size}")
    A, B = tab(0, 0.0)
    res = place_poles(A, B, poles)
    K = -res.gain_matrix
    return Gain("place", [K] * len(tab.T), {"poles": poles.tolist(), "achieved": np.sort_complex(res.computed_poles).tolist()})


def pointwise_lqr(tab: Tabulated, Q=None, R=None, shift: float = 1e-6) -> Gain:
    """K(t) = -R^-1 B^T P(t), P(t) the algebraic Riccati solution of (A(t) + shift I, B(t)) at every sample
    (9.2.2). The small shift keeps the problem solvable where theta' = 0 leaves I uncontrollable."""
    Q, R = _weights(tab, Q, R)
    sched, failed = [], 0
    for k in range(len(tab.T)):
        Ks = []
        for A, B in zip(tab.A[k], tab.B[k]):
            try:
                P = solve_continuous_are(A + shift * np.eye(tab.dim), B, Q, R)
                Ks.append(-np.linalg.solve(R, B.T @ P))
            except (np.linalg.LinAlgError, ValueError):
                failed += 1
                Ks.append(Ks[-1] if Ks else np.zeros((tab.m, tab.dim)))
        sched.append((tab.t[k], np.array(Ks)))
    return Gain("lqr", sched, {"failed_samples": failed})


def periodic_riccati(tab: Tabulated, Q=None, R=None, Qd=None, *, tol: float = 1e-8, max_cycles: int = 200,
                     rtol: float = 1e-9) -> Gain:
    """The periodic solution of the hybrid Riccati equation by backward sweeps over the cycle (see the module
    docstring); raises RuntimeError if it does not settle within ``max_cycles`` (not stabilisable)."""
    Q, R = _weights(tab, Q, R)
    d = tab.dim
    Qd = np.zeros((d, d)) if Qd is None else np.asarray(Qd, dtype=float)
    Rinv = np.linalg.inv(R)
    P0 = np.zeros((d, d))                       # P at the start of phase 1 (after the last jump)
    sols = [None] * len(tab.T)
    change = np.inf
    for cycle in range(max_cycles):
        P_next = P0
        for k in reversed(range(len(tab.T))):
            P_end = tab.J[k].T @ P_next @ tab.J[k] + Qd

            def rhs(t, z, k=k):
                A, B = tab(k, t)
                P = z.reshape(d, d)
                P = (P + P.T) / 2
                return -(A.T @ P + P @ A - P @ B @ Rinv @ B.T @ P + Q).ravel()
            r = solve_ivp(rhs, (tab.T[k], 0.0), P_end.ravel(), method="DOP853", rtol=rtol, atol=1e-10,
                          dense_output=True)
            if r.status != 0:
                raise RuntimeError(f"hybrid Riccati: the backward sweep of phase {k + 1} failed: {r.message}")
            sols[k] = r.sol
            P_next = r.y[:, -1].reshape(d, d)
        change = float(np.max(np.abs(P_next - P0)) / max(1.0, np.max(np.abs(P_next))))
        P0 = (P_next + P_next.T) / 2
        if change < tol:
            break
    else:
        raise RuntimeError(f"hybrid Riccati: no periodic solution after {max_cycles} cycles "
                           f"(relative change {change:.1e}): the transverse system may not be stabilisable")
    sched = []
    for k in range(len(tab.T)):
        ts = tab.t[k]
        Ps = np.array([(lambda P: (P + P.T) / 2)(sols[k](t).reshape(d, d)) for t in ts])
        Ks = np.array([-Rinv @ tab(k, t)[1].T @ P for t, P in zip(ts, Ps)])
        sched.append((ts, Ks))
    g = Gain("riccati", sched, {"cycles": cycle + 1, "change": change})
    g.P = [(tab.t[k], np.array([(lambda P: (P + P.T) / 2)(sols[k](t).reshape(d, d)) for t in tab.t[k]]))
           for k in range(len(tab.T))]
    g.P_dense = [(lambda t, s=sols[k]: s(t).reshape(d, d)) for k in range(len(tab.T))]   # P_k(t), any t
    return g
