"""Shape functions for virtual holonomic constraints: Bézier polynomials and others.

A *shape* maps the phase variable theta to the k actuated coordinates,
``shape(theta) -> (k,)`` (or ``(k, N)`` for an array of N values), with
derivatives ``shape.d(theta)`` and ``shape.dd(theta)``. Three kinds:

* :class:`Bezier`: the Bernstein form on an arbitrary interval [theta_0, theta_e]
  (Hareide (52) with the exponent corrected to n - i, Appendix B; Westervelt et
  al.), any order n, control points P (k x (n+1));
* :class:`PolynomialShape`: a power-series polynomial per coordinate (Hareide (51));
* :class:`FunctionShape`: any C^2 function with its two derivatives (e.g. from
  sympy via :meth:`FunctionShape.from_sympy`).

``elevate`` raises the order of a Bézier polynomial without changing it
(used to warm-start an order-n design from an order n-1 one).
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from math import comb
from typing import Callable

import numpy as np

from ... import baseline, io

__all__ = ["Shape", "Bezier", "PolynomialShape", "FunctionShape", "bernstein", "elevate", "bezier_from_ends"]


class Shape(ABC):
    """Base of shape functions q = Phi(theta); subclasses define ``value``, ``d``, ``dd`` and ``k``."""

    k: int

    def __call__(self, theta):
        return self.value(theta)

    @abstractmethod
    def value(self, theta):
        """Phi(theta), shape (k,) or (k, n)."""

    @abstractmethod
    def d(self, theta):
        """Phi'(theta)."""

    @abstractmethod
    def dd(self, theta):
        """Phi''(theta)."""


def _contract(P, B):
    """sum_i P[:, i] B[i, ...] (a matrix product for scalar or 1-D theta, tensordot otherwise)."""
    return P @ B if B.ndim <= 2 and not baseline.active() else np.tensordot(P, B, axes=(1, 0))


_BASES: dict = {}


def bernstein(n: int, s, derivative: int = 0):
    """Bernstein basis b_{i,n}(s), i = 0..n (rows), or its ``derivative``-th derivative in s.

    b_{i,n}(s) = C(n, i) (1 - s)^(n-i) s^i (Hareide Appendix B; (52) misprints n - i as n - 1).
    The bases of the last few hundred (n, s, derivative) are kept (read-only): a design's finite
    differences move the control points, not the angles the shapes are evaluated at.
    """
    if not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f"order n must be a non-negative integer, got {n!r}")
    s = np.asarray(s)
    if s.dtype != float or baseline.active():
        return _bernstein(n, s, derivative)
    key = (n, derivative, s.shape, s.tobytes())          # float only (checked above)
    b = _BASES.get(key)
    if b is None:
        b = _bernstein(n, s, derivative)
        b.setflags(write=False)
        if len(_BASES) >= 512:
            _BASES.pop(next(iter(_BASES)))
        _BASES[key] = b
    return b


def _bernstein(n: int, s, derivative: int):
    if derivative == 0:
        i = np.arange(n + 1).reshape((-1,) + (1,) * s.ndim)
        c = np.array([comb(n, j) for j in range(n + 1)], dtype=float).reshape(i.shape)
        return c * (1 - s) ** (n - i) * s ** i
    if derivative < 0:
        raise ValueError(f"derivative must be >= 0, got {derivative}")
    if n == 0:
        return np.zeros((1,) + s.shape, dtype=np.result_type(s, float))
    # d/ds b_{i,n} = n (b_{i-1,n-1} - b_{i,n-1})
    low = _bernstein(n - 1, s, derivative - 1)
    zero = np.zeros((1,) + low.shape[1:], dtype=low.dtype)
    return n * (np.concatenate([zero, low]) - np.concatenate([low, zero]))


