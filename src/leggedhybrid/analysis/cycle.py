"""Metrics of a virtual-constraint gait cycle (hybrid zero dynamics), for any robot with one passive DOF.

Along each phase of an :class:`~leggedhybrid.planning.vhc.HZDSolution` in the chart
of a stance mode: the torques (Hareide (35)), the ground reaction from Newton-Euler
(Sobotka (2.23)), the swing point's clearance, the friction ratio |R_t|/R_n, and over
the cycle the positive-and-negative mechanical work E = int sum_j |u_j (B^T q')_j| dt,
the step length, speed, cost of transport E/(m g d) and Froude number v/sqrt(g l)
(Hareide (60)-(62), made explicit and dimensionless).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["phase_samples", "phase_energy", "CycleMetrics", "cycle_metrics"]


def phase_samples(robot, mode: str, record, n: int = 201, swing_point: str | None = None) -> dict:
    """Dense samples of one phase: theta, theta', q, q', q'', u, the ground reaction (R_x, R_y, T_z),
    the swing point's height ``swing_height`` and the lowest fall point ``lowest``."""
    chart = robot.chart(mode)
    sol, c = record.solution, record.constraint
    th = sol.grid(n)
    Z = np.maximum(sol.Z(th), 0.0)
    thd = sol.direction * np.sqrt(Z)
    thdd = sol.theta_ddot(th)
    q, dq = c.q(th), c.dq(th)
    qd = dq * thd
    qdd = c.ddq(th) * thd ** 2 + dq * thdd
    u = sol.torques(th)
    if not chart.direct:
        raise ValueError(f"phase_samples needs a direct chart (a pinned stance point); mode {mode!r} is not")
    Q = chart.positions(q)
    Qd, Qdd = np.zeros_like(Q), np.zeros_like(Q)
    Qd[list(chart.free)], Qdd[list(chart.free)] = qd, qdd
    R = robot.compiled.wrench(Q, Qd, Qdd, robot.p)
    P = robot.compiled.points(Q, robot.p)                        # (K, 2, n)

    def height(k):
        return robot.terrain.clearance(P[robot.compiled.point_index(k)])
    out = {"theta": th, "theta_dot": thd, "q": q, "dq": dq, "qd": qd, "qdd": qdd, "u": u, "R": R}
    if swing_point is not None:
        out["swing_height"] = height(swing_point)
    out["lowest"] = min((float(np.min(height(k))) for k in robot.fall_points), default=np.inf)
    return out


def phase_energy(record, B, n: int = 400) -> float:
    """E = int sum_j |u_j (B^T q')_j| dt = int sum_j |u_j (B^T Phi'(theta))_j| |d theta| over one phase."""
    sol, c = record.solution, record.constraint
    x, w = np.polynomial.legendre.leggauss(n)
    a, b = sol.theta_start, sol.theta_end
    th = a + (b - a) * (x + 1) / 2
    u = sol.torques(th)
    rates = np.asarray(B).T @ c.dq(th)
    return float(np.sum(w * np.sum(np.abs(u * rates), axis=0)) * abs(b - a) / 2)


@dataclass
class CycleMetrics:
    """Headline numbers of one cycle (SI units; energy in J)."""

    T: float
    peak_torque: float
    min_swing_clearance: float
    min_normal_force: float
    max_friction_ratio: float
    energy: float
    step_length: float
    speed: float
    cost_of_transport: float
    froude: float
    landing_speeds: np.ndarray = field(default_factory=lambda: np.zeros(0))
    impulses: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    theta_dot_after_impacts: np.ndarray = field(default_factory=lambda: np.zeros(0))
    invariance_residual: float = np.nan
    lowest_point: float = np.inf
    impact_friction_ratio: float = 0.0    # max |Lambda_t| / Lambda_n over the impacts' impulses (both feet)


def cycle_metrics(robot, mode: str, sol, *, swing_point: str, stance_point: str | None = None,
                  leg_length: float, samples: int = 201, theta_index: int = 0) -> CycleMetrics:
    """Metrics of an HZD cycle of ``robot`` in the chart of ``mode`` (see the module docstring).

    The step length sums, over the touchdowns, the horizontal distance of the landing
    (swing) point ahead of the stance point; phases that did not reach their end
    contribute nothing and an incomplete cycle has infinite T and cost of transport.
    """
    chart = robot.chart(mode)
    stance_point = stance_point or robot.contact_mode(mode).points[0]
    recs = sol.phases
    peak, clearance, minR, maxfr, low = 0.0, np.inf, np.inf, 0.0, np.inf
    for r in recs:
        if not r.solution.reached:
            continue
        arr = phase_samples(robot, mode, r, samples, swing_point)
        peak = max(peak, float(np.max(np.abs(arr["u"]))) if arr["u"].size else 0.0)
        clearance = min(clearance, float(arr["swing_height"][1:-1].min()))
        Ry = arr["R"][1]
        minR = min(minR, float(Ry.min()))
        fr = np.abs(arr["R"][0]) / np.where(Ry > 0, Ry, np.nan)
        maxfr = max(maxfr, float(np.nanmax(fr)) if np.any(Ry > 0) else np.inf)
        low = min(low, arr["lowest"])
    B = robot.dynamics(mode).B[list(chart.free)]
    E = float(sum(phase_energy(r, B) for r in recs if r.solution.reached))
    impacts = [r for r in recs if r.extra and r.solution.reached]
    land = np.array([float(np.linalg.norm(r.extra["landing_velocity"])) for r in impacts])
    imp = np.array([np.asarray(r.extra["impulse"]) for r in impacts]) if impacts else np.zeros((0, 2))
    cone = 0.0
    for r in impacts:
        for key in ("impulse", "old_impulse"):
            lt, ln = np.real(r.extra.get(key, np.zeros(2)))
            if lt != 0 or ln != 0:
                cone = max(cone, abs(lt) / ln if ln > 0 else np.inf)
    thd_after = np.array([float(r.qd_plus[theta_index]) for r in impacts])
    m = robot.total_mass
    g = robot.params.get("g", 9.81)
    if sol.complete:
        T = float(sum(r.duration for r in recs))
        d = 0.0
        for r in impacts:
            Q = chart.positions(r.q_minus)
            d += float(robot.point(swing_point, Q)[0] - robot.point(stance_point, Q)[0])
        speed = d / T
        cot = E / (m * g * d) if d > 0 else np.inf
        # impact invariance: q'+ = Phi_next'(theta+) theta'+ with the post-transition theta'+ (not the start
        # rate of the cycle, whose mismatch is the periodicity residual)
        inv = 0.0
        for k, r in enumerate(recs):
            c = recs[(k + 1) % len(recs)].constraint
            th_p, thd_p = float(r.q_plus[theta_index]), float(r.qd_plus[theta_index])
            inv = max(inv, float(np.max(np.abs(r.qd_plus - c.dq(th_p) * thd_p))))
    else:
        T, d, speed, cot, inv = np.inf, np.nan, 0.0, np.inf, np.inf
    return CycleMetrics(T, peak, clearance, minR, maxfr, E, d, speed, cot, float(speed / np.sqrt(g * leg_length)),
                        land, imp, thd_after, inv, low, cone)
