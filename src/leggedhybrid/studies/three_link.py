"""A periodic walking gait of the three-link walker with a torso (Grizzle, Abba & Plestan 2001), designed
with the generic virtual-constraint layer (:mod:`leggedhybrid.planning.vhc`) and the physical impact.

One phase per step in the stance chart (q1, q2, q3), theta = q1 (the stance leg, from theta0 to -theta0,
theta' < 0): (q2, q3) = Phi(theta), a Bézier of order N on [theta0, -theta0], ended by the touchdown of
the swing foot at theta = -theta0 (inelastic impact, then ``swap``: the landing foot is the stance foot).

Determined columns of P (2 x (N+1), rows q2, q3): the ends (-theta0, tau) and (theta0, tau), the swing
foot on the ground with symmetric legs and the same torso angle tau at both ends, so the relabelled
impact posture is the start posture; P[:, 1] from the post-impact slope (impact invariance by
construction); P[0, N//2] such that Phi_2(0) = 0. A knee-less walker's swing foot must touch the ground
when its leg passes the vertical (its height is r (cos q1 - cos q2)); with Phi_2(0) = 0 it grazes the
ground exactly at mid-stance, tangentially, and is above it everywhere else (see docs/models/three_link.md).
Free: theta0', tau, the other interior columns. One equality (theta'+ = theta0', polished on theta0').
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analysis.cycle import cycle_metrics, phase_samples
from ..control.vhc import VirtualConstraintController
from ..hybrid import simulate
from ..models.three_link import three_link_walker
from ..planning.vhc import (Bezier, GaitPhase, HZDPhase, Layout, MinimalModel, Touchdown, VirtualConstraint,
                            bernstein, design, gait_system, post_impact_slope, solve_hzd)
from ..planning.vhc.optimize import Evaluation, GaitProblem, polish_equalities

__all__ = ["STEP_ANGLE", "TORQUE_LIMIT", "FRICTION_LIMIT", "CLEARANCE", "MIN_SPEED", "DESIGNED_P",
           "DESIGNED_THETA_DOT0", "GaitDesign", "ThreeLinkGait", "gait_from_solution", "initial_guess", "design_gait",
           "shipped_gait", "closed_loop", "simulate_gait"]

STEP_ANGLE = 0.2          # rad: stance leg from +0.2 to -0.2 off the vertical (step length 2 r sin 0.2)
TORQUE_LIMIT = 60.0       # N m, both hips
FRICTION_LIMIT = 0.7      # |R_x| / R_y at the stance foot
CLEARANCE = 0.005         # m: swing-foot height >= CLEARANCE * w(theta), w = 4 theta^2 (theta0^2 - theta^2) / theta0^4
MIN_SPEED = 0.5           # m/s: walking, not creeping over mid-stance (minimum cost of transport alone would creep)

#: the designed order-5 gait (``design_gait(5)``: minimum cost of transport at 0.5 m/s), rows q2 (swing leg),
#: q3 (torso), on theta = q1 in [STEP_ANGLE, -STEP_ANGLE]; and its periodic theta'(0)
DESIGNED_P = np.array([
    [-0.2, -0.25330456791606, -0.17730493658173807, 0.18236420649793894, 0.24318602808365822, 0.2],
    [-0.07944161209646665, -0.091106111704227, -0.116728565648133, 0.04673471431788588, -0.09756251493642569,
     -0.07944161209646665]])
DESIGNED_THETA_DOT0 = -0.7295694006413938


@dataclass
class ThreeLinkGait:
    """A designed gait and its headline numbers (SI units; cost of transport E / (m g d), E = int sum |u q'|)."""

    P: np.ndarray
    theta0: float
    theta_dot0: float
    step_length: float
    period: float
    speed: float
    cost_of_transport: float
    peak_torque: float
    min_normal_force: float
    max_friction_ratio: float
    min_swing_clearance: float      # 0: the grazing at mid-stance
    clearance_margin: float         # min of height - CLEARANCE w(theta) (>= 0: the clearance envelope holds)
    periodicity_residual: float
    invariance_residual: float      # max |q'+ - Phi'(theta+) theta'+| after the impact
    impulse: np.ndarray
    landing_speed: float
    stability: float                # d theta'+ / d theta0' at the fixed point: the restricted Poincare map's slope
    info: dict = field(default_factory=dict)


class GaitDesign:
    """The design problem: order N >= 4, objective the cost of transport (see the module docstring).

    Inequalities at ``grid`` samples of the step: |u| <= ``torque_limit``; swing-foot height >=
    ``clearance`` w(theta); normal force >= 0.05 m g; |R_x| <= ``friction`` R_y; theta' kept away from 0
    (min theta'^2 >= 1% of theta0'^2) and alpha from 0; and at the impact: one foot in it (the old stance foot
    lifts off at >= 1 cm/s), a pushing landing impulse, the swing foot coming down (>= 5 cm/s); mean speed
    >= ``min_speed``.
    """

    def __init__(self, order: int = 5, robot=None, *, theta0: float = STEP_ANGLE, torque_limit: float = TORQUE_LIMIT,
                 friction: float = FRICTION_LIMIT, clearance: float = CLEARANCE, min_speed: float = MIN_SPEED,
                 grid: int = 31):
        if order < 4:
            raise ValueError("order must be >= 4 (ends, impact column, mid-stance column and one free column)")
        self.N, self.theta0, self.grid = int(order), float(theta0), int(grid)
        self.torque_limit, self.friction, self.clearance = torque_limit, friction, clearance
        self.min_speed = min_speed
        self.robot = robot or three_link_walker()
        self.model = MinimalModel.from_robot(self.robot, "stance")
        self.touchdown = Touchdown(self.robot, "stance", "swing_foot", "swap", impact_law="physical")
        self.mid = self.N // 2
        self.swing_cols = [c for c in range(2, self.N) if c != self.mid]
        self.layout = Layout(["theta_dot0", "tau"], {"swing": len(self.swing_cols), "torso": self.N - 2})
        self.lower = np.r_[-4.0, -0.6, np.full(self.layout.size - 2, -1.5)]
        self.upper = np.r_[-0.2, 0.3, np.full(self.layout.size - 2, 1.5)]
        self.mg = self.robot.total_mass * self.robot.params["g"]
        self.step = 2 * self.robot.params["r"] * np.sin(self.theta0)

    def matrix(self, d) -> np.ndarray:
        """The full Bézier matrix from the free values ``d`` (a dict of :attr:`layout`)."""
        N, t0 = self.N, self.theta0
        P = np.zeros((2, N + 1))
        P[:, 0], P[:, N] = (-t0, d["tau"]), (t0, d["tau"])
        P[0, self.swing_cols], P[1, 2:N] = d["swing"], d["torso"]
        slope = np.r_[1.0, N * (P[:, N] - P[:, N - 1]) / (-2 * t0)]          # dq/dtheta arriving at -theta0
        # the velocity passed must have the sign of the real one (theta' < 0): post_impact_slope runs the
        # physical impact with theta' = +1, which lifts the swing foot off the ground and has no impact
        after = post_impact_slope(self.touchdown, np.r_[-t0, t0, d["tau"]], -slope)
        P[:, 1] = P[:, 0] + (-2 * t0) / N * after[1:]
        b = bernstein(N, 0.5)                                                # Phi_2(0) = 0 (s = 1/2)
        P[0, self.mid] = -(b @ P[0] - b[self.mid] * P[0, self.mid]) / b[self.mid]
        return P

    def pack(self, P, theta_dot0) -> np.ndarray:
        P = np.asarray(P, float)
        return self.layout.pack({"theta_dot0": theta_dot0, "tau": P[1, 0], "swing": P[0, self.swing_cols],
                                 "torso": P[1, 2:self.N]})

    def solve_matrix(self, P, theta_dot0):
        c = VirtualConstraint(Bezier(P, self.theta0, -self.theta0), 0)
        phase = HZDPhase("step", c, -self.theta0, self.touchdown.transition())
        return solve_hzd(self.model, [phase], self.theta0, theta_dot0)

    def solve(self, x):
        d = self.layout.unpack(x)
        return self.solve_matrix(self.matrix(d), d["theta_dot0"])

    def weight(self, th):
        return 4 * th ** 2 * (self.theta0 ** 2 - th ** 2) / self.theta0 ** 4

    def evaluate(self, x) -> Evaluation:
        n_ineq = 7 * self.grid + 3
        try:
            with np.errstate(all="ignore"):
                sol = self.solve(x)
        except (ValueError, np.linalg.LinAlgError):        # the impact stops theta, a singular phase
            return Evaluation(1e3, [10.0], -np.ones(n_ineq))
        rec = sol.phases[0] if sol.phases else None
        if rec is None or not (rec.solution.reached or rec.solution.kind == "angle"):
            return Evaluation(1e3, [10.0], -np.ones(n_ineq))
        s = phase_samples(self.robot, "stance", rec, self.grid, "swing_foot")
        Rx, Ry = s["R"][0] / self.mg, s["R"][1] / self.mg
        td = self.touchdown(rec.q_minus, rec.qd_minus)
        single = td.participating == ("swing_foot",)
        ineq = np.concatenate([
            (1 - (s["u"] / self.torque_limit) ** 2).ravel(),
            (s["swing_height"] - self.clearance * self.weight(s["theta"]))[1:-1] / 0.01,
            Ry - 0.05, self.friction * Ry - Rx, self.friction * Ry + Rx,
            [rec.solution.margin - 0.01, rec.solution.alpha_margin - 0.05,
             td.impulse[1] if single else -1.0,                 # the landing impulse pushes
             (td.old_velocity[1] - 0.01) / 0.1 if single else -1.0,   # the old stance foot lifts off
             (-td.landing_velocity[1] - 0.05) / 0.1,             # the swing foot comes down
             self.step / sol.T / self.min_speed - 1 if sol.complete else -1.0]])
        ineq = np.where(np.isfinite(ineq), ineq, -1.0)
        if not sol.complete:
            return Evaluation(1e3, [10.0], ineq)
        th, w = rec.solution.quadrature(48)                   # E = int sum |u_j (B^T q')_j| dt, |.| smoothed
        pw = rec.solution.torques(th) * (self.model.B.T @ rec.constraint.dq(th))
        E = float(np.sum(w * np.sum(np.sqrt(pw ** 2 + 1e-6) - 1e-3, axis=0)))
        return Evaluation(E / (self.mg * self.step), [rec.velocity_defect[0]], ineq)

    def problem(self) -> GaitProblem:
        return GaitProblem(self.evaluate, self.lower, self.upper)

    def periodic(self, x) -> np.ndarray:
        """x with theta0' solved for theta'+ = theta0' (Newton)."""
        return polish_equalities(self.problem(), x, [0])

    def gait(self, x, info=None) -> ThreeLinkGait:
        d = self.layout.unpack(x)
        return gait_from_solution(self, self.matrix(d), self.solve(x), info)


def gait_from_solution(D: GaitDesign, P, sol, info=None) -> ThreeLinkGait:
    r = D.robot
    m = cycle_metrics(r, "stance", sol, swing_point="swing_foot", leg_length=r.params["r"], samples=401)
    rec = sol.phases[0]
    th = rec.solution.grid(801)[1:-1]
    h = r.params["r"] * (np.cos(th) - np.cos(rec.constraint.q(th)[1]))
    ti = rec.constraint.theta_index
    inv = float(np.max(np.abs(rec.qd_plus - rec.constraint.dq(rec.q_plus[ti]) * rec.qd_plus[ti])))
    e = 1e-6 * abs(sol.theta_dot0)
    slope = (D.solve_matrix(P, sol.theta_dot0 + e).theta_dot_end - D.solve_matrix(P, sol.theta_dot0 - e).theta_dot_end)
    return ThreeLinkGait(np.asarray(P), D.theta0, float(sol.theta_dot0), m.step_length, m.T, m.speed,
                         m.cost_of_transport, m.peak_torque, m.min_normal_force, m.max_friction_ratio,
                         m.min_swing_clearance, float(np.min(h - D.clearance * D.weight(th))),
                         float(sol.periodicity_residual), inv, m.impulses[0], float(m.landing_speeds[0]),
                         float(slope / (2 * e)), dict(info or {}))


def initial_guess(D: GaitDesign, swing_gain: float = 1.0, tau: float = -0.3, theta_dot0: float = -0.8):
    """q2 = -theta - k theta (1 - theta^2/theta0^2) (the swing foot clear of the ground), torso at tau."""
    N, t0 = D.N, D.theta0
    s = np.linspace(0, 1, 4 * N)
    th = t0 - 2 * t0 * s
    P2 = np.linalg.lstsq(bernstein(N, s).T, -th - swing_gain * th * (1 - th ** 2 / t0 ** 2), rcond=None)[0]
    return D.periodic(D.pack(np.vstack([P2, np.full(N + 1, tau)]), theta_dot0))


def design_gait(order: int = 5, starts=None, progress: bool = False, **options):
    """Design from scratch (minimum cost of transport); returns ``(gait, x, design)``."""
    D = GaitDesign(order, **options)
    starts = starts if starts is not None else [initial_guess(D)]
    out = design(D.problem(), starts, [0], progress=progress, label=f"three-link order {order}")
    if not out.feasible:
        raise RuntimeError("no feasible three-link gait found")
    return D.gait(out.x, {"wall_time": out.wall_time}), out.x, D


def shipped_gait(P=None, theta_dot0=None, robot=None) -> ThreeLinkGait:
    """The shipped gait (:data:`DESIGNED_P`, or ``P``) re-solved with ``solve_hzd``, theta0' polished (Newton)."""
    P = np.asarray(DESIGNED_P if P is None else P, float)
    D = GaitDesign(P.shape[1] - 1, robot)
    x = D.periodic(D.pack(P, DESIGNED_THETA_DOT0 if theta_dot0 is None else theta_dot0))
    return gait_from_solution(D, P, D.solve_matrix(P, x[0]))


def closed_loop(robot, gait: ThreeLinkGait, Kp=400.0, Kd=40.0):
    """The gait's hybrid system (stance chart, one phase ``step``) under the constraint-enforcing controller,
    and the designed start state."""
    c = VirtualConstraint(Bezier(gait.P, gait.theta0, -gait.theta0), 0)
    model = MinimalModel.from_robot(robot, "stance")
    ctrl = VirtualConstraintController(model, {"step": c}, Kp=Kp, Kd=Kd)
    td = Touchdown(robot, "stance", "swing_foot", "swap", impact_law="physical")
    system = gait_system(robot, "stance", [GaitPhase("step", td, -1, "one step")], ctrl)
    return system, c.state(gait.theta0, gait.theta_dot0)


def simulate_gait(gait: ThreeLinkGait, steps: int = 3, robot=None, **options):
    """``steps`` steps of the full model from the designed start: (trajectory, start, states after each impact)."""
    robot = robot or three_link_walker()
    system, z0 = closed_loop(robot, gait)
    traj = simulate(system, z0, (0.0, 2 * steps * gait.period), "step",
                    stop_after={"touchdown11": steps}, **options)
    after = np.array([np.real(e.x_plus) for e in traj.events if e.kind == "touchdown"])
    return traj, z0, after
