"""Solutions of the reduced dynamics (34) by quadrature, and the integral of motion (38).

Along a constraint, Z(theta) = theta'^2 obeys a *linear* first-order equation in theta,

    dZ/dtheta = -2 beta/alpha Z - 2 gamma/alpha,

whose solution is the integral of motion of Shiriaev et al. (Hareide (38)):

    Z(theta) = e^{-P(theta)} [ theta_0'^2 - W(theta) ],
    P(theta) = int_{theta_0}^{theta} 2 beta/alpha,   W(theta) = int_{theta_0}^{theta} e^{P(s)} 2 gamma(s)/alpha(s) ds,
    I(theta, theta') = theta'^2 - Z(theta)  (zero along every solution).

A phase is therefore solved without time stepping: the model is evaluated once
(batched) at Chebyshev points of the phase's theta interval, P and W are
Chebyshev series integrated exactly, the stopping angle (theta' = 0, the shift
of (44)) is a root of theta_0'^2 - W, and the duration is the integral of
dtheta / sqrt(Z) after the substitution theta = theta_a + (theta_b - theta_a)(1 - cos pi tau)/2,
which removes the square-root singularity at a stop. The vectors A, Bv, Gam of
the torques (35) are Chebyshev series too, so torques, energies and constraint
functions anywhere in the phase cost no further model evaluations.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import chebyshev as C
from scipy.integrate import quad, solve_ivp

from ... import baseline
from .reduced import ReducedDynamics

__all__ = ["ZeroDynamicsPhase", "solve_phase", "integral_of_motion_quad", "PhaseFailure"]

DEFAULT_NODES = 40
MAX_NODES = 160
RESOLUTION = 1e-12
_GL_POINTS = 64


class PhaseFailure(ValueError):
    """A phase that cannot be solved (bad start, wrong direction of motion)."""


@lru_cache(maxsize=16)
def _cheb_nodes(K: int):
    x = np.cos(np.pi * (np.arange(K) + 0.5) / K)[::-1]        # increasing, first kind
    Vinv = np.linalg.inv(C.chebvander(x, K - 1))
    return x, Vinv


@lru_cache(maxsize=4)
def _gauss_legendre(n: int):
    x, w = np.polynomial.legendre.leggauss(n)
    return (x + 1) / 2, w / 2


_BASES: dict = {}


def _chebT(x, K):
    """Chebyshev polynomials T_0..T_{K-1} at x (N,), as an (N, K) array, without a Python loop
    inside [-1, 1] (T_k = cos(k arccos x)); the three-term recurrence outside (extrapolation).
    The last few hundred are kept (read-only): a design's finite differences evaluate phases whose
    intervals they do not move on the same points again."""
    if baseline.active():
        return _chebvander(x, K)
    key = (K, x.dtype.str, x.tobytes())
    T = _BASES.get(key)
    if T is None:
        T = _chebvander(x, K)
        T.setflags(write=False)
        if len(_BASES) >= 512:
            _BASES.pop(next(iter(_BASES)))
        _BASES[key] = T
    return T


def _chebvander(x, K):
    ax = np.abs(x)
    if np.all(ax <= 1.0 + 1e-12):                # round-off at the ends is not extrapolation
        return np.cos(np.outer(np.arccos(np.clip(x, -1.0, 1.0)), np.arange(K)))
    return C.chebvander(x, K - 1)


class _Series:
    """Chebyshev series on [a, b] (coefficients along axis 0; trailing axes are components)."""

    def __init__(self, a, b, coef):
        self.a, self.b, self.c = a, b, coef

    @classmethod
    def fit(cls, a, b, values, Vinv):
        values = np.asarray(values)        # tensordot(Vinv, values, (1, 0)) as one matrix product
        if baseline.active():
            return cls(a, b, np.tensordot(Vinv, values, axes=(1, 0)))
        return cls(a, b, (Vinv @ values.reshape(values.shape[0], -1)).reshape((Vinv.shape[0],) + values.shape[1:]))

    def x(self, theta):
        return (2 * np.asarray(theta) - (self.a + self.b)) / (self.b - self.a)

    def __call__(self, theta):
        """Values; for vector series the components lead: (m,) or (m, N)."""
        x = self.x(theta)
        T = _chebT(np.atleast_1d(x), self.c.shape[0])   # (N, K), kept by its points (_chebT)
        c = self.c
        if baseline.active():
            v = np.tensordot(c, T, axes=(0, 1))
        else:
            v = (T @ c.reshape(c.shape[0], -1)).T.reshape(c.shape[1:] + (T.shape[0],))   # (components..., N)
        return v[..., 0] if np.ndim(x) == 0 else v

    def integ(self, lbnd_theta):
        c = C.chebint(self.c, m=1, lbnd=self.x(lbnd_theta), scl=(self.b - self.a) / 2)
        return _Series(self.a, self.b, c)

    def deriv(self):
        return _Series(self.a, self.b, C.chebder(self.c, m=1, scl=2 / (self.b - self.a)))

    def tail(self):
        c = np.abs(self.c).reshape(self.c.shape[0], -1)
        scale = max(c.max(), 1e-300)
        return float(c[-3:].max() / scale)


@dataclass
class ZeroDynamicsPhase:
    """theta'^2 = Z(theta) on [theta_start, theta_end] of one phase, with everything derived from it.

    ``kind`` is ``"stop"`` (the phase ends where theta' = 0, found as a root) or
    ``"angle"`` (it ends at the given theta_end). ``reached`` is False when the
    motion does not do what the phase asks (no stop inside the shape's interval,
    or theta' vanishing before theta_end); ``margin`` then measures by how much
    (positive is feasible) so that optimisers see a continuous constraint.
    """

    reduced: ReducedDynamics
    kind: str
    theta_start: float
    theta_dot_start: float
    theta_end: float
    direction: int
    reached: bool
    margin: float
    alpha_margin: float
    nodes: int
    resolution: float
    _S: _Series = None           # components: P, W, alpha, beta, gamma, A (n), Bv (n), Gam (n)

    # ------------------------------------------------------------ core
    def _eval(self, theta):
        return self._S(theta)

    def _Z(self, v):
        with np.errstate(over="ignore"):        # far outside the reachable part: Z = +-inf, never reached
            return np.exp(-v[0]) * (self.theta_dot_start ** 2 - v[1])

    def Z(self, theta):
        """theta'^2 along the phase (may be negative outside the reachable part)."""
        return self._Z(self._eval(theta))

    def theta_dot(self, theta):
        return self.direction * np.sqrt(np.maximum(self.Z(theta), 0.0))

    @property
    def theta_dot_end(self) -> float:
        return 0.0 if self.kind == "stop" and self.reached else self.theta_dot(self.theta_end)

    def coefficients(self, theta):
        """(alpha, beta, gamma) from the series."""
        v = self._eval(theta)
        return v[2], v[3], v[4]

    def vectors(self, theta):
        """(A, Bv, Gam) of the torque equation from the series, each (n,) or (n, N)."""
        v = self._eval(theta)
        n = self.reduced.model.n
        return v[5:5 + n], v[5 + n:5 + 2 * n], v[5 + 2 * n:]

    def theta_ddot(self, theta):
        v = self._eval(theta)
        return -(v[3] * self._Z(v) + v[4]) / v[2]

    def torques(self, theta):
        """u(theta) of (35) along the phase."""
        v = self._eval(theta)
        n = self.reduced.model.n
        Z = self._Z(v)
        thdd = -(v[3] * Z + v[4]) / v[2]
        return self.reduced.model.B_pinv @ (v[5:5 + n] * thdd + v[5 + n:5 + 2 * n] * Z + v[5 + 2 * n:])

    def state(self, theta):
        """(Z, theta'', u) in one series evaluation."""
        v = self._eval(theta)
        n = self.reduced.model.n
        Z = self._Z(v)
        thdd = -(v[3] * Z + v[4]) / v[2]
        return Z, thdd, self.reduced.model.B_pinv @ (v[5:5 + n] * thdd + v[5 + n:5 + 2 * n] * Z + v[5 + 2 * n:])

    def integral(self, theta, theta_dot, theta0=None, theta_dot0=None):
        """Hareide (38): I(theta, theta'; theta0, theta0') for the constraint of this phase.

        Defaults to the phase's own start, where I = theta'^2 - Z(theta).
        """
        if theta0 is None:
            return theta_dot ** 2 - self.Z(theta)
        v0, v = self._eval(theta0), self._eval(theta)
        return theta_dot ** 2 - np.exp(-(v[0] - v0[0])) * theta_dot0 ** 2 + np.exp(-v[0]) * (v[1] - v0[1])

    # ------------------------------------------------------------ time
    def _tau_grid(self, a, b, n=_GL_POINTS):
        tau, w = _gauss_legendre(n)
        th = a + (b - a) * (1 - np.cos(np.pi * tau)) / 2
        dth = (b - a) * np.pi / 2 * np.sin(np.pi * tau)
        return th, dth, w

    def time_to(self, theta) -> float:
        """Time from the phase start to ``theta`` (inside the phase)."""
        if theta == self.theta_start:
            return 0.0
        th, dth, w = self._tau_grid(self.theta_start, theta)
        Z = self.Z(th)
        if np.any(Z <= 0):
            return np.inf
        return float(np.sum(w * np.abs(dth) / np.sqrt(Z)))

    @property
    def duration(self):
        """T = int dtheta / |theta'| over the phase (inf if it is not traversed)."""
        return self.time_to(self.theta_end)

    def grid(self, n: int = 200):
        """theta samples over the phase, denser at the ends (cosine spacing)."""
        tau = np.linspace(0, 1, n)
        return self.theta_start + (self.theta_end - self.theta_start) * (1 - np.cos(np.pi * tau)) / 2

    def quadrature(self, n: int = _GL_POINTS):
        """(theta, weights) integrating f(theta) d|theta| over the phase (Gauss-Legendre)."""
        x, w = _gauss_legendre(n)
        th = self.theta_start + (self.theta_end - self.theta_start) * x
        return th, w * abs(self.theta_end - self.theta_start)

    def time_solution(self, rtol: float = 1e-12, atol: float = 1e-12):
        """theta(t), theta'(t) by integrating (34) in time with the series coefficients.

        Returns ``(T, sol)`` where ``sol(t)`` gives (theta, theta') for t in [0, T]
        (scipy dense output); the end is located as an event.
        """
        def rhs(t, y):
            a, b, g = self.coefficients(y[0])
            return [y[1], -(b * y[1] ** 2 + g) / a]

        T = self.duration
        if not np.isfinite(T):
            raise PhaseFailure("the phase is not traversed (infinite duration)")
        if self.kind == "stop":
            ev = lambda t, y: y[1]                                        # noqa: E731
            ev.direction = -self.direction
        else:
            ev = lambda t, y: y[0] - self.theta_end                       # noqa: E731
            ev.direction = self.direction
        ev.terminal = True
        y0 = [self.theta_start, self.theta_dot_start]
        sol = solve_ivp(rhs, (0, 2 * T + 1e-6), y0, method="DOP853", rtol=rtol, atol=atol, dense_output=True,
                        events=ev)
        t_end = float(sol.t_events[0][0]) if len(sol.t_events[0]) else float(sol.t[-1])
        return t_end, sol.sol

    # ------------------------------------------------------------ samples
    def samples(self, n: int = 200):
        """Dict of arrays over the phase: theta, theta_dot, theta_ddot, t, q, qd, qdd, u."""
        th = self.grid(n)
        Z = np.maximum(self.Z(th), 0.0)
        thd = self.direction * np.sqrt(Z)
        thdd = self.theta_ddot(th)
        c = self.reduced.constraint
        # time at each sample: cumulative integral with the singularity-free substitution
        t = np.array([0.0] + [self.time_to(x) for x in th[1:]])
        q = c.q(th)
        qd = c.dq(th) * thd
        qdd = c.ddq(th) * thd ** 2 + c.dq(th) * thdd
        return {"theta": th, "theta_dot": thd, "theta_ddot": thdd, "t": t, "q": q, "qd": qd, "qdd": qdd,
                "u": self.torques(th)}


def _node_values(reduced: ReducedDynamics, a, b, K):
    x, Vinv = _cheb_nodes(K)
    th = (a + b) / 2 + (b - a) / 2 * x
    A, Bv, G = reduced.vectors(th)
    bp = reduced.model.B_perp
    alpha, beta, gamma = bp @ A, bp @ Bv, bp @ G
    return th, Vinv, A, Bv, G, alpha, beta, gamma


def _build(reduced, a, b, K, theta0, Z0):
    th, Vinv, A, Bv, G, alpha, beta, gamma = _node_values(reduced, a, b, K)
    p = 2 * beta / alpha
    r = 2 * gamma / alpha
    ps = _Series.fit(a, b, p, Vinv)
    rs = _Series.fit(a, b, r, Vinv)
    P = ps.integ(theta0)
    W = _Series.fit(a, b, np.exp(P(th)) * r, Vinv).integ(theta0)
    rest = _Series.fit(a, b, np.concatenate([np.stack([alpha, beta, gamma]), A, Bv, G]).T, Vinv)
    rc = np.vstack([rest.c, np.zeros((1, rest.c.shape[1]))])          # integration added one coefficient
    S = _Series(a, b, np.column_stack([P.c, W.c, rc]))
    resolution = max(ps.tail(), rs.tail())
    return th, alpha, P, W, S, resolution


def _first_root(f, a, b, n=128):
    """The first zero of f on the way from a to b: ``(secant estimate, far end of its bracket)``, or None."""
    xs = np.linspace(a, b, n)
    v = f(xs)
    s = np.sign(v)
    idx = np.nonzero(s[1:] * s[:-1] <= 0)[0]
    if len(idx) == 0:
        return None
    i = idx[0]
    if v[i + 1] == v[i]:
        return xs[i], xs[i + 1]
    return xs[i] - v[i] * (xs[i + 1] - xs[i]) / (v[i + 1] - v[i]), xs[i + 1]


def _polish_root(W, Z0, x):
    """Newton on Z0 - W(theta) = 0 (theta' = 0) from x."""
    dW = W.deriv()
    x = float(x)
    for _ in range(12):
        step = (Z0 - W(x)) / dW(x)
        x = x + step
        if abs(step) < 1e-14 * max(1.0, abs(x)):
            break
    return x


def solve_phase(reduced: ReducedDynamics, theta_start, theta_dot_start, theta_end, *, stop: bool,
                nodes: int = DEFAULT_NODES, adaptive: bool = True, search_limit=None,
                refine: int = 1) -> ZeroDynamicsPhase:
    """Solve (34) for one phase of the hybrid zero dynamics (44).

    stop=True:
        start with theta_dot_start (moving towards ``theta_end``) and end where
        theta' = 0; ``theta_end`` bounds the search (the end of the shape's interval,
        Hareide's theta_e^1, theta_e^3). If theta' does not vanish before it the
        phase is returned with ``reached=False`` and ``margin = -Z(theta_end)/theta0'^2``,
        unless ``search_limit`` (a theta beyond theta_end) allows the search to go on
        along the continued shape (then ``margin`` < 0 tells how far beyond it stopped).
    stop=False:
        run from theta_start (theta_dot_start may be 0: a start at rest after a
        shift) to theta_end; ``reached=False`` if theta' vanishes on the way.

    """
    a = theta_start
    b = theta_end
    a, b, theta_dot_start = float(a), float(b), float(theta_dot_start)
    if not (np.isfinite(a) and np.isfinite(b) and np.isfinite(theta_dot_start)):
        raise PhaseFailure(f"non-finite phase start/end: {a}, {theta_dot_start}, {b}")
    if b == a:
        raise PhaseFailure(f"empty phase: theta_start = theta_end = {a}")
    direction = 1 if b > a else -1
    Z0 = theta_dot_start ** 2
    if stop:
        if not Z0 > 0:
            raise PhaseFailure("a phase that ends at theta' = 0 must start with theta' != 0")
        if np.sign(theta_dot_start) != direction:
            raise PhaseFailure(f"theta' = {theta_dot_start:.6g} points away from theta_end = {b:.6g}")
    elif theta_dot_start != 0 and np.sign(theta_dot_start) != direction:
        raise PhaseFailure(f"theta' = {theta_dot_start:.6g} points away from theta_end = {b:.6g}")

    K = nodes
    while True:
        th, alpha, P, W, S, res = _build(reduced, a, b, K, a, Z0)
        if not adaptive or res < RESOLUTION or K >= MAX_NODES:
            break
        K *= 2
    # alpha must keep its sign over the phase (else the reduced dynamics are singular)
    s0 = np.sign(alpha[0] if direction > 0 else alpha[-1])
    am = alpha * s0
    alpha_scale = np.max(np.abs(alpha))
    if stop:
        F = lambda x: Z0 - W(x)                       # noqa: E731 - zero where theta' = 0
        root = _first_root(F, a, b)
        # the first pass resolves [a, b] and the root (else a second pass on the traversed part: a
        # nearly singular alpha beyond the stop keeps the series of [a, b] from converging)
        inside = root is not None and bool(np.all(am > 0)) and (res < RESOLUTION or baseline.active())
        if root is None and search_limit is not None and (search_limit - b) * direction > 0:
            # continue along the shape beyond its interval, as far as alpha keeps its sign
            lim = float(search_limit)
            for _ in range(6):
                _, alpha2, P2, W2, _, _ = _build(reduced, a, lim, K, a, Z0)
                if np.all(alpha2 * s0 > 0):
                    root = _first_root(lambda x: Z0 - W2(x), a, lim)
                    break
                lim = b + 0.5 * (lim - b)
        if root is None:
            margin = -np.exp(-P(b)) * F(b) / Z0
            ph = ZeroDynamicsPhase(reduced, "stop", a, theta_dot_start, b, direction, False, float(margin),
                                   float(am.min() / alpha_scale), K, res, S)
            return ph
        end, far = root
        if inside:
            end = _polish_root(W, Z0, end)
        elif baseline.active():
            # the former second pass: on [a, secant estimate], the root then just outside the interval
            # (where a Chebyshev series of K terms amplifies its truncation error like T_K)
            th, alpha, P, W, S, res = _build(reduced, a, end, K, a, Z0)
            end = _polish_root(W, Z0, end)
        else:
            # alpha changes sign further on, or the root lies beyond the shape's interval: the first pass
            # does not resolve the root. Re-solve on [a, hi] with hi the far end of the bracket, take the
            # first root of that series; while there is none (the true stop lies beyond hi), extend hi past
            # the extrapolated root. The root always ends inside the series' interval, so theta_end is
            # smooth in the phase's inputs (the optimiser differentiates it by finite differences).
            hi = far
            for _ in range(max(1, refine) + 7):
                th, alpha, P, W, S, res = _build(reduced, a, hi, K, a, Z0)
                r2 = _first_root(lambda x: Z0 - W(x), a, hi)
                end = _polish_root(W, Z0, r2[0] if r2 is not None else end)
                if r2 is not None and (hi - end) * direction >= 0:
                    break
                if not np.all(alpha * s0 > 0):
                    break                     # singular before any stop: alpha_margin < 0 reports it
                grown = a + 1.5 * (hi - a)
                hi = grown if not np.isfinite(end) or (end - grown) * direction <= 0 else end + 0.1 * (end - a)
        traversed = (th - a) * direction <= (end - a) * direction + 1e-12
        am_t = alpha[traversed] * s0 if np.any(traversed) else alpha * s0
        alpha_scale = np.max(np.abs(alpha))
        ph = ZeroDynamicsPhase(reduced, "stop", a, theta_dot_start, float(end), direction, True,
                               float((b - end) / (b - a)), float(am_t.min() / alpha_scale), K, res, S)
        return ph
    # angle phase: theta' must stay nonzero on (a, b]
    xs = a + (b - a) * (1 - np.cos(np.linspace(0, np.pi, 64)[1:])) / 2
    Z = np.exp(-P(xs)) * (Z0 - W(xs))
    if Z0 == 0:
        ratio = Z / np.abs(xs - a)
    else:
        ratio = Z / Z0
    margin = float(ratio.min())
    return ZeroDynamicsPhase(reduced, "angle", a, theta_dot_start, b, direction, bool(margin > 0), margin,
                             float(am.min() / alpha_scale), K, res, S)


def integral_of_motion_quad(reduced: ReducedDynamics, theta0, theta_dot0, theta, theta_dot) -> float:
    """Hareide (38) evaluated literally with adaptive quadrature (a cross-check of the series)."""
    def ratio(t, which):
        a, b, g = reduced.coefficients(t)
        return (b if which == "b" else g) / a

    def psi(lo, hi):
        return quad(lambda s: 2 * ratio(s, "b"), lo, hi, epsabs=1e-13, epsrel=1e-13, limit=200)[0]

    e = np.exp(-psi(theta0, theta))
    inner = quad(lambda s: np.exp(psi(theta0, s)) * 2 * ratio(s, "g"), theta0, theta, epsabs=1e-13,
                 epsrel=1e-13, limit=200)[0]
    return theta_dot ** 2 - e * theta_dot0 ** 2 + e * inner
