"""SemiQuad studies (Hareide chapters 4-7): the four-phase Curvet gait as hybrid zero dynamics,
the gaits of Appendix A under two touchdown models, the design of physical gaits, and
full-dynamics (10-state) simulations under feed-forward and constraint-enforcing control.

The gait (Hareide 2.2, 4.2.2, 6.1) has four phases, each a Bézier virtual constraint
q_{2..5} = Phi_k(theta), theta = q1:

1. lift the front leg from the starting posture (theta0 = 2.2, both feet down) until
   theta' = 0; Bézier P1 on [theta0, theta_e^1];
2. place it: Bézier P2 on [theta_stop^1, theta_td], ending in the impact posture of the
   step length (the last column of P2); the touchdown angle theta_td puts the swing foot
   on the ground in that posture; impact + F^{2-3};
3. lift the hind leg until theta' = 0: Bézier P3 on [theta+, theta_e^3];
4. place it: Bézier P4 on [theta_stop^3, theta_4e] with theta_4e such that F^{4-1}
   returns theta = theta0; impact + F^{4-1}.

``touchdown`` decides what the impacts do: ``"inelastic"`` is the no-slip impact
(27)-(30); ``"velocity_preserving"`` keeps the rates and only swaps the coordinates,
which is what closes the gaits of Appendix A (see docs/semiquad_appendix_a.md).
"""
from __future__ import annotations

import json
import pickle
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from .. import io
from ..analysis.cycle import cycle_metrics
from ..hybrid.system import HybridSystem
from ..models._compat import renamed_keywords
from ..models.semiquad import START_POSTURE, START_THETA, TORQUE_LIMIT, SemiQuad, semiquad
from ..models.touchdown import post_impact_slope
from ..planning.vhc import Bezier, MinimalModel, VirtualConstraint, bezier_from_ends, elevate
from ..planning.vhc.design import Layout
from ..planning.vhc.design import design as _design
from ..planning.vhc.design import feasible_point as _feasible_point
from ..planning.vhc.gait import GaitPhase
from ..planning.vhc.gait import gait_system as _gait_system
from ..planning.vhc.hzd import HZDPhase, HZDSolution, PhaseCache, solve_hzd
from ..planning.vhc.optimize import Evaluation, GaitProblem

__all__ = ["STEP_POSTURES", "THESIS_STEP_NAMES", "THETA_BOUNDS", "mirror", "load_appendix_a", "SemiQuadGait",
           "gait_phases", "run_gait", "gait_from_solution", "appendix_a_study", "AppendixARow",
           "GaitDesign", "design_gait", "DesignResult", "load_gaits", "shipped_gaits_path", "clear_caches",
           "nominal", "simulate_gait", "GaitSimulation", "initial_state", "feedforward_controller", "vhc_controller",
           "gait_by_name", "gait_system", "gait_table", "gait_table_markdown", "design_from_library", "simulation_figures",
           "table_values",
           "feasible_point", "step_continuation", "design_library", "rocking_start", "SEED_2_SHORT"]

#: impact postures (q2..q5, last column of P2) of the three step lengths of Appendix A
STEP_POSTURES = {
    "short": (-1.5, -0.75, -0.75, -1.5),
    "medium": (-1.55, -0.5, -0.7, -1.634),
    "long": (-1.55, -0.45, -0.6, -1.648),
}
#: Appendix A calls the short step "Small"
THESIS_STEP_NAMES = {"small": "short", "medium": "medium", "long": "long"}
#: (59): theta_min <= theta <= theta_max, 20 degrees clear of the ground on both sides (our choice)
THETA_BOUNDS = (0.35, np.pi - 0.35)
#: Coulomb friction coefficient the designed gaits must respect (ground reaction and impact impulses)
FRICTION = 0.8
#: the least stance normal force of a designed gait, as a fraction of the weight m g
NORMAL_MARGIN = 0.1


def mirror(shape):
    """q_{2..5} after F^{2-3}/F^{4-1}: q_k+ = -q_{7-k} (47)-(48)."""
    return -np.asarray(shape, dtype=float)[::-1]


_ROBOTS: dict = {}


def _robot(params=None) -> SemiQuad:
    key = tuple(sorted((params or {}).items()))
    if key not in _ROBOTS:
        _ROBOTS[key] = semiquad(**dict(key))
    return _ROBOTS[key]


def clear_caches():
    _ROBOTS.clear()


# --------------------------------------------------------------------------- data
def load_appendix_a() -> dict:
    """The transcribed tables of Appendix A (``data/semiquad_appendix_a.json``)."""
    with resources.files("leggedhybrid.data").joinpath("semiquad_appendix_a.json").open() as fh:
        return json.load(fh)


def shipped_gaits_path() -> Path:
    return Path(str(resources.files("leggedhybrid.data").joinpath("semiquad_gaits.json")))


def load_gaits(path=None) -> list:
    """The physical gaits shipped with the package (or saved at ``path``) as :class:`SemiQuadGait`."""
    data = io.load(path or shipped_gaits_path())
    return list(data) if isinstance(data, (list, tuple)) else [data]


# --------------------------------------------------------------------------- gait record
@io.register
@dataclass
class SemiQuadGait:
    """A four-phase SemiQuad gait and its headline numbers.

    ``P`` holds the four position matrices (4 x (N+1), rows q2..q5) and
    ``bezier_intervals`` the theta start and end of each phase's polynomial.
    ``switch_thetas``: (theta_stop^1, theta_td, theta+ after F^{2-3}, theta_stop^3, theta_4e).
    Energies in J, speed in m/s, torques in N m; ``cost_of_transport`` = E / (m g d)
    with E = sum over joints of int |tau_i q_i'| dt (Hareide (60)-(61) made explicit and
    dimensionless), ``froude`` = v / sqrt(g l) with l = l1 + l2 (62).
    """

    name: str
    order: int
    step_length_name: str
    objective: str
    touchdown: str
    P: list
    bezier_intervals: np.ndarray
    theta0: float
    theta_dot0: float
    theta_e1: float
    theta_e3: float
    switch_thetas: np.ndarray
    durations: np.ndarray
    T_tot: float
    periodicity_residual: float
    invariance_residual: float
    peak_torque: float
    step_length: float
    speed: float
    energy: float
    cost_of_transport: float
    froude: float
    theta_dot_after_impacts: np.ndarray
    landing_speeds: np.ndarray
    impulses: np.ndarray
    min_swing_clearance: float
    min_normal_force: float
    max_friction_ratio: float
    complete: bool = True
    message: str = ""
    source: str = "designed"
    info: dict = field(default_factory=dict)
    impact_friction_ratio: float = float("nan")   # max |Lambda_t| / Lambda_n of the impacts (nan: not recorded)

    @property
    def min_normal_force_over_weight(self) -> float:
        """The least stance normal force as a fraction of the weight m g (the design margin is 0.1)."""
        r = _robot()
        return float(self.min_normal_force / (r.total_mass * r.params["g"]))

    def physical(self, mu: float = FRICTION, margin: float = NORMAL_MARGIN, torque_limit: float = TORQUE_LIMIT) -> dict:
        """Which of the physical requirements the gait meets: friction cone (ground reaction and
        impulses), normal-force margin, torque limit, swing clearance, periodicity."""
        checks = {"friction": bool(self.max_friction_ratio <= mu),
                  "impact_friction": bool(self.impact_friction_ratio <= mu),
                  "normal_force": bool(self.min_normal_force_over_weight >= margin - 1e-9),
                  "torque": bool(self.peak_torque <= torque_limit),
                  "clearance": bool(self.min_swing_clearance > 0),
                  "periodic": bool(self.complete and self.periodicity_residual < 1e-8)}
        checks["all"] = all(checks.values())
        return checks

    def to_json(self) -> dict:
        """The headline numbers as plain JSON (the CLI's ``design --json``): every field, and the normal-force margin."""
        return {**io.plain_fields(self), "min_normal_force_over_weight": self.min_normal_force_over_weight}


