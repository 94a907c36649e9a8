"""Charts: the minimal coordinates of a contact mode (Sobotka (2.28), Hareide (18)).

The constraints of a mode hold k rows of its contact points; k coordinates are
then *dependent* (solved from the constraints) and the others *free*. A chart
is the choice of free coordinates with the maps between the full state
x = (q, q') and the minimal state z = (q_F, q_F'):

* ``to_minimal(x)`` picks z out of x;
* ``to_full(z, anchor)`` solves c(q) = targets for the dependent coordinates
  (Newton; exact in one step when they enter linearly, like a base position) and
  their rates from J_D q_D' + J_F q_F' = 0; ``anchor`` says where along the
  ground each contact point with a tangential row sits (default: the first at 0).

The choice: when every row *is* a coordinate (a pinned foot whose position is
(xi, eta)) the chart is *direct*: those coordinates are dependent and the
minimal dynamics are the rows and columns of the free coordinates,
M_FF q_F'' + h_F = B_F u (Sobotka (2.28)). Otherwise the dependent coordinates
are picked in declaration order (base coordinates first) so that J_D is
invertible, e.g. (xi, eta, alpha) for the monoped's flat foot (2.36), whose
third constraint eta + 2 l_f sin(alpha) = 0 is not a coordinate; the dynamics
are then projected with T = dq/dq_F = [I; -J_D^-1 J_F].
"""
from __future__ import annotations

import numpy as np

from .contact import ModeDynamics

__all__ = ["Chart"]


