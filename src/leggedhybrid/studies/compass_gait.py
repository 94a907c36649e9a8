"""Compass gait studies: the passive limit cycle on a slope (Goswami et al., Sobotka 2.3.1)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import io
from ..analysis.poincare import PoincareMap, find_limit_cycle
from ..models.compass_gait import compass_gait

__all__ = ["PassiveGait", "passive_gait", "PASSIVE_START"]

#: default start (beta, alpha_dot, beta_dot) for the passive search: a few degrees downhill
PASSIVE_START = (2.6, -1.09, 0.71)


@io.register
@dataclass
class PassiveGait:
    """Stable passive limit cycle of the compass gait (post-impact fixed point)."""

    params: dict
    fixed_point: dict             # alpha, beta, alpha_dot, beta_dot right after the impact
    step_period: float
    step_length: float
    speed: float
    eigenvalues: np.ndarray       # of the 3x3 step map on Sigma (4.15), chart (beta, alpha', beta')
    max_abs_eigenvalue: float
    singular_values: np.ndarray
    stable: bool
    residual: float
    settle_steps: int
    newton_iterations: int
    z: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def to_json(self) -> dict:
        """Headline numbers (complex eigenvalues as [re, im] pairs)."""
        return {
            "params": self.params,
            "fixed_point": self.fixed_point,
            "step_period": self.step_period,
            "step_length": self.step_length,
            "speed": self.speed,
            "eigenvalues": [[float(v.real), float(v.imag)] for v in self.eigenvalues],
            "max_abs_eigenvalue": self.max_abs_eigenvalue,
            "singular_values": [float(v) for v in self.singular_values],
            "stable": bool(self.stable),
            "residual": self.residual,
            "settle_steps": self.settle_steps,
            "newton_iterations": self.newton_iterations,
        }


def passive_gait(slope: float = 0.0525, start=PASSIVE_START, *, settle_steps: int = 200,
                 jacobian: str = "sensitivity", **params) -> PassiveGait:
    """Find the stable passive walking cycle on ``slope``.

    Walks from ``start`` (a post-impact state on Sigma) until successive steps
    agree to 1e-4, then Newton on the step-to-step map with DP from trajectory
    sensitivities (or ``jacobian="central"`` differences).
    """
    if not slope > 0:
        raise ValueError(f"slope must be positive (downhill) for passive walking, got {slope!r}")
    robot = compass_gait(slope=slope, **params)
    pmap = PoincareMap(robot.hybrid_system(), robot.step_section())
    lc = find_limit_cycle(pmap, np.asarray(start, dtype=float), settle_steps=settle_steps,
                          jacobian_method=jacobian)
    period, length, speed = robot.step_metrics(lc.trajectory)
    x = robot.stance_state(*lc.z)
    return PassiveGait(
        params=dict(robot.params),
        fixed_point={"alpha": float(x[2]), "beta": float(x[3]), "alpha_dot": float(x[6]), "beta_dot": float(x[7])},
        step_period=float(period), step_length=float(length), speed=float(speed),
        eigenvalues=lc.stability.eigenvalues, max_abs_eigenvalue=lc.stability.max_abs_eigenvalue,
        singular_values=lc.stability.singular_values, stable=bool(lc.stability.stable),
        residual=lc.residual, settle_steps=lc.settle_steps, newton_iterations=lc.newton_iterations, z=lc.z)
