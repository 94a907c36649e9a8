"""Computed torque and partial feedback linearisation tracking (Sobotka 3.2.2).

In every contact mode the constrained accelerations are affine in the input,
q'' = a(x) + b(x) u (from (2.14)-(2.15)). For outputs y = S q (the actuated
joints beta) the feedback u = (S b)^-1 (v - S a) gives y'' = v (3.1)/(3.2), and

    v = y_d'' + K_D (y_d' - y') + K_P (y_d - y)                         (3.3)

makes y track y_d. When the mode is fully actuated this is the computed torque
controller u = M v + n of (3.1); otherwise the passive coordinates alpha follow
the internal dynamics f_int of (3.2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

__all__ = ["Reference", "CosineReference", "SineReference", "PFLTracking", "ComputedTorque", "Saturated"]


class Reference(Protocol):
    """Desired outputs: ``reference(t) -> (y_d, y_d', y_d'')``."""

    def __call__(self, t) -> tuple: ...


@dataclass
class CosineReference:
    """y_d = offset + A cos(omega t + phase), e.g. beta_d = pi + A cos(omega t) (3.6)."""

    offset: float
    amplitude: float
    omega: float
    phase: float = 0.0

    def __call__(self, t):
        w, A = self.omega, self.amplitude
        if type(t) is float:                   # the common scalar case, without numpy's per-call overhead
            arg = w * t + self.phase
            c, s = math.cos(arg), math.sin(arg)
            return (np.array([self.offset + A * c]), np.array([-A * w * s]), np.array([-A * w * w * c]))
        c, s = np.cos(w * t + self.phase), np.sin(w * t + self.phase)
        return (np.atleast_1d(self.offset + A * c), np.atleast_1d(-A * w * s), np.atleast_1d(-A * w * w * c))


def SineReference(offset: float, amplitude: float, omega: float, phase: float = 0.0) -> CosineReference:
    """y_d = offset + A sin(omega t + phase), e.g. the monoped's beta_d = pi/2 + A sin(omega t) (3.7)."""
    return CosineReference(offset, amplitude, omega, phase - np.pi / 2)


def _gain(K, k, name):
    K = np.asarray(K, dtype=float)
    if K.ndim == 0:
        K = K * np.eye(k)
    elif K.ndim == 1:
        K = np.diag(K)
    if K.shape != (k, k):
        raise ValueError(f"{name} must be a scalar, a length-{k} vector or a {k}x{k} matrix, got shape {K.shape}")
    if not np.all(np.isfinite(K)):
        raise ValueError(f"{name} must be finite")
    return K


class PFLTracking:
    """Partial feedback linearisation tracking of joint references, for any robot.

    Parameters
    ----------
    robot:
        a :class:`~leggedhybrid.models.Robot`.
    outputs:
        coordinate names (or indices) to track, e.g. ``["beta"]``; there must be
        as many as inputs.
    reference:
        ``reference(t) -> (y_d, y_d', y_d'')``.
    Kp, Kd:
        gains of (3.3) (thesis: K_P = 100, K_D = 10 sqrt 2).
    modes:
        modes in which the controller acts (default: all); elsewhere u = 0.
    """

    def __init__(self, robot, outputs, reference: Callable, Kp=100.0, Kd=10 * np.sqrt(2), modes=None):
        self.robot = robot
        names = robot.coordinates
        idx = []
        for o in outputs:
            if isinstance(o, str):
                if o not in names:
                    raise ValueError(f"unknown output coordinate {o!r}; valid: {names}")
                idx.append(names.index(o))
            else:
                if not 0 <= int(o) < len(names):
                    raise ValueError(f"output index {o} out of range 0..{len(names) - 1}")
                idx.append(int(o))
        m = robot.compiled.m
        if len(idx) != m:
            raise ValueError(f"outputs must name {m} coordinate(s) (one per input), got {len(idx)}")
        self.outputs = idx
        self.reference = reference
        self._y = np.array(idx)
        self._yd = robot.n + self._y
        self.Kp = Kp
        self.Kd = Kd
        self.modes = None if modes is None else {robot.contact_mode(mm).name for mm in modes}

    # the gains are validated when set, and the scalar fast path follows them
    @property
    def Kp(self) -> np.ndarray:
        return self._Kp

    @Kp.setter
    def Kp(self, K):
        self._Kp = _gain(K, len(self.outputs), "Kp")
        self._rescalar()

    @property
    def Kd(self) -> np.ndarray:
        return self._Kd

    @Kd.setter
    def Kd(self, K):
        self._Kd = _gain(K, len(self.outputs), "Kd")
        self._rescalar()

    def _rescalar(self):
        ok = len(self.outputs) == 1 and hasattr(self, "_Kp") and hasattr(self, "_Kd")
        self._scalar = (float(self._Kp[0, 0]), float(self._Kd[0, 0])) if ok else None

    #: accepts N states at once (x of shape (2n, N), t of shape (N,)), see :meth:`__call__`
    vectorized = True

    def v(self, t, x):
        """Outer loop (3.3): v = y_d'' + K_D (y_d' - y') + K_P (y_d - y)."""
        if self._scalar is not None and x.ndim == 1:
            kp, kd = self._scalar
            r, rd, rdd = self.reference(t)
            return rdd + kd * (rd - x[self._yd]) + kp * (r - x[self._y])
        n = self.robot.n
        y, yd = x[self.outputs], x[n:][self.outputs]
        r, rd, rdd = self.reference(t)
        if x.ndim == 2:                          # references of shape (N,), (k,) or (k, N) -> (k, N)
            k, N = len(self.outputs), x.shape[1]
            r, rd, rdd = (np.broadcast_to(np.reshape(v, (k, -1)), (k, N)) for v in (r, rd, rdd))
        return rdd + self.Kd @ (rd - yd) + self.Kp @ (r - y)

    def __call__(self, t, x, mode):
        if self.modes is not None and mode not in self.modes:
            return np.zeros((self.robot.compiled.m,) + np.shape(x)[1:], dtype=np.result_type(x, float))
        n = self.robot.n
        if np.ndim(x) == 2:                      # N states: one generated-code call for all of them
            aff = self.robot.dynamics(mode).affine_batch(x[:n], x[n:])
            Sb = aff.b[self.outputs]             # (k, m, N)
            rhs = self.v(t, x) - aff.a[self.outputs]
            if Sb.shape[:2] == (1, 1):
                return rhs / Sb[0, 0]
            return np.linalg.solve(np.moveaxis(Sb, -1, 0), rhs.T[..., None])[..., 0].T
        return self.from_affine(t, x, self.robot.dynamics(mode).affine(x[:n], x[n:]))

    def from_affine(self, t, x, aff):
        """u = (S b)^-1 (v - S a) given the mode's affine dynamics at x (3.2)."""
        Sb = aff.b[self.outputs]
        rhs = self.v(t, x) - aff.a[self.outputs]
        if Sb.shape == (1, 1):
            return rhs / Sb[0, 0]
        return np.linalg.solve(Sb, rhs)


class ComputedTorque(PFLTracking):
    """Computed torque u = B_r^-1 (M_r v + n_r) for a fully actuated mode (3.1).

    Equivalent to :class:`PFLTracking` there; kept as the thesis's explicit
    formula (and tested against it).
    """

    def __call__(self, t, x, mode):
        if self.modes is not None and mode not in self.modes:
            return np.zeros(self.robot.compiled.m, dtype=np.result_type(x, float))
        n = self.robot.n
        chart = self.robot.chart(mode)
        M, h, B = chart.reduced(x[:n], x[n:])
        free = list(chart.free)
        if sorted(self.outputs) != free or B.shape[0] != B.shape[1]:
            raise ValueError(f"computed torque needs a fully actuated mode with all free coordinates as "
                             f"outputs; mode {mode!r} has free coordinates {free}, outputs {self.outputs}")
        order = [free.index(i) for i in self.outputs]
        v = np.empty(len(free), dtype=np.result_type(x, float))
        v[order] = self.v(t, x)
        return np.linalg.solve(B, M @ v + h)


class Saturated:
    """Clip a controller's torques to |u_i| <= limit_i (complex-step safe)."""

    def __init__(self, controller: Callable, limit):
        lim = np.asarray(limit, dtype=float)
        if np.any(~np.isfinite(lim)) or np.any(lim <= 0):
            raise ValueError(f"limit must be positive and finite, got {limit!r}")
        self.controller, self.limit = controller, lim

    def __call__(self, t, x, mode):
        u = np.asarray(self.controller(t, x, mode))
        lim = np.broadcast_to(self.limit, u.shape)
        inside = np.abs(np.real(u)) <= lim
        return np.where(inside, u, np.sign(np.real(u)) * lim)
