"""Robustness of a stabilised SemiQuad gait (Hareide ch. 10), with the torque saturated at 40 N m.

Every study runs the full 10-state model under a controller of
:mod:`~leggedhybrid.studies.semiquad_transverse` from a perturbed start for ``cycles`` cycles and
records the section error max |x_k - x*| after every 4-1 touchdown. A run **survives** when it
completes all its cycles and its last section error is below ``tol`` (default 1e-2): it is back on
the gait. A fall or an unmodelled contact is a row with its status, never an exception.

* :func:`theta_dot_margin` -- 10.2.1: the largest positive and negative error on theta_0' that
  survives, by bisection (delta+max, delta-max);
* :func:`deviation_study` -- 10.2.2-10.2.4: named deviations of the configuration, the velocities,
  or all coordinates at once (Hareide's delta_tot);
* :func:`floor_study` -- 10.3: a step in the floor between where the front (swing) foot lifts and
  where it lands; the hind foot reaches the new level only cycles later;
* :func:`basin` -- the region of (delta theta, delta theta') that converges, on a grid.

Every run is simulated one cycle (or half cycle) at a time under a **budget**: a run ends with status
``"non_finite"`` when the state or the torque stops being finite (``scipy.integrate.solve_ivp`` never
returns from a right-hand side that is NaN at its first step: its step size becomes NaN and no test
on it ever fails), ``"evaluation_budget"`` after ``max_evaluations`` evaluations of the control law,
or ``"wall_time"`` after ``wall_time`` seconds; the cycles done before are kept.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from .. import io
from . import semiquad as sq
from .semiquad_hzd import full_system
from .semiquad_transverse import CONTROLLERS, gain, transverse_gait

__all__ = ["Loop", "closed_loop", "Run", "run", "theta_dot_margin", "deviation_study", "floor_study", "basin",
           "THESIS_DEVIATIONS", "HAREIDE_DEVIATIONS", "FLOOR_CHANGES", "EVALUATIONS_PER_CYCLE", "WALL_TIME"]

#: 10.2.2-10.2.4: configuration (theta, q2..q5), velocities (q2', q3') and all coordinates at once
THESIS_DEVIATIONS = {
    "theta+0.05": {0: 0.05}, "theta-0.05": {0: -0.05},
    "q2+0.05": {1: 0.05}, "q3-0.05": {2: -0.05}, "q4+0.05": {3: 0.05}, "q5-0.05": {4: -0.05},
    "q2'=q3'-0.05": {6: -0.05, 7: -0.05}, "q2'=q3'-0.1": {6: -0.1, 7: -0.1}, "q2'=q3'-0.15": {6: -0.15, 7: -0.15},
    "all (delta_tot)": dict(enumerate([0.1, -0.1, 0.05, -0.12, 0.105, 0.08, 0.05, 0.05, -0.2, -0.2])),
}
#: the configuration and velocity cases Hareide simulated in 10.2.2-10.2.3 as he states them: q2, q5 together
#: (d1, d2) = (0.01, 0.055), (0.02, 0.11), (0.04, 0.22) and reversed; theta, q3, q4 together; q4', q5' > 0.5
HAREIDE_DEVIATIONS = {
    "q2+0.01,q5+0.055": {1: 0.01, 4: 0.055}, "q2+0.02,q5+0.11": {1: 0.02, 4: 0.11},
    "q2+0.04,q5+0.22": {1: 0.04, 4: 0.22}, "q2-0.04,q5-0.22": {1: -0.04, 4: -0.22},
    "theta+0.2,q3-0.198,q4-0.16": {0: 0.2, 2: -0.198, 3: -0.16},
    "q4'=q5'+0.5": {8: 0.5, 9: 0.5}, "q4'=q5'-0.5": {8: -0.5, 9: -0.5},
}
#: 10.3: floor height where the swing leg lands [m] (negative: lowered)
FLOOR_CHANGES = (-0.05, -0.01, 0.005, 0.01)
#: tolerances of the studies' runs: the stabilised loops are stiff (gains grow where theta' -> 0), and at
#: rtol 1e-8 a cycle costs a third of rtol 1e-10 with section errors equal to 1e-6 (2-energy-medium, delta 0.05)
RTOL, ATOL = 1e-8, 1e-10
#: default budget of a run: control-law evaluations per cycle (a nominal cycle of 2-energy-medium takes about
#: 6e3 with the guards' evaluations), and seconds of wall time per run
EVALUATIONS_PER_CYCLE = 100_000
WALL_TIME = 600.0
#: the sections of a cycle: the 4-1 touchdown, or the same foot landing while phase 3 still runs
SECTIONS = ("touchdown41", "early41")
FRONT = ("touchdown23", "early23")


@dataclass
class Loop:
    """A closed loop of one gait: the full model's hybrid system under a controller, and its nominal cycle."""

    gait: object
    controller: str
    system: object
    nominal: object
    law: object
    info: dict = field(default_factory=dict)
    limit: float = 40.0


