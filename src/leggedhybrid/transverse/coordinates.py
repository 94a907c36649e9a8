"""Transverse coordinates of a virtual-constraint phase and the control transform (Hareide 8.2.2).

For a phase with one passive degree of freedom, constraint q = Phi(theta) (theta the
coordinate ``theta_index``, the n - 1 others actuated through B) and nominal zero-dynamics
solution (``ZeroDynamicsPhase``), the 2n - 1 transverse coordinates are (99)

    x_perp = (I, y, y'),   y = q_a - Phi_a(theta) (78),   y' = q_a' - Phi_a'(theta) theta' (85),

with I = theta'^2 - Z(theta) the integral of motion (38) of the nominal phase (zero on it).
The control transform (90)-(92) makes y'' = v exactly:

    u = N^-1 (v - R),   [y''; theta''] from L^-1 (M^-1 (B u - h) - L' [y'; theta']) (88)-(89),

written here without L: the passive row B_perp of M q'' + h = B u with
q_a'' = Phi_a'' theta'^2 + Phi_a' theta'' + v gives theta'' (a scalar linear equation), and
then u = B^+ (M q'' + h). Off the constraint the passive equation reads (93)

    alpha theta'' + beta theta'^2 + gamma = g(theta, theta', y, y', v),

which vanishes when y = y' = v = 0, and I obeys exactly

    I' = 2 theta' (g - beta I) / alpha.

Everything is computed from the model's M, h, B (complex-step derivatives where the
linearisation needs them, :mod:`~leggedhybrid.transverse.linearization`).
"""
from __future__ import annotations

import numpy as np

__all__ = ["TransversePhase"]


class TransversePhase:
    """One phase of a gait: its constraint, its nominal zero dynamics and the coordinates around it."""

    def __init__(self, model, record):
        self.model = model
        self.record = record
        self.constraint = record.constraint
        self.solution = record.solution
        self.n = model.n
        self.ti = self.constraint.theta_index
        self.act = [i for i in range(self.n) if i != self.ti]
        self.Bp = np.asarray(model.B_perp, dtype=float).reshape(-1)
        if self.Bp.size != self.n:
            raise ValueError("transverse coordinates need exactly one passive degree of freedom "
                             f"(B_perp of shape (1, {self.n})), got B_perp of shape {np.shape(model.B_perp)}")
        self.Bpinv = np.asarray(model.B_pinv)
        self._T = None
        self._memo = (None, None)

    def _phi(self, theta):
        """(Phi, Phi', Phi'') at theta, memoised for the last real theta (the controller asks three times)."""
        if isinstance(theta, float) or (np.ndim(theta) == 0 and np.isrealobj(theta)):
            key = float(theta)
            if self._memo[0] != key:
                c = self.constraint
                self._memo = (key, (c.q(key), c.dq(key), c.ddq(key)))
            return self._memo[1]
        c = self.constraint
        return c.q(theta), c.dq(theta), c.ddq(theta)

    @property
    def dim(self) -> int:
        return 2 * self.n - 1

    # ------------------------------------------------------------ nominal orbit in time
    def orbit(self):
        """(T, sol) with sol(t) = (theta*, theta*') on [0, T] (the phase's time solution)."""
        if self._T is None:
            self._T = self.solution.time_solution()
        return self._T

    def nominal(self, t):
        """(theta, theta', theta'') of the nominal phase at time t since its start."""
        T, sol = self.orbit()
        th, thd = (float(v) for v in sol(min(max(t, 0.0), T)))
        return th, thd, float(self.solution.theta_ddot(th))

    def nominal_state(self, t):
        """x*(t) = (q*, q*') and f*(t) = (q*', q*'')."""
        th, thd, thdd = self.nominal(t)
        c = self.constraint
        q, dq, ddq = c.q(th), c.dq(th), c.ddq(th)
        return np.concatenate([q, dq * thd]), np.concatenate([dq * thd, ddq * thd ** 2 + dq * thdd])

    # ------------------------------------------------------------ coordinates
    def coordinates(self, x):
        """x_perp = (I, y, y') of the state x = (q, q') (Hareide (99))."""
        x = np.asarray(x)
        q, qd = x[:self.n], x[self.n:]
        th, thd = q[self.ti], qd[self.ti]
        Phi, dPhi, _ = self._phi(th)
        y = q - Phi
        yd = qd - dPhi * thd
        I = thd ** 2 - self.solution.Z(th)
        return np.concatenate([[I], y[self.act], yd[self.act]])

    def state(self, theta, theta_dot, y, yd):
        """x = (q, q') from theta, theta' and the constraint errors (85)."""
        c = self.constraint
        y_full = np.zeros(self.n, dtype=np.result_type(y, yd, theta, theta_dot, float))
        yd_full = np.zeros_like(y_full)
        y_full[self.act], yd_full[self.act] = y, yd
        return np.concatenate([c.q(theta) + y_full, c.dq(theta) * theta_dot + yd_full])

    def L(self, t):
        """dx_perp/dx at x*(t) (Hareide (105)), 2n - 1 by 2n."""
        th, thd, thdd = self.nominal(t)
        c = self.constraint
        n, ti, a = self.n, self.ti, self.act
        dq, ddq = c.dq(th), c.ddq(th)
        L = np.zeros((2 * n - 1, 2 * n))
        L[0, ti] = -2 * thdd                     # dI/dtheta = -Z'(theta) = -2 theta'' on the orbit
        L[0, n + ti] = 2 * thd
        k = len(a)
        for r, i in enumerate(a):
            L[1 + r, i] = 1.0
            L[1 + r, ti] = -dq[i]
            L[1 + k + r, n + i] = 1.0
            L[1 + k + r, ti] = -ddq[i] * thd
            L[1 + k + r, n + ti] = -dq[i]
        return L

    # ------------------------------------------------------------ dynamics
    def accelerations(self, x, v):
        """(q'', u) of the full model under the control transform (92): y'' = v exactly."""
        x = np.asarray(x)
        q, qd = x[:self.n], x[self.n:]
        th, thd = q[self.ti], qd[self.ti]
        _, dq, ddq = self._phi(th)
        M, h = self.model.mass_matrix(q), self.model.bias(q, qd)
        base = ddq * thd ** 2                             # q'' = base + dq theta'' + [0; v]
        base = base.astype(np.result_type(base, v, float))
        base[self.act] = base[self.act] + v
        base[self.ti] = 0.0
        thdd = -(self.Bp @ (M @ base + h)) / (self.Bp @ (M @ dq))
        qdd = base + dq * thdd
        u = self.Bpinv @ (M @ qdd + h)
        return qdd, u

    def control(self, x, v):
        """u of (92) at state x for the transverse input v (y'' = v)."""
        return self.accelerations(x, v)[1]

    def g(self, theta, theta_dot, y, yd, v):
        """g of (93): alpha theta'' + beta theta'^2 + gamma of the full model, zero on the constraint."""
        x = self.state(theta, theta_dot, y, yd)
        qdd, _ = self.accelerations(x, v)
        a, b, gm = self.solution.coefficients(np.real(theta))
        return a * qdd[self.ti] + b * theta_dot ** 2 + gm