class Chart:
    """Minimal coordinates of one contact mode. Built by ``robot.chart(mode)``."""

    def __init__(self, dyn: ModeDynamics, terrain, seed: int = 11):
        self.dyn = dyn
        self.terrain = terrain
        cm = dyn.compiled
        self.compiled, self.p = cm, dyn.p
        n = cm.n
        rows = list(dyn.rows)
        dep = list(dyn.dependent)
        self.direct = dyn.direct
        self.rows = rows
        self.dependent = tuple(dep)                       # in row order for direct charts
        self.free = tuple(j for j in range(n) if j not in dep)
        names = cm.model.coordinate_names
        self.names = [names[j] for j in self.free]
        self.state_names = self.names + [c + "_dot" for c in self.names]
        self._tangential = [i for i, (_, ax) in enumerate(rows) if ax == 0]
        self._default_targets = None
        # rows that do not involve the free coordinates (a flat foot below a leg, (2.36)) hold the
        # dependent ones at constants: solved once per anchor, with zero rates
        model = cm.model
        free_syms = {model.coordinates[j] for j in self.free}
        self.constant_dependent = bool(rows) and not self.direct and dyn.use_code and all(
            not (model.points[pt][ax].free_symbols & free_syms) for pt, ax in rows)
        self._constants: dict = {}

    @property
    def mode(self) -> str:
        return self.dyn.name

    @property
    def n(self) -> int:
        """Number of free coordinates."""
        return len(self.free)

    def __repr__(self):
        dep = [self.compiled.model.coordinate_names[j] for j in self.dependent]
        return f"Chart({self.mode!r}, free={self.names}, dependent={dep}{', direct' if self.direct else ''})"

    # ------------------------------------------------------------ the maps
    def to_minimal(self, x):
        """z = (q_F, q_F') from the full state x = (q, q')."""
        x = np.asarray(x)
        n = self.compiled.n
        return np.concatenate([x[..., list(self.free)], x[..., [n + j for j in self.free]]], axis=-1)

    def targets(self, anchor=None) -> np.ndarray:
        """Values of the constraint rows: the anchors (tangential rows) and 0 clearance (normal rows)."""
        if anchor is None:
            if self._default_targets is None:
                self._default_targets = self._targets(None)
            return self._default_targets
        return self._targets(anchor)

    def _targets(self, anchor) -> np.ndarray:
        t = np.zeros(len(self.rows))
        anchors = {} if anchor is None else (dict(anchor) if isinstance(anchor, dict) else
                                             {self.rows[self._tangential[0]][0]: float(anchor)}
                                             if self._tangential else {})
        for i in self._tangential:
            pt = self.rows[i][0]
            if pt in anchors:
                t[i] = float(anchors[pt])
            elif i == self._tangential[0]:
                t[i] = 0.0
            else:
                raise ValueError(f"chart of mode {self.mode!r}: give the position of {pt!r} along the ground "
                                 f"(anchor={{{pt!r}: ...}}); only the first contact point defaults to 0")
        if self.direct:   # a coordinate that is a height equals the ground height there
            for i, (pt, ax) in enumerate(self.rows):
                if ax == 1:
                    xs = t[self._tangential[0]] if self._tangential else 0.0
                    t[i] = float(np.real(self.terrain.height(xs)))
        return t

    def _rows(self, q):
        """Constraint-row values: tangential position and clearance of each row's point."""
        cm, p = self.compiled, self.p
        out = []
        for pt, ax in self.rows:
            r = cm.point(pt, q, p)
            out.append(self.terrain.tangential(r) if ax == 0 else self.terrain.clearance(r))
        return np.array(out)

    def positions(self, q_free, anchor=None, guess=None, tol: float = 1e-13, max_iter: int = 30):
        """Full q from the free coordinates: the dependent ones solved from the constraints."""
        n = self.compiled.n
        q_free = np.asarray(q_free)
        if self.constant_dependent and guess is None:
            return self._constant_positions(q_free, anchor, tol, max_iter)
        if q_free.ndim > 1:                   # a batch (k, N): one column per configuration
            if self.direct:
                q = np.zeros((n,) + q_free.shape[1:], dtype=np.result_type(q_free, float))
                q[list(self.free)] = q_free
                if self.rows:
                    q[list(self.dependent)] = self.targets(anchor).reshape((-1,) + (1,) * (q_free.ndim - 1))
                return q
            return np.stack([self.positions(c, anchor, guess, tol, max_iter) for c in q_free.T], axis=-1)
        return self._newton(q_free, anchor, guess, tol, max_iter)

    def _newton(self, q_free, anchor, guess, tol, max_iter):
        """Dependent coordinates from the constraints by Newton (exact at once where they enter linearly)."""
        n = self.compiled.n
        q = np.zeros(n, dtype=np.result_type(q_free, float))
        if guess is not None:
            q[:] = np.asarray(guess)
        q[list(self.free)] = q_free
        if not self.rows:
            return q
        tgt = self.targets(anchor)
        dep = list(self.dependent)
        if self.direct:
            q[dep] = tgt
            return q
        for _ in range(max_iter):
            res = self._rows(q) - tgt
            if np.max(np.abs(res)) < tol * (1.0 + np.max(np.abs(tgt))):
                return q
            JD = self.dyn.constraint_jacobian(q)[:, dep]
            q[dep] = q[dep] - np.linalg.solve(JD, res)
        res = self._rows(q) - tgt
        if np.max(np.abs(res)) < 1e3 * tol * (1.0 + np.max(np.abs(tgt))):
            return q
        raise ValueError(f"chart of mode {self.mode!r}: the constraints cannot be met at q_free={np.real(q_free)} "
                         f"(residual {np.max(np.abs(res)):.2e}); the contact points cannot all reach the ground")

    def _constant_positions(self, q_free, anchor, tol, max_iter):
        key = None if anchor is None else repr(sorted(anchor.items()) if isinstance(anchor, dict) else float(anchor))
        if key not in self._constants:
            q0 = self._newton(np.zeros(len(self.free)), anchor, None, tol, max_iter)   # once, as in general
            self._constants[key] = np.real(q0[list(self.dependent)])
        n = self.compiled.n
        q = np.zeros((n,) + q_free.shape[1:], dtype=np.result_type(q_free, float))
        q[list(self.free)] = q_free
        q[list(self.dependent)] = self._constants[key].reshape((-1,) + (1,) * (q_free.ndim - 1))
        return q

    def velocities(self, q, qd_free):
        """Full q' at configuration q from the free rates (J q' = 0)."""
        n = self.compiled.n
        qd_free = np.asarray(qd_free)
        qd = np.zeros(n, dtype=np.result_type(q, qd_free, float))
        qd[list(self.free)] = qd_free
        if self.rows and not self.direct and not self.constant_dependent:
            J = self.dyn.constraint_jacobian(q)
            dep = list(self.dependent)
            qd[dep] = -np.linalg.solve(J[:, dep], J[:, list(self.free)] @ qd_free)
        return qd

    def to_full(self, z, anchor=None, guess=None):
        """The full state x = (q, q') on the constraints from z = (q_F, q_F')."""
        z = np.asarray(z)
        k = self.n
        q = self.positions(z[:k], anchor, guess)
        return np.concatenate([q, self.velocities(q, z[k:])])

    # -------------------------------------------------------- the dynamics
    def tangent(self, q):
        """T = dq/dq_F (n x |F|): the motions the constraints allow."""
        n, F = self.compiled.n, list(self.free)
        T = np.zeros((n, len(F)), dtype=np.result_type(q, float))
        T[F, range(len(F))] = 1.0
        if self.rows and not self.direct:
            J = self.dyn.constraint_jacobian(q)
            dep = list(self.dependent)
            T[dep] = -np.linalg.solve(J[:, dep], J[:, F])
        return T

    def reduced(self, q, qd):
        """(M_r, h_r, B_r): M_r q_F'' + h_r = B_r u on the chart at a full state on the constraints.

        Direct charts: the free rows and columns with the dependent rates set to
        zero (Sobotka (2.28)); otherwise T^T M T, T^T (h + M c), T^T B with
        c the dependent accelerations at q_F'' = 0.
        """
        F = list(self.free)
        if self.direct:
            qd = np.array(qd, dtype=np.result_type(qd, float))
            if self.dependent:
                qd[list(self.dependent)] = 0.0
            M = self.dyn.mass_matrix(q)
            h = self.dyn.bias(q, qd)
            return M[np.ix_(F, F)], h[F], self.dyn.B[F]
        M, h, J, Jd = self.dyn.terms(q, qd)
        T = self.tangent(q)
        c = np.zeros(self.compiled.n, dtype=np.result_type(h, float))
        dep = list(self.dependent)
        c[dep] = -np.linalg.solve(J[:, dep], Jd)
        return T.T @ M @ T, T.T @ (h + M @ c), T.T @ self.dyn.B

    def accelerations(self, q, qd, u=None):
        """q_F'' at a full state on the constraints."""
        if self.direct:
            M, h, B = self.reduced(q, qd)
            rhs = -h if u is None or B.shape[1] == 0 else B @ u - h
            return np.linalg.solve(M, rhs)
        return self.dyn.accelerations(q, qd, u)[list(self.free)]

    def vector_field(self, t, z, u=None, anchor=None):
        """z' = (q_F', q_F'') of the mode in the chart."""
        z = np.asarray(z)
        k = self.n
        if self.direct:
            n = self.compiled.n
            q = self.positions(z[:k], anchor)
            qd = np.zeros(n, dtype=np.result_type(z, float))
            qd[list(self.free)] = z[k:]
            return np.concatenate([z[k:], self.accelerations(q, qd, u)])
        x = self.to_full(z, anchor)
        n = self.compiled.n
        return np.concatenate([z[k:], self.dyn.accelerations(x[:n], x[n:], u)[list(self.free)]])
