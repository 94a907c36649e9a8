"""Touchdown maps in a chart: impact, then relabelling back into the chart (Hareide (20)-(30), (43), (47)-(48)).

A gait of one stance mode (the SemiQuad's pinned foot, a walker's point foot)
lives in that mode's chart z = (q_F, q_F'). When the swing point lands, the
impact acts on the full state, the robot relabels itself with a symmetry (the
landing foot becomes the stance foot) and the gait continues in the same chart:

    z+ = to_minimal(S(Delta(to_full(z-)))) + offset

with ``impact_law`` (formerly ``model``) choosing the impact Delta:

* ``"physical"`` — the inelastic impact with the participation check (Sobotka 2.2.2):
  if the old stance point would be driven into the ground it takes part (a
  double-support impact, both points end at rest) and is released afterwards;
* ``"free"`` — the inelastic impact with only the landing point taking an impulse,
  the old stance point free whatever its velocity (Hareide (27)-(30) as printed);
  ``old_lifts`` tells whether that is consistent;
* ``"velocity_preserving"`` — no impact: the relabelling alone.

``blend`` in [0, 1] applies that fraction of the velocity jump (a homotopy between
no impact and the impact, for continuation). ``offset`` adds constants to the chart
coordinates after relabelling (the SemiQuad's F^{4-1} is F^{2-3} with theta - 2 pi).
Everything is holomorphic in the state, so complex-step derivatives through a
touchdown (saltation matrices, impact invariance) are exact.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mechanics.impact import impact_law
from ._compat import renamed_keywords

__all__ = ["Touchdown", "TouchdownResult", "post_impact_slope", "release_directions", "IMPACT_LAWS", "MODELS"]

#: values of ``Touchdown(impact_law=...)``
IMPACT_LAWS = ("physical", "free", "velocity_preserving")
MODELS = IMPACT_LAWS        # the former name


@dataclass
class TouchdownResult:
    """A touchdown in chart coordinates, before and after relabelling.

    ``qd_plus`` are the post-impact chart rates in the old labelling, ``q_new``/``qd_new``
    the chart state after the relabelling; ``impulse`` is (Lambda_t, Lambda_n) at the
    landing point, ``old_impulse`` at the old stance point (nonzero only in a
    double-support impact); ``old_velocity`` is the old stance point's velocity after
    the impact and ``old_lifts`` whether it leaves the ground consistently;
    ``landing_velocity`` the landing point's velocity before the impact.
    """

    q: np.ndarray
    qd_minus: np.ndarray
    qd_plus: np.ndarray
    q_new: np.ndarray
    qd_new: np.ndarray
    impulse: np.ndarray
    old_impulse: np.ndarray
    old_velocity: np.ndarray
    old_lifts: bool
    participating: tuple
    impact_law: str
    landing_velocity: np.ndarray

    @property
    def model(self) -> str:
        """The former name of :attr:`impact_law`."""
        return self.impact_law


class Touchdown:
    """The touchdown of ``point`` from ``mode`` of ``robot`` and the relabelling ``symmetry`` (see module doc)."""

    @renamed_keywords(model="impact_law")
    def __init__(self, robot, mode: str, point: str, symmetry: str, impact_law: str = "physical", offset=None,
                 blend: float = 1.0):
        if impact_law not in IMPACT_LAWS:
            raise ValueError(f"impact_law (formerly model) must be one of {IMPACT_LAWS}, got {impact_law!r}")
        if not 0.0 <= blend <= 1.0:
            raise ValueError(f"blend must lie in [0, 1], got {blend!r}")
        self.robot, self.impact_law, self.blend = robot, impact_law, float(blend)
        self.ground_tol = 1e-6           # how far from the ground the landing point may be (a step: more)
        self.chart = robot.chart(mode)
        self.mode, self.point = self.chart.mode, point
        robot.compiled.point_index(point)
        self.symmetry = robot.symmetry(symmetry)
        self.symmetry.require_exact(f"the relabelling after a touchdown of {point}")
        old = robot.contact_mode(mode).points
        if len(old) != 1:
            raise ValueError(f"a touchdown map needs a stance mode with one contact point; {mode!r} has {old}")
        self.old = old[0]
        if self.symmetry.points.get(point) != self.old:
            raise ValueError(f"symmetry {symmetry!r} maps {point!r} to {self.symmetry.points.get(point)!r}, "
                             f"not to the stance point {self.old!r}")
        k = self.chart.n
        self.offset = np.zeros(k) if offset is None else np.asarray(offset, dtype=float).reshape(k)
        cm = robot.compiled
        self._i_new, self._i_old = cm.point_index(point), cm.point_index(self.old)

    @property
    def model(self) -> str:
        """The former name of :attr:`impact_law`."""
        return self.impact_law

    def with_impact_law(self, impact_law: str, blend: float | None = None) -> "Touchdown":
        """The same touchdown under another impact law (and ``blend``)."""
        return Touchdown(self.robot, self.mode, self.point, self.symmetry.name, impact_law, self.offset,
                         self.blend if blend is None else blend)

    def with_model(self, model: str, blend: float | None = None) -> "Touchdown":
        """Deprecated: :meth:`with_impact_law`."""
        import warnings
        warnings.warn("Touchdown.with_model() is deprecated, use with_impact_law()", DeprecationWarning, stacklevel=2)
        return self.with_impact_law(model, blend)

    def _point_velocity(self, J, i, qd):
        return J[2 * i: 2 * i + 2] @ qd

    def __call__(self, q, qd, ground_tol: float | None = None) -> TouchdownResult:
        """The touchdown at chart state (q, qd) (chart coordinates and rates).

        The landing point must be on the ground (within ``ground_tol`` m, default the
        attribute ``ground_tol``, 1e-6): an impact in mid-air is refused with a ValueError.
        """
        ground_tol = self.ground_tol if ground_tol is None else ground_tol
        q, qd = np.asarray(q), np.asarray(qd)
        r, chart = self.robot, self.chart
        x = chart.to_full(np.concatenate([q, qd]))
        n = r.n
        h = float(np.real(r.height(self.point, x)))
        if abs(h) > ground_tol:
            raise ValueError(f"{r.name}: touchdown of {self.point} at q={np.real(q)} but it is {h:.3g} m from the "
                             f"ground (more than ground_tol={ground_tol:g})")
        Q, Qd = x[:n], x[n:]
        J = r.compiled.point_jacobians(Q, r.p)
        v_land = self._point_velocity(J, self._i_new, Qd)
        zeros = np.zeros(2, dtype=np.result_type(Qd, float))
        old_imp = zeros
        if self.impact_law == "physical":
            res = r.impact(x, [self.point])
            qd_imp = res.qd_plus
            imp = res.impulse.get(self.point, zeros)
            old_imp = res.impulse.get(self.old, zeros)
            participating = res.participating if res.consistent else ("inconsistent",)
        elif self.impact_law == "free":
            M = r.compiled.mass_matrix(Q, r.p)
            qd_imp, imp = impact_law(M, J[2 * self._i_new: 2 * self._i_new + 2], Qd)
            participating = r.impact(x, [self.point]).participating
        else:
            qd_imp, imp, participating = Qd, zeros, (self.point,)
        Qd_plus = Qd + self.blend * (qd_imp - Qd)
        imp, old_imp = self.blend * imp, self.blend * old_imp
        v_old = self._point_velocity(J, self._i_old, Qd_plus)
        up = bool(np.real(v_old[1]) >= -1e-12)
        lifts = up and tuple(participating) == (self.point,) if self.impact_law == "physical" else up
        y = self.symmetry.apply(np.concatenate([Q, Qd_plus]))
        z = chart.to_minimal(y)
        k = chart.n
        return TouchdownResult(q, qd, chart.to_minimal(np.concatenate([Q, Qd_plus]))[k:], z[:k] + self.offset, z[k:],
                               imp, old_imp, v_old, lifts, tuple(participating), self.impact_law, v_land)

    def transition(self):
        """``transition(q, qd) -> (q+, qd+, info)`` for a :class:`~leggedhybrid.planning.vhc.HZDPhase` (virtual-constraint gaits)."""
        def f(q, qd):
            td = self(q, qd)
            return td.q_new, td.qd_new, {"impulse": td.impulse, "old_impulse": td.old_impulse,
                                         "landing_velocity": td.landing_velocity,
                                         "old_lifts": td.old_lifts, "participating": td.participating}
        return f


def post_impact_slope(touchdown: Touchdown, q, slope, theta_index: int = 0):
    """q'+/theta'+ after a touchdown at chart posture ``q`` reached along ``slope`` = dq/dtheta.

    The impact and the relabelling are linear in the velocity, so the direction of the
    post-impact velocity does not depend on theta'- (it is run with the sign of theta' for which
    the swing point lands, which matters for the participation check): choosing the next constraint's slope
    at its start from it (for a Bézier, P[:,1] = P[:,0] + (theta_e - theta+)/N (q'+/theta'+))
    makes q'+ = Phi'(theta+) theta'+ hold by construction: impact invariance of the hybrid
    zero dynamics (Westervelt et al.), whatever theta'-.
    """
    slope = np.asarray(slope, float)
    td = touchdown(np.asarray(q, float), slope)
    if np.real(td.landing_velocity[1]) > 0:
        # along +slope the point would leave the ground (the gait runs with theta' < 0): the impact is
        # linear in the velocity, so run it along -slope, where the point lands; the ratio is the same
        td = touchdown(np.asarray(q, float), -slope)
    if abs(td.qd_new[theta_index]) < 1e-9:
        raise ValueError("the impact stops theta: no post-impact slope")
    return td.qd_new / td.qd_new[theta_index]


def release_directions(touchdown: Touchdown, q, n: int = 7200) -> np.ndarray:
    """Directions (degrees, atan2) of the landing velocity for which the free impact is consistent.

    Consistent means: the landing point comes down (v_n < 0), its normal impulse pushes
    (Lambda_n > 0) and the old stance point moves up afterwards (v_n >= 0). The impulse
    is -Lambda v with Lambda = (J M^-1 J^T)^-1 of the landing point and the old point's
    velocity jump J_o M^-1 J^T F: both depend only on the configuration and the landing
    velocity, so this set is a property of the touchdown posture. Empty (or a sliver):
    the old stance point takes part in the impact (double support).
    """
    r = touchdown.robot
    x = touchdown.chart.to_full(np.concatenate([np.asarray(q, float), np.zeros(touchdown.chart.n)]))
    Q = x[: r.n]
    M = r.compiled.mass_matrix(Q, r.p)
    J = r.compiled.point_jacobians(Q, r.p)
    i, j = touchdown._i_new, touchdown._i_old
    Jl, Jo = J[2 * i: 2 * i + 2], J[2 * j: 2 * j + 2]
    Mi = np.linalg.inv(M)
    Lam = np.linalg.inv(Jl @ Mi @ Jl.T)
    ang = np.linspace(-np.pi, np.pi, n, endpoint=False)
    V = np.vstack([np.cos(ang), np.sin(ang)])
    F = -Lam @ V
    vo = Jo @ Mi @ Jl.T @ F
    ok = (V[1] < 0) & (F[1] > 0) & (vo[1] >= 0)
    return np.degrees(ang[ok])