# --------------------------------------------------------------------------- phases
@renamed_keywords(touchdown="impact_law")
def gait_phases(robot: SemiQuad, *, P=None, design=None, order=None, theta_e1, theta_e3, step_posture,
                impact_law="inelastic", theta0=START_THETA, start_posture=START_POSTURE, search_limits=(None, None),
                blend: float = 1.0):
    """The four :class:`HZDPhase` of the gait.

    Either ``P`` (four given matrices, the convention of Appendix A: phase 2 and 4
    polynomials run from the actual stopping angle to the touchdown angle) or
    ``design`` (a dict of free columns, see :class:`GaitDesign`): ``P1``, ``P3``
    (4 x (N-1): columns 3..N+1), ``P2`` (the free columns of P2), ``P4`` (the free
    columns of P4 but its second-to-last) and ``slope4`` (dPhi_4/dtheta at the 4-1
    touchdown, which fixes P4's second-to-last column). The other columns follow
    from the run: C^0 (and with ``shift="C1"`` C^1) continuity at the shifts (64),
    (66), the impact posture ending P2, the swapped postures starting P3 and P1, and
    the second columns of P3 and P1 from the impacts (:func:`post_impact_slope`), so the
    impact invariance q'+ = Phi'(theta+) theta'+ holds at both touchdowns by construction
    and only theta'+ = theta_0' after the 4-1 impact remains an equality of the design.
    ``blend`` scales the impacts' velocity jumps (see :meth:`SemiQuad.touchdown`).
    """
    S = np.asarray(step_posture, dtype=float)
    S0 = np.asarray(start_posture, dtype=float)
    theta_td = robot.touchdown_theta(S)
    theta_4e = theta0 + np.pi - float(np.sum(mirror(S0)))
    if (P is None) == (design is None):
        raise ValueError("give exactly one of P (table gait) or design (free columns)")
    if P is not None:
        P = [np.asarray(p, dtype=float) for p in P]
        N = P[0].shape[1] - 1
    else:
        N = int(order)
        if N < 2:
            raise ValueError(f"order must be >= 2, got {order!r}")
        C1 = design.get("shift", "C1") == "C1"
        if C1 and N < 3:
            raise ValueError("order 2 has no free column in P4 with C^1 shifts: use shift='C0'")
        slope4 = np.asarray(design["slope4"], dtype=float)
        q4e = np.concatenate([[theta_4e], mirror(S0)])
        r1 = post_impact_slope(robot.touchdown_map(-1, impact_law, blend), q4e, np.concatenate([[1.0], slope4]))
        P1 = np.column_stack([S0, S0 + (theta_e1 - theta0) / N * r1[1:], np.asarray(design["P1"]).reshape(4, N - 1)])

    def c1(ctx):
        return VirtualConstraint(Bezier(P[0] if P is not None else P1, theta0, theta_e1))

    def c2(ctx):
        th = ctx["theta"]
        if P is not None:
            return VirtualConstraint(Bezier(P[1], th, theta_td))
        prev = ctx["previous"].constraint
        M = bezier_from_ends(th, theta_td, ctx["q"][1:], S, N, d_start=prev.shape.d(th) if C1 else None,
                             interior=np.asarray(design["P2"]).reshape(4, N - 2 if C1 else N - 1))
        return VirtualConstraint(Bezier(M, th, theta_td))

    def c3(ctx):
        th = ctx["theta"]
        if P is not None:
            return VirtualConstraint(Bezier(P[2], th, theta_e3))
        r3 = np.asarray(ctx["qd"], dtype=float) / ctx["theta_dot"]
        M = np.column_stack([ctx["q"][1:], ctx["q"][1:] + (theta_e3 - th) / N * r3[1:],
                             np.asarray(design["P3"]).reshape(4, N - 1)])
        return VirtualConstraint(Bezier(M, th, theta_e3))

    def c4(ctx):
        th = ctx["theta"]
        if P is not None:
            return VirtualConstraint(Bezier(P[3], th, theta_4e))
        prev = ctx["previous"].constraint
        M = bezier_from_ends(th, theta_4e, ctx["q"][1:], mirror(S0), N, d_start=prev.shape.d(th) if C1 else None,
                             d_end=slope4, interior=np.asarray(design["P4"]).reshape(4, N - 3 if C1 else N - 2))
        return VirtualConstraint(Bezier(M, th, theta_4e))

    return [
        HZDPhase("phase1", c1, "stop", None, search_limit=search_limits[0]),
        HZDPhase("phase2", c2, theta_td, robot.touchdown_map(+1, impact_law, blend).transition()),
        HZDPhase("phase3", c3, "stop", None, search_limit=search_limits[1]),
        HZDPhase("phase4", c4, theta_4e, robot.touchdown_map(-1, impact_law, blend).transition()),
    ]


def run_gait(robot: SemiQuad, theta_dot0, **kwargs) -> HZDSolution:
    """Solve the four-phase hybrid zero dynamics; keyword arguments as :func:`gait_phases`."""
    model = _minimal(robot)
    theta0 = kwargs.get("theta0", START_THETA)
    return solve_hzd(model, gait_phases(robot, **kwargs), theta0, theta_dot0)


_MINIMAL: dict = {}


def _minimal(robot) -> MinimalModel:
    key = id(robot)
    if key not in _MINIMAL:
        _MINIMAL[key] = (robot, MinimalModel.from_robot(robot, "stance"))
    return _MINIMAL[key][1]


# --------------------------------------------------------------------------- metrics
def gait_from_solution(robot, sol: HZDSolution, *, name, order, step_length_name, objective, touchdown, theta_e1,
                       theta_e3, source, theta0=START_THETA, info=None, samples: int = 201) -> SemiQuadGait:
    """Headline numbers of a solved (or failed) gait (:func:`~leggedhybrid.analysis.cycle.cycle_metrics`)."""
    recs = sol.phases
    P = [np.asarray(r.constraint.shape.P) for r in recs]
    intervals = np.array([r.constraint.shape.interval for r in recs]) if recs else np.zeros((0, 2))
    durations = np.array([r.duration for r in recs])
    m = cycle_metrics(robot, "stance", sol, swing_point="swing_foot", leg_length=robot.leg_length,
                      samples=samples)
    switch = []
    if len(recs) >= 1:
        switch.append(recs[0].solution.theta_end)
    if len(recs) >= 2:
        switch += [recs[1].solution.theta_end, float(recs[1].q_plus[0])]
    if len(recs) >= 4:
        switch += [recs[2].solution.theta_end, recs[3].solution.theta_end]
    return SemiQuadGait(
        name=name, order=int(order), step_length_name=step_length_name, objective=objective, touchdown=touchdown,
        P=P, bezier_intervals=intervals, theta0=float(theta0), theta_dot0=float(sol.theta_dot0),
        theta_e1=float(theta_e1), theta_e3=float(theta_e3), switch_thetas=np.array(switch, dtype=float),
        durations=durations, T_tot=m.T, periodicity_residual=float(sol.periodicity_residual),
        invariance_residual=m.invariance_residual, peak_torque=m.peak_torque, step_length=float(m.step_length),
        speed=float(m.speed), energy=m.energy, cost_of_transport=float(m.cost_of_transport), froude=m.froude,
        theta_dot_after_impacts=m.theta_dot_after_impacts, landing_speeds=m.landing_speeds, impulses=m.impulses,
        min_swing_clearance=float(m.min_swing_clearance), min_normal_force=float(m.min_normal_force),
        max_friction_ratio=float(m.max_friction_ratio), complete=bool(sol.complete), message=sol.message, source=source,
        info=dict(info or {}), impact_friction_ratio=float(m.impact_friction_ratio))


# --------------------------------------------------------------------------- Appendix A
@io.register
@dataclass
class AppendixARow:
    """One gait of Appendix A under one touchdown model, beside the thesis's numbers."""

    id: str
    order: int
    objective: str
    step_length: str
    touchdown: str
    thesis_T_tot: float
    thesis_theta_dot0: float
    theta_dot0: float
    T_tot: float
    T_rel_error: float
    periodicity_residual: float
    theta_dot_after_23: float
    theta_dot_after_41: float
    peak_torque: float
    landing_speed_23: float
    switch_thetas: np.ndarray
    shift_continuity: float          # |P2[:,0] - Phi_1(theta_stop^1)|: does the table's P2 start where phase 1 stopped?
    stance_lifts_23: bool            # does the hind foot leave the ground at the 2-3 touchdown (participation check)?
    complete: bool
    message: str
    typos: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return io.plain_fields(self)


#: how far the table gaits may run past their Bezier intervals (theta > pi puts the stance knee below the ground)
TABLE_SEARCH_LIMITS = (3.6, -0.4)


def table_values(g, corrections: bool = True) -> dict:
    """theta_dot0, theta_e1, theta_e3 of a table gait, with the derived corrections of marked typos."""
    out = {k: g[k] for k in ("theta_dot0", "theta_e1", "theta_e3")}
    if corrections:
        for k in out:
            t = g.get("typos", {}).get(k)
            if t and "corrected" in t:
                out[k] = t["corrected"]
    return out


def _table_gait(robot, g, touchdown, corrections=True):
    P = [np.array(g[f"P{k}"]) for k in (1, 2, 3, 4)]
    v = table_values(g, corrections)
    sol = run_gait(robot, v["theta_dot0"], P=P, theta_e1=v["theta_e1"], theta_e3=v["theta_e3"],
                   step_posture=P[1][:, -1], impact_law=touchdown, search_limits=TABLE_SEARCH_LIMITS)
    return P, sol, v


def appendix_a_id(name: str, data=None) -> str:
    """The Appendix A id of ``name``: the thesis's own (``2-velocity-small``) or the library's spelling of the same
    gait (``2-speed-short``: the speed objective is the thesis's "velocity", the short step its "small");
    a ValueError naming the valid ids otherwise."""
    data = data or load_appendix_a()
    known = [g["id"] for g in data["gaits"]]
    parts = str(name).split("-")
    if len(parts) == 3:
        parts[1] = {"speed": "velocity"}.get(parts[1], parts[1])
        parts[2] = {"short": "small"}.get(parts[2], parts[2])
    thesis = "-".join(parts)
    if thesis not in known:
        raise ValueError(f"no Appendix A gait {name!r}; the ids are {known} (the library's names, e.g. "
                         f"2-speed-short, are accepted too)")
    return thesis


