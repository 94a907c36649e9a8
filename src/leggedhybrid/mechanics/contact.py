"""Contact modes: holonomic constraints, constrained dynamics, contact forces, ZMP.

A contact mode is a set of constraint rows ``(point, axis)``: the point's
horizontal (axis 0, no slip) or vertical (axis 1, no penetration) position is
held fixed, ``c(q) = r_point[axis] - const = 0`` (Sobotka 2.2.2). Its Jacobian
J = dc/dq and J_dot q' come from the generated point functions.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .compiled import CompiledModel

__all__ = ["ContactMode", "ModeDynamics", "AffineDynamics"]

AXES = {"x": 0, "y": 1, 0: 0, 1: 1}


@dataclass(frozen=True)
class ContactMode:
    """A named contact situation x_d with its constraint rows.

    ``rows`` holds ``(point_name, axis)`` pairs, axis ``"x"``/``0`` (tangential)
    or ``"y"``/``1`` (normal). An empty tuple is flight.
    """

    name: str
    code: int
    rows: tuple = ()
    description: str = ""

    def __post_init__(self):
        norm = []
        for pt, ax in self.rows:
            if ax not in AXES:
                raise ValueError(f"contact mode {self.name!r}: axis must be 'x' or 'y', got {ax!r}")
            norm.append((pt, AXES[ax]))
        object.__setattr__(self, "rows", tuple(norm))

    @property
    def points(self) -> tuple[str, ...]:
        seen = []
        for pt, _ in self.rows:
            if pt not in seen:
                seen.append(pt)
        return tuple(seen)


@dataclass
class AffineDynamics:
    """q'' = a + b u and lambda = lam_a + lam_b u for one contact mode."""

    a: np.ndarray
    b: np.ndarray
    lam_a: np.ndarray
    lam_b: np.ndarray

    def qdd(self, u):
        return self.a + self.b @ np.asarray(u)

    def forces(self, u):
        return self.lam_a + self.lam_b @ np.asarray(u)


@dataclass
class ModeDynamics:
    """Numeric dynamics of one contact mode of a compiled model with parameters ``p``.

    ``free``/``fixed`` list the coordinates left free / held constant by the
    constraints (e.g. xi and eta for the compass gait's reference-foot stance);
    :meth:`reduced` gives the minimal-coordinate dynamics on ``free``.
    """

    compiled: CompiledModel
    mode: ContactMode
    p: np.ndarray
    row_index: np.ndarray = field(init=False)
    fixed: tuple = field(init=False)
    free: tuple = field(init=False)

    def __post_init__(self):
        cm = self.compiled
        for pt, _ in self.mode.rows:
            if cm.point_index(pt) >= cm.n_contact_points:
                raise ValueError(f"contact mode {self.mode.name!r}: point {pt!r} is not a contact point "
                                 f"of the model (contact points: {cm.model.contact_points})")
        self.row_index = np.array([2 * cm.point_index(pt) + ax for pt, ax in self.mode.rows], dtype=int)
        self._memo = None
        fixed = []
        for pt, ax in self.mode.rows:
            j = cm.model.fixed_coordinate(pt, ax)
            if j is not None:
                fixed.append(j)
        self.fixed = tuple(sorted(fixed))
        self.free = tuple(j for j in range(cm.n) if j not in fixed)
        self.B = np.asarray(cm.actuation(self.p), dtype=float)
        self.row_labels = [f"{pt}.{'xy'[ax]}" for pt, ax in self.mode.rows]

    @property
    def n(self) -> int:
        return self.compiled.n

    @property
    def name(self) -> str:
        return self.mode.name

    # ------------------------------------------------------------------ terms
    def mass_matrix(self, q):
        return self.compiled.mass_matrix(q, self.p)

    def bias(self, q, qd):
        return self.compiled.bias(q, qd, self.p)

    def coriolis(self, q, qd):
        return self.compiled.coriolis(q, qd, self.p)

    def gravity(self, q):
        return self.compiled.gravity(q, self.p)

    def terms(self, q, qd):
        """(M, h, J, J_dot q') of this mode."""
        M, h, J, Jd = self.compiled.dynamics(q, qd, self.p)
        return M, h, J[self.row_index], Jd[self.row_index]

    def constraint_jacobian(self, q):
        return self.compiled.point_jacobians(q, self.p)[self.row_index]

    def constraint_bias(self, q, qd):
        return self.compiled.point_bias(q, qd, self.p)[self.row_index]

    # ----------------------------------------------------- constrained motion
    def affine(self, q, qd) -> AffineDynamics:
        """q'' and contact forces as affine functions of u.

        Solves (2.13)-(2.14) as one linear system
            [M  -J^T] [q'' ]   [B u - h  ]
            [J    0 ] [lam ] = [-J_dot q']
        whose solution is lambda = (J M^-1 J^T)^-1 (J M^-1 h - J_dot q')
        - (J M^-1 J^T)^-1 J M^-1 B u (Sobotka (2.15)); one factorisation serves
        the drift and every input column.
        """
        # The controller and the vector field ask for the same state in turn: reuse it.
        # (also for complex states: complex-step Jacobians evaluate each perturbation twice)
        memo = (isinstance(q, np.ndarray) and isinstance(qd, np.ndarray) and q.ndim == 1
                and q.dtype.kind in "fc" and qd.dtype.kind in "fc")
        if memo:
            key = q.dtype.char.encode() + q.tobytes() + qd.dtype.char.encode() + qd.tobytes()
            if self._memo is not None and self._memo[0] == key:
                return self._memo[1]
        M, h, J, Jd = self.terms(q, qd)
        B = self.B
        n, k, m = self.n, J.shape[0], B.shape[1]
        dtype = np.result_type(M, h, J, Jd)
        K = np.zeros((n + k, n + k), dtype=dtype)
        K[:n, :n] = M
        K[:n, n:] = -J.T
        K[n:, :n] = J
        rhs = np.zeros((n + k, 1 + m), dtype=dtype)
        rhs[:n, 0] = -h
        rhs[n:, 0] = -Jd
        rhs[:n, 1:] = B
        sol = np.linalg.solve(K, rhs)
        out = AffineDynamics(sol[:n, 0], sol[:n, 1:], sol[n:, 0], sol[n:, 1:])
        if memo:
            self._memo = (key, out)
        return out

    def accelerations(self, q, qd, u=None):
        aff = self.affine(q, qd)
        return aff.a if u is None else aff.qdd(u)

    def contact_forces(self, q, qd, u=None):
        """Contact forces lambda, one per constraint row (``row_labels``)."""
        aff = self.affine(q, qd)
        return aff.lam_a if u is None else aff.forces(u)

    def vector_field(self, x, u=None):
        """x' = (q', q'') of this mode (fixed coordinates stay fixed)."""
        n = self.n
        q, qd = x[:n], x[n:]
        aff = self.affine(q, qd)
        qdd = aff.a if u is None else aff.a + aff.b @ u
        return np.concatenate([qd, qdd])

    # --------------------------------------------------------- minimal form
    def reduced(self, q, qd):
        """(M_r, h_r, B_r) on the free coordinates, fixed velocities set to zero.

        The constrained equations M_{x_d}(q) q'' + n_{x_d}(q, q') = u of Sobotka
        (2.28), obtained from (2.14) when the constraints fix coordinates.
        """
        if len(self.fixed) != len(self.mode.rows):
            raise ValueError(f"reduced() needs a mode whose constraints fix coordinates directly; mode "
                             f"{self.name!r} has rows {self.row_labels} of which only {len(self.fixed)} do "
                             f"(use affine() for its constrained dynamics)")
        qd = np.array(qd, dtype=np.result_type(qd, float))
        if self.fixed:
            qd[list(self.fixed)] = 0.0
        fr = list(self.free)
        M = self.mass_matrix(q)
        h = self.bias(q, qd)
        return M[np.ix_(fr, fr)], h[fr], self.B[fr]

    # ------------------------------------------------------------------ ZMP
    def wrench(self, q, qd, u=None):
        """Ground reaction (R_x, R_y, T_z about the origin) from Newton-Euler (2.23)."""
        return self.compiled.wrench(q, qd, self.accelerations(q, qd, u), self.p)

    def zmp(self, q, qd, u=None):
        """r_zmp = T_z / R_y (Sobotka (2.24))."""
        Rx, Ry, Tz = self.wrench(q, qd, u)
        return Tz / Ry
