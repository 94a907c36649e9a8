"""Compliant ground (Sobotka 2.4.2): penalty forces of Marhefka and Orin as used by Denk et al.

At a contact point r (terrain frame: r_t along the surface, r_n the clearance, negative
inside) that made contact at r_0::

    F_t = -k1 (r_t - r_0,t) - k2 r_t'                    (stick: a linear spring at r_0)
    F_n = max(0, -k3 r_n + k4 r_n r_n')                  (Hunt-Crossley / Marhefka-Orin)

with Coulomb friction: while |F_t| <= mu F_n the point sticks; otherwise it slips with
F_t = -mu F_n sign(r_t') until the sliding velocity vanishes, when it sticks again with
r_0 set so that F_t is continuous. The forces enter M q'' + h = B u + J^T F (2.41) in the
coordinates of the unconstrained (flight) model.

*Sign of the damping term.* The thesis prints F_y = -k3 r_y - k4 r_y r_y'. With r_y < 0
inside, the power of that damping term is -k4 r_y r_y'^2 > 0: it would feed energy in on
every contact. Marhefka and Orin's law is F = k d + lambda d d' with d = -r_y the
penetration, i.e. -k3 r_y + k4 r_y r_y', which dissipates; that is the law here (the
energy test of tests/test_contact_models.py shows the contact work is never positive).

The events of 2.4.2 (contact made r_n = 0 with r_n' < 0, contact dissolved r_n = 0 with
r_n' > 0) and the stick <-> slip switches (|F_t| = mu F_n; r_t' = 0) are located by
``solve_ivp`` and the stiff integrator (Radau or BDF) is restarted there, so the
discontinuous tangential force never sits inside a step. Whether a point reaching the
ground touches down is the robot's own ``touchdown_enabled`` hook (the compass gait's
swing leg scuffing through the ground while passing the stance leg, 2.3.1): the contact
model has no guard of its own.

*The stiff integration.* Radau's Newton matrix is the analytic Jacobian of the contact law
(:meth:`_Compliant.jac`; the smooth rest by a batched forward difference), and each segment is
integrated in the chart anchored at its first sticking point (:class:`_Anchored`), where the springs
are linear in the coordinates and their deflections keep full precision however far the robot walked.
``CompliantGround(jacobian="numeric", anchored=False)`` is the former path (scipy's ``num_jac`` in the
flight coordinates); both give the same motion to rtol/atol (docs/contact_models.md).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .common import (ContactEvent, ContactGeometry, ContactRun, check_mu, check_positive, check_span, check_state,
                     controller_switches, robot_options, run_end)

__all__ = ["CompliantGround", "simulate_compliant"]

#: default penetration above which a compliant run is flagged ``penetration_exceeded`` [m]
PENETRATION_TOLERANCE = 5e-3
_FREE, _GHOST, _STICK, _SLIP = "free", "ghost", "stick", "slip"
#: at re-sticking, the spring starts this fraction inside the cone (no immediate re-slip)
_RESTICK_MARGIN = 1e-3
#: the Newton matrix of the stiff integrator: the contact law differentiated, or scipy's num_jac
JACOBIANS = ("analytic", "numeric")
#: relative forward-difference step of the smooth part of the Jacobian (sqrt of the machine epsilon)
_FD_STEP = np.sqrt(np.finfo(float).eps)


@dataclass(frozen=True)
class CompliantGround:
    """Spring-damper ground of Sobotka 2.4.2: k1 [N/m], k2 [N s/m] tangential; k3 [N/m], k4 [N s/m^2]
    normal; ``mu`` Coulomb friction; ``penetration_tolerance`` [m] flags runs on too soft ground.
    ``jacobian``: what the stiff integrator's Newton iteration uses, ``"analytic"`` (the contact law
    differentiated, :meth:`_Compliant.jac`) or ``"numeric"`` (scipy's ``num_jac`` finite differences
    of the whole right-hand side, the former path); ``anchored``: integrate each segment in
    coordinates whose base is the first sticking point (:class:`_Anchored`; False: the flight
    coordinates q throughout, the former path). Neither changes the solution beyond rtol/atol.

    :meth:`scaled` gives the documented scaling of k1, k2, k4 with the stiffness k3.
    """

    k3: float
    k4: float
    k1: float
    k2: float
    mu: float = 1.0
    penetration_tolerance: float = PENETRATION_TOLERANCE
    method: str = "Radau"
    rtol: float = 1e-8
    atol: float = 1e-10
    jacobian: str = "analytic"
    anchored: bool = True

    def __post_init__(self):
        for name in ("k1", "k2", "k3", "k4", "penetration_tolerance", "rtol", "atol"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        object.__setattr__(self, "mu", check_mu(self.mu))
        if self.method not in ("Radau", "BDF", "LSODA"):
            raise ValueError(f"method must be a stiff solve_ivp method ('Radau', 'BDF', 'LSODA'), got {self.method!r}")
        if self.jacobian not in JACOBIANS:
            raise ValueError(f"jacobian must be one of {list(JACOBIANS)}, got {self.jacobian!r}")
        if not isinstance(self.anchored, (bool, np.bool_)):
            raise TypeError(f"anchored must be True or False, got {self.anchored!r}")

    name = "compliant"

    @classmethod
    def scaled(cls, k3: float, mass: float, g: float = 9.81, zeta: float = 1.0, mu: float = 1.0,
               **kw) -> "CompliantGround":
        """Ground of stiffness ``k3`` for a robot of ``mass`` [kg] standing on one point:

        * k4 = 2 zeta sqrt(k3 m) / d_s with d_s = m g / k3 the static penetration, i.e.
          k4 = 2 zeta k3^(3/2) / (g sqrt m): the normal law, linearised at rest, critically damped;
          the largest rebound speed k3 / k4 = g / (2 zeta omega), omega = sqrt(k3/m), goes to zero,
          so the limit k3 -> infinity is the perfectly plastic impact (2.19);
        * k1 = k4 * (1 m/s) (~ k3^(3/2)): the tangential spring must act as fast as the normal impact
          (whose duration shrinks like k3^(-3/4)); with k1 = k3 it is slower, stores the impact's
          tangential impulse and gives it back after the impact, and the walk converges to the rigid
          cycle only like k3^(-1/4) (measured, docs/contact_models.md);
        * k2 = 2 zeta sqrt(k1 m): the tangential spring critically damped for the whole mass.
        """
        k3 = check_positive("stiffness k3", k3)
        m = check_positive("mass", mass)
        g = check_positive("g", g)
        zeta = check_positive("zeta (damping ratio)", zeta)
        k4 = 2 * zeta * k3 ** 1.5 / (g * np.sqrt(m))
        k1 = k4 * 1.0
        return cls(k3=k3, k4=k4, k1=k1, k2=2 * zeta * np.sqrt(k1 * m), mu=mu, **kw)

    @classmethod
    def for_robot(cls, robot, k3: float, **kw) -> "CompliantGround":
        g = float(robot.params.get("g", 9.81))
        return cls.scaled(k3, robot.total_mass, g=g, **kw)

    def simulate(self, robot, x0, t_span, **kw) -> ContactRun:
        return simulate_compliant(robot, x0, t_span, self, **kw)


def _normal_force(ground, rn, vn):
    """F_n of the dissipative Marhefka-Orin law at one point; zero above the surface."""
    return max(0.0, -float(rn) * (ground.k3 - ground.k4 * float(vn))) if rn < 0 else 0.0


class _Compliant:
    """The state of one compliant run: contact states, anchors, slip directions."""

    def __init__(self, robot, ground: CompliantGround, controller, options):
        self.robot, self.ground, self.controller, self.options = robot, ground, controller, options
        self.geo = ContactGeometry(robot)
        self.n = robot.n
        self.B = robot.compiled.actuation(robot.p)
        self.K = self.geo.K
        self.state = [_FREE] * self.K
        self.anchor = np.zeros(self.K)
        self.sdir = np.zeros(self.K)
        self._cache = (None, None)

    # ------------------------------------------------------------ kinematics
    def kin(self, y):
        key = y[: 2 * self.n].tobytes()
        if self._cache[0] == key:
            return self._cache[1]
        q, qd = y[: self.n], y[self.n: 2 * self.n]
        cm, p = self.robot.compiled, self.robot.p
        rt, rn = self.geo.frame_values(q)
        J = cm.point_jacobians(q, p)
        rows = np.concatenate([[2 * i, 2 * i + 1] for i in self.geo.index]).astype(int)
        Jt, Jn = self.geo.framed(J[rows])
        out = (rt, rn, Jt @ qd, Jn @ qd)
        self._cache = (key, out)
        return out

    def snapshot(self):
        return (list(self.state), self.anchor.copy(), self.sdir.copy())

    def active(self):
        return tuple(k for k, s in zip(self.geo.points, self.state) if s in (_STICK, _SLIP))

    def mode(self):
        return self.robot.mode_for_contacts(self.active())

    def forces(self, rt, rn, vt, vn, anchor=None):
        """(F_t, F_n) of the points at (r_t, r_n, r_t', r_n'); ``anchor``: the stick anchors in the frame of
        ``rt`` (default: the absolute ones)."""
        g = self.ground
        anchor = self.anchor if anchor is None else anchor
        Fn = np.zeros(self.K)
        Ft = np.zeros(self.K)
        for i, s in enumerate(self.state):
            if s == _STICK:
                Fn[i] = _normal_force(g, rn[i], vn[i])
                Ft[i] = -g.k1 * (rt[i] - anchor[i]) - g.k2 * vt[i]
            elif s == _SLIP:
                Fn[i] = _normal_force(g, rn[i], vn[i])
                Ft[i] = -self.sdir[i] * g.mu * Fn[i]
        return Ft, Fn

    def input(self, t, x):
        if self.controller is None:
            return np.zeros(self.robot.m)
        return np.asarray(self.controller(t, x, self.mode()), dtype=float).reshape(self.robot.m)

    def rhs(self, t, y, frame=None):
        """y' with y = (q, q', contact work, input work); ``frame``: (r_t, r_n, r_t', r_n', anchors) of the
        contact points given by a chart (:meth:`_Anchored.frame`), else computed from q."""
        n = self.n
        q, qd = y[:n], y[n: 2 * n]
        M, h, J, _ = self.robot.compiled.dynamics(q, qd, self.robot.p)
        Jt, Jn = self.geo.framed(J)
        if frame is None:
            rt, rn = self.geo.frame_values(q)
            frame = (rt, rn, Jt @ qd, Jn @ qd, self.anchor)
        return self.derivative(t, y, M, h, Jt, Jn, frame)

    def derivative(self, t, y, M, h, Jt, Jn, frame):
        """y' from the dynamics (M, h) at y, the framed contact Jacobians and the contact points' frame."""
        n = self.n
        qd = y[n: 2 * n]
        rt, rn, vt, vn, anchor = frame
        Ft, Fn = self.forces(rt, rn, vt, vn, anchor)
        u = self.input(t, y[: 2 * n])
        Bu = self.B @ u
        qdd = np.linalg.solve(M, Bu - np.asarray(h).ravel() + Jt.T @ Ft + Jn.T @ Fn)
        return np.concatenate([qd, qdd, [Ft @ vt + Fn @ vn, Bu @ qd]])

    # ------------------------------------------------------------ Jacobian
    def force_derivatives(self, rn, vn):
        """d(F_t, F_n)/d(r_t, r_n) and d(F_t, F_n)/d(r_t', r_n') of each point in its contact state,
        (K, 2, 2) each (rows F_t, F_n; columns tangential, normal): the stick spring -k1, -k2; the normal
        law -(k3 - k4 r_n'), k4 r_n where F_n > 0; slip F_t = -s mu F_n differentiates through F_n."""
        g = self.ground
        Dr, Dv = np.zeros((self.K, 2, 2)), np.zeros((self.K, 2, 2))
        for i, s in enumerate(self.state):
            if s not in (_STICK, _SLIP):
                continue
            c = g.k3 - g.k4 * vn[i]
            if rn[i] < 0 and c > 0:                      # F_n = -r_n (k3 - k4 r_n') > 0
                Dr[i, 1, 1], Dv[i, 1, 1] = -c, g.k4 * rn[i]
            if s == _STICK:
                Dr[i, 0, 0], Dv[i, 0, 0] = -g.k1, -g.k2
            else:
                Dr[i, 0, 1], Dv[i, 0, 1] = -self.sdir[i] * g.mu * Dr[i, 1, 1], -self.sdir[i] * g.mu * Dv[i, 1, 1]
        return Dr, Dv

    def jac(self, t, y, frame=None):
        """d rhs / d y for the stiff integrator's Newton iteration (``jacobian="analytic"``).

        With q'' = M^-1 (B u - h + J_t^T F_t + J_n^T F_n) (2.41) and F(r, r') the contact law at the
        points' terrain-frame positions r = (r_t, r_n)(q) and velocities r' = J q':

            dq''/dq  = [M^-1 (B u - h + J^T F)]_q|F fixed + M^-1 J^T (F_r J + F_r' d(J q')/dq)
            dq''/dq' = [M^-1 (B u - h)]_q'              + M^-1 J^T F_r' J

        The stiff part (F_r of order k1, k3; F_r' of order k2, k4 r_n) is analytic (:meth:`force_derivatives`);
        the smooth rest — the bracket with the forces frozen (dM/dq, dh/dq, dJ/dq^T F, the controller)
        and d(J q')/dq — is a forward difference of the generated dynamics, all columns in one batched
        call. The rows of the work accumulators are exact as well; their columns are zero (they do not
        act on the motion)."""
        n, K, geo = self.n, self.K, self.geo
        cm, p = self.robot.compiled, self.robot.p
        x = y[: 2 * n]
        N = 2 * n + 1
        step = _FD_STEP * np.maximum(1.0, np.abs(x))
        X = np.repeat(x[:, None], N, axis=1)
        X[np.arange(2 * n), 1 + np.arange(2 * n)] += step
        M, h, J, _ = cm.dynamics(X[:n], X[n:], p)
        J4 = _columns(J, (2 * K, n, N)).reshape(K, 2, n, N)
        Jt = np.einsum("j,kjnc->ckn", geo.t_dir, J4)           # (N, K, n)
        Jn = np.einsum("j,kjnc->ckn", geo.n_dir, J4)
        q, qd = x[:n], x[n:]
        if frame is None:
            rt, rn = geo.frame_values(q)
            vt, vn = Jt[0] @ qd, Jn[0] @ qd
            Ft, Fn = self.forces(rt, rn, vt, vn)
        else:
            rt, rn, vt, vn, anchor = frame
            Ft, Fn = self.forces(rt, rn, vt, vn, anchor)
        if self.controller is None:
            Bu = np.zeros((N, n))
        else:
            Bu = np.array([self.B @ self.input(t, X[:, c]) for c in range(N)])
        Q = Bu - _columns(h, (n, N)).T + np.einsum("ckn,k->cn", Jt, Ft) + np.einsum("ckn,k->cn", Jn, Fn)
        Mc = np.moveaxis(_columns(M, (n, n, N)), 2, 0)
        acc = np.linalg.solve(Mc, Q[..., None])[..., 0]          # (N, n), forces frozen
        smooth = ((acc[1:] - acc[0]) / step[:, None]).T          # (n, 2n)
        dBu = ((Bu[1:] - Bu[0]) / step[:, None]).T               # (n, 2n)
        Ht = ((Jt[1: n + 1] @ qd - vt) / step[:n, None]).T       # d(J_t q')/dq (K, n)
        Hn = ((Jn[1: n + 1] @ qd - vn) / step[:n, None]).T
        Jt0, Jn0 = Jt[0], Jn[0]
        Dr, Dv = self.force_derivatives(rn, vn)
        dF_dq, dF_dqd = [], []
        for r in (0, 1):                                         # rows F_t, F_n: (K, n) each
            dF_dq.append(Dr[:, r, :1] * Jt0 + Dr[:, r, 1:] * Jn0 + Dv[:, r, :1] * Ht + Dv[:, r, 1:] * Hn)
            dF_dqd.append(Dv[:, r, :1] * Jt0 + Dv[:, r, 1:] * Jn0)
        stiff = np.linalg.solve(Mc[0], np.hstack([Jt0.T @ dF_dq[0] + Jn0.T @ dF_dq[1],
                                                  Jt0.T @ dF_dqd[0] + Jn0.T @ dF_dqd[1]]))
        out = np.zeros((2 * n + 2, 2 * n + 2))
        out[:n, n: 2 * n] = np.eye(n)
        out[n: 2 * n, : 2 * n] = smooth + stiff
        # contact power F . r' and input power (B u) . q'
        dV = np.hstack([np.vstack([Ht, Hn]), np.vstack([Jt0, Jn0])])   # d r'/d(q, q')
        F, V = np.concatenate([Ft, Fn]), np.concatenate([vt, vn])
        dFx = np.vstack([np.hstack([dF_dq[0], dF_dqd[0]]), np.hstack([dF_dq[1], dF_dqd[1]])])
        out[2 * n, : 2 * n] = V @ dFx + F @ dV
        out[2 * n + 1, : 2 * n] = qd @ dBu
        out[2 * n + 1, n: 2 * n] += Bu[0]
        return out

    def chart(self, y):
        """The coordinates of the segment starting at ``y``: :class:`_Anchored` on the first sticking
        (else slipping) point when ``ground.anchored`` and the robot has a translating floating base,
        else None (the flight coordinates q themselves)."""
        if not self.ground.anchored:
            return None
        for wanted in (_STICK, _SLIP):
            for i, s in enumerate(self.state):
                if s == wanted:
                    return _Anchored.make(self, i, y)
        return None

    # ------------------------------------------------------------ events
    def events(self):
        evs, acts = [], []
        for i, s in enumerate(self.state):
            if s == _FREE:
                evs.append(self._ev(lambda t, y, i=i: self.kin(y)[1][i], -1))
                acts.append(("contact", i))
            elif s == _GHOST:
                evs.append(self._ev(lambda t, y, i=i: self.kin(y)[1][i], +1))
                acts.append(("unghost", i))
            else:
                evs.append(self._ev(lambda t, y, i=i: self.kin(y)[1][i], +1))
                acts.append(("release", i))
                if s == _STICK:
                    for sgn in (+1, -1):
                        def cone(t, y, i=i, sgn=sgn):
                            Ft, Fn = self.forces(*self.kin(y))
                            return self.ground.mu * Fn[i] - sgn * Ft[i]
                        evs.append(self._ev(cone, -1))
                        acts.append(("slip", i, -sgn))
                else:
                    evs.append(self._ev(lambda t, y, i=i: self.kin(y)[2][i], -self.sdir[i]))
                    acts.append(("stick", i))
        for j, k in enumerate(self.geo.fall_index):
            evs.append(self._ev(lambda t, y, k=k: self.geo.clearances_of(y[: self.n], [k])[0], -1))
            acts.append(("fall", j))
        for j, (g, direction) in enumerate(controller_switches(self.controller)):
            evs.append(self._ev(lambda t, y, g=g: g(t, y[: 2 * self.n]), direction))
            acts.append(("control", j))
        return evs, acts

    @staticmethod
    def _ev(f, direction):
        f.terminal = True
        f.direction = direction
        return f

    def apply(self, act, t, y):
        """Update the contact state for the event ``act`` at (t, y); returns (kind, point) recorded."""
        kind, i = act[0], act[1]
        rt, rn, vt, vn = self.kin(y)
        if kind == "fall":
            return "fall", self.robot.fall_points[i]
        if kind == "control":
            return "control", self.controller.switch(i, t, y[: 2 * self.n])
        name = self.geo.points[i]
        if kind == "contact":
            if not self.geo.enabled(t, y[: 2 * self.n], name, self.active(), self.options):
                self.state[i] = _GHOST
                return "scuff", name
            self.anchor[i] = rt[i]
            if abs(vt[i]) > 0 and self.ground.mu < np.inf:
                self.state[i], self.sdir[i] = _SLIP, np.sign(vt[i])
            else:
                self.state[i] = _STICK
            return "contact", name
        if kind == "unghost":
            self.state[i] = _FREE
            return "unscuff", name
        if kind == "release":
            self.state[i] = _FREE
            return "release", name
        if kind == "slip":
            self.state[i], self.sdir[i] = _SLIP, act[2]
            return "slip", name
        if kind == "stick":
            Fn = _normal_force(self.ground, rn[i], vn[i])
            # continuous F_t: -k1 (r_t - r_0) = -s mu F_n (1 - margin)
            self.anchor[i] = rt[i] - self.sdir[i] * self.ground.mu * Fn * (1 - _RESTICK_MARGIN) / self.ground.k1
            self.state[i] = _STICK
            return "stick", name
        raise AssertionError(kind)  # pragma: no cover


class _Anchored:
    """Flight coordinates with the floating base moved to the contact point ``i``: z = q with the base
    coordinates q_b replaced by the point's position r_i(q) = q_b + f(q_rest) relative to where it was at
    the segment's start, r_i(q) - r_i(q_0) (and q_b' by r_i' = J_i q').

    The stiff contact springs then act on z_b alone, linearly (the stance point's coordinates), as when the
    point is the robot's base: the integrator's stage predictions (polynomials in the coordinates) no
    longer violate a spring that is curved in q, whose Newton iterations otherwise fail at steps 1/10
    (k3 = 1e7) to 1/30 (1e8) of those the same motion takes with the point as base (docs/contact_models.md). Relative to
    its start, the point's coordinates stay of the size of the spring's deflection, so the absolute
    tolerance (not rtol times the distance walked) bounds their error: k1 atol, not k1 rtol |r|, is the
    force error the step control admits, the same on every step of a walk. The motion is the same; only
    the integrator's coordinates change, so any robot whose base coordinates translate (J_i = I in their
    columns) qualifies, for any contact point."""

    def __init__(self, run, i, base, y):
        self.run, self.n, self.i, self.k = run, run.n, run.geo.index[i], i
        self.b = np.asarray(base)
        self.rest = np.array([j for j in range(run.n) if j not in base])
        self._y = (None, None)
        geo, cm, p = run.geo, run.robot.compiled, run.robot.p
        self.origin = np.asarray(cm.points(y[: run.n], p))[self.i]
        self.t0 = float(self.origin @ geo.t_dir)                     # r_t of the origin
        self.n0 = float(self.origin @ geo.n_dir + geo.offset)        # its clearance
        self.anchor = run.anchor - self.t0                           # the anchors from the origin (small)

    @classmethod
    def make(cls, run, i, y):
        robot = run.robot
        base = [list(robot.coordinates).index(c) for c in getattr(robot, "base_coordinates", ())]
        if len(base) != 2:
            return None
        J = np.asarray(robot.compiled.point_jacobians(y[: run.n], robot.p)).reshape(-1, 2, run.n)
        if np.max(np.abs(J[run.geo.index][:, :, base] - np.eye(2))) > 1e-12:
            return None                     # the base does not translate the contact points: keep q
        return cls(run, i, base, y)

    def to_z(self, y):
        n, b = self.n, self.b
        cm, p = self.run.robot.compiled, self.run.robot.p
        J = np.asarray(cm.point_jacobians(y[:n], p))[2 * self.i: 2 * self.i + 2]
        z = y.copy()
        z[b], z[n + b] = np.asarray(cm.points(y[:n], p))[self.i] - self.origin, J @ y[n: 2 * n]
        return z

    def _state(self, z):
        """(y, P0): the flight state of z and the contact points with the base at 0 (rows of geo)."""
        key = z.tobytes()
        if self._y[0] == key:
            return self._y[1]
        n, b = self.n, self.b
        cm, p = self.run.robot.compiled, self.run.robot.p
        q = z[:n].copy()
        q[b] = 0.0                          # the points with the base at 0; J does not depend on q_b
        P0 = np.asarray(cm.points(q, p))[self.run.geo.index]
        J = np.asarray(cm.point_jacobians(q, p))[2 * self.i: 2 * self.i + 2]
        q[b] = z[b] + self.origin - P0[self.k]
        y = z.copy()
        y[:n] = q
        y[n + b] = z[n + b] - J[:, self.rest] @ z[n + self.rest]
        self._y = (key, (y, P0))
        return y, P0

    def to_y(self, z):
        return self._state(z)[0]

    def frame(self, z, P0, Jt, Jn):
        """(r_t, r_n, r_t', r_n', anchors) of the contact points, positions from the origin: the points'
        offsets from the anchored one plus its z_b, so the spring deflections keep the precision of z,
        not the rounding of the distance walked (r_t - r_0 of two numbers of ~ metres)."""
        geo, n, b, k = self.run.geo, self.n, self.b, self.k
        d = P0 - P0[k] + z[b]
        y = self._state(z)[0]
        vt, vn = Jt @ y[n: 2 * n], Jn @ y[n: 2 * n]
        vt[k], vn[k] = z[n + b] @ geo.t_dir, z[n + b] @ geo.n_dir
        return d @ geo.t_dir, d @ geo.n_dir + self.n0, vt, vn, self.anchor

    def rhs(self, t, z):
        """z' : (z_q', z_q'') with z_b'' = J_i q'' + J_i' q' (the point's acceleration)."""
        n, b, k = self.n, self.b, self.k
        y, P0 = self._state(z)
        M, h, J, Jd = self.run.robot.compiled.dynamics(y[:n], y[n: 2 * n], self.run.robot.p)
        Jt, Jn = self.run.geo.framed(J)
        f = self.run.derivative(t, y, M, h, Jt, Jn, self.frame(z, P0, Jt, Jn))
        out = f.copy()
        out[b] = z[n + b]
        out[n + b] = np.asarray(J)[2 * k: 2 * k + 2] @ f[n: 2 * n] + np.ravel(Jd)[2 * k: 2 * k + 2]
        return out

    def jac(self, t, z):
        """d z'/d z = (D Phi f' + D^2 Phi [f]) D Psi, with Phi: y -> z, D Psi = (D Phi)^-1 and f' the
        flight coordinates' Jacobian (:meth:`_Compliant.jac`); the kinematic second derivatives
        D^2 Phi [f] (smooth) by forward differences of the generated point Jacobian and bias."""
        n, b, k = self.n, self.b, self.i
        cm, p = self.run.robot.compiled, self.run.robot.p
        y, P0 = self._state(z)
        M, h, Jc, _ = cm.dynamics(y[:n], y[n: 2 * n], p)
        Jt, Jn = self.run.geo.framed(Jc)
        fr = self.frame(z, P0, Jt, Jn)
        A = self.run.jac(t, y, fr)
        f = self.run.derivative(t, y, M, h, Jt, Jn, fr)
        x = y[: 2 * n]
        N = 2 * n + 1
        step = _FD_STEP * np.maximum(1.0, np.abs(x))
        X = np.repeat(x[:, None], N, axis=1)
        X[np.arange(2 * n), 1 + np.arange(2 * n)] += step
        P = len(cm.point_names)
        Jc = _columns(cm.point_jacobians(X[:n], p), (2 * P, n, N))[2 * k: 2 * k + 2]   # (2, n, N)
        bias = _columns(cm.point_bias(X[:n], X[n:], p), (2 * P, N))[2 * k: 2 * k + 2]  # (2, N)
        J = Jc[:, :, 0]
        qd, qdd = x[n:], f[n: 2 * n]
        H = (np.einsum("knc,n->kc", Jc[:, :, 1: n + 1], qd) - (J @ qd)[:, None]) / step[:n]   # d(J q')/dq
        G = np.einsum("knc,n->kc", Jc, qdd) + bias                                # J_i q''(frozen) + J_i' q'
        dG = (G[:, 1:] - G[:, :1]) / step                                         # (2, 2n)
        D = np.eye(2 * n + 2)                                                     # D Phi
        D[b, :n] = J
        D[n + b, :n], D[n + b, n: 2 * n] = H, J
        out = D @ A                              # rows b, n + b replaced by the exact derivatives:
        out[b] = D[n + b]                        # z_b' = J_i q': (d(J_i q')/dq, J_i, 0)
        out[n + b] = J @ A[n: 2 * n]             # z_b'' = J_i q'' + J_i' q'
        out[n + b, : 2 * n] += dG
        return out @ np.linalg.inv(D)


def simulate_compliant(robot, x0, t_span, ground: CompliantGround, *, controller=None, contacts=(),
                       options: dict | None = None, max_events: int = 200, stop=None,
                       max_step: float = np.inf) -> ContactRun:
    """Integrate ``robot`` on compliant ground from ``x0`` over ``t_span``.

    ``contacts``: the points in contact at the start (sticking, anchored where they are); they must
    be at or below the ground. Points below the ground and not listed start as scuffing (no force
    until they are above it again). ``controller(t, x, mode) -> u`` with ``mode`` the robot's contact
    mode of the current contact set (None if it has none, e.g. the compass gait's double support);
    a controller with phases of its own declares their switches (:func:`~.common.controller_switches`),
    located like the contact events so that a jump of u never sits inside a step.
    ``options``: the robot's ``system_options`` (e.g. the compass gait's walking ``direction``).
    ``stop(event) -> bool`` ends the run (status ``"stopped"``) after the event it accepts.
    """
    if not isinstance(ground, CompliantGround):
        raise TypeError(f"ground must be a CompliantGround, got {type(ground).__name__}")
    x0 = check_state(robot, x0)
    t0, t1 = check_span(t_span)
    opts = robot_options(robot, options)
    run = _Compliant(robot, ground, controller, opts)
    for k in contacts:
        if k not in run.geo.points:
            raise ValueError(f"contacts: {k!r} is not a contact point of {robot.name} {list(run.geo.points)}")
    rt, rn = run.geo.frame_values(x0[: robot.n])
    for i, k in enumerate(run.geo.points):
        if k in contacts:
            if rn[i] > 1e-9:
                raise ValueError(f"contacts: {k!r} is {rn[i]:.3g} m above the ground, it cannot start in contact")
            run.state[i], run.anchor[i] = _STICK, rt[i]
        elif rn[i] < -1e-12:
            run.state[i] = _GHOST
    run._initial = run.snapshot()
    wall = time.perf_counter()
    y = np.concatenate([x0, [0.0, 0.0]])
    T, Y, events = [np.array([t0])], [y[:, None]], []
    t, status, message = t0, "completed", ""
    while t < t1:
        evs, acts = run.events()
        chart = run.chart(y)
        if chart is None:
            fun, jac, z = run.rhs, run.jac, y
        else:
            fun, jac, z = chart.rhs, chart.jac, chart.to_z(y)
            evs = [_in_chart(e, chart) for e in evs]
        sol = solve_ivp(fun, (t, t1), z, method=ground.method, rtol=ground.rtol, atol=ground.atol,
                        events=evs, max_step=max_step, **({"jac": jac} if ground.jacobian == "analytic" else {}))
        if chart is not None:
            sol.y = np.array([chart.to_y(c) for c in sol.y.T]).T.reshape(len(y), -1)
            sol.y_events = [np.array([chart.to_y(c) for c in ye]).reshape(-1, len(y)) for ye in sol.y_events]
        if sol.status == -1:
            status, message = "integration_failed", f"t={sol.t[-1]:.6g}: {sol.message}"
            T.append(sol.t[1:])
            Y.append(sol.y[:, 1:])
            break
        hit = [j for j, te in enumerate(sol.t_events) if len(te)]
        T.append(sol.t[1:])
        Y.append(sol.y[:, 1:])
        if not hit:
            t = t1
            break
        j = min(hit, key=lambda j: sol.t_events[j][0])
        t, y = float(sol.t_events[j][0]), sol.y_events[j][0].copy()
        if T[-1].size == 0 or T[-1][-1] != t:
            T.append(np.array([t]))
            Y.append(y[:, None])
        kind, point = run.apply(acts[j], t, y)
        ev = ContactEvent(t, kind, point, y[: 2 * robot.n].copy(), run.active())
        ev._after = run.snapshot()
        events.append(ev)
        if kind == "fall":
            status, message = "fell", f"{point} reached the ground at t={t:.6g}"
            break
        end = run_end(events, [ev], stop, max_events, t)
        if end is not None:
            status, message = end
            break
    wall = time.perf_counter() - wall
    t_all = np.concatenate(T)
    y_all = np.concatenate(Y, axis=1).T
    return _finish(run, "compliant", t_all, y_all, events, status, message, wall)


def _columns(a, shape):
    """A batched generated value as ``shape`` (.., N): a constant comes back without the batch axis."""
    a = np.asarray(a, dtype=float)
    if a.shape == shape:
        return a
    if a.size == np.prod(shape[:-1]):
        return np.broadcast_to(a.reshape(shape[:-1])[..., None], shape)
    return a.reshape(shape)


def _in_chart(event, chart):
    """The event function ``event(t, y)`` of the flight coordinates as a function of the chart's z."""
    def f(t, z):
        return event(t, chart.to_y(z))
    f.terminal, f.direction = event.terminal, event.direction
    return f


def _finish(run, model, t_all, y_all, events, status, message, wall):
    """Forces and gaps at the samples (recomputed with the contact state each sample had)."""
    n, K = run.n, run.K
    forces = np.zeros((len(t_all), K, 2))
    gap = np.zeros((len(t_all), K))
    # replay the contact states along the samples
    state_hist = _state_history(run, t_all, events)
    pen = 0.0
    for s, (tt, yy) in enumerate(zip(t_all, y_all)):
        rt, rn, vt, vn = run.kin(yy)
        gap[s] = rn
        st, anchor, sdir = state_hist[s]
        saved = (run.state, run.anchor, run.sdir)
        run.state, run.anchor, run.sdir = st, anchor, sdir
        Ft, Fn = run.forces(rt, rn, vt, vn)
        run.state, run.anchor, run.sdir = saved
        forces[s, :, 0], forces[s, :, 1] = Ft, Fn
        for i in range(K):
            if st[i] in (_STICK, _SLIP):
                pen = max(pen, float(-rn[i]))
    if status in ("completed", "stopped") and pen > run.ground.penetration_tolerance:
        status = "penetration_exceeded"
        message = (f"{message + '; ' if message else ''}the largest penetration {pen:.3g} m exceeds penetration_tolerance="
                   f"{run.ground.penetration_tolerance:g} m: the ground is too soft to stand for rigid ground")
    return ContactRun(model=model, status=status, message=message, t=t_all, x=y_all[:, : 2 * n], events=events,
                      contact_points=run.geo.points, forces=forces, gap=gap, contact_work=y_all[:, 2 * n],
                      input_work=y_all[:, 2 * n + 1], max_penetration=pen, wall_time=wall,
                      extra={"ground": run.ground})


def _state_history(run, t_all, events):
    """The (state, anchor, sdir) in force at each sample: recorded by re-running the event log.

    The event log holds kinds and points; the anchors are those computed at the events, which
    ``run`` kept only for the last ones, so they are stored on the events as they happen."""
    hist = []
    k = 0
    cur = run._initial
    for tt in t_all:
        while k < len(events) and events[k].t < tt:
            cur = events[k]._after
            k += 1
        hist.append(cur)
    return hist