@io.register
@dataclass
class Bezier(Shape):
    """Bézier polynomial of order n = P.shape[1] - 1 on [theta0, theta1] (theta1 < theta0 allowed).

        Phi(theta) = sum_i C(n, i) (1 - s)^(n-i) s^i P[:, i],  s = (theta - theta0) / (theta1 - theta0)

    It starts at P[:, 0] and ends at P[:, -1]; Phi'(theta0) = n (P[:, 1] - P[:, 0]) / (theta1 - theta0)
    and Phi'(theta1) = n (P[:, -1] - P[:, -2]) / (theta1 - theta0). Outside the interval
    the polynomial is continued (no clipping).
    """

    P: np.ndarray
    theta0: float
    theta1: float

    def __post_init__(self):
        P = np.asarray(self.P)
        if P.ndim == 1:
            P = P.reshape(1, -1)
        if P.ndim != 2 or P.shape[1] < 2:
            raise ValueError(f"P must be a (k, n+1) array with n >= 1, got shape {P.shape}")
        if not np.all(np.isfinite(P)):
            raise ValueError("P must be finite")
        self.P = P
        self.theta0 = float(np.real(self.theta0)) if np.isrealobj(self.theta0) else self.theta0
        self.theta1 = float(np.real(self.theta1)) if np.isrealobj(self.theta1) else self.theta1
        if not np.isfinite(self.theta0 - self.theta1) or self.theta0 == self.theta1:
            raise ValueError(f"the interval [theta0, theta1] must be finite and non-empty, got "
                             f"[{self.theta0}, {self.theta1}]")

    @property
    def order(self) -> int:
        return self.P.shape[1] - 1

    @property
    def k(self) -> int:
        return self.P.shape[0]

    @property
    def interval(self):
        return (self.theta0, self.theta1)

    def _s(self, theta):
        return (np.asarray(theta) - self.theta0) / (self.theta1 - self.theta0)

    def value(self, theta):
        return _contract(self.P, bernstein(self.order, self._s(theta)))

    def d(self, theta):
        return _contract(self.P, bernstein(self.order, self._s(theta), 1)) / (self.theta1 - self.theta0)

    def dd(self, theta):
        return (_contract(self.P, bernstein(self.order, self._s(theta), 2))
                / (self.theta1 - self.theta0) ** 2)

    def derivative_at_start(self, k: int = 1):
        """k-th derivative at theta0 from the first k+1 control points."""
        return self.d(self.theta0) if k == 1 else self.dd(self.theta0)

    def elevate(self, times: int = 1) -> "Bezier":
        """The same polynomial written with ``times`` more control points."""
        return Bezier(elevate(self.P, times), self.theta0, self.theta1)

    def to_polynomial(self) -> "PolynomialShape":
        """Power-series coefficients in theta (Hareide (51), highest power first)."""
        n = self.order
        # sample exactly and fit: n + 1 points determine the polynomial
        th = np.linspace(self.theta0, self.theta1, n + 1)
        V = np.vander(th, n + 1)
        return PolynomialShape(np.linalg.solve(V, self.value(th).T).T)


def elevate(P, times: int = 1):
    """Degree elevation of Bézier control points P (k x (n+1)) -> (k x (n+1+times)), same curve."""
    P = np.asarray(P)
    if not isinstance(times, (int, np.integer)) or times < 0:
        raise ValueError(f"times must be a non-negative integer, got {times!r}")
    for _ in range(times):
        n = P.shape[1] - 1
        Q = np.empty((P.shape[0], n + 2), dtype=P.dtype)
        Q[:, 0] = P[:, 0]
        Q[:, -1] = P[:, -1]
        for i in range(1, n + 1):
            a = i / (n + 1)
            Q[:, i] = a * P[:, i - 1] + (1 - a) * P[:, i]
        P = Q
    return P


