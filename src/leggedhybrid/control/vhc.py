"""Control that enforces virtual holonomic constraints, and event-triggered feed-forward.

For a mechanical system in minimal coordinates with one passive degree of freedom,
M(q) q'' + h(q, q') = B u, and a constraint q = Phi(theta) (one coordinate is theta),
the outputs

    y = q_a - Phi_a(theta),   y' = q_a' - Phi_a'(theta) theta'         (Hareide (78), (143))

have y'' = H q'' - Phi_a''(theta) theta'^2 with H = dy/dq = [I_a, -Phi_a'(theta) e_theta^T].
With q'' = a + b u (a = -M^-1 h, b = M^-1 B), partial feedback linearisation

    u = (H b)^-1 (v + Phi_a'' theta'^2 - H a),   v = -K_p y - K_d y'

gives y'' = v: the constraint becomes attractive and invariant, and on it (y = y' = 0)
u equals the torques (35) of the reduced dynamics. It does not stabilise the motion
along the constraint (the zero dynamics, Hareide 7.3): errors in theta' are left to
the hybrid zero dynamics, which is what chapter 7 of the thesis studies.

:class:`PhaseFeedForward` replays recorded torques per phase, restarting each
phase's clock when the hybrid simulation enters it (open loop).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .tracking import _gain

__all__ = ["VirtualConstraintController", "PhaseFeedForward"]


class VirtualConstraintController:
    """u(t, x, mode) enforcing ``constraints[mode]`` by PFL on y = q_a - Phi_a(theta).

    Parameters
    ----------
    model:
        a :class:`~leggedhybrid.planning.vhc.MinimalModel` (M, h, B on the coordinates
        of the state x = (q, q')).
    constraints:
        ``{mode: VirtualConstraint}``; modes not listed get u = 0.
    Kp, Kd:
        output gains (scalars, vectors or matrices); the default places both poles of
        each output at -20 rad/s.
    limit:
        optional torque limit (the output is clipped, which breaks exactness).
    """

    def __init__(self, model, constraints: dict, Kp=400.0, Kd=40.0, limit=None):
        self.model = model
        self.constraints = dict(constraints)
        n = model.n
        for mode, c in self.constraints.items():
            if c.n != n:
                raise ValueError(f"constraint of mode {mode!r} has {c.n} coordinates, the model {n}")
        m = model.B.shape[1]
        self.Kp = _gain(Kp, m, "Kp")
        self.Kd = _gain(Kd, m, "Kd")
        self.limit = None if limit is None else float(limit)
        if self.limit is not None and not self.limit > 0:
            raise ValueError(f"limit must be positive, got {limit!r}")

    def outputs(self, x, mode):
        """(y, y') of the constraint of ``mode``."""
        n = self.model.n
        return self.constraints[mode].outputs(x[:n], x[n:])

    def __call__(self, t, x, mode):
        m = self.model.B.shape[1]
        c = self.constraints.get(mode)
        if c is None:
            return np.zeros(m, dtype=np.result_type(x, float))
        n = self.model.n
        q, qd = x[:n], x[n:]
        i = c.theta_index
        th, thd = q[i], qd[i]
        M = self.model.mass_matrix(q)
        h = self.model.bias(q, qd)
        B = self.model.B
        Minv = np.linalg.solve(M, np.column_stack([h, B]))
        a, b = -Minv[:, 0], Minv[:, 1:]
        dphi = c.shape.d(th)
        H = np.zeros((n - 1, n), dtype=np.result_type(x, float))
        H[:, c.others] = np.eye(n - 1)
        H[:, i] = -dphi
        y = q[c.others] - c.shape.value(th)
        yd = qd[c.others] - dphi * thd
        v = -self.Kp @ y - self.Kd @ yd
        u = np.linalg.solve(H @ b, v + c.shape.dd(th) * thd ** 2 - H @ a)
        if self.limit is not None:
            u = np.clip(u, -self.limit, self.limit)
        return u


class PhaseFeedForward:
    """Open-loop torques ``schedules[mode](tau)``, tau = time since the mode was entered.

    The controller remembers when the simulation first asked for a new mode (the
    event time of the transition into it). Beyond a schedule's end its last value is held.
    Call :meth:`reset` before reusing it for another run.
    """

    def __init__(self, schedules: dict, durations: dict, m: int):
        self.schedules = dict(schedules)
        self.durations = {k: float(v) for k, v in durations.items()}
        self.m = int(m)
        self.reset()

    def reset(self, t0: float = 0.0, mode=None):
        self._mode, self._entry = mode, float(t0)

    def __call__(self, t, x, mode):
        t = float(np.real(t))
        if mode != self._mode:
            self._mode, self._entry = mode, t
        f: Callable | None = self.schedules.get(mode)
        if f is None:
            return np.zeros(self.m)
        tau = min(max(t - self._entry, 0.0), self.durations.get(mode, np.inf))
        return np.asarray(f(tau), dtype=float)