def appendix_a_study(touchdowns=("velocity_preserving", "inelastic"), ids=None, corrections: bool = True) -> list:
    """Every gait of Appendix A under each touchdown model (rows of :class:`AppendixARow`).

    With ``corrections`` a gait whose table entry is marked as a typo in the data file
    is run with the corrected value given there (e.g. theta_dot0 of 3rd-order energy Small).
    """
    data = load_appendix_a()
    if ids is not None:
        ids = {appendix_a_id(i, data) for i in ids}       # unknown names fail here, before any gait runs
    robot = _robot()
    rows = []
    for g in data["gaits"]:
        if ids is not None and g["id"] not in ids:
            continue
        typos = g.get("typos", {})
        for td in touchdowns:
            P, sol, v = _table_gait(robot, g, td, corrections)
            thd0 = v["theta_dot0"]
            gait = gait_from_solution(robot, sol, name=g["id"], order=g["order"], step_length_name=g["step_length"],
                                      objective=g["objective"], touchdown=td, theta_e1=v["theta_e1"],
                                      theta_e3=v["theta_e3"], source="thesis", samples=101)
            recs = sol.phases
            cont = np.nan
            if len(recs) >= 2:
                cont = float(np.max(np.abs(P[1][:, 0] - recs[0].constraint.shape(recs[0].solution.theta_end))))
            thd = list(gait.theta_dot_after_impacts) + [np.nan, np.nan]
            rows.append(AppendixARow(
                id=g["id"], order=g["order"], objective=g["objective"], step_length=g["step_length"], touchdown=td,
                thesis_T_tot=g["T_tot"], thesis_theta_dot0=g["theta_dot0"], theta_dot0=float(thd0),
                T_tot=gait.T_tot, T_rel_error=float((gait.T_tot - g["T_tot"]) / g["T_tot"]),
                periodicity_residual=gait.periodicity_residual, theta_dot_after_23=float(thd[0]),
                theta_dot_after_41=float(thd[1]), peak_torque=gait.peak_torque,
                landing_speed_23=float(gait.landing_speeds[0]) if len(gait.landing_speeds) else np.nan,
                switch_thetas=gait.switch_thetas, shift_continuity=cont,
                stance_lifts_23=bool(len(recs) >= 2 and recs[1].solution.reached
                                     and recs[1].extra.get("participating") == ("swing_foot",)),
                complete=gait.complete,
                message=gait.message, typos=typos))
    return rows


# --------------------------------------------------------------------------- gait design
OBJECTIVES = ("energy", "speed")


def _soft(v):
    """Identity on [-1, 1], logarithmic beyond (C^1): wild designs give O(10) residuals, not O(1e20),
    so SLSQP's linearisations stay usable; the feasible set and the solution are unchanged."""
    a = np.abs(v)
    return np.where(a <= 1.0, v, np.sign(v) * (1.0 + np.log(np.maximum(a, 1.0))))


def _layout(N, shift="C1") -> Layout:
    """The design vector: theta_dot0, theta_e1, theta_e3, then the free columns row-major
    (P1, P2, P3, P4) and the end slope of phase 4."""
    k2 = N - 2 if shift == "C1" else N - 1
    return Layout(["theta_dot0", "theta_e1", "theta_e3"],
                  {"P1": (4, N - 1), "P2": (4, k2), "P3": (4, N - 1), "P4": (4, k2 - 1), "slope4": (4,)})


