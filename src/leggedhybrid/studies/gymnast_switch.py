"""Switching between preplanned walking gaits of the gymnast (Sobotka 4.3.3, Fig. 4.15).

The desired trajectories (3.8) with piecewise inputs: gait k = (A_k, omega_k) holds from the switching
time t_s,k on, with a continuous phase phi(t) = phi_k + omega_k (t - t_s,k) (so beta_d stays continuous).
The thesis's rule: A changes where cos(phi) = 0 (beta3 = pi whatever A), omega where the knees beta2,
beta4 are at an extremum (sin(2 phi) = 0, their velocities continuous whatever omega); both hold at
phi = (2 j + 1) pi / 2, so a switch is placed at the first such phase after the previous gait has run
``half_periods`` half periods. With the thesis's schedule S1 = (0.64, 1.9) -> S2 = (0.72, 3.0) -> S3 =
(0.92, 3.8) (started here from S1's planned cycle, the model having no double support to stand in):
t_s,2 = 5 pi / (2 omega_1), t_s,3 = t_s,2 + 2 pi / (2 omega_2), as printed. Those three plans are not
feasible in our model (the ZMP leaves the sole, docs/gymnast_studies.md); its feasible gaits lie on a narrow
branch at A = 0.56 (:data:`FEASIBLE_GAITS`), so the run shown (:data:`SCHEDULE`) switches between two of
them, 1.9 -> 1.95 -> 1.9 rad/s, with the thesis's rule and switching times.

The run is the hybrid model under PFL (3.2)-(3.3) on the switching reference; after every step (the
section of :mod:`leggedhybrid.studies.gymnast`, the end of the heel roll relabelled by T_feet) the point
z = (beta, beta') is compared with the fixed point of the gait in force, in the phase of that gait: the
distance to the target cycle. A switch "lands in the basin" of the next gait when those distances fall
below ``tol`` before the next switch (or the end).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import io
from .gymnast import KD, KP, SECTION, SEQUENCE, SEQUENCE_OTHER, GymnastWalking, check_inputs

__all__ = ["SwitchingReference", "switch_schedule", "GymnastSwitchRun", "simulate_switching", "THESIS_SCHEDULE",
           "FEASIBLE_GAITS", "SCHEDULE", "check_schedule", "feasible_plan", "switching_study"]

#: the gaits of Fig. 4.15 after the start: (A, omega) of S1, S2, S3 (B = 0.4)
THESIS_SCHEDULE = ((0.64, 1.9), (0.72, 3.0), (0.92, 3.8))

#: p_out = (t0, t1, t2, beta_0, beta'_0) of the feasible walking gaits of our model (uniform parameter set,
#: B = 0.4), found by continuation from the (0.56, 1.9) gait (docs/gymnast_studies.md), to full precision:
#: the branch is narrow (a 4-digit start leaves Newton), so Newton re-solves from these and every check runs
#: again (:func:`feasible_plan`). At A = 0.56 it is feasible for omega in [1.9, 1.95]: 1.97 puts the ZMP
#: behind the toe edge, 2.0 and 1.85 do not converge from the neighbour; A = 0.54 and 0.58 neither.
FEASIBLE_GAITS = {
    (0.56, 1.9): (1.063393008855337, 1.5280876818355131, 2.216853370063277, 1.5709064616343755,
                  -0.32445384543920336, 2.8981850834097127, 1.2977300716971916, 1.5708047840824795,
                  1.674342741501307, -0.47516641341829874, -0.2909657284084306, -2.9169948327969695,
                  -0.3854545441553281),
    (0.56, 1.95): (1.0791880345196208, 1.4856958624785686, 2.1625297433579735, 1.5705958150907986,
                   -0.29646740631431007, 2.856752354284663, 1.1860268901118942, 1.570780876574875,
                   1.973050360647192, -0.4720984215620678, -0.12118844685486158, -3.505000000308297,
                   -0.47662015013381565),
}

#: the switching run of our model: slow -> a little faster -> slow, (A, omega) with B = 0.4
SCHEDULE = ((0.56, 1.9), (0.56, 1.95), (0.56, 1.9))


class SwitchingReference:
    """(3.8) with inputs (A_k, omega_k) from t_k on and a continuous phase; ``(t) -> (beta_d, beta_d', beta_d'')``."""

    vectorized = False

    def __init__(self, times, gaits, B: float = 0.4, phase0: float = 0.0):
        times = [float(t) for t in times]
        if len(times) != len(gaits) or not times or any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError("times must be increasing, one per gait")
        for A, w in gaits:
            check_inputs(A, w, B)
        self.times, self.gaits, self.B = times, [(float(a), float(w)) for a, w in gaits], float(B)
        phis = [float(phase0)]
        for k in range(1, len(times)):
            phis.append(phis[-1] + self.gaits[k - 1][1] * (times[k] - times[k - 1]))
        self.phases = phis

    def segment(self, t: float) -> int:
        k = 0
        while k + 1 < len(self.times) and t >= self.times[k + 1]:
            k += 1
        return k

    def phase(self, t: float) -> tuple[float, float, float]:
        k = self.segment(t)
        A, w = self.gaits[k]
        return self.phases[k] + w * (t - self.times[k]), A, w

    def __call__(self, t):
        t = float(t)
        phi, A, w = self.phase(t)
        B = self.B
        first = math.fmod(phi, 2 * math.pi) % (2 * math.pi) <= math.pi
        a2, a4 = (B / 2, -2 * B) if first else (2 * B, -B / 2)
        c2, s2, c1, s1 = math.cos(2 * phi), math.sin(2 * phi), math.cos(phi), math.sin(phi)
        return (np.array([math.pi / 2, a2 * c2 - a2, math.pi + A * c1, a4 * c2 - a4, math.pi / 2]),
                np.array([0.0, -2 * w * a2 * s2, -A * w * s1, -2 * w * a4 * s2, 0.0]),
                np.array([0.0, -4 * w * w * a2 * c2, -A * w * w * c1, -4 * w * w * a4 * c2, 0.0]))


def switch_schedule(gaits, t_start: float = 0.0, half_periods=None) -> list[float]:
    """Switching times for a list of gaits (A, omega) started at phase 0 at ``t_start``: gait k + 1 starts at
    the first phase phi = (2 j + 1) pi / 2 (cos phi = 0 and the knees at an extremum) after gait k has run
    ``half_periods[k]`` half periods (default 2.5 for the first, 1 for the others: the thesis's
    t_s,2 = 5 pi/(2 omega_1), t_s,3 = t_s,2 + 2 pi/(2 omega_2))."""
    n = len(gaits)
    if half_periods is None:
        half_periods = [2.5] + [1.0] * (n - 2)
    if len(half_periods) != n - 1:
        raise ValueError(f"half_periods must hold {n - 1} values (one per switch), got {len(half_periods)}")
    times, phi, t = [float(t_start)], 0.0, float(t_start)
    for k in range(n - 1):
        w = gaits[k][1]
        target = phi + half_periods[k] * math.pi
        j = math.ceil((target - math.pi / 2) / math.pi - 1e-12)
        phi_s = (2 * j + 1) * math.pi / 2
        t += (phi_s - phi) / w
        phi = phi_s
        times.append(t)
    return times


@io.register
@dataclass
class GymnastSwitchRun:
    """The switching run: schedule, trajectory status and, per step, the distance to the target cycle.

    Physical checks along the whole run (not only the planned cycles): the hybrid model itself switches
    contact mode where the ZMP reaches a sole edge or a normal force vanishes, so a completed run kept
    both; ``events_as_planned`` tells whether every transition was one of the planned step (stable
    support -> toe roll -> heel strike and heel roll -> sole landing), ``unplanned_events`` lists the
    others (e.g. a heel that rocks back down); ``max_friction_ratio`` |R_x|/R_y (and |Lambda_t|/Lambda_n of
    every impact) and ``min_normal_force`` R_y of the ground reaction, ``peak_torque``; ``decay`` the ratio
    of successive distances after the last switch (it tends to the target gait's max |lambda|).
    """

    times: list
    gaits: list
    status: str
    message: str
    steps: list = field(default_factory=list)          # dicts: t, gait index, distance, phase error
    basin: list = field(default_factory=list)          # per switch: the next gait's cycle reached
    fixed_points: list = field(default_factory=list)
    events_as_planned: bool = False
    unplanned_events: list = field(default_factory=list)
    max_friction_ratio: float = float("nan")
    min_normal_force: float = float("nan")
    peak_torque: float = float("nan")
    decay: list = field(default_factory=list)
    friction: float = float("nan")
    trajectory: object = field(default=None, repr=False, compare=False, metadata={"save": False})  # not saved

    @property
    def physical(self) -> bool:
        """The run completed (no fall, no unmodelled contact) inside the friction cone with positive normal
        force (unplanned but modelled transitions, such as a rocking heel, are allowed)."""
        return bool(self.status == "completed" and self.min_normal_force > 0
                    and self.max_friction_ratio <= self.friction)

    def to_json(self) -> dict:
        return {**io.plain_fields(self, rename={"basin": "lands_in_basin"}), "physical": self.physical}


def simulate_switching(plans, times=None, B: float = 0.4, extra: float = 3.0, tol: float = 1e-3,
                       **params) -> GymnastSwitchRun:
    """Simulate the switching run through the planned gaits ``plans`` (:class:`GymnastWalkingPlan`, feasible
    and repeated by the hybrid model), started on the first gait's fixed point at its t0; ``times`` default
    to :func:`switch_schedule` (with the first gait's phase at t0); ``extra`` seconds after the last switch."""
    from ..hybrid.simulate import simulate
    gaits = [(pl.A, pl.omega) for pl in plans]
    for pl in plans:
        if not (pl.success and pl.feasible):
            raise ValueError(f"gait (A={pl.A:g}, omega={pl.omega:g}) is not a feasible plan: {pl.message}")
    g0 = GymnastWalking(*gaits[0], B, **params)
    t0 = float(plans[0].p[0])
    if times is None:
        times = switch_schedule(gaits, 0.0)
    ref = SwitchingReference(times, gaits, B)
    from ..control.tracking import PFLTracking
    ctrl = PFLTracking(g0.robot, ["beta1", "beta2", "beta3", "beta4", "beta5"], ref, KP, KD)
    system = g0.robot.hybrid_system(ctrl)
    x0 = g0.support_state(plans[0].p[3:8], plans[0].p[8:13])
    t_end = times[-1] + extra
    traj = simulate(system, x0, (t0, t_end), "support_ref", rtol=1e-10, atol=1e-11,
                    max_events=int(10 * (t_end - t0)) + 20)
    zs = [np.concatenate([pl.p[3:13]]) for pl in plans]
    run = GymnastSwitchRun(list(times), gaits, traj.status, traj.message,
                           fixed_points=[[float(v) for v in z] for z in zs])
    rob = g0.robot
    other = SEQUENCE_OTHER[-1]                          # the reference foot's sole landing (no relabel)
    for ev in traj.events:
        if ev.transition not in (SECTION, other):
            continue
        x = rob.T_feet(ev.x_plus) if ev.transition == SECTION else ev.x_plus
        z = x[g0.support.index]
        k = ref.segment(ev.t)
        # the target cycle's point on Sigma: its fixed point, reached at phase t0 (mod the half period)
        Tk = math.pi / gaits[k][1]
        phi, _, _ = ref.phase(ev.t)
        phase_err = (phi - gaits[k][1] * float(plans[k].p[0]) + math.pi / 2) % math.pi - math.pi / 2
        run.steps.append({"t": float(ev.t), "gait": k, "distance": float(np.max(np.abs(z - zs[k]))),
                          "phase_error": float(phase_err / gaits[k][1]), "half_period": Tk})
    for k in range(1, len(gaits)):
        after = [s for s in run.steps if s["gait"] == k]
        run.basin.append(bool(after) and after[-1]["distance"] < tol)
    last = [s["distance"] for s in run.steps if s["gait"] == len(gaits) - 1]
    run.decay = [b / a for a, b in zip(last, last[1:]) if a > 0]
    _check_run(run, traj, g0.robot, ctrl, g0.friction)
    run.trajectory = traj
    return run


def _check_run(run: GymnastSwitchRun, traj, robot, ctrl, friction: float, samples: int = 40):
    """The physical checks of :class:`GymnastSwitchRun` along every segment of ``traj`` (``samples`` points
    per second, and both ends): ground reaction by Newton-Euler (2.23) under the controller's torques, and
    every impact impulse (2.19) inside the cone too."""
    planned = set(SEQUENCE) | set(SEQUENCE_OTHER)
    run.unplanned_events = [f"{ev.transition} at t={ev.t:.4f}" for ev in traj.events if ev.transition not in planned]
    run.events_as_planned = not run.unplanned_events and bool(traj.events)
    run.friction = float(friction)
    ratio, normal, peak = 0.0, np.inf, 0.0
    for ev in traj.events:
        for lam in (ev.impulse or {}).values():
            lt, ln = float(np.real(lam[0])), float(np.real(lam[1]))
            if lt or ln:
                ratio = max(ratio, abs(lt) / ln if ln > 0 else np.inf)
    for seg in traj.segments:
        if seg.t_end <= seg.t_start:
            continue
        dyn = robot.dynamics(seg.mode)
        n = robot.n
        for t in np.linspace(seg.t_start, seg.t_end, max(3, int(samples * (seg.t_end - seg.t_start)) + 2)):
            x = seg(t)
            u = np.asarray(ctrl(t, x, seg.mode), float)
            peak = max(peak, float(np.max(np.abs(u))))
            Rx, Ry, _ = (float(np.real(v)) for v in dyn.wrench(x[:n], x[n:], u))
            normal = min(normal, Ry)
            ratio = max(ratio, abs(Rx) / Ry if Ry > 0 else np.inf)
    run.max_friction_ratio, run.min_normal_force, run.peak_torque = ratio, normal, peak


def feasible_plan(A: float, omega: float, B: float = 0.4, **params):
    """The plan of a gait in :data:`FEASIBLE_GAITS` re-solved by Newton from its stored p_out, with every check
    of :func:`~leggedhybrid.studies.gymnast.plan_walking`; a ValueError naming the known gaits otherwise."""
    from .gymnast import plan_walking
    key = (round(float(A), 10), round(float(omega), 10))
    if float(B) != 0.4 or key not in FEASIBLE_GAITS:
        raise ValueError(f"(A, omega, B) = ({A:g}, {omega:g}, {B:g}) is not a known feasible gait of our model; "
                         f"known (B = 0.4): {sorted(FEASIBLE_GAITS)}")
    pl = plan_walking(A, omega, B, p0=FEASIBLE_GAITS[key], jacobian_method="none", planned=False, marches=0,
                      **params)
    if not (pl.success and pl.feasible):
        raise RuntimeError(f"the stored gait ({A:g}, {omega:g}) no longer solves or is infeasible: {pl.message}")
    return pl


def check_schedule(schedule) -> list:
    """``schedule`` as a list of (A, omega), every gait one of :data:`FEASIBLE_GAITS` and at least two of them;
    a ValueError naming the known gaits otherwise (checked before any plan is solved)."""
    gaits = [tuple(map(float, g)) for g in schedule]
    if len(gaits) < 2:
        raise ValueError(f"schedule must hold at least two gaits (A, omega), got {len(gaits)}")
    for A, w in gaits:
        if (round(A, 10), round(w, 10)) not in FEASIBLE_GAITS:
            raise ValueError(f"schedule: ({A:g}, {w:g}) is not a known feasible gait of our model; "
                             f"known: {sorted(FEASIBLE_GAITS)}")
    return gaits


def switching_study(schedule=SCHEDULE, *, extra: float = 16.0, tol: float = 1e-3, half_periods=None,
                    **params) -> GymnastSwitchRun:
    """Fig. 4.15 for our model: plan every gait of ``schedule`` (:func:`feasible_plan`, checked before the run
    starts), switch with the thesis's rule and times (:func:`switch_schedule`) and simulate ``extra`` seconds
    after the last switch."""
    gaits = check_schedule(schedule)                  # all inputs known before any Newton solve
    if not (np.isfinite(extra) and extra > 0):
        raise ValueError(f"extra must be a positive time in seconds, got {extra!r}")
    plans = {g: feasible_plan(*g, **params) for g in dict.fromkeys(gaits)}
    times = switch_schedule(gaits, 0.0, half_periods)
    return simulate_switching([plans[g] for g in gaits], times, extra=extra, tol=tol, **params)


def switching_figure(run: GymnastSwitchRun, *, dt: float = 0.4, before: float = 1.5, after: float = 3.0):
    """Fig. 4.15: snapshot series of the run from ``before`` seconds ahead of the first switch to ``after``
    seconds past the last (left), the gaits in the (A, omega) plane (middle) and the distance to the target
    cycle per step with the switches marked (right)."""
    import matplotlib.pyplot as plt

    from .. import viz
    from ..hybrid.trajectory import HybridTrajectory
    from .gymnast import GymnastWalking
    robot = GymnastWalking(*run.gaits[0]).robot
    traj = run.trajectory
    a, b = run.times[1] - before, run.times[-1] + after
    segs = [sg for sg in traj.segments if sg.t_end > a and sg.t_start < b]
    window = HybridTrajectory(segs, [e for e in traj.events if a <= e.t <= b], traj.status, segs[-1].t_end,
                              segs[-1](segs[-1].t_end), segs[-1].mode)
    fig = plt.figure(figsize=(13, 4.4), layout="constrained")
    gs = fig.add_gridspec(1, 3, width_ratios=[2.4, 1, 1.2])
    ax = fig.add_subplot(gs[0])
    viz.snapshot_series(robot, window, dt=dt, ax=ax, legend=False)
    ax.set_title(f"switching run, {len(run.gaits) - 1} switch(es) at t = "
                 + ", ".join(f"{t:.2f}" for t in run.times[1:]) + " s")
    ax2 = fig.add_subplot(gs[1])
    known = np.array(sorted(FEASIBLE_GAITS))
    ax2.plot(known[:, 1], known[:, 0], "o", ms=4, color="0.6", label="feasible gaits (our model)")
    used = np.array(run.gaits)
    ax2.plot(used[:, 1], used[:, 0], "o", ms=11, mfc="none", mec="C0", mew=1.6, label="in the run")
    th = np.array(THESIS_SCHEDULE)
    ax2.plot(th[:, 1], th[:, 0], "s", ms=7, mfc="none", mec="C3", label="thesis S1-S3 (infeasible here)")
    ax2.set_xlabel(r"$\omega$ [rad/s]")
    ax2.set_ylabel(r"$A$ [rad]")
    ax2.legend(fontsize="small")
    ax3 = fig.add_subplot(gs[2])
    t = [s["t"] for s in run.steps]
    ax3.semilogy(t, [max(s["distance"], 1e-16) for s in run.steps], "o-", ms=4)
    for ts in run.times[1:]:
        ax3.axvline(ts, color="0.5", ls=":", lw=1)
    ax3.set_xlabel(r"$t$ [s]")
    ax3.set_ylabel(r"$\max|z - z^*_k|$ at the section")
    ax3.set_title("distance to the gait in force")
    return fig, (ax, ax2, ax3)
