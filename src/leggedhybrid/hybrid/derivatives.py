"""Jacobians of vector fields, guards and resets for sensitivity analysis.

The default is the complex step, df/dx_j = Im f(x + i h e_j) / h, exact to
rounding for the holomorphic code this library generates (no subtractive
cancellation, unlike finite differences). Functions that cannot take complex
input fall back to central differences automatically.
"""
from __future__ import annotations

import numpy as np

__all__ = ["jacobian", "derivative", "COMPLEX_STEP"]

COMPLEX_STEP = 1e-30


def _complex_ok(y) -> bool:
    return np.iscomplexobj(y)


def jacobian(fun, x, method: str = "complex", step: float | None = None) -> np.ndarray:
    """Jacobian of ``fun: R^n -> R^k`` (or scalar) at ``x``; shape (k, n) or (n,)."""
    x = np.asarray(x, dtype=float)
    n = x.size
    if method == "complex":
        h = COMPLEX_STEP if step is None else step
        cols = []
        try:
            for j in range(n):
                xc = x.astype(complex)
                xc[j] += 1j * h
                y = fun(xc)
                if not _complex_ok(y):
                    raise TypeError("function dropped the imaginary part")
                cols.append(np.imag(np.asarray(y)) / h)
            return np.stack(cols, axis=-1)
        except (TypeError, ValueError, np.linalg.LinAlgError):
            method = "central"
    if method != "central":
        raise ValueError(f"method must be 'complex' or 'central', got {method!r}")
    cols = []
    for j in range(n):
        h = (step or 1e-6) * max(1.0, abs(x[j]))
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        cols.append((np.asarray(fun(xp), dtype=float) - np.asarray(fun(xm), dtype=float)) / (2 * h))
    return np.stack(cols, axis=-1)


def derivative(fun, t: float, method: str = "complex") -> np.ndarray:
    """Derivative of ``fun(t)`` with respect to the scalar ``t``."""
    if method == "complex":
        try:
            y = fun(t + 1j * COMPLEX_STEP)
            if _complex_ok(y):
                return np.imag(np.asarray(y)) / COMPLEX_STEP
        except (TypeError, ValueError):
            pass
    h = 1e-6 * max(1.0, abs(t))
    return (np.asarray(fun(t + h), dtype=float) - np.asarray(fun(t - h), dtype=float)) / (2 * h)