class GaitDesign:
    """The design problem of Hareide 6.1 for physical gaits: order N, a step length, an objective.

    Variables: theta_0', theta_e^1, theta_e^3 and the free control points -- columns
    3..N+1 of P1 and P3, the interior columns of P2 (3..N with C^1 shifts, 2..N with
    C^0) and of P4 but its second-to-last, and the slope dPhi_4/dtheta at the 4-1
    touchdown (which gives P4's second-to-last column): 16 N - 13 numbers with C^0
    shifts (16 N - 21 with C^1). Determined columns: P1[:,0] (start posture), P2[:,0]
    and P4[:,0] (C^0 at the shifts; P2[:,1], P4[:,1] from C^1 with ``shift="C1"``),
    P2[:,N] (impact posture), P3[:,0] (swapped impact posture), P4[:,N] (mirrored start),
    and P3[:,1], P1[:,1] from the impacts (:func:`post_impact_slope`): the impact
    invariance q'+ = Phi'(theta+) theta'+ of hybrid zero dynamics holds at both
    touchdowns by construction (Westervelt et al.), whatever the rates.
    With ``shift="C0"`` (the default) only the posture is continuous at the shifts: the
    torques jump there, but at theta' = 0 the state is on both constraints either way, so
    the gait stays an exact orbit. Order 2 needs it (with C^1 shifts its P4 has no free
    column), and with it the order-N gaits elevated are exact order-(N+1) starts.

    One equality remains: theta'+ = theta_0' after the 4-1 impact, the periodicity
    (54)-(56) (theta+ = theta0 and the posture hold by construction); it is polished to
    round-off on theta_0'. Inequalities (57)-(59) and physical consistency, sampled
    at ``grid`` points per phase: |tau| <= 40 - ``torque_margin``, swing foot above the
    ground between lift-off and touchdown by ``clearance`` sin^2(pi s), the old stance
    foot leaving the ground upwards after each impact (vertical speed >= ``lift_speed``:
    the participation check of the inelastic impact) and the swing foot landing with a
    vertical speed of at least ``foot_speed`` and at most ``max_landing_speed`` (m/s) fast,
    theta within ``THETA_BOUNDS``, each stop inside its Bézier interval, touchdowns reached,
    alpha bounded away from 0, stance-foot normal force >= ``min_normal`` m g (default 10 %),
    the ground reaction inside the friction cone |R_x| <= ``mu`` R_y (default 0.8; sampled with
    ``mu_margin`` = 2 % to spare, so the dense check at mu holds between the samples; the normal
    force likewise with ``normal_margin_extra`` = 5 %) over every phase, the impulse of every impact inside the cone |Lambda_t| <= mu Lambda_n (the landing
    foot's, and the old stance foot's when it takes part in a double-support impact), knees
    and hips ``min_joint_height`` above the ground. ``feasible`` means all of them; Hareide's
    designs (Appendix A) constrain neither friction nor the normal force.

    Objectives: ``"energy"`` the cost of transport E/(m g d) with E = int sum |tau_i q_i'| dt
    (a smoothed |.| in the optimiser); ``"speed"`` the cycle time T_tot (d is fixed by the step).
    """

    @renamed_keywords(touchdown="impact_law")
    def __init__(self, order: int, step_length: str = "short", objective: str = "energy", *,
                 impact_law: str = "physical", grid: int = 21, torque_limit: float = TORQUE_LIMIT,
                 torque_margin: float = 1.0, clearance: float = 0.005,
                 foot_speed: float = 0.05, lift_speed: float = 0.0, max_landing_speed: float = 1.5,
                 min_normal: float = NORMAL_MARGIN, mu: float = FRICTION, mu_margin: float = 0.02,
                 normal_margin_extra: float = 0.05,
                 min_joint_height: float = 0.02,
                 theta_bounds=THETA_BOUNDS, robot: SemiQuad | None = None, blend: float = 1.0,
                 shift: str | None = None, step_posture=None):
        # the arguments, for pickling (a worker rebuilds the design from them, once per process)
        self._spec = (order, step_length, objective, {k: v for k, v in locals().items() if k not in (
            "self", "order", "step_length", "objective")})
        if not isinstance(order, (int, np.integer)) or not 2 <= order <= 12:
            raise ValueError(f"order must be an integer in 2..12, got {order!r}")
        if step_length not in STEP_POSTURES:
            raise ValueError(f"step_length must be one of {sorted(STEP_POSTURES)}, got {step_length!r}")
        if objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
        shift = shift or "C0"
        if shift not in ("C1", "C0"):
            raise ValueError(f"shift must be 'C1' (P2, P4 columns 1-2 from continuity) or 'C0', got {shift!r}")
        if shift == "C1" and order < 3:
            raise ValueError("order 2 needs shift='C0' (with C^1 shifts P4 has no free column)")
        self.order, self.step_length, self.objective = int(order), step_length, objective
        self.shift = shift
        self.impact_law = self.touchdown = impact_law      # touchdown: the former name, kept for saved records
        self.blend = float(blend)
        self.robot = robot or _robot()
        self.model = _minimal(self.robot)
        self.step_posture = np.array(STEP_POSTURES[step_length] if step_posture is None else step_posture, float)
        self.grid = int(grid)
        self.torque_limit = float(torque_limit)
        self.torque_margin = float(torque_margin)
        self.clearance = float(clearance)
        if not (np.isfinite(mu) and mu > 0):
            raise ValueError(f"mu must be a positive friction coefficient, got {mu!r}")
        if not (np.isfinite(min_normal) and 0 <= min_normal < 1):
            raise ValueError(f"min_normal must be a fraction of the weight in [0, 1), got {min_normal!r}")
        if not 0 <= mu_margin < 1:
            raise ValueError(f"mu_margin must be a fraction in [0, 1), got {mu_margin!r}")
        self.mu = float(mu)
        # the cone is sampled on the grid: the design keeps a margin so that the dense check at mu holds
        self.mu_design = self.mu * (1.0 - float(mu_margin))
        self.normal_margin_extra = float(normal_margin_extra)    # likewise for R_y >= min_normal m g
        self.foot_speed, self.min_normal, self.min_joint_height = foot_speed, min_normal, min_joint_height
        self.max_landing_speed = float(max_landing_speed)
        self.lift_speed = float(lift_speed)
        self.theta_bounds = theta_bounds
        self.layout = _layout(self.order, shift)
        self.slices, self.size = self.layout.slices, self.layout.size
        N = self.order
        first2 = 2 if shift == "C1" else 1
        lo = np.full(self.size, -3.5)
        hi = np.full(self.size, 3.5)
        lo[:3] = [0.3, START_THETA + 0.1, -0.5]
        hi[:3] = [12.0, 3.6, 0.85]
        lo[self.slices["slope4"]], hi[self.slices["slope4"]] = -10.0, 10.0
        self.lower, self.upper = lo, hi
        cols = {"P1": range(2, N + 1), "P2": range(first2, N), "P3": range(2, N + 1), "P4": range(first2, N - 1)}
        self.names = ["theta_dot0", "theta_e1", "theta_e3"] + [
            f"{m}[{r},{c}]" for m, cc in cols.items() for r in range(4) for c in cc] + [
            f"dPhi4/dtheta[{r}]" for r in range(4)]
        self.theta_td = self.robot.touchdown_theta(self.step_posture)
        self.theta_4e = START_THETA + np.pi - float(np.sum(mirror(START_POSTURE)))
        self.step = (self.robot.foot_distance(np.concatenate([[self.theta_td], self.step_posture]))
                     - self.robot.foot_distance(np.concatenate([[START_THETA], START_POSTURE])))
        self.cache = PhaseCache(512)
        self._ineq_cache: dict = {}

    # ---------------------------------------------------------- vectors
    def unpack(self, x):
        return {**self.layout.unpack(x), "shift": self.shift}

    def pack(self, theta_dot0, theta_e1, theta_e3, P, theta_stop3=None):
        """Design vector from full position matrices (the determined columns are ignored).

        ``theta_stop3`` (the start of P4's interval, default ``theta_e3``) converts P4's
        second-to-last column into the end slope.
        """
        N = self.order
        P = [np.asarray(p, dtype=float) for p in P]
        if any(p.shape != (4, N + 1) for p in P):
            raise ValueError(f"P must be four 4 x {N + 1} matrices for order {N}")
        f = 2 if self.shift == "C1" else 1
        a = theta_e3 if theta_stop3 is None else theta_stop3
        slope4 = N * (P[3][:, N] - P[3][:, N - 1]) / (self.theta_4e - a)
        return self.layout.pack({"theta_dot0": theta_dot0, "theta_e1": theta_e1, "theta_e3": theta_e3,
                                 "P1": P[0][:, 2:], "P2": P[1][:, f:N], "P3": P[2][:, 2:], "P4": P[3][:, f:N - 1],
                                 "slope4": slope4})

    def from_gait(self, gait: "SemiQuadGait"):
        """Design vector of a gait of the same or a lower order (degree elevation: the same gait)."""
        N = self.order
        if gait.order > N:
            raise ValueError(f"cannot warm-start order {N} from order {gait.order}")
        P = [elevate(np.asarray(p), N - gait.order) for p in gait.P]
        return self.pack(gait.theta_dot0, gait.theta_e1, gait.theta_e3, P,
                         theta_stop3=float(np.asarray(gait.bezier_intervals)[3][0]))

    @property
    def equality_indices(self):
        """The variable the periodicity equality is polished on: theta_0'."""
        return [0]

    # ---------------------------------------------------------- evaluation
    def solve(self, x) -> HZDSolution:
        d = self.unpack(x)
        phases = gait_phases(self.robot, design=d, order=self.order, theta_e1=d["theta_e1"],
                             theta_e3=d["theta_e3"], step_posture=self.step_posture, impact_law=self.impact_law,
                             search_limits=TABLE_SEARCH_LIMITS, blend=self.blend)
        return solve_hzd(self.model, phases, START_THETA, d["theta_dot0"], cache=self.cache)

    def _phase_constraints(self, rec, k):
        """Sampled inequalities of phase k (fixed size)."""
        r = self.robot
        sol, c = rec.solution, rec.constraint
        n = self.grid
        th = sol.grid(n)
        Z, thdd, u = sol.state(th)                  # one series evaluation for theta'^2, theta'', u
        Z = np.maximum(Z, 0.0)
        thd = sol.direction * np.sqrt(Z)
        q, dq = c.q(th), c.dq(th)
        qd = dq * thd
        qdd = c.ddq(th) * thd ** 2 + dq * thdd
        ang = np.cumsum(q, axis=0)
        p = r.params
        L = np.array([p[f"l{i}"] for i in range(1, 6)])
        heights = np.cumsum(L[:, None] * np.sin(ang), axis=0)      # knee1, hip1, hip2, knee2, swing foot
        y = heights[4]
        low = heights[1:4].min(axis=0)
        q7 = np.vstack([np.zeros((2, n)), q])
        R = r.compiled.wrench(q7, np.vstack([np.zeros((2, n)), qd]), np.vstack([np.zeros((2, n)), qdd]), r.p)
        mg = r.total_mass * p["g"]
        # swing-foot clearance: at least clearance * sin(pi s)^2 over the swing (s: 0 at lift-off, 1 at
        # touchdown); quadratic at the ends because right after an impact the new swing foot has
        # (almost) no vertical speed: the impact hardly reaches the far end of the free chain
        s_phase = (1 - np.cos(np.pi * np.linspace(0, 1, n))) / 2
        s_swing = s_phase / 2 if k % 2 == 0 else 0.5 + s_phase / 2
        lim = self.torque_limit - self.torque_margin
        return np.concatenate([
            (1 - (u / lim) ** 2).ravel(),
            (y[1:-1] - self.clearance * np.sin(np.pi * s_swing[1:-1]) ** 2) / 0.01,
            (low - self.min_joint_height) / 0.1,
            R[1] / mg - self.min_normal * (1.0 + self.normal_margin_extra),
            (self.mu_design * R[1] - R[0]) / mg,   # the friction cone |R_x| <= mu R_y, as two smooth sides
            (self.mu_design * R[1] + R[0]) / mg,
            [sol.alpha_margin - 0.05],
        ])

    def _foot_vy(self, q, qd):
        J = self.robot.compiled.point_jacobians(self.robot.full_q(q), self.robot.p)
        i = self.robot.compiled.point_index("swing_foot")
        return float(J[2 * i + 1] @ np.concatenate([[0.0, 0.0], qd]))

    @property
    def _sizes(self):
        n_phase = 4 * self.grid + (self.grid - 2) + self.grid + 3 * self.grid + 1
        return n_phase, 4 * n_phase + 4 + 4 + 2 + 2 + 2 + 8

    def evaluate(self, x) -> Evaluation:
        """Objective, the periodicity equality and the sampled inequalities at design vector x.

        A design the reduced dynamics cannot run (a phase that never stops, a singular
        alpha, non-finite numbers) gets a penalty point (objective 1e3, equalities 10,
        inequalities -1 where unknown), never an exception.
        """
        _, n_ineq = self._sizes
        try:
            with np.errstate(all="ignore"):
                ev = self._evaluate(x)
        except (ValueError, FloatingPointError, np.linalg.LinAlgError, ZeroDivisionError) as exc:
            return Evaluation(1e3, np.full(1, 10.0), -np.ones(n_ineq), {"complete": False, "message": str(exc)})
        if not np.isfinite(ev.objective):
            ev.objective = 1e3
        ev.eq = _soft(np.where(np.isfinite(ev.eq), ev.eq, 10.0))
        ineq = np.where(np.isfinite(ev.ineq), ev.ineq, -1.0)
        ev.ineq = np.where(ineq >= -1.0, ineq, -1.0 - np.log(np.maximum(-ineq, 1.0)))
        return ev

    def _evaluate(self, x) -> Evaluation:
        sol = self.solve(x)
        recs = sol.phases
        n_phase, n_ineq = self._sizes
        ineq = -np.ones(n_ineq)
        eq = np.full(1, 10.0)
        for k, rec in enumerate(recs):
            if rec.solution.reached or rec.solution.kind == "angle":
                key = (getattr(rec.solution, "cache_key", None), k)
                vals = self._ineq_cache.get(key) if key[0] is not None else None
                if vals is None:
                    try:
                        vals = self._phase_constraints(rec, k)
                    except (FloatingPointError, ValueError):
                        vals = None
                    if vals is not None and key[0] is not None:
                        if len(self._ineq_cache) > 1024:
                            self._ineq_cache.clear()
                        self._ineq_cache[key] = vals
                if vals is not None:
                    ineq[k * n_phase:(k + 1) * n_phase] = vals
        o = 4 * n_phase
        for k, rec in enumerate(recs):                       # stop / reach margins
            ineq[o + k] = rec.solution.margin if k % 2 == 0 else rec.solution.margin - 1e-2
        o += 4
        if len(recs) >= 1:                                   # lift-off and touchdown vertical foot speeds
            q, qd = recs[0].constraint.q(START_THETA), recs[0].constraint.dq(START_THETA) * sol.theta_dot0
            ineq[o] = (self._foot_vy(q, qd) - self.lift_speed) / 0.01 if self.touchdown == "inelastic" else 1.0
        if len(recs) >= 2 and recs[1].solution.reached:
            ineq[o + 1] = (-self._foot_vy(recs[1].q_minus, recs[1].qd_minus) - self.foot_speed) / 0.1
            ineq[o + 2] = ((self._foot_vy(recs[1].q_plus, recs[1].qd_plus) - self.lift_speed) / 0.01
                           if self.touchdown == "inelastic" else 1.0)
        if len(recs) >= 4 and recs[3].solution.reached:
            ineq[o + 3] = (-self._foot_vy(recs[3].q_minus, recs[3].qd_minus) - self.foot_speed) / 0.1
        o += 4
        lo, hi = self.theta_bounds
        if len(recs) >= 1:
            ineq[o] = hi - recs[0].solution.theta_end
        if len(recs) >= 3:
            ineq[o + 1] = recs[2].solution.theta_end - lo
        o += 2
        for j, k in enumerate((1, 3)):                       # landing impulses push
            if len(recs) > k and recs[k].extra:
                ineq[o + j] = (recs[k].extra["impulse"][1] if recs[k].extra["participating"] != ("inconsistent",)
                               else -1.0)
        o += 2
        for j, k in enumerate((1, 3)):                       # landing speeds bounded
            if len(recs) > k and recs[k].extra and recs[k].solution.reached:
                v = np.linalg.norm(recs[k].extra["landing_velocity"])
                ineq[o + j] = (self.max_landing_speed - v) / self.max_landing_speed
        o += 2
        for j, k in enumerate((1, 3)):                       # impact impulses inside the friction cone [N s]
            if len(recs) > k and recs[k].extra and recs[k].solution.reached:
                for i, key in enumerate(("impulse", "old_impulse")):
                    lt, ln = np.real(recs[k].extra[key])
                    ineq[o + 4 * j + 2 * i] = self.mu_design * ln - lt
                    ineq[o + 4 * j + 2 * i + 1] = self.mu_design * ln + lt
        if sol.complete:
            eq[0] = recs[3].velocity_defect[0]             # theta'+ - theta_0' after the 4-1 impact
            J = self._objective(sol)
        else:
            J = 1e3
        return Evaluation(J, eq, ineq, {"complete": sol.complete, "message": sol.message})

    def _objective(self, sol):
        if self.objective == "speed":
            return sol.T
        E = 0.0
        eps = 1e-3
        for rec in sol.phases:
            th, w = rec.solution.quadrature(48)
            u = rec.solution.torques(th)
            P = u * rec.constraint.shape.d(th)
            E += float(np.sum(w * np.sum(np.sqrt(P ** 2 + eps ** 2) - eps, axis=0)))
        return E / (self.robot.total_mass * self.robot.params["g"] * self.step)

    def problem(self, executor=None) -> GaitProblem:
        """The design as a :class:`GaitProblem`; ``executor`` spreads its forward-difference Jacobians
        over workers (each rebuilds this design once, see :meth:`__reduce__`)."""
        return GaitProblem(self.evaluate, self.lower, self.upper, self.names, executor=executor)

    def __reduce__(self):
        """Pickle as the constructor's arguments: a worker builds the design (robot, model) once and keeps
        it, with its phase caches, for every later task (:func:`_design_in_process`)."""
        if self._spec[3]["robot"] is not None:
            raise TypeError("a GaitDesign on a robot= of its own does not pickle (its compiled model stays in "
                            "this process); use the default robot or executor=None")
        return (_design_in_process, (pickle.dumps(self._spec),))

    def gait(self, x, name=None, source="designed", info=None) -> SemiQuadGait:
        d = self.unpack(x)
        sol = self.solve(x)
        return gait_from_solution(self.robot, sol, name=name or self.label, order=self.order,
                                  step_length_name=self.step_length, objective=self.objective,
                                  touchdown=self.touchdown, theta_e1=d["theta_e1"], theta_e3=d["theta_e3"],
                                  source=source, info=info)

    @property
    def label(self) -> str:
        return f"{self.order}-{self.objective}-{self.step_length}"