def bezier_from_ends(theta0, theta1, start, end, order: int, d_start=None, dd_start=None, d_end=None,
                     interior=None):
    """Control points of an order-n Bézier with prescribed end values and end derivatives.

    ``d_start``/``dd_start`` fix the first and second derivative at theta0 (the
    C^1 / C^2 continuity of Hareide (66) or the impact-invariance condition),
    ``d_end`` the first derivative at theta1. ``interior`` fills the remaining
    free columns in order. Returns P (k x (n+1)).
    """
    start = np.atleast_1d(np.asarray(start))
    end = np.atleast_1d(np.asarray(end))
    k = start.size
    h = theta1 - theta0
    cols = [None] * (order + 1)
    cols[0] = start
    cols[order] = end
    if d_start is not None:
        if order < 2 and d_end is not None:
            raise ValueError("order 1 cannot take both end derivatives")
        cols[1] = start + np.asarray(d_start) * h / order
    if dd_start is not None:
        if d_start is None or order < 3:
            raise ValueError("a second derivative at the start needs d_start and order >= 3")
        # Phi'' (theta0) = n (n - 1) (P2 - 2 P1 + P0) / h^2
        cols[2] = np.asarray(dd_start) * h ** 2 / (order * (order - 1)) + 2 * cols[1] - cols[0]
    if d_end is not None:
        if cols[order - 1] is not None:
            raise ValueError(f"order {order} is too low for the prescribed derivatives")
        cols[order - 1] = end - np.asarray(d_end) * h / order
    free = [i for i, c in enumerate(cols) if c is None]
    interior = np.zeros((k, 0)) if interior is None else np.asarray(interior).reshape(k, -1)
    if interior.shape[1] != len(free):
        raise ValueError(f"interior must supply {len(free)} free column(s) for order {order}, got {interior.shape[1]}")
    for j, i in enumerate(free):
        cols[i] = interior[:, j]
    dtype = np.result_type(*[np.asarray(c) for c in cols], float)
    return np.column_stack([np.asarray(c, dtype=dtype) for c in cols])


@io.register
@dataclass
class PolynomialShape(Shape):
    """phi_m(theta) = sum_j C[m, j] theta^(d - j) (numpy ``polyval`` order, Hareide (51))."""

    C: np.ndarray

    def __post_init__(self):
        C = np.asarray(self.C, dtype=float)
        if C.ndim == 1:
            C = C.reshape(1, -1)
        if C.ndim != 2 or C.shape[1] < 1 or not np.all(np.isfinite(C)):
            raise ValueError(f"C must be a finite (k, d+1) array, got shape {C.shape}")
        self.C = C

    @property
    def k(self) -> int:
        return self.C.shape[0]

    def _eval(self, C, theta):
        theta = np.asarray(theta)
        out = np.zeros((C.shape[0],) + theta.shape, dtype=np.result_type(theta, float))
        for j in range(C.shape[1]):
            out = out * theta + C[:, j].reshape((-1,) + (1,) * theta.ndim)
        return out

    def _der(self, C):
        d = C.shape[1] - 1
        if d == 0:
            return np.zeros_like(C)
        return C[:, :-1] * np.arange(d, 0, -1)

    def value(self, theta):
        return self._eval(self.C, theta)

    def d(self, theta):
        return self._eval(self._der(self.C), theta)

    def dd(self, theta):
        return self._eval(self._der(self._der(self.C)), theta)


class FunctionShape(Shape):
    """Any C^2 shape given by three callables theta -> (k,) (or (k, N) for arrays)."""

    def __init__(self, phi: Callable, dphi: Callable, ddphi: Callable, k: int):
        if not (callable(phi) and callable(dphi) and callable(ddphi)):
            raise TypeError("phi, dphi and ddphi must be callables")
        self._f, self._d, self._dd, self.k = phi, dphi, ddphi, int(k)

    @classmethod
    def from_sympy(cls, exprs, theta):
        """From sympy expressions of ``theta`` (exact derivatives by differentiation)."""
        import sympy as sp
        exprs = [sp.sympify(e) for e in exprs]
        fs = [sp.lambdify(theta, sp.Matrix([sp.diff(e, theta, k) for e in exprs]), "numpy") for k in range(3)]

        def wrap(f):
            def g(t):
                t = np.asarray(t)
                out = np.asarray(f(t), dtype=np.result_type(t, float))
                out = out.reshape(len(exprs), *out.shape[2:]) if out.ndim > 1 else out
                return np.broadcast_to(out, (len(exprs),) + t.shape) if out.shape[1:] != t.shape else out
            return g
        return cls(wrap(fs[0]), wrap(fs[1]), wrap(fs[2]), len(exprs))

    def value(self, theta):
        return np.asarray(self._f(theta))

    def d(self, theta):
        return np.asarray(self._d(theta))

    def dd(self, theta):
        return np.asarray(self._dd(theta))
