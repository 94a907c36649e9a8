"""Transverse linearisation of a hybrid virtual-constraint gait with impacts (Hareide 8.2).

Per phase (continuous part), (100)-(102) with the coefficients derived from the exact
identity I' = 2 theta' (g - beta I)/alpha of :mod:`~leggedhybrid.transverse.coordinates`:

    A(t) = [[-2 th' beta/alpha, 2 th' g_y/alpha, 2 th' g_y'/alpha], [0, 0, I], [0, 0, 0]],
    B(t) = [[2 th' g_v/alpha], [0], [I]],

g_y, g_y', g_v the complex-step derivatives of g at y = y' = v = 0 along the nominal orbit.
(Hareide's (102) prints a11 with g_y, a12 with g_y' and a13 with g_v, and no beta term:
a typo; with I a scalar and y a vector the printed a11 cannot be right. The form here is
Shiriaev et al.'s and is checked against the full model below.)

At the end of each phase the switching surface Gamma (theta' = 0 for a shift (72)-(73),
the swing foot's height for a touchdown (74)-(76)) has normal m; the update law F (the
identity for a shift, impact and relabelling for a touchdown) has Jacobian dF (71). With
n(t) = f*(t) the flow on the orbit and L(t) of (105), a transverse vector is carried over as
(104)-(117):

    dx = [L(T); n(T)^T]^-1 [x_perp; 0]                (109)
    dx = dx - (m^T dx / m^T n(T)) n(T)                (113: along the flow onto T Gamma)
    x_perp+ = L_next(0) dF dx                         (116)-(117: L_next n_next = 0)

The check beyond the thesis (``tests/test_transverse.py``): with v = K x_perp the monodromy
of this linear hybrid system has the eigenvalues of the full model's Poincaré map linearised
at the orbit (its nine non-trivial ones; the tenth is 0, the flow direction).
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from .coordinates import TransversePhase

__all__ = ["TransverseGait", "jacobian_fd", "hybrid_monodromy"]


def jacobian_fd(f, x, h=1e-7):
    """Central-difference Jacobian of a vector function (for maps whose code is not complex-safe)."""
    x = np.asarray(x, dtype=float)
    f0 = np.asarray(f(x), dtype=float)
    J = np.zeros((f0.size, x.size))
    for j in range(x.size):
        e = np.zeros(x.size)
        e[j] = h * max(1.0, abs(x[j]))
        J[:, j] = (np.asarray(f(x + e), float) - np.asarray(f(x - e), float)) / (2 * e[j])
    return J


def hybrid_monodromy(durations, matrices, jumps, gain=None, rtol: float = 1e-10, atol: float = 1e-12):
    """Product over the phases of jump_k @ flow_k, the flow of x' = (A + B gain(k, t)) x on [0, T_k] with
    ``matrices(k, t) -> (A, B)``: the monodromy of a linear hybrid system."""
    d = jumps[0].shape[0]
    Phi = np.eye(d)
    for k, T in enumerate(durations):
        def rhs(t, z, k=k):
            A, B = matrices(k, t)
            if gain is not None:
                A = A + B @ gain(k, t)
            return (A @ z.reshape(d, d)).ravel()
        r = solve_ivp(rhs, (0.0, T), np.eye(d).ravel(), method="DOP853", rtol=rtol, atol=atol)
        if r.status != 0:
            raise RuntimeError(f"phase {k + 1}: the transverse flow failed: {r.message}")
        Phi = jumps[k] @ r.y[:, -1].reshape(d, d) @ Phi
    return Phi


class TransverseGait:
    """The linearised transverse dynamics of a gait: phases, matrices A(t), B(t), jumps, monodromy.

    model:
        the :class:`~leggedhybrid.planning.vhc.MinimalModel` of the stance chart.
    solution:
        the nominal :class:`~leggedhybrid.planning.vhc.HZDSolution` (a complete cycle).
    system, transitions:
        a :class:`~leggedhybrid.hybrid.HybridSystem` of the gait (its modes the phases) and the
        names of the transitions that end each phase on the nominal orbit: their guards give m,
        their resets dF.
    """

    def __init__(self, model, solution, system, transitions):
        if not solution.complete:
            raise ValueError(f"the nominal cycle is not complete: {solution.message}")
        if len(transitions) != len(solution.phases):
            raise ValueError(f"transitions must name one transition per phase ({len(solution.phases)}), "
                             f"got {len(transitions)}")
        self.model, self.solution, self.system = model, solution, system
        self.phases = [TransversePhase(model, rec) for rec in solution.phases]
        self.transitions = [system.transition(name) for name in transitions]
        self.dim = self.phases[0].dim
        self._jumps = {}

    # ------------------------------------------------------------ continuous part
    def durations(self):
        return [p.orbit()[0] for p in self.phases]

    def matrices(self, k: int, t: float, h: float = 1e-20):
        """(A(t), B(t)) of phase k at time t since its start ((100)-(102), g-derivatives by complex step)."""
        p = self.phases[k]
        th, thd, _ = p.nominal(t)
        a, b, _ = p.solution.coefficients(th)
        m = len(p.act)
        gy, gyd, gv = np.zeros(m), np.zeros(m), np.zeros(m)
        z = np.zeros(m)
        for j in range(m):
            e = np.zeros(m, dtype=complex)
            e[j] = 1j * h
            gy[j] = np.imag(p.g(th, thd, e, z, z)) / h
            gyd[j] = np.imag(p.g(th, thd, z, e, z)) / h
            gv[j] = np.imag(p.g(th, thd, z, z, e)) / h
        A = np.zeros((self.dim, self.dim))
        B = np.zeros((self.dim, m))
        c = 2 * thd / a
        A[0, 0] = -c * b
        A[0, 1:1 + m] = c * gy
        A[0, 1 + m:] = c * gyd
        A[1:1 + m, 1 + m:] = np.eye(m)
        B[0] = c * gv
        B[1 + m:] = np.eye(m)
        return A, B

    # ------------------------------------------------------------ discrete part
    def jump(self, k: int):
        """x_perp+ of phase k+1 from x_perp- at the end of phase k ((104)-(117))."""
        if k in self._jumps:
            return self._jumps[k]
        p, nxt = self.phases[k], self.phases[(k + 1) % len(self.phases)]
        tr = self.transitions[k]
        T = p.orbit()[0]
        x, f = p.nominal_state(T)
        if p.solution.kind == "stop":          # on the orbit theta' = 0 there exactly (the series' root)
            x[p.n + p.ti] = 0.0
        sys = self.system
        m = jacobian_fd(lambda z: np.atleast_1d(np.real(sys.guard_value(tr, 0.0, z))), x).ravel()
        dF = jacobian_fd(lambda z: np.real(sys.apply_reset(tr, 0.0, z).x), x)
        Lx = np.vstack([p.L(T), f[None, :]])
        Pm = np.eye(2 * p.n) - np.outer(f, m) / (m @ f)
        J = nxt.L(0.0) @ dF @ Pm @ np.linalg.solve(Lx, np.vstack([np.eye(self.dim), np.zeros((1, self.dim))]))
        self._jumps[k] = J
        return J

    def monodromy(self, K=None):
        """The 2n-1 square monodromy of the linear hybrid transverse system over one cycle (from phase 1's start),
        with v = K x_perp (K: a matrix, a callable K(k, t) or None)."""
        gain = K if callable(K) or K is None else (lambda k, t: K)
        return hybrid_monodromy(self.durations(), self.matrices, [self.jump(k) for k in range(len(self.phases))],
                                gain)

    @staticmethod
    def pd_gain(m: int, Kp: float, Kd: float):
        """K of v = -Kp y - Kd y' (the constraint-enforcing tracker in transverse form)."""
        K = np.zeros((m, 2 * m + 1))
        K[:, 1:1 + m] = -Kp * np.eye(m)
        K[:, 1 + m:] = -Kd * np.eye(m)
        return K
