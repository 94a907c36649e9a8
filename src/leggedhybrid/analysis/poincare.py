"""Hybrid Poincaré maps, their linearisation and fixed points (Sobotka 4.2).

The map (4.8) runs the hybrid system from a point of the section Sigma through
whatever modes and resets occur until the section's transition fires (``count``
times), relabels with the section's symmetry map and reads the chart z = psi(x)
(4.6). Non-autonomous closed loops get the phase extension (4.16): with
``period`` set, the last chart coordinate is the phase theta = t mod period.

DP is available two ways that must agree: central differences (4.14) and the
hybrid trajectory sensitivities with saltation matrices (4.10) (``monodromy``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..hybrid.derivatives import jacobian
from ..hybrid.section import Section
from ..hybrid.simulate import simulate
from ..hybrid.system import HybridSystem
from ..hybrid.trajectory import HybridTrajectory

__all__ = ["PoincareMap", "PoincareReturn", "PoincareMapError", "Stability", "stability", "LimitCycle",
           "find_limit_cycle"]


class PoincareMapError(RuntimeError):
    """The trajectory did not return to the section (fell, unmodelled contact, ...)."""

    def __init__(self, message, trajectory=None):
        super().__init__(message)
        self.trajectory = trajectory


@dataclass
class PoincareReturn:
    """One evaluation of the map: the image, the return time and the run."""

    z: np.ndarray
    x_plus: np.ndarray          # relabelled post-event state on Sigma
    return_time: float
    trajectory: HybridTrajectory
    jacobian: np.ndarray | None = None


@dataclass
class Stability:
    """Eigenvalues and singular values of DP (Sobotka 4.2.2, "Discussion")."""

    eigenvalues: np.ndarray
    max_abs_eigenvalue: float
    singular_values: np.ndarray
    stable: bool


def stability(DP) -> Stability:
    """Orbital stability from DP: asymptotically stable iff all |lambda| < 1."""
    DP = np.asarray(DP, dtype=float)
    ev = np.linalg.eigvals(DP)
    ev = ev[np.argsort(-np.abs(ev))]
    sv = np.linalg.svd(DP, compute_uv=False)
    m = float(np.max(np.abs(ev))) if ev.size else 0.0
    return Stability(ev, m, sv, m < 1.0)


class PoincareMap:
    """P: Sigma -> Sigma of ``system`` for ``section``.

    Parameters
    ----------
    period:
        phase period of a non-autonomous closed loop (4.16); the chart then gets
        a last coordinate theta, the start time modulo ``period``.
    t_max:
        longest admissible return time (the run is reported as not returning).
    sim_options:
        passed to :func:`leggedhybrid.simulate` (tolerances, ``max_events``).
    """

    def __init__(self, system: HybridSystem, section: Section, *, period: float | None = None,
                 t0: float = 0.0, t_max: float = 20.0, rtol: float = 1e-11, atol: float = 1e-12, **sim_options):
        if not isinstance(section, Section):
            raise TypeError(f"section must be a Section, got {type(section).__name__}")
        system.transition(section.transition)
        system.mode(section.mode)
        if period is not None and not (np.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive and finite, got {period!r}")
        self.system, self.section, self.period = system, section, period
        self.t0, self.t_max = t0, t_max
        self.sim_options = {"rtol": rtol, "atol": atol, "max_events": 200, **sim_options}

    # ---------------------------------------------------------------- chart
    def _split(self, z):
        z = np.asarray(z)
        if self.period is None:
            return z, self.t0
        return z[:-1], z[-1]

    def state(self, z):
        """x = psi^-1(z) on Sigma (and the start time)."""
        zs, t = self._split(z)
        return np.asarray(self.section.to_state(zs)), t

    def _wrap(self, t_event, theta0):
        if self.period is None:
            return None
        k = np.round((t_event - theta0) / self.period)
        return t_event - k * self.period

    # ------------------------------------------------------------ evaluation
    def evaluate(self, z, sensitivity: bool = False) -> PoincareReturn:
        """Run one return; with ``sensitivity`` also DP from the monodromy (4.10)."""
        z = np.asarray(z, dtype=float)
        x0, t_start = self.state(z)
        seed = None
        if sensitivity:
            zs, _ = self._split(z)
            seed = jacobian(lambda w: self.section.to_state(w), zs)
        traj = simulate(self.system, x0, (t_start, t_start + self.t_max), self.section.mode,
                        stop_after={self.section.transition: self.section.count}, sensitivity=sensitivity,
                        seed=seed, t0_sensitivity=sensitivity and self.period is not None, **self.sim_options)
        if traj.status != "stopped":
            raise PoincareMapError(f"no return to the section from z={z}: {traj.status} ({traj.message})", traj)
        ev = traj.events[-1]
        x_plus = ev.x_plus
        rel = self.section.relabel
        x_sec = rel(x_plus) if rel is not None else x_plus
        z_next = np.asarray(self.section.from_state(x_sec), dtype=float)
        if self.period is not None:
            z_next = np.append(z_next, self._wrap(ev.t, t_start))
        DP = None
        if sensitivity:
            dx = ev.dx_plus
            if rel is not None:
                dx = jacobian(rel, x_plus) @ dx
            DP = jacobian(lambda w: self.section.from_state(w), x_sec) @ dx
            if self.period is not None:
                DP = np.vstack([DP, ev.dtau[None, :]])
        return PoincareReturn(z_next, np.asarray(x_sec, dtype=float), ev.t - t_start, traj, DP)

    def __call__(self, z) -> np.ndarray:
        return self.evaluate(z).z

    def jacobian(self, z, method: str = "central", eps: float = 1e-5) -> np.ndarray:
        """DP at z: ``"central"`` differences (4.14) or ``"sensitivity"`` (monodromy, 4.10)."""
        z = np.asarray(z, dtype=float)
        if method == "sensitivity":
            return self.evaluate(z, sensitivity=True).jacobian
        if method != "central":
            raise ValueError(f"method must be 'central' or 'sensitivity', got {method!r}")
        if not eps > 0:
            raise ValueError(f"eps must be positive, got {eps!r}")
        cols = []
        for j in range(z.size):
            dz = np.zeros_like(z)
            dz[j] = eps
            cols.append((self(z + dz) - self(z - dz)) / (2 * eps))
        return np.column_stack(cols)


@dataclass
class LimitCycle:
    """A fixed point z* of a Poincaré map with its linearisation."""

    z: np.ndarray
    x: np.ndarray
    return_time: float
    DP: np.ndarray
    stability: Stability
    residual: float
    newton_iterations: int
    settle_steps: int
    names: list = field(default_factory=list)
    trajectory: HybridTrajectory | None = None

    @property
    def eigenvalues(self):
        return self.stability.eigenvalues


def find_limit_cycle(pmap: PoincareMap, z0, *, settle_steps: int = 200, settle_tol: float = 1e-4,
                     tol: float = 1e-11, max_newton: int = 20, jacobian_method: str = "sensitivity") -> LimitCycle:
    """Fixed point of ``pmap``: iterate from ``z0`` until it settles, then Newton.

    Iteration (a passive walker converging to its stable cycle) stops once
    successive points differ by less than ``settle_tol``; Newton on
    P(z) - z = 0 with DP from ``jacobian_method`` then converges to ``tol``.
    """
    z = np.asarray(z0, dtype=float)
    steps = 0
    for steps in range(1, settle_steps + 1):
        z_new = pmap(z)
        done = np.max(np.abs(z_new - z)) < settle_tol
        z = z_new
        if done:
            break
    residual = np.inf
    it = 0
    for it in range(1, max_newton + 1):
        ret = pmap.evaluate(z, sensitivity=jacobian_method == "sensitivity")
        DP = ret.jacobian if ret.jacobian is not None else pmap.jacobian(z, jacobian_method)
        F = ret.z - z
        residual = float(np.max(np.abs(F)))
        if residual < tol:
            break
        z = z - np.linalg.solve(DP - np.eye(z.size), F)
    ret = pmap.evaluate(z, sensitivity=jacobian_method == "sensitivity")
    DP = ret.jacobian if ret.jacobian is not None else pmap.jacobian(z, jacobian_method)
    residual = float(np.max(np.abs(ret.z - z)))
    return LimitCycle(z, ret.x_plus, ret.return_time, DP, stability(DP), residual, it, steps,
                      list(pmap.section.names), ret.trajectory)
