"""Feasibility and gait metrics of a planned or simulated motion (Sobotka 3.3, 4.3.1).

Along a sampled trajectory in one contact mode: the vertical contact force R_y
(must stay positive), the friction ratio |R_x| / R_y against a coefficient nu
(the foot sticks while |R_x| < nu R_y; nu = 0.8 for rubber on concrete), the
swing-foot height (negative = scuffing, with its duration), the peak torque,
and speed as progression per period.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import io

__all__ = ["GaitMetrics", "gait_metrics", "FRICTION_RUBBER_CONCRETE"]

FRICTION_RUBBER_CONCRETE = 0.8
_trapezoid = getattr(np, "trapezoid", None) or np.trapz


@io.register
@dataclass
class GaitMetrics:
    min_Ry: float
    max_friction_ratio: float
    friction_coefficient: float
    contact_feasible: bool        # R_y > 0 throughout
    friction_feasible: bool       # and |R_x| < nu R_y throughout
    min_swing_height: float
    scuffing: bool
    scuffing_duration: float
    step_length: float
    speed: float
    peak_torque: float

    def to_json(self) -> dict:
        return io.plain_fields(self)


def gait_metrics(robot, mode: str, controller, t, X, *, stance_point: str, swing_point: str | None = None,
                 period: float | None = None, progression: float | None = None,
                 friction: float = FRICTION_RUBBER_CONCRETE, end_margin: float = 1e-6) -> GaitMetrics:
    """Metrics along samples ``X`` (full states, shape (2n, len(t))) in ``mode``.

    ``progression`` is the distance travelled in ``period`` (speed = progression /
    period). Swing heights within ``end_margin`` of the phase ends (where the
    foot is on the ground by construction) do not count as scuffing.
    """
    if not friction > 0:
        raise ValueError(f"friction must be positive, got {friction!r}")
    t = np.asarray(t, float)
    X = np.asarray(X, float)
    dyn = robot.dynamics(mode)
    rx, ry = dyn.row(stance_point, 0), dyn.row(stance_point, 1)
    n = robot.n
    Rx, Ry, U, H = [], [], [], []
    for tk, x in zip(t, X.T):
        u = np.real(controller(tk, x, dyn.name)) if controller is not None else np.zeros(robot.compiled.m)
        lam = dyn.contact_forces(x[:n], x[n:], u)
        Rx.append(lam[rx])
        Ry.append(lam[ry])
        U.append(np.max(np.abs(u)) if u.size else 0.0)
        if swing_point is not None:
            H.append(robot.height(swing_point, x))
    Rx, Ry, H = np.array(Rx), np.array(Ry), np.array(H)
    ratio = np.where(Ry > 0, np.abs(Rx) / np.where(Ry > 0, Ry, 1.0), np.inf)
    inner = (t > t[0] + end_margin) & (t < t[-1] - end_margin)
    if swing_point is not None and inner.any():
        below = inner & (H < -1e-9)
        min_h = float(H[inner].min())
        dur = float(_trapezoid(below.astype(float), t))
    else:
        min_h, dur, below = float("nan"), 0.0, np.zeros(0, bool)
    length = float(abs(progression)) if progression is not None else float("nan")
    speed = length / period if (progression is not None and period) else float("nan")
    min_Ry = float(Ry.min())
    max_ratio = float(ratio.max())
    return GaitMetrics(min_Ry, max_ratio, friction, bool(min_Ry > 0), bool(min_Ry > 0 and max_ratio < friction),
                       min_h, bool(below.any()), dur, length, speed, float(max(U) if U else 0.0))
