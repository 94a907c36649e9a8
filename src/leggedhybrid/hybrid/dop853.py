"""scipy's DOP853 with terminal events, compiled with numba (the optional ``jit`` path of :func:`simulate`).

The same algorithm as ``solve_ivp(method="DOP853", dense_output=True, events=...)``,
step for step: Dormand-Prince 8(5,3) coefficients from scipy, scipy's initial step
(Hairer-Norsett-Wanner II.4), its step-size control (safety 0.9, factors 0.2..10,
exponent -1/8, the 5th/3rd-order error blend), the 7th-order dense output with three
extra stages per step, the sign test of ``find_active_events`` at every step end and
Brent's method (scipy's ``brentq.c``, xtol = rtol = 4 eps) on the dense output. Only
the floating-point summation order differs, so results agree with scipy's to rounding
(``tests/test_jit.py`` checks 1e-12 on whole hybrid runs). Every event is terminal
(:func:`simulate` stops a segment at the first guard crossing); the value of each
event at the segment start is given (``g0``), the masking rule of ``simulate``.

:func:`integrate` returns an object with the fields of ``solve_ivp``'s result that
:func:`simulate` reads (``t``, ``y``, ``sol``, ``status``, ``message``, ``t_events``, ``nfev``).
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from scipy.integrate._ivp.common import OdeSolution
from scipy.integrate._ivp.rk import Dop853DenseOutput

from ..mechanics.jit import require

__all__ = ["integrate"]

_MESSAGES = {0: "The solver successfully reached the end of the integration interval.",
             1: "A termination event occurred.",
             -1: "Required step size is less than spacing between numbers."}


def kernel():
    """The compiled kernel module (ImportError with advice when numba is missing)."""
    require()
    from . import _dop853_kernel
    return _dop853_kernel


def integrate(f, g, c, t_span, y0, *, rtol, atol, max_step=np.inf, g0=None, direction=None, entry=None):
    """DOP853 from ``t_span[0]`` to ``t_span[1]`` of x' = f(t, x, c) with the terminal events g(t, x, c).

    ``f`` and ``g`` are numba functions of signature ``kernel().FUNC`` (``g`` returns one value per event; ``g0`` are the
    events' values at the start, ``direction`` their firing directions as in solve_ivp).
    With ``g=None`` no events are watched. ``entry`` optionally is a compiled caller of the
    kernel with f and g bound (:mod:`~leggedhybrid.hybrid.accelerate` makes them).
    """
    kern = kernel()
    y0 = np.array(y0, dtype=float)          # a writable contiguous copy (states may be read-only views)
    n = y0.size
    atol_v = np.array(np.broadcast_to(np.asarray(atol, dtype=float), (n,)))      # writable (numba types it so)
    use = g is not None and g0 is not None and len(g0) > 0
    if g is None:
        g = kern.no_events
    g0 = np.zeros(0) if not use else np.array(g0, dtype=float)
    direction = np.zeros(0) if not use else np.array(direction, dtype=float)
    t0, t1 = float(t_span[0]), float(t_span[1])
    args = (np.ascontiguousarray(c, dtype=float), t0, t1, y0, float(rtol), atol_v, float(max_step), g0, direction, use)
    if entry is not None:
        out = entry(*args)
    else:
        out = kern.run(f, g, *args)
    status, ts, ys, Fs, te, ev_k, ev_t, nfev = out
    # one interpolant per step, over the whole step (the last one too when an event cut it), as solve_ivp
    interp = [Dop853DenseOutput(ts[i], te[i], ys[i], Fs[i]) for i in range(len(te))]
    t_events = [np.array([ev_t]) if k == ev_k else np.zeros(0) for k in range(len(g0))]
    return SimpleNamespace(t=ts, y=ys.T, sol=OdeSolution(ts, interp) if len(ts) > 1 else None,
                           status=status, message=_MESSAGES.get(status, ""), t_events=t_events, nfev=nfev)