def closed_loop(gait, controller: str = "riccati", *, limit: float = 40.0, robot=None) -> Loop:
    """The full model of ``gait`` under ``controller`` (:data:`~leggedhybrid.studies.semiquad_transverse.CONTROLLERS`;
    "none" is the tracker Kp = 400, Kd = 40), saturated at ``limit``."""
    from ..transverse import TransverseController
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    robot = robot or sq._robot()
    if controller == "none":
        system, sol = full_system(gait, robot=robot, torque_limit=limit)
        return Loop(gait, controller, system, sol, system.controller, limit=limit)
    T = transverse_gait(gait, robot)
    G, _ = gain(T, controller)
    law = TransverseController(T, G, limit=limit)
    system, sol = full_system(gait, law, robot=robot)
    return Loop(gait, controller, system, sol, law, dict(G.info), limit=limit)


@io.register
@dataclass
class Run:
    """One perturbed run: what was perturbed, how it ended, the section errors per cycle.

    ``evaluations``: control-law evaluations used; ``wall_time`` [s]; ``landings``: (foot, x [m], level [m])
    of every touchdown in the world frame (floor study only); ``trace``: sampled t, x (N x 10), u (N x 4),
    phase (N,) when the run was recorded (not in :meth:`to_json`)."""

    label: str
    offsets: dict
    status: str
    message: str
    cycles_completed: int
    section_errors: list
    survived: bool
    peak_torque: float
    evaluations: int = 0
    wall_time: float = 0.0
    landings: list = field(default_factory=list)
    trace: dict | None = None

    def to_json(self) -> dict:
        return io.plain_fields(self, exclude=("trace",))


class _Halt(Exception):
    def __init__(self, status, message):
        super().__init__(message)
        self.status, self.message = status, message


class _Budgeted:
    """The loop's control law, ending the run (:class:`_Halt`) on a non-finite state or torque or a spent budget."""

    def __init__(self, law, max_evaluations, wall_time):
        self.law, self.max_evaluations = law, max_evaluations
        self.deadline = None if wall_time is None else time.perf_counter() + float(wall_time)
        self.wall_time, self.n = wall_time, 0

    def __call__(self, t, x, mode):
        self.n += 1
        if self.max_evaluations is not None and self.n > self.max_evaluations:
            raise _Halt("evaluation_budget", f"{self.max_evaluations} control-law evaluations spent at t={np.real(t):.6g} "
                                             f"in {mode}")
        if self.deadline is not None and self.n % 64 == 0 and time.perf_counter() > self.deadline:
            raise _Halt("wall_time", f"wall time {self.wall_time:g} s spent at t={np.real(t):.6g} in {mode}")
        if not (np.isfinite(t) and np.all(np.isfinite(x))):
            raise _Halt("non_finite", f"non-finite state at t={np.real(t):.6g} in {mode}")
        u = self.law(t, x, mode)
        if not np.all(np.isfinite(u)):
            raise _Halt("non_finite", f"non-finite torque at t={np.real(t):.6g} in {mode} (theta={np.real(x[0]):.4g}, "
                                      f"theta'={np.real(x[5]):.4g})")
        return u


def _guarded(system, law, transitions=None):
    from ..hybrid import HybridSystem
    return HybridSystem(list(system.modes.values()), system.transitions if transitions is None else transitions, law,
                        system.n_inputs, system.state_names, system.name)


def _leg(loop, system, x, t, mode, stop, budget):
    """One stretch of simulation until one of the ``stop`` transitions; ``(trajectory or None, halt or None)``."""
    from ..hybrid import simulate
    try:
        traj = simulate(system, x, (t, t + 3.0 * loop.nominal.T + 1.0), mode, stop_after={k: 1 for k in stop},
                        max_events=16, rtol=RTOL, atol=ATOL)
        return traj, None
    except _Halt as h:
        return None, h