_DESIGNS: dict = {}


def _design_in_process(spec: bytes) -> GaitDesign:
    """The :class:`GaitDesign` of the pickled constructor arguments ``spec``, built once per process."""
    d = _DESIGNS.get(spec)
    if d is None:
        order, step_length, objective, kw = pickle.loads(spec)
        d = _DESIGNS[spec] = GaitDesign(order, step_length, objective, **kw)
        if len(_DESIGNS) > 8:
            _DESIGNS.pop(next(iter(_DESIGNS)))
    return d


# --------------------------------------------------------------------------- design driver
@io.register
@dataclass
class DesignResult:
    """A designed gait with the optimisation record (wall time, starts, feasibility)."""

    gait: SemiQuadGait
    x: np.ndarray
    feasible: bool
    wall_time: float
    starts: list
    message: str


def feasible_point(D: GaitDesign, x0, *, outer: int = 40, progress: bool = False):
    """Feasibility first: a feasible design near x0 (:func:`~leggedhybrid.planning.vhc.design.feasible_point`
    on the problem of ``D``, the periodicity polished on theta_0'). Returns ``(x, feasible)``."""
    return _feasible_point(D.problem(), x0, D.equality_indices, outer=outer, progress=progress,
                           desc=f"{D.label} feasibility")


def step_continuation(gait: SemiQuadGait, step_length: str, *, order=None, step: float = 0.1,
                      min_step: float = 0.005, progress: bool = False, log=None, **design_options):
    """A design vector for ``step_length`` continued from a gait of another step length.

    The impact posture moves from the gait's towards the target in adaptive steps (grown by
    1.5 after a success, halved after a failure), each followed by :func:`feasible_point`
    (energy problem). Returns ``(x, reached)``: the point at the target, or the last
    feasible one on the way.
    """
    order = order or gait.order
    a = np.asarray(STEP_POSTURES[gait.step_length_name], float)
    b = np.asarray(STEP_POSTURES[step_length], float)
    x = GaitDesign(order, gait.step_length_name, "energy", **design_options).from_gait(gait)
    w, h = 0.0, float(step)
    while w < 1.0 and h >= min_step:
        wn = min(1.0, w + h)
        D = GaitDesign(order, step_length, "energy", step_posture=(1 - wn) * a + wn * b, **design_options)
        xn, ok = feasible_point(D, x, outer=20, progress=progress)
        if log is not None:
            log.append((float(wn), bool(ok)))
        if ok:
            x, w, h = xn, wn, 1.5 * h
        else:
            h /= 2
    return x, w >= 1.0


@renamed_keywords(touchdown="impact_law")
def design_gait(order: int, step_length: str, objective: str, *, starts=None, warm_start=None, maxiter: int = 60,
                progress: bool = True, n_random: int = 0, seed: int = 0, impact_law: str = "physical",
                shift: str | None = None, refine: int = 20, executor=None, **design_options) -> DesignResult:
    """Optimise one gait (Hareide 6) from every start; the periodicity polished to round-off.

    Per start: feasibility first (:func:`feasible_point`), then SLSQP on the objective
    (scaled by its value at the feasible start, ``maxiter`` iterations), then up to ``refine``
    trust-box steps (:func:`~leggedhybrid.planning.vhc.optimize.boxed_slsqp`) that restore
    feasibility and keep improving; the best feasible point wins.

    starts:
        design vectors (or :class:`SemiQuadGait` records of the same or a lower order,
        warm starts by degree elevation, or of another step length); ``warm_start`` adds one.
    n_random:
        extra starts: the first start perturbed by N(0, 0.05) in the control points.
    executor:
        a ``concurrent.futures.Executor`` for the forward-difference Jacobians (:class:`GaitProblem`):
        the columns of each gradient on its workers, the same numbers as serially.
    ``design_options`` go to :class:`GaitDesign` (margins, grid, ...).
    """
    D = GaitDesign(order, step_length, objective, impact_law=impact_law, shift=shift, **design_options)
    xs = []
    t0 = time.perf_counter()
    for s in list(starts or []) + ([warm_start] if warm_start is not None else []):
        if isinstance(s, SemiQuadGait) and s.step_length_name != step_length:
            xs.append(step_continuation(s, step_length, order=order, shift=D.shift, impact_law=impact_law,
                                        progress=progress, **design_options)[0])
        else:
            xs.append(D.from_gait(s) if isinstance(s, SemiQuadGait) else np.asarray(s, dtype=float))
    if not xs:
        raise ValueError("design_gait needs at least one start (a design vector or a SemiQuadGait)")
    rng = np.random.default_rng(seed)
    for _ in range(n_random):
        x = xs[0].copy()
        x[3:] += rng.normal(0, 0.05, x.size - 3)
        xs.append(x)

    def dense_ok(x):
        # the constraints are sampled on D.grid points per phase: check the gait densely
        g = D.gait(x)
        return g.physical(D.mu, D.min_normal, D.torque_limit)["all"]

    def denser():
        opts = {**design_options, "grid": 2 * D.grid - 1}
        return GaitDesign(order, step_length, objective, impact_law=impact_law, shift=D.shift, **opts).problem(executor)
    out = _design(D.problem(executor), xs, D.equality_indices, maxiter=maxiter, refine=refine, progress=progress,
                  label=D.label, dense_check=dense_ok, denser=denser)
    x, feasible, summary, ev = out.x, out.feasible, out.starts, out.evaluation
    wall = time.perf_counter() - t0
    gait = D.gait(x, info={"design_variables": int(D.size), "shift": D.shift,
                           "degrees_of_freedom": int(D.size - 1), "wall_time": wall,
                           "feasible": bool(feasible), "min_inequality": float(ev.ineq.min()),
                           "max_equality": float(np.max(np.abs(ev.eq))), "starts": len(xs)})
    return DesignResult(gait, x, bool(feasible), wall, summary, "feasible" if feasible else "no feasible point found")


# --------------------------------------------------------------------------- full dynamics (chapter 7)
def nominal(gait: SemiQuadGait, robot=None) -> HZDSolution:
    """The reduced-dynamics cycle of a saved gait (its own touchdown model)."""
    robot = robot or _robot()
    P = [np.asarray(p) for p in gait.P]
    return run_gait(robot, gait.theta_dot0, P=P, theta_e1=gait.theta_e1, theta_e3=gait.theta_e3,
                    step_posture=P[1][:, -1], impact_law=gait.touchdown, theta0=gait.theta0,
                    search_limits=TABLE_SEARCH_LIMITS)


