"""Why a SemiQuad gait with contracting zero dynamics is unstable in the full model (issue 11, part 5).

The hybrid zero dynamics (Hareide (41)-(44)) of a gait reduce a cycle to a one-dimensional
return map theta_0' -> theta' after the four phases. How a perturbed motion re-enters each
phase's constraint decides that map, and three rules are computed here (:func:`return_map`):

``"fixed"``
    the constraints of the closed loop (each phase's Bézier on its nominal theta interval);
    at a theta' = 0 shift the motion continues at the same (theta, theta' = 0) on the next
    constraint, after an impact at the same (theta+, theta'+) -- the projection of the
    classical HZD analysis.
``"stretched"``
    Appendix A's convention, the one the designs use (:func:`~leggedhybrid.studies.semiquad.nominal`):
    phases 2 and 4 re-parameterise their polynomial from the actual stopping angle.
``"momentum"``
    the high-gain limit of constraint-enforcing feedback. During a fast transient only the
    actuated joints are driven, so the momentum conjugate to the passive coordinate,
    p = B_perp M(q) q', is conserved (the SemiQuad's q1 is absolute, M does not depend on it,
    and gravity acts for a vanishing time). A position error y0 = q_a - Phi_a(theta) at a
    shift decays along the straight segment y = s y0 (s: 1 -> 0, equal PD gains on every
    joint) while theta follows the zero-momentum path

        (B_perp M T)(theta, s) dtheta/ds = -B_perp M [0; y0],   T = (1, Phi_a'(theta)),

    and after an impact theta' is the one that keeps p: (B_perp M T) theta' = p.

The classical projection misses the motion of the passive coordinate that the fast joint
transients cause (a geometric phase of the zero-momentum constraint), so its slope
(0.197 for 2-energy-medium) is not what the full model approaches as the gains grow
(:func:`full_model_eigenvalues`, :func:`gain_study`); the momentum rule is.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..planning.vhc.hzd import HZDPhase, solve_hzd
from . import semiquad as sq

__all__ = ["REENTRY", "full_system", "return_map", "return_slope", "full_model_map", "full_model_monodromy",
           "full_model_eigenvalues", "gain_study", "GainRow"]

REENTRY = ("fixed", "stretched", "momentum")


def _phases(gait, robot):
    P = [np.asarray(p) for p in gait.P]
    return sq.gait_phases(robot, P=P, theta_e1=gait.theta_e1, theta_e3=gait.theta_e3, step_posture=P[1][:, -1],
                          impact_law=gait.touchdown, theta0=gait.theta0, search_limits=sq.TABLE_SEARCH_LIMITS)


def _passive_row(model, q):
    return (model.B_perp @ model.mass_matrix(q)).ravel()


def _momentum_entry(model, constraint, q, qd):
    """(theta, theta') on ``constraint`` after a high-gain transient from (q, q'): see the module docstring."""
    ti = constraint.theta_index
    p = float(_passive_row(model, q) @ qd)
    theta = float(q[ti])
    y0 = np.asarray(q, float) - constraint.q(theta)
    y0[ti] = 0.0
    if np.max(np.abs(y0)) > 1e-14:
        def rate(s, th):
            qs = constraint.q(th[0]) + s * y0
            row = _passive_row(model, qs)
            return [-(row @ y0) / (row @ constraint.dq(th[0]))]
        r = solve_ivp(rate, (1.0, 0.0), [theta], method="DOP853", rtol=1e-12, atol=1e-14)
        if r.status != 0:
            raise RuntimeError(f"zero-momentum re-entry failed: {r.message}")
        theta = float(r.y[0, -1])
    qn = constraint.q(theta)
    return theta, p / float(_passive_row(model, qn) @ constraint.dq(theta))


def return_map(gait, theta_dot0=None, *, reentry: str = "fixed", robot=None) -> float:
    """theta' after one cycle of the hybrid zero dynamics from theta_0' (default: the gait's own)."""
    if reentry not in REENTRY:
        raise ValueError(f"reentry must be one of {REENTRY}, got {reentry!r}")
    robot = robot or sq._robot()
    thd0 = gait.theta_dot0 if theta_dot0 is None else float(theta_dot0)
    if reentry == "stretched":
        sol = sq.run_gait(robot, thd0, P=[np.asarray(p) for p in gait.P], theta_e1=gait.theta_e1,
                          theta_e3=gait.theta_e3, step_posture=np.asarray(gait.P[1])[:, -1],
                          impact_law=gait.touchdown, theta0=gait.theta0, search_limits=sq.TABLE_SEARCH_LIMITS)
        if not sol.complete:
            raise ValueError(f"{gait.name}: the cycle from theta_0' = {thd0} is not complete: {sol.message}")
        return sol.theta_dot_end
    nom = sq.nominal(gait, robot)
    model = sq._minimal(robot)
    cons = [rec.constraint for rec in nom.phases]
    start = [None] * 4
    if reentry == "momentum":
        start = [None] + [(lambda ctx, c=c: _momentum_entry(model, c, ctx["q"], ctx["qd"])) for c in cons[1:]]
    phases = [HZDPhase(b.name, c, b.end, b.transition, search_end=b.search_end, search_limit=b.search_limit,
                       start=s) for b, c, s in zip(_phases(gait, robot), cons, start)]
    sol = solve_hzd(model, phases, gait.theta0, thd0)
    if not sol.complete:
        raise ValueError(f"{gait.name}: the cycle from theta_0' = {thd0} is not complete: {sol.message}")
    last = sol.phases[-1]
    if reentry == "momentum":
        return _momentum_entry(model, cons[0], last.q_plus, last.qd_plus)[1]
    return sol.theta_dot_end


def return_slope(gait, *, reentry: str = "fixed", h: float = 1e-6, robot=None) -> float:
    """d theta'_end / d theta_0' at the gait by central differences (the map is one-dimensional and smooth;
    h = 1e-4 ... 1e-6 agree to 7 digits)."""
    f = lambda t: return_map(gait, t, reentry=reentry, robot=robot)      # noqa: E731
    return (f(gait.theta_dot0 + h) - f(gait.theta_dot0 - h)) / (2 * h)


def full_system(gait, controller=None, *, Kp: float = 400.0, Kd: float = 40.0, robot=None, torque_limit=None,
                landing_tolerance=None):
    """``(system, nominal)``: the four-phase hybrid system of the full 10-state model (Hareide ch. 7) of a
    gait, under ``controller`` (default :func:`~leggedhybrid.studies.semiquad.vhc_controller` with Kp, Kd)."""
    robot = robot or sq._robot()
    sol = sq.nominal(gait, robot)
    model = sq._minimal(robot)
    ctrl = controller if controller is not None else sq.vhc_controller(sol, robot, Kp, Kd, torque_limit)

    def f(t, x, u):
        return np.concatenate([x[5:], np.linalg.solve(model.mass_matrix(x[:5]), model.B @ u - model.bias(x[:5], x[5:]))])
    return sq.gait_system(robot, ctrl, impact_law=gait.touchdown, vector_field=f,
                          landing_tolerance=landing_tolerance), sol


def _return(system, sol, x0, rtol, atol, sensitivity=False):
    from ..hybrid import simulate
    traj = simulate(system, x0, (0.0, 3.0 * sol.T + 1.0), "phase1", stop_after={"touchdown41": 1},
                    max_events=16, rtol=rtol, atol=atol, sensitivity=sensitivity)
    ev = [e for e in traj.events if e.transition == "touchdown41"]
    if not ev:
        raise RuntimeError(f"no 4-1 touchdown: {traj.status} ({traj.message})")
    return ev[-1]


def full_model_map(gait, Kp: float, Kd: float, *, robot=None, rtol: float = 1e-10, atol: float = 1e-12,
                   torque_limit=None):
    """``(F, x*)``: F(x+) = x+ after the next 4-1 touchdown of the full 10-state model under
    :func:`~leggedhybrid.studies.semiquad.vhc_controller` (PFL making y'' = -Kp y - Kd y'), x* the gait's start."""
    system, sol = full_system(gait, Kp=Kp, Kd=Kd, robot=robot, torque_limit=torque_limit)
    return (lambda x0: _return(system, sol, x0, rtol, atol).x_plus), sq.initial_state(sol)


def full_model_monodromy(gait, Kp: float = 400.0, Kd: float = 40.0, *, controller=None, method: str = "sensitivity",
                         eps: float = 1e-6, robot=None, rtol: float = 1e-11, atol: float = 1e-12):
    """``(DP, |P(x*) - x*|)``: the Jacobian of :func:`full_model_map` at the gait's start, by trajectory
    sensitivities with saltation matrices (Sobotka (4.10); one run) or by central differences (20 runs).
    ``controller`` replaces the tracker (Kp, Kd); a controller that is not complex-step safe (a saturated
    or table-driven one) needs ``method="central"``."""
    if method not in ("sensitivity", "central"):
        raise ValueError(f"method must be 'sensitivity' or 'central', got {method!r}")
    system, sol = full_system(gait, controller, Kp=Kp, Kd=Kd, robot=robot)
    x0 = sq.initial_state(sol)
    if method == "sensitivity":
        ev = _return(system, sol, x0, rtol, atol, sensitivity=True)
        return np.real(ev.dx_plus), float(np.max(np.abs(ev.x_plus - x0)))
    F = lambda z: _return(system, sol, z, rtol, atol).x_plus          # noqa: E731
    res = float(np.max(np.abs(F(x0) - x0)))
    DP = np.zeros((x0.size, x0.size))
    for j in range(x0.size):
        e = np.zeros(x0.size)
        e[j] = eps
        DP[:, j] = (F(x0 + e) - F(x0 - e)) / (2 * eps)
    return DP, res


def full_model_eigenvalues(gait, Kp: float = 400.0, Kd: float = 40.0, *, method: str = "sensitivity", robot=None,
                           **kw):
    """Eigenvalues of :func:`full_model_monodromy`, largest first, and the fixed-point residual."""
    DP, res = full_model_monodromy(gait, Kp, Kd, method=method, robot=robot, **kw)
    ev = np.linalg.eigvals(DP)
    return ev[np.argsort(-np.abs(ev))], res


@dataclass
class GainRow:
    """One tracking gain of :func:`gain_study`: the full model's leading Poincaré eigenvalues."""

    Kp: float
    Kd: float
    max_abs_eigenvalue: float
    eigenvalues: np.ndarray
    fixed_point_residual: float


def gain_study(gait, gains=((400.0, 40.0), (1600.0, 80.0), (6400.0, 160.0), (25600.0, 320.0)), *,
               executor=None, progress: bool = False, robot=None) -> dict:
    """The three HZD slopes beside the full model's max |lambda| as the (critically damped) gains grow."""
    from ..analysis.sweep import run_tasks
    for Kp, Kd in gains:
        if not (Kp > 0 and Kd > 0):
            raise ValueError(f"gains must be positive (Kp, Kd) pairs, got {(Kp, Kd)}")
    slopes = {r: return_slope(gait, reentry=r, robot=robot) for r in REENTRY}
    rows = run_tasks(_gain_row, [(gait, Kp, Kd) for Kp, Kd in gains], executor=executor, progress=progress,
                     desc=f"{gait.name} gains")
    return {"gait": gait.name, "hzd_slopes": slopes, "rows": rows}


def _gain_row(task):
    gait, Kp, Kd = task
    ev, res = full_model_eigenvalues(gait, Kp, Kd)
    return GainRow(float(Kp), float(Kd), float(np.abs(ev[0])), ev[:4], res)