def _budget(loop, cycles, max_evaluations, wall_time):
    n = EVALUATIONS_PER_CYCLE * cycles if max_evaluations is None else max_evaluations
    return _Budgeted(loop.law, n, WALL_TIME if wall_time is None else wall_time)


def _samples(loop, trajs, record):
    """Peak |u| and, with ``record``, the sampled trace (about 40 points per segment)."""
    ts, xs, us, ph = [], [], [], []
    for traj in trajs:
        for s in traj.segments:
            step = max(1, s.x.shape[1] // (40 if record else 30))
            idx = list(range(0, s.x.shape[1], step))
            if record and idx[-1] != s.x.shape[1] - 1:
                idx.append(s.x.shape[1] - 1)
            for j in idx:
                x = np.real(s.x[:, j])
                ts.append(float(np.real(s.t[j])))
                xs.append(x)
                us.append(np.asarray(loop.law(s.t[j], x, s.mode), float))
                ph.append(int(s.mode[-1]) if s.mode[-1].isdigit() else 0)
    peak = float(np.max(np.abs(us))) if us else 0.0
    trace = None
    if record:
        m = loop.system.n_inputs
        trace = {"t": np.array(ts, float), "x": np.array(xs, float).reshape(-1, 10),
                 "u": np.array(us, float).reshape(-1, m), "phase": np.array(ph, int)}
    return peak, trace


def _finish(loop, label, offsets, trajs, sections, halt, cycles, tol, budget, t_start, record, landings=()):
    x_star = sq.initial_state(loop.nominal)
    errs = [float(np.max(np.abs(np.real(x) - x_star))) for x in sections]
    if halt is not None:
        status, message = halt.status, halt.message
    elif trajs and trajs[-1].status != "stopped":
        status, message = trajs[-1].status, trajs[-1].message
    else:
        status, message = "stopped", f"{len(sections)} cycles"
    ok = halt is None and len(sections) >= cycles and bool(errs) and errs[-1] < tol and status == "stopped"
    peak, trace = _samples(loop, trajs, record)
    return Run(label, offsets, status, message, len(sections), errs, bool(ok), peak, budget.n,
               time.perf_counter() - t_start, list(landings), trace)


def _check(cycles, offsets):
    if not isinstance(cycles, (int, np.integer)) or cycles < 1:
        raise ValueError(f"cycles must be a positive integer, got {cycles!r}")
    offsets = {int(k): float(v) for k, v in (offsets or {}).items()}
    if any(not 0 <= k < 10 for k in offsets):
        raise ValueError(f"offsets must index the 10 states 0..9, got {sorted(offsets)}")
    return offsets


def run(loop: Loop, offsets=None, *, cycles: int = 10, tol: float = 1e-2, label: str = "",
        max_evaluations: int | None = None, wall_time: float | None = None, record: bool = False) -> Run:
    """The loop from the gait's start plus ``offsets`` ({state index: offset}, indices 0..9 of
    (theta, q2..q5, theta', q2'..q5')), one cycle at a time (the law depends on the state and the phase
    only, so this is the same motion as one long simulation). Budget: ``max_evaluations`` of the control
    law (default :data:`EVALUATIONS_PER_CYCLE` per cycle) and ``wall_time`` seconds (default
    :data:`WALL_TIME`); ``record`` keeps a sampled trace for figures."""
    offsets = _check(cycles, offsets)
    t_start = time.perf_counter()
    x = sq.initial_state(loop.nominal).copy()
    for k, v in offsets.items():
        x[k] += v
    budget = _budget(loop, cycles, max_evaluations, wall_time)
    system = _guarded(loop.system, budget)
    trajs, sections, halt, t, mode = [], [], None, 0.0, "phase1"
    while len(sections) < cycles:
        traj, halt = _leg(loop, system, x, t, mode, SECTIONS, budget)
        if halt is not None:
            break
        trajs.append(traj)
        if traj.status != "stopped":
            break
        ev = traj.events[-1]
        sections.append(ev.x_plus)
        x, t, mode = ev.x_plus, ev.t, ev.target
    return _finish(loop, label, offsets, trajs, sections, halt, cycles, tol, budget, t_start, record)


def theta_dot_margin(loop: Loop, sign: int = +1, *, hi: float = 0.6, tol_delta: float = 0.005, cycles: int = 10,
                     tol: float = 1e-2, **kw) -> dict:
    """Bisection for the largest |delta| on theta_0' (direction ``sign``) that survives (10.2.1); the runs are kept.
    ``kw`` goes to :func:`run` (budget, ``record``)."""
    if sign not in (-1, 1):
        raise ValueError(f"sign must be +1 or -1, got {sign!r}")
    runs = []
    lo = 0.0
    r = run(loop, {5: sign * hi}, cycles=cycles, tol=tol, label=f"delta={sign * hi:g}", **kw)
    runs.append(r)
    if r.survived:
        return {"delta_max": sign * hi, "bracketed": False, "runs": runs}
    while hi - lo > tol_delta:
        mid = (lo + hi) / 2
        r = run(loop, {5: sign * mid}, cycles=cycles, tol=tol, label=f"delta={sign * mid:g}", **kw)
        runs.append(r)
        lo, hi = (mid, hi) if r.survived else (lo, mid)
    return {"delta_max": sign * lo, "bracketed": True, "first_failure": sign * hi, "runs": runs}


# ------------------------------------------------------------------ parallel runs
_LOOPS: dict = {}


def _spec(loop):
    return (loop.gait, loop.controller, loop.limit)


def _remote(item):
    """In a worker: rebuild (once per process) the loop of ``spec`` and call ``fn(loop, *args, **kw)``."""
    (gait, controller, limit), fn, args, kw = item
    key = (getattr(gait, "name", id(gait)), controller, limit)
    if key not in _LOOPS:
        _LOOPS[key] = closed_loop(gait, controller, limit=limit)
    return fn(_LOOPS[key], *args, **kw)


def _map(loop, fn, argss, kw, executor, progress, desc):
    """``[fn(loop, *args, **kw) for args in argss]``; with an executor the loop is rebuilt in each worker
    (its hybrid system holds closures, which do not pickle)."""
    from ..analysis.sweep import run_tasks
    if executor is None:
        return run_tasks(lambda a: fn(loop, *a, **kw), list(argss), progress=progress, desc=desc)
    return run_tasks(_remote, [(_spec(loop), fn, tuple(a), kw) for a in argss], executor=executor,
                     progress=progress, desc=desc)


def _run_named(loop, name, offsets, **kw):
    return run(loop, offsets, label=name, **kw)


def deviation_study(loop: Loop, deviations=None, *, cycles: int = 10, tol: float = 1e-2, executor=None,
                    progress: bool = False, **kw) -> list:
    """One run per named deviation (default :data:`THESIS_DEVIATIONS`, 10.2.2-10.2.4), in order; with an
    ``executor`` (any :class:`concurrent.futures.Executor`) in parallel. ``kw`` goes to :func:`run`."""
    deviations = THESIS_DEVIATIONS if deviations is None else deviations
    return _map(loop, _run_named, list(deviations.items()), dict(cycles=cycles, tol=tol, **kw), executor, progress,
                "deviations")


# ------------------------------------------------------------------ 10.3 floor
def floor_edge(loop: Loop) -> float:
    """Where the default step of :func:`floor_study` lies [m, world frame of the first stance foot]: halfway
    between the front foot's start and its nominal landing (the gait's step length further)."""
    robot = sq._robot()
    return _foot_x(robot, sq.initial_state(loop.nominal)) + 0.5 * float(loop.gait.step_length)


def _foot_x(robot, x):
    ch = robot.chart("stance")
    P = robot.compiled.points(ch.positions(np.real(x[:5])), robot.p)
    return float(np.real(P[robot.compiled.point_index("swing_foot")][0]))


def floor_study(loop: Loop, changes=FLOOR_CHANGES, *, cycles: int = 12, tol: float = 1e-2, edge: float | None = None,
                executor=None, progress: bool = False, **kw) -> list:
    """10.3: a step in the floor, ``dh`` [m] higher (negative: lower) beyond ``edge`` (default
    :func:`floor_edge`: halfway along the front foot's first swing), so the swing foot lands off level 0
    on the first 2-3 touchdown, as in Hareide's Figs 35-38.

    The floor is a world-frame terrain: the robot's stance chart is relative to its stance foot, and the
    study follows the stance foot's world position and level from touchdown to touchdown; every touchdown
    guard is the swing foot's height above the floor under it. The hind foot lands behind the step for
    the first cycles (the feet stand on two levels, so x* cannot be reached, as Hareide remarks), and
    the section error can vanish only once both feet stand on the new level. A swing foot meeting the
    step's riser ends the run as ``unmodelled_contact``. The impact law is that of a level floor (it
    depends on the configuration and the velocities only); the fall check compares the fall points with
    the lower of the two levels. ``kw`` goes to the budget of :func:`run` (``max_evaluations``,
    ``wall_time``, ``record``)."""
    edge = floor_edge(loop) if edge is None else float(edge)
    return _map(loop, _floor_one, [(float(dh), edge) for dh in changes], dict(cycles=cycles, tol=tol, **kw),
                executor, progress, "floor")


def _floor_one(loop, dh, edge, *, cycles, tol, max_evaluations=None, wall_time=None, record=False):
    if not isinstance(cycles, (int, np.integer)) or cycles < 1:
        raise ValueError(f"cycles must be a positive integer, got {cycles!r}")
    t_start = time.perf_counter()
    robot = sq._robot()

    def level(xw):
        return dh if xw >= edge else 0.0

    budget = _budget(loop, cycles, max_evaluations, wall_time)
    maps = [robot.touchdown_map(s, loop.gait.touchdown) for s in (1, -1)]
    saved = [m.ground_tol for m in maps]
    trajs, sections, landings, halt = [], [], [], None
    x, t, mode = sq.initial_state(loop.nominal).copy(), 0.0, "phase1"
    stance_x, stance_level = 0.0, 0.0
    try:
        for m in maps:
            m.ground_tol = abs(dh) + 1e-6          # the landing foot may be off the stance foot's level
        while len(sections) < cycles and halt is None:
            for names, foot in ((FRONT, "front"), (SECTIONS, "hind")):
                system = _stepped(loop, budget, names, level, stance_x, stance_level, min(0.0, dh))
                traj, halt = _leg(loop, system, x, t, mode, names, budget)
                if halt is not None:
                    break
                trajs.append(traj)
                if traj.status != "stopped":
                    break
                ev = traj.events[-1]
                xw = stance_x + _foot_x(robot, ev.x_minus)
                h = stance_level + float(np.real(robot.height("swing_foot", robot.chart("stance").to_full(ev.x_minus))))
                landings.append((foot, xw, level(xw)))
                if abs(h - level(xw)) > 1e-5:
                    halt = _Halt("unmodelled_contact", f"the {foot} foot meets the step's riser at x={xw:.4f} m, "
                                                       f"{h:+.4f} m (floor {level(xw):+g} m beyond {edge:.4f} m)")
                    break
                stance_x, stance_level = xw, level(xw)
                x, t, mode = ev.x_plus, ev.t, ev.target
                if foot == "hind":
                    sections.append(ev.x_plus)
            else:
                continue
            break
    finally:
        for m, g in zip(maps, saved):
            m.ground_tol = g
    r = _finish(loop, f"floor {dh:+g} m", {"floor": dh, "edge": edge}, trajs, sections, halt, cycles, tol,
                budget, t_start, record, landings)
    return r


def _stepped(loop, law, names, level, stance_x, stance_level, lowest):
    """The loop's system with the touchdown guards ``names`` measured from the floor under the swing foot,
    and the fall guards from ``lowest`` (the lower level)."""
    robot = sq._robot()
    trs = []
    for tr in loop.system.transitions:
        g = tr.guard
        if tr.name in names:
            def guard(t, x, u, g=g):
                return g(t, x, u) - (level(stance_x + _foot_x(robot, x)) - stance_level)
            trs.append(replace(tr, guard=guard))
        elif tr.kind == "fall":
            trs.append(replace(tr, guard=(lambda t, x, u, g=g, s=stance_level - lowest: g(t, x, u) + s)))
        else:
            trs.append(tr)
    return _guarded(loop.system, law, trs)


# ------------------------------------------------------------------ basin
def basin(loop: Loop, d_theta, d_theta_dot, *, cycles: int = 6, tol: float = 1e-2, executor=None,
          progress: bool = True, **kw) -> dict:
    """Which starts (theta + d_theta, theta' + d_theta_dot) converge, on the grid of both arrays (rows:
    d_theta_dot, columns: d_theta). ``kw`` goes to :func:`run`."""
    d_theta, d_theta_dot = np.asarray(d_theta, float), np.asarray(d_theta_dot, float)
    argss = [(f"dtheta={a:+g}, dtheta'={b:+g}", {0: float(a), 5: float(b)}) for b in d_theta_dot for a in d_theta]
    runs = _map(loop, _run_named, argss, dict(cycles=cycles, tol=tol, **kw), executor, progress, "basin")
    ok = np.array([r.survived for r in runs]).reshape(d_theta_dot.size, d_theta.size)
    return {"d_theta": d_theta, "d_theta_dot": d_theta_dot, "survived": ok, "runs": runs}