def feedforward_controller(sol: HZDSolution, robot=None):
    """:class:`~leggedhybrid.control.vhc.PhaseFeedForward` replaying the torques (35) of each phase."""
    from ..control.vhc import PhaseFeedForward
    schedules, durations = {}, {}
    for k, rec in enumerate(sol.phases):
        T, ts = rec.solution.time_solution()
        ph = rec.solution

        def u(tau, ph=ph, ts=ts):
            th, thd = ts(tau)
            v = ph._eval(th)
            n = ph.reduced.model.n
            thdd = -(v[3] * thd ** 2 + v[4]) / v[2]
            return ph.reduced.model.B_pinv @ (v[5:5 + n] * thdd + v[5 + n:5 + 2 * n] * thd ** 2 + v[5 + 2 * n:])
        schedules[f"phase{k + 1}"] = u
        durations[f"phase{k + 1}"] = T
    return PhaseFeedForward(schedules, durations, 4)


def vhc_controller(sol: HZDSolution, robot=None, Kp=400.0, Kd=40.0, limit=None):
    """:class:`~leggedhybrid.control.vhc.VirtualConstraintController` on the four nominal constraints."""
    from ..control.vhc import VirtualConstraintController
    robot = robot or _robot()
    return VirtualConstraintController(_minimal(robot), {f"phase{k + 1}": r.constraint for k, r in
                                                         enumerate(sol.phases)}, Kp, Kd, limit)


@io.register
@dataclass
class GaitSimulation:
    """A run of the full 10-state model (Hareide chapter 7) and how far it strays from the gait.

    ``section_states``: the state right after every completed cycle (touchdown 4-1 and
    F^{4-1}); ``section_errors`` their distance max|x_k - x*| from the designed start
    x*; ``constraint_errors``/``integral_errors``: per cycle, max |y| = |q_a - Phi_a(theta)|
    and max |I| (38) along the nominal constraint of each phase (transverse coordinates
    of chapter 8).
    """

    gait: str
    controller: str
    delta_theta_dot: float
    q_offsets: dict
    cycles: int
    cycles_completed: int
    status: str
    message: str
    section_states: np.ndarray
    section_errors: np.ndarray
    section_theta_dot: np.ndarray
    constraint_errors: np.ndarray
    integral_errors: np.ndarray
    event_times: np.ndarray
    events: list
    t: np.ndarray
    x: np.ndarray
    modes: list
    x0: np.ndarray
    trajectory: object = field(default=None, repr=False, compare=False, metadata={"save": False})  # not saved

    def to_json(self) -> dict:
        return io.plain_fields(self, exclude=("t", "x", "modes"))


def initial_state(sol: HZDSolution, delta_theta_dot: float = 0.0, q_offsets=None):
    """x(0) on the first constraint (Hareide (69)) with theta'(0) + delta (7.2.1) and joint offsets (70).

    ``q_offsets``: ``{index: offset}`` on q1..q5 (index 1 = q2, 4 = q5), joint rates unchanged.
    """
    c = sol.phases[0].constraint
    th0, thd0 = sol.theta0, sol.theta_dot0
    q = c.q(th0).astype(float)
    qd = (c.dq(th0) * thd0).astype(float)
    qd[c.theta_index] += delta_theta_dot
    for i, dq in (q_offsets or {}).items():
        i = int(i)
        if not 0 <= i < 5:
            raise ValueError(f"q_offsets keys must be coordinate indices 0..4 (q1..q5), got {i}")
        q[i] += float(dq)
    return np.concatenate([q, qd])


def simulate_gait(gait: SemiQuadGait, *, controller: str = "vhc", cycles: int = 1, delta_theta_dot: float = 0.0,
                  q_offsets=None, rtol: float = 1e-11, atol: float = 1e-12, Kp=400.0, Kd=40.0, robot=None,
                  dt: float = 0.005, return_trajectory: bool = False, torque_limit: float | None = None):
    """Run the full 10-state model from the gait's start (optionally perturbed) for ``cycles`` cycles.

    controller ``"vhc"``: :func:`vhc_controller` (constraint-enforcing feedback);
    ``"feedforward"``: the nominal torques replayed per phase (open loop). A robot that
    falls or meets an unmodelled contact ends the run with that status. ``torque_limit``
    saturates the feedback (None: unlimited, the thesis's chapter 7). Returns a :class:`GaitSimulation`
    whose ``trajectory`` is the hybrid trajectory (not saved); ``return_trajectory=True``, the former way
    to get it as ``(result, trajectory)``, still works with a DeprecationWarning.
    """
    from ..hybrid import simulate
    if return_trajectory:
        import warnings
        warnings.warn("simulate_gait(return_trajectory=True) is deprecated: the result's .trajectory holds it",
                      DeprecationWarning, stacklevel=2)
    if controller not in ("vhc", "feedforward"):
        raise ValueError(f"controller must be 'vhc' or 'feedforward', got {controller!r}")
    if not isinstance(cycles, (int, np.integer)) or cycles < 1:
        raise ValueError(f"cycles must be a positive integer, got {cycles!r}")
    robot = robot or _robot()
    sol = nominal(gait, robot)
    if not sol.complete:
        raise ValueError(f"gait {gait.name!r} is not a complete cycle of its own reduced dynamics: {sol.message}")
    model = _minimal(robot)
    ctrl = vhc_controller(sol, robot, Kp, Kd, torque_limit) if controller == "vhc" else feedforward_controller(sol, robot)

    def f(t, x, u):
        M = model.mass_matrix(x[:5])
        h = model.bias(x[:5], x[5:])
        return np.concatenate([x[5:], np.linalg.solve(M, model.B @ u - h)])

    system = gait_system(robot, ctrl, impact_law=gait.touchdown, vector_field=f)
    x0 = initial_state(sol, delta_theta_dot, q_offsets)
    T = sol.T
    traj = simulate(system, x0, (0.0, 3.0 * cycles * T + 1.0), "phase1", stop_after={"touchdown41": int(cycles)},
                    max_events=12 * cycles + 4, rtol=rtol, atol=atol)
    xstar = x0 if (delta_theta_dot == 0 and not q_offsets) else initial_state(sol)
    sec = [e for e in traj.events if e.transition in ("touchdown41", "early41")]
    S = np.array([e.x_plus for e in sec]) if sec else np.zeros((0, 10))
    errs = np.max(np.abs(S - xstar), axis=1) if len(S) else np.zeros(0)
    # per-cycle constraint and integral errors along the nominal constraints
    cons = {f"phase{k + 1}": r for k, r in enumerate(sol.phases)}
    bounds = [0.0] + [e.t for e in sec] + ([traj.final_time] if not sec or sec[-1].t < traj.final_time else [])
    ce, ie = [], []
    for a, b in zip(bounds[:-1], bounds[1:]):
        ymax, imax = 0.0, 0.0
        for s in traj.segments:
            if s.t_end < a or s.t_start > b or s.mode not in cons:
                continue
            rec = cons[s.mode]
            X = np.real(s.x)
            y, _ = rec.constraint.outputs(X[:5], X[5:])
            ymax = max(ymax, float(np.max(np.abs(y))))
            imax = max(imax, float(np.max(np.abs(rec.solution.integral(X[0], X[5])))))
        ce.append(ymax)
        ie.append(imax)
    ts, xs, ms = traj.sample(dt)
    result = GaitSimulation(
        gait=gait.name, controller=controller, delta_theta_dot=float(delta_theta_dot),
        q_offsets={str(k): float(v) for k, v in (q_offsets or {}).items()}, cycles=int(cycles),
        cycles_completed=len(sec), status=traj.status, message=traj.message, section_states=S,
        section_errors=errs, section_theta_dot=S[:, 5] if len(S) else np.zeros(0),
        constraint_errors=np.array(ce), integral_errors=np.array(ie),
        event_times=np.array([e.t for e in traj.events]), events=[e.transition for e in traj.events],
        t=ts, x=np.real(xs), modes=ms, x0=x0, trajectory=traj)
    return (result, traj) if return_trajectory else result


@renamed_keywords(touchdown="impact_law")
def gait_system(robot: SemiQuad, controller=None, impact_law: str = "inelastic", vector_field=None,
                landing_tolerance: float | None = None) -> HybridSystem:
    """The four-phase hybrid model (44) of the Curvet gait on the stance chart (q1..q5, q1'..q5'), Hareide ch. 7.

    Phases: 1 lifts the front leg until theta' = 0 (``shift12``), 2 places it until the
    swing foot lands (``touchdown23``: impact + F^{2-3}), 3 lifts the hind leg
    (``shift34``, theta' < 0), 4 places it (``touchdown41``: impact + F^{4-1});
    ``early23``/``early41`` are a touchdown while still lifting; ``fall<k>``, ``liftoff<k>``
    end the run. See :func:`~leggedhybrid.planning.vhc.gait.gait_system`. ``landing_tolerance`` [m]:
    how far from level 0 the front foot may land (default 1e-6; a step in the floor needs more).
    """
    if impact_law not in ("inelastic", "physical", "velocity_preserving"):
        raise ValueError(f"impact_law must be 'inelastic', 'physical' or 'velocity_preserving', got {impact_law!r}")
    front = robot.touchdown_map(+1, impact_law)
    if landing_tolerance is not None:            # the front foot may land off level 0 (a step, Hareide 10.3)
        front.ground_tol = float(landing_tolerance)
    phases = [GaitPhase("phase1", "stop", +1, "lift the front leg (theta rising)"),
              GaitPhase("phase2", front, -1, "place the front leg (theta falling)"),
              GaitPhase("phase3", "stop", -1, "lift the hind leg"),
              GaitPhase("phase4", robot.touchdown_map(-1, impact_law), +1, "place the hind leg")]
    return _gait_system(robot, "stance", phases, controller, vector_field=vector_field, name="semiquad gait")


