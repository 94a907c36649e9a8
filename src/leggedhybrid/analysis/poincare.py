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
           "LimitCycleError", "find_limit_cycle", "continue_limit_cycle"]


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

    def with_tolerances(self, rtol: float, atol: float) -> "PoincareMap":
        """The same map integrated with other tolerances."""
        opts = {k: v for k, v in self.sim_options.items() if k not in ("rtol", "atol")}
        return PoincareMap(self.system, self.section, period=self.period, t0=self.t0, t_max=self.t_max,
                           rtol=rtol, atol=atol, **opts)

    def accuracy(self, z) -> float:
        """Estimated error of one evaluation at z: max |P(z) - P_fine(z)| with 10x tighter tolerances."""
        fine = self.with_tolerances(self.sim_options["rtol"] / 10, self.sim_options["atol"] / 10)
        return float(np.max(np.abs(self(z) - fine(z))))

    # ---------------------------------------------------------------- chart
    @property
    def dimension(self) -> int | None:
        """Length of z: the section's chart coordinates (``section.names``) plus the phase (4.16) if ``period``.

        None when the section does not name its coordinates.
        """
        if not self.section.names:
            return None
        return len(self.section.names) + (self.period is not None)

    def _coordinates(self) -> str:
        names = list(self.section.names) + (["theta"] if self.period is not None else [])
        return f"{self.dimension} values ({', '.join(names)})"

    def _split(self, z):
        z = np.asarray(z)
        n = self.dimension
        if z.ndim != 1 or (n is not None and z.size != n) or (self.period is not None and z.size < 2):
            want = self._coordinates() if n is not None else "a 1-D point of the chart"
            raise ValueError(f"z must hold {want} on the section after {self.section.transition!r}, "
                             f"got shape {z.shape}: {z.tolist()}")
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

    def jacobian(self, z, method: str = "sensitivity", eps: float = 1e-5) -> np.ndarray:
        """DP at z: ``"sensitivity"`` (monodromy, 4.10; the library's one default) or ``"central"``
        differences (4.14, step ``eps``)."""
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


class LimitCycleError(RuntimeError):
    """No fixed point was found: Newton stalled, hit its iteration limit, or the map could not be evaluated.

    ``cycle`` holds the last iterate (a :class:`LimitCycle` with ``converged=False``) when there is one.
    """

    def __init__(self, message, cycle=None):
        super().__init__(message)
        self.cycle = cycle


@dataclass
class LimitCycle:
    """A fixed point z* of a Poincaré map with its linearisation.

    ``converged`` tells whether |P(z*) - z*| reached the tolerance; ``message`` says how
    the search ended. :func:`find_limit_cycle` raises instead of returning an
    unconverged cycle unless asked not to.
    """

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
    converged: bool = True
    message: str = ""
    tol: float = np.nan

    @property
    def eigenvalues(self):
        return self.stability.eigenvalues