# --------------------------------------------------------------------------- library of gaits
def gait_by_name(name: str, path=None) -> SemiQuadGait:
    """A shipped gait by name, e.g. ``"3-energy-long"`` (order-objective-step)."""
    gaits = load_gaits(path)
    for g in gaits:
        if g.name == name:
            return g
    raise ValueError(f"no gait named {name!r}; shipped: {[g.name for g in gaits]}")


def gait_table(gaits) -> list:
    """One row of headline numbers per gait (the table of docs/semiquad_appendix_a.md)."""
    keys = ("name", "order", "step_length_name", "objective", "T_tot", "speed", "step_length", "cost_of_transport",
            "froude", "energy", "peak_torque", "periodicity_residual", "invariance_residual", "min_swing_clearance",
            "min_normal_force", "max_friction_ratio", "impact_friction_ratio", "min_normal_force_over_weight")
    rows = []
    for g in gaits:
        d = {k: io.plain(getattr(g, k)) for k in keys}
        d["wall_time_s"] = g.info.get("wall_time")
        d["landing_speeds"] = io.plain(g.landing_speeds)
        rows.append(d)
    return rows


def gait_table_markdown(gaits) -> str:
    """:func:`gait_table` as a Markdown table (T_tot, speed, step, cost of transport, Froude, peak torque,
    friction ratios of the ground reaction and of the impulses, the normal-force margin, landing speeds,
    periodicity residual, design wall time), as in docs/semiquad_appendix_a.md."""
    lines = ["| gait | T_tot [s] | speed [m/s] | step [m] | cost of transport | Froude | peak torque [N m] "
             "| max \\|R_x\\|/R_y | max impulse \\|Λ_t\\|/Λ_n | min R_y / m g "
             "| landing speeds [m/s] | periodicity residual | design time [s] |", "|---" * 13 + "|"]
    for r in gait_table(gaits):
        land = ", ".join(f"{v:.2f}" for v in r["landing_speeds"])
        wt = r["wall_time_s"]
        lines.append(f"| {r['name']} | {r['T_tot']:.4f} | {r['speed']:.5f} | {r['step_length']:.4f} | "
                     f"{r['cost_of_transport']:.4f} | {r['froude']:.5f} | {r['peak_torque']:.2f} | "
                     f"{r['max_friction_ratio']:.3f} | {r['impact_friction_ratio']:.3f} | "
                     f"{r['min_normal_force_over_weight']:.3f} | {land} | "
                     f"{r['periodicity_residual']:.1e} | {'--' if wt is None else f'{wt:.0f}'} |")
    return "\n".join(lines) + "\n"


def design_from_library(order: int, step_length: str, objective: str, *, maxiter: int = 50, progress: bool = True,
                        n_random: int = 0, seed: int = 0, path=None, executor=None) -> DesignResult:
    """Design a gait warm-started from the shipped gaits of the same step length.

    Starts: the shipped gait of that step length with the highest order <= ``order``
    (degree elevation keeps it exact), the requested objective first; ``n_random``
    perturbed copies of it. The wall time is in ``result.gait.info["wall_time"]``. ``executor``: see
    :func:`design_gait`.
    """
    if step_length not in STEP_POSTURES:
        raise ValueError(f"step_length must be one of {sorted(STEP_POSTURES)}, got {step_length!r}")
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    try:
        lib = load_gaits(path)
    except FileNotFoundError:
        lib = []
    cands = [g for g in lib if g.step_length_name == step_length and g.order <= order]
    cands.sort(key=lambda g: (-g.order, g.objective != objective))
    if not cands:
        raise ValueError(f"no shipped {step_length} gait of order <= {order} to start from; "
                         f"see examples/semiquad_design_all.py for designing from the thesis's tables")
    return design_gait(order, step_length, objective, starts=cands[:1], maxiter=maxiter, progress=progress,
                       n_random=n_random, seed=seed, executor=executor)


# --------------------------------------------------------------------------- drawing
def simulation_figures(gait, sim, traj, out, gif: bool = False) -> list:
    """Figures of a chapter-7 run: phase portrait (Figs. 9, 12), joints vs time (Fig. 11), final posture (Fig. 10)."""
    import matplotlib.pyplot as plt

    from .. import viz
    out = Path(out)
    robot = _robot()
    sol = nominal(gait, robot)
    files = []
    fig, ax = plt.subplots(figsize=(6, 4.2))
    viz.hzd_phase_portrait(sol, ax=ax, color="0.6", label="designed (reduced dynamics)")
    for s in traj.segments:
        ax.plot(np.real(s.x[0]), np.real(s.x[5]), "-", color="C0", lw=1.2)
    for e in traj.events:
        if e.transition.startswith(("touchdown", "early")):
            ax.plot([e.x_minus[0], e.x_plus[0]], [e.x_minus[5], e.x_plus[5]], ":", color="C0", lw=0.8)
    ax.plot([], [], "-", color="C0", label=f"full model, {sim.controller}")
    ax.set_title(f"{gait.name}: theta'(0) + {sim.delta_theta_dot:g}, {sim.cycles_completed} cycle(s), {sim.status}")
    ax.legend(fontsize="small")
    files.append(viz.save_figure(fig, out / "phase_portrait.png", dpi=120))
    plt.close(fig)
    fig, axes = plt.subplots(2, 2, figsize=(9, 5.5), sharex=True)
    nom = viz.nominal_samples(sol)
    for k, a in enumerate(axes.ravel()):
        a.plot(nom["t"], nom["q"][k + 1], "-", color="0.6", lw=1.5, label="nominal")
        a.plot(sim.t, sim.x[k + 1], "-", color="C0", lw=1.0, label="full model")
        a.set_ylabel(f"q{k + 2} [rad]")
    for a in axes[1]:
        a.set_xlabel("t [s]")
    axes[0, 0].legend(fontsize="small")
    files.append(viz.save_figure(fig, out / "joints.png", dpi=120))
    plt.close(fig)
    world = viz.world_trajectory(traj, robot, "stance")
    fig, ax = viz.snapshot_series(robot, world, n=10)
    files.append(viz.save_figure(fig, out / "snapshots.png", dpi=120))
    plt.close(fig)
    if gif:
        files.append(viz.animate(robot, world, out / "gait.gif", fps=20, speed=0.5))
    return files


# --------------------------------------------------------------------------- the library of physical gaits
#: A feasible order-2, short-step design vector (layout of :class:`GaitDesign`, C^0 shifts, physical
#: impacts): the start of :func:`design_library`. Provenance: the thesis's 2nd-order velocity "Small"
#: gait carried by a continuation in the impact (a blend from the velocity-preserving touchdown,
#: blend 0.9945) and put on the physical impact by :func:`feasible_point` (both touchdowns end in
#: double support: see docs/models/semiquad.md). It is a start, not a result: any feasible point works.
SEED_2_SHORT = np.array([
    4.758848496247299, 2.5707783497228824, 0.6067530518964078, -1.6969548897319755, -0.7447364481713947,
    -0.6600373626545274, -1.5014965114192018, -1.6046640366264826, -0.7389948559163004, -0.5943597768814918,
    -1.7109655622369053, 1.6927544239139931, 0.7193392695953963, 0.5691600248384786, 1.633319392363577,
    -0.22549415482082127, -0.5827987945787693, 0.317510789180746, 0.021741439072283087])


def design_library(orders=(2, 3, 4, 5), step_lengths=("short", "medium", "long"), objectives=OBJECTIVES, *,
                   seed=SEED_2_SHORT, maxiter: int = 60, refine: int = 20, progress: bool = False, workdir=None,
                   log=print, deadline: float | None = None) -> list:
    """Design the library of physical gaits (the work behind ``data/semiquad_gaits.json``).

    ``seed``: a feasible design vector (order 2, short step) or a :class:`SemiQuadGait`;
    every other gait is continued from one gait already designed, nearest first: the other
    objective of the same order and step, the order below (degree elevation: the same gait,
    feasible at once, since all orders use C^0 shifts), the same objective at the
    neighbouring step length (:func:`step_continuation`). Infeasible designs
    are kept with ``info["feasible"] = False``. After each order a second pass re-optimises
    every gait that is worse than the same gait of the order below (elevated), from that one;
    ``info["wall_time"]`` then sums both passes. With ``workdir`` every finished gait is
    saved there as it completes (feasible ones are reused on a rerun, infeasible ones redone). ``deadline`` (a
    ``time.time()`` value) stops starting new designs after it.
    """
    workdir = Path(workdir) if workdir else None
    if workdir:
        workdir.mkdir(parents=True, exist_ok=True)
    done: dict = {}
    out = []
    steps = [s for s in ("short", "medium", "long") if s in step_lengths]
    for N in sorted(orders):
        for i, step in enumerate(steps):
            for obj in objectives:
                name = f"{N}-{obj}-{step}"
                f = workdir / f"{name}.json" if workdir else None
                if f is not None and f.exists():
                    g = io.load(f)
                    if g.info.get("feasible"):
                        done[(N, step, obj)] = g
                        out.append(g)
                        log(f"[{name}] loaded from {f}")
                        continue
                if deadline is not None and time.time() > deadline:
                    log(f"[{name}] skipped: out of time")
                    continue
                other = [o for o in objectives if o != obj]
                keys = ([(N, step, o) for o in other] + [(N - 1, step, obj), (N - 1, step) + tuple(other[:1])]
                        + [(N, steps[j], obj) for j in (i - 1, i + 1) if 0 <= j < len(steps)])
                st = [done[k] for k in keys if k in done][:1]
                if not st and N == 2 and step == "short" and seed is not None:
                    st = [seed]
                if not st:
                    log(f"[{name}] no start")
                    continue
                res = design_gait(N, step, obj, starts=st, maxiter=maxiter, refine=refine, progress=progress)
                g = res.gait
                g.name = name
                g.info["starts_from"] = [s.name if isinstance(s, SemiQuadGait) else "seed" for s in st]
                log(f"[{name}] feasible={res.feasible} T_tot={g.T_tot:.4f} c_t={g.cost_of_transport:.4f} "
                    f"peak={g.peak_torque:.2f} residual={g.periodicity_residual:.1e} from {g.info['starts_from']} "
                    f"({res.wall_time:.0f} s)")
                if res.feasible:
                    done[(N, step, obj)] = g
                out.append(g)
                if f is not None:
                    io.save(g, f)
        # second pass for this order: a gait worse than the order below (elevated: the same gait,
        # also an order-N gait) is re-optimised from that one as well
        for (n, step, obj), g in sorted(done.items()):
            low = done.get((n - 1, step, obj))
            if n != N or low is None or g.info.get("second_pass") is not None:
                continue
            Dn = GaitDesign(n, step, obj)
            if Dn.problem().evaluate(Dn.from_gait(low)).objective >= Dn.problem().evaluate(Dn.from_gait(g)).objective:
                g.info["second_pass"] = "not needed"
            elif deadline is not None and time.time() > deadline:
                continue
            else:
                res = design_gait(n, step, obj, starts=[low], maxiter=maxiter, refine=refine, progress=progress)
                better = res.feasible and (res.gait.cost_of_transport if obj == "energy" else res.gait.T_tot) < (
                    g.cost_of_transport if obj == "energy" else g.T_tot)
                log(f"[{g.name}] second pass from {low.name}: feasible={res.feasible} T_tot={res.gait.T_tot:.4f} "
                    f"c_t={res.gait.cost_of_transport:.4f} ({res.wall_time:.0f} s){' -> kept' if better else ''}")
                if better:
                    h = res.gait
                    h.name = g.name
                    h.info.update({"starts_from": [low.name], "first_pass": {
                        "starts_from": g.info.get("starts_from"), "wall_time": g.info["wall_time"],
                        "T_tot": g.T_tot, "cost_of_transport": g.cost_of_transport}})
                    h.info["wall_time"] += g.info["wall_time"]
                    out[out.index(g)] = h
                    done[(n, step, obj)] = g = h
                g.info["second_pass"] = "improved" if better else "no improvement"
            if workdir:
                io.save(g, workdir / f"{g.name}.json")
    return out


def _redesign_one(task):
    """Worker of :func:`redesign_library`: one gait from its starts, under the physical constraints."""
    name, order, step, obj, starts, kw = task
    t0 = time.perf_counter()
    try:
        res = design_gait(order, step, obj, starts=starts, progress=False, **kw)
    except (ValueError, RuntimeError, np.linalg.LinAlgError) as exc:
        return name, None, f"failed: {exc}", time.perf_counter() - t0
    g = res.gait
    g.name = name
    g.info["starts_from"] = [s.name for s in starts]
    g.info["physical"] = g.physical(kw.get("mu", FRICTION), kw.get("min_normal", NORMAL_MARGIN))
    return name, g, res.message, time.perf_counter() - t0


def _polish_one(task):
    """Worker of :func:`redesign_library`'s polish: feasibility restored from a nearly physical design."""
    name, g, kw = task
    t0 = time.perf_counter()
    D = GaitDesign(g.order, g.step_length_name, g.objective, **{k: v for k, v in kw.items()
                                                                 if k not in ("maxiter", "refine")})
    try:
        x, _ = feasible_point(D, D.from_gait(g), outer=25)
    except (ValueError, RuntimeError, np.linalg.LinAlgError) as exc:
        return name, None, f"failed: {exc}", time.perf_counter() - t0
    h = D.gait(x, name=name, info=dict(g.info))
    h.info["physical"] = h.physical(D.mu, D.min_normal, D.torque_limit)
    h.info["polished"] = True
    h.info["wall_time"] = g.info.get("wall_time", 0.0) + time.perf_counter() - t0
    return name, h, "polished", time.perf_counter() - t0


def redesign_library(gaits=None, *, executor=None, workdir=None, log=print, progress: bool = True,
                     maxiter: int = 60, refine: int = 20, second_pass: bool = True, **design_options) -> list:
    """Re-design gaits under the physical constraints of :class:`GaitDesign` (friction cone of the
    ground reaction and of the impulses, the normal-force margin, torques, clearance).

    Pass 1 starts every gait from itself (the old design, usually infeasible now: feasibility
    is restored first). The polish restores feasibility (:func:`feasible_point`) from every pass-1
    result that misses the dense check. Pass 2 (``second_pass``) restarts each gait still
    infeasible from the feasible redesigns of the same order and step (the other objective) and of
    the order below (degree elevation); the better feasible result is kept. All stages run their
    gaits through ``executor`` (independent designs). With ``workdir`` every result is saved as
    ``NAME.json``; feasible ones found there are reused. Returns the gaits in the input order,
    ``info["physical"]`` telling which requirements each meets.
    """
    gaits = list(load_gaits() if gaits is None else gaits)
    if not gaits:
        raise ValueError("redesign_library needs at least one gait")
    from ..analysis.sweep import run_tasks
    workdir = Path(workdir) if workdir else None
    if workdir:
        workdir.mkdir(parents=True, exist_ok=True)
    kw = dict(maxiter=maxiter, refine=refine, **design_options)
    done: dict = {}
    if workdir:
        for g in gaits:
            f = workdir / f"{g.name}.json"
            if f.exists():
                h = io.load(f)
                if h.info.get("physical", {}).get("all"):
                    done[g.name] = h
                    log(f"[{g.name}] loaded from {f}")

    def record(results, pass_name):
        for name, g, msg, dt in results:
            if g is None:
                log(f"[{name}] {pass_name}: {msg} ({dt:.0f} s)")
                continue
            old = done.get(name)
            ok = g.info["physical"]["all"]
            better = old is None or (ok and not old.info["physical"]["all"]) or (
                ok and (g.cost_of_transport if g.objective == "energy" else g.T_tot)
                < (old.cost_of_transport if old.objective == "energy" else old.T_tot))
            log(f"[{name}] {pass_name}: physical={ok} {'' if ok else g.info['physical']} T_tot={g.T_tot:.4f} "
                f"c_t={g.cost_of_transport:.4f} friction={g.max_friction_ratio:.2f} "
                f"R_y/mg>={g.min_normal_force_over_weight:.3f} ({dt:.0f} s){' -> kept' if better else ''}")
            if better:
                done[name] = g
                if workdir:
                    io.save(g, workdir / f"{name}.json")

    todo = [g for g in gaits if g.name not in done]
    record(run_tasks(_redesign_one, [(g.name, g.order, g.step_length_name, g.objective, [g], kw) for g in todo],
                     executor=executor, progress=progress, desc="redesign"), "pass 1")
    near = [(name, h, kw) for name, h in done.items() if not h.info["physical"]["all"]]
    if near:
        record(run_tasks(_polish_one, near, executor=executor, progress=progress, desc="polish"), "polish")
    if not second_pass:
        return [done.get(g.name, g) for g in gaits]

    def feasible(name):
        h = done.get(name)
        return h if h is not None and h.info["physical"]["all"] else None
    tasks = []
    for g in gaits:
        if feasible(g.name):
            continue
        other = "speed" if g.objective == "energy" else "energy"
        starts = [h for h in (feasible(f"{g.order}-{other}-{g.step_length_name}"),
                              feasible(f"{g.order - 1}-{g.objective}-{g.step_length_name}")) if h is not None]
        if starts:
            tasks.append((g.name, g.order, g.step_length_name, g.objective, starts[:1], kw))
    if tasks:
        record(run_tasks(_redesign_one, tasks, executor=executor, progress=progress, desc="redesign pass 2"), "pass 2")
    return [done.get(g.name, g) for g in gaits]


def rocking_start(order: int, step_length: str, *, shift: str | None = None, theta_dot0: float = 1.2,
                  lift: float = 0.25):
    """A design vector for a gentle "rocking" gait: the posture changes while theta' is small.

    Phase 1 moves from the start posture towards the impact posture, phase 2 keeps
    the impact posture (so the robot lands almost rigidly), and phases 3-4 do the same
    mirrored. It is not periodic; it is where a feasibility search with the inelastic
    impact starts (see :func:`design_library`).
    """
    D = GaitDesign(order, step_length, "energy", shift=shift)
    N = order
    S0 = np.asarray(START_POSTURE, dtype=float)
    S = D.step_posture
    w = np.clip((np.arange(N + 1) - 1) / max(N - 2, 1), 0.0, 1.0) if N >= 3 else np.array([0.0, 0.0, 1.0])
    P1 = S0[:, None] + (S - S0)[:, None] * w[None, :]
    P2 = np.repeat(S[:, None], N + 1, axis=1)
    P3 = mirror(S)[:, None] + (mirror(S0) - mirror(S))[:, None] * w[None, :]
    P4 = np.repeat(mirror(S0)[:, None], N + 1, axis=1)
    theta3 = float(np.sum(np.concatenate([[D.theta_td], S])) + np.pi)
    x = D.pack(theta_dot0, D.theta_td + lift, theta3 - lift, [P1, P2, P3, P4])
    return np.clip(x, D.lower, D.upper)