def find_limit_cycle(pmap: PoincareMap, z0, *, settle_steps: int = 200, settle_tol: float = 1e-4,
                     tol: float = 1e-11, max_newton: int = 20, jacobian_method: str = "sensitivity",
                     raise_on_failure: bool = True, jacobian_at_solution: bool = True) -> LimitCycle:
    """Fixed point of ``pmap``: iterate from ``z0`` until it settles, then damped Newton.

    Iteration (a passive walker converging to its stable cycle) stops once
    successive points differ by less than ``settle_tol`` (``settle_steps=0``:
    Newton from ``z0`` at once, for unstable cycles and continuation); Newton on
    P(z) - z = 0 with DP from ``jacobian_method`` then runs until the residual
    max |P(z) - z| is below ``tol``. A Newton step that does not reduce the
    residual, or leaves the region where the map is defined (the robot falls), is
    halved up to six times. Convergence is reported explicitly: if the residual
    does not reach ``tol`` a :class:`LimitCycleError` is raised (or, with
    ``raise_on_failure=False``, a cycle with ``converged=False`` and the reason
    is returned); a map that cannot be evaluated raises :class:`PoincareMapError`.

    ``jacobian_at_solution=False`` keeps the DP of the last Newton step instead of
    computing it again at z* (one run fewer when Newton polishes a good guess, e.g.
    a collocation solution; the message gives the distance between the two points,
    which bounds the difference in DP to first order).
    """
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be positive, got {tol!r}")
    if not isinstance(max_newton, (int, np.integer)) or max_newton < 1:
        raise ValueError(f"max_newton must be a positive integer, got {max_newton!r}")
    z = np.asarray(z0, dtype=float)
    if z.shape != (len(pmap.section.names) + (pmap.period is not None),) and pmap.section.names:
        raise ValueError(f"z0 must have {len(pmap.section.names) + (pmap.period is not None)} components "
                         f"({pmap.section.names}{' + phase' if pmap.period is not None else ''}), got shape {z.shape}")
    steps = 0
    for steps in range(1, settle_steps + 1):
        z_new = pmap(z)
        done = np.max(np.abs(z_new - z)) < settle_tol
        z = z_new
        if done:
            break
    sens = jacobian_method == "sensitivity"

    def derivative(zz):
        """DP at zz: from the monodromy (4.10) or central differences (4.14)."""
        return pmap.evaluate(zz, sensitivity=True).jacobian if sens else pmap.jacobian(zz, jacobian_method)

    # residuals always from the map itself (a run without sensitivities takes other steps)
    ret = pmap.evaluate(z)
    residual = float(np.max(np.abs(ret.z - z)))
    DP, DP_at = None, None
    it, message, converged = 0, "", residual < tol
    while not converged and it < max_newton:
        it += 1
        DP, DP_at = derivative(z), z.copy()
        try:
            dz = -np.linalg.solve(DP - np.eye(z.size), ret.z - z)
        except np.linalg.LinAlgError:
            message = "DP has an eigenvalue 1 (a bifurcation): Newton's matrix DP - I is singular"
            break
        lam, trial = 1.0, None
        while lam >= 1 / 64:
            try:
                cand = pmap.evaluate(z + lam * dz)
                r_c = float(np.max(np.abs(cand.z - (z + lam * dz))))
                if r_c < residual:
                    trial = (z + lam * dz, r_c, cand)
                    break
            except PoincareMapError:
                pass
            lam /= 2
        if trial is None:
            # the residual cannot be reduced: is it the noise of the map's own integration?
            acc = pmap.accuracy(z)
            if residual <= 10 * acc and acc < 1e-7:
                converged = True
                message = (f"converged to the accuracy of the map: residual {residual:.2e} is within 10x of "
                           f"the error of one evaluation, {acc:.1e} (rtol={pmap.sim_options.get('rtol')}), "
                           f"after {it} Newton step(s)")
            else:
                message = (f"Newton stalled at residual {residual:.3g} (no step along the Newton direction reduces "
                           f"it; the map itself is accurate to {acc:.1e})")
            break
        z, residual, ret = trial
        converged = residual < tol
    if DP_at is None or not (np.array_equal(DP_at, z) or not jacobian_at_solution):
        DP, DP_at = derivative(z), z.copy()
    if converged and not message:
        message = f"converged: residual {residual:.2e} < tol {tol:g} after {it} Newton step(s)"
        if not np.array_equal(DP_at, z):
            message += f"; DP from the last Newton step, at |dz| = {np.max(np.abs(DP_at - z)):.1e} from z*"
    elif not message:
        message = f"not converged: residual {residual:.3g} >= tol {tol:g} after {max_newton} Newton steps"
    cycle = LimitCycle(z, ret.x_plus, ret.return_time, DP, stability(DP), residual, it, steps,
                       list(pmap.section.names), ret.trajectory, converged, message, tol)
    if not converged and raise_on_failure:
        raise LimitCycleError(f"no limit cycle found from z0={np.asarray(z0).tolist()}: {message}", cycle)
    return cycle


def continue_limit_cycle(pmap_at, z0, *, step: float = 0.1, min_step: float = 1e-4, max_step: float = 0.25,
                         tol: float = 1e-11, path_tol: float = 1e-8, jacobian_method: str = "sensitivity",
                         path_jacobian: str = "central", progress: bool = False,
                         desc: str = "continuation") -> tuple[LimitCycle, list]:
    """Follow a fixed point from s = 0 to s = 1 along a family of maps ``pmap_at(s)``.

    ``z0`` is a fixed point (or a good guess) of ``pmap_at(0)``. Each step predicts
    by secant extrapolation from the last two fixed points and corrects by Newton
    (:func:`find_limit_cycle` without settling, to ``path_tol`` with ``path_jacobian``);
    a failed step is halved, a good one grows by 1.5. The end point is converged to
    ``tol`` with ``jacobian_method``. Returns the cycle at s = 1 and the path
    ``[(s, z), ...]``; raises :class:`LimitCycleError` naming the last s reached if
    the step falls below ``min_step``.
    """
    from tqdm.auto import tqdm
    lc = find_limit_cycle(pmap_at(0.0), z0, settle_steps=0, tol=path_tol, jacobian_method=path_jacobian)
    path = [(0.0, lc.z.copy())]
    s, h = 0.0, float(step)
    bar = tqdm(total=1.0, desc=desc, disable=not progress, bar_format="{l_bar}{bar}| s={n:.3f}")
    try:
        while s < 1.0:
            s_new = min(1.0, s + h)
            z_pred = path[-1][1]
            if len(path) >= 2:
                (s0, z_a), (s1, z_b) = path[-2], path[-1]
                z_pred = z_b + (z_b - z_a) * (s_new - s1) / (s1 - s0)
            try:
                cand = find_limit_cycle(pmap_at(s_new), z_pred, settle_steps=0, tol=path_tol,
                                        jacobian_method=path_jacobian, max_newton=12)
            except (PoincareMapError, LimitCycleError, np.linalg.LinAlgError, ValueError):
                cand = None
            if cand is None:
                h /= 2
                if h < min_step:
                    raise LimitCycleError(f"continuation stalled at s={s:.6g} (step below {min_step:g}); "
                                          f"last fixed point z={path[-1][1].tolist()}", lc)
                continue
            bar.update(s_new - s)
            s, lc = s_new, cand
            path.append((s, lc.z.copy()))
            h = min(max_step, 1.5 * h)
    finally:
        bar.close()
    lc = find_limit_cycle(pmap_at(1.0), lc.z, settle_steps=0, tol=tol, jacobian_method=jacobian_method)
    path[-1] = (1.0, lc.z.copy())
    return lc, path
