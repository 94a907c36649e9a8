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
* :func:`floor_study` -- 10.3: the floor lowered or raised where the swing leg lands (a step under the
  landing foot; the next steps on the new level);
* :func:`basin` -- the region of (delta theta, delta theta') that converges, on a grid.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from . import semiquad as sq
from .semiquad_hzd import full_system
from .semiquad_transverse import CONTROLLERS, gain, transverse_gait

__all__ = ["Loop", "closed_loop", "Run", "run", "theta_dot_margin", "deviation_study", "floor_study", "basin",
           "THESIS_DEVIATIONS", "FLOOR_CHANGES"]

#: 10.2.2-10.2.4: configuration (theta, q2..q5), velocities (q2', q3') and all coordinates at once
THESIS_DEVIATIONS = {
    "theta+0.05": {0: 0.05}, "theta-0.05": {0: -0.05},
    "q2+0.05": {1: 0.05}, "q3-0.05": {2: -0.05}, "q4+0.05": {3: 0.05}, "q5-0.05": {4: -0.05},
    "q2'=q3'-0.05": {6: -0.05, 7: -0.05}, "q2'=q3'-0.1": {6: -0.1, 7: -0.1}, "q2'=q3'-0.15": {6: -0.15, 7: -0.15},
    "all (delta_tot)": dict(enumerate([0.1, -0.1, 0.05, -0.12, 0.105, 0.08, 0.05, 0.05, -0.2, -0.2])),
}
#: 10.3: floor height where the swing leg lands [m] (negative: lowered)
FLOOR_CHANGES = (-0.05, -0.01, 0.005, 0.01)
#: tolerances of the studies' runs: the stabilised loops are stiff (gains grow where theta' -> 0), and at
#: rtol 1e-8 a cycle costs a third of rtol 1e-10 with section errors equal to 1e-6 (2-energy-medium, delta 0.05)
RTOL, ATOL = 1e-8, 1e-10


@dataclass
class Loop:
    """A closed loop of one gait: the full model's hybrid system under a controller, and its nominal cycle."""

    gait: object
    controller: str
    system: object
    nominal: object
    law: object
    info: dict = field(default_factory=dict)


def closed_loop(gait, controller: str = "riccati", *, limit: float = 40.0, robot=None) -> Loop:
    """The full model of ``gait`` under ``controller`` (:data:`~leggedhybrid.studies.semiquad_transverse.CONTROLLERS`;
    "none" is the tracker Kp = 400, Kd = 40), saturated at ``limit``."""
    from ..transverse import TransverseController
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    robot = robot or sq._robot()
    if controller == "none":
        system, sol = full_system(gait, robot=robot, torque_limit=limit)
        return Loop(gait, controller, system, sol, system.controller)
    T = transverse_gait(gait, robot)
    G, _ = gain(T, controller)
    law = TransverseController(T, G, limit=limit)
    system, sol = full_system(gait, law, robot=robot)
    return Loop(gait, controller, system, sol, law, dict(G.info))


@dataclass
class Run:
    """One perturbed run: what was perturbed, how it ended, the section errors per cycle."""

    label: str
    offsets: dict
    status: str
    message: str
    cycles_completed: int
    section_errors: list
    survived: bool
    peak_torque: float

    def to_json(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _simulate(loop, x0, cycles, system=None, stop=None):
    from ..hybrid import simulate
    system = system or loop.system
    T = loop.nominal.T
    return simulate(system, x0, (0.0, 3.0 * cycles * T + 1.0), "phase1", stop_after=stop or {"touchdown41": int(cycles)},
                    max_events=12 * cycles + 4, rtol=RTOL, atol=ATOL)


def _peak(loop, trajs):
    peak = 0.0
    for traj in trajs:
        for s in traj.segments:
            for j in range(0, s.x.shape[1], max(1, s.x.shape[1] // 30)):
                peak = max(peak, float(np.max(np.abs(loop.law(s.t[j], np.real(s.x[:, j]), s.mode)))))
    return peak


def run(loop: Loop, offsets=None, *, cycles: int = 10, tol: float = 1e-2, label: str = "") -> Run:
    """The loop from the gait's start plus ``offsets`` ({state index: offset}, indices 0..9 of
    (theta, q2..q5, theta', q2'..q5'))."""
    if not isinstance(cycles, (int, np.integer)) or cycles < 1:
        raise ValueError(f"cycles must be a positive integer, got {cycles!r}")
    offsets = {int(k): float(v) for k, v in (offsets or {}).items()}
    if any(not 0 <= k < 10 for k in offsets):
        raise ValueError(f"offsets must index the 10 states 0..9, got {sorted(offsets)}")
    x_star = sq.initial_state(loop.nominal)
    x0 = x_star.copy()
    for k, v in offsets.items():
        x0[k] += v
    traj = _simulate(loop, x0, cycles)
    return _result(loop, traj, [traj], x_star, cycles, tol, label, offsets)


def _result(loop, traj, trajs, x_star, cycles, tol, label, offsets):
    sec = [e for e in traj.events if e.transition == "touchdown41"]
    errs = [float(np.max(np.abs(e.x_plus - x_star))) for e in sec]
    ok = len(sec) >= cycles and bool(errs) and errs[-1] < tol
    return Run(label, offsets, traj.status, traj.message, len(sec), errs, bool(ok), _peak(loop, trajs))


def theta_dot_margin(loop: Loop, sign: int = +1, *, hi: float = 0.6, tol_delta: float = 0.005, cycles: int = 10,
                     tol: float = 1e-2) -> dict:
    """Bisection for the largest |delta| on theta_0' (direction ``sign``) that survives (10.2.1); the runs are kept."""
    if sign not in (-1, 1):
        raise ValueError(f"sign must be +1 or -1, got {sign!r}")
    runs = []
    lo = 0.0
    r = run(loop, {5: sign * hi}, cycles=cycles, tol=tol, label=f"delta={sign * hi:g}")
    runs.append(r)
    if r.survived:
        return {"delta_max": sign * hi, "bracketed": False, "runs": runs}
    while hi - lo > tol_delta:
        mid = (lo + hi) / 2
        r = run(loop, {5: sign * mid}, cycles=cycles, tol=tol, label=f"delta={sign * mid:g}")
        runs.append(r)
        lo, hi = (mid, hi) if r.survived else (lo, mid)
    return {"delta_max": sign * lo, "bracketed": True, "first_failure": sign * hi, "runs": runs}


def deviation_study(loop: Loop, deviations=None, *, cycles: int = 10, tol: float = 1e-2) -> list:
    """One run per named deviation (default :data:`THESIS_DEVIATIONS`, 10.2.2-10.2.4)."""
    deviations = THESIS_DEVIATIONS if deviations is None else deviations
    return [run(loop, offs, cycles=cycles, tol=tol, label=name) for name, offs in deviations.items()]


def floor_study(loop: Loop, changes=FLOOR_CHANGES, *, cycles: int = 10, tol: float = 1e-2) -> list:
    """10.3: the floor ``dh`` [m] higher (negative: lower) where the swing leg first lands (the 2-3
    touchdown); the robot walks on at the new level. The first touchdown's guards (and the fall check
    until then) see the step; the impact law is that of flat ground (it depends on the configuration and
    velocities only)."""
    x_star = sq.initial_state(loop.nominal)
    out = []
    for dh in changes:
        dh = float(dh)
        trs = []
        base, _ = full_system(loop.gait, loop.law, landing_tolerance=abs(dh) + 1e-6)
        for tr in base.transitions:
            if tr.name in ("touchdown23", "early23") or tr.kind == "fall":
                g = tr.guard
                shift = -dh if tr.kind != "fall" else -min(dh, 0.0)
                trs.append(replace(tr, guard=(lambda t, x, u, g=g, s=shift: g(t, x, u) + s)))
            else:
                trs.append(tr)
        from ..hybrid import HybridSystem
        stepped = HybridSystem(list(base.modes.values()), trs, base.controller, base.n_inputs,
                               base.state_names, base.name + f" (floor {dh:+g} m)")
        first = _simulate(loop, x_star, 1, stepped, stop={"touchdown23": 1})
        if first.status != "stopped":
            out.append(_result(loop, first, [first], x_star, cycles, tol, f"floor {dh:+g} m", {}))
            continue
        ev = first.events[-1]
        rest = _simulate_from(loop, ev.x_plus, ev.target, cycles)
        r = _result(loop, rest, [first, rest], x_star, cycles, tol, f"floor {dh:+g} m", {})
        r.offsets = {"floor": dh}
        out.append(r)
    return out


def _simulate_from(loop, x, mode, cycles):
    from ..hybrid import simulate
    T = loop.nominal.T
    return simulate(loop.system, x, (0.0, 3.0 * cycles * T + 1.0), mode, stop_after={"touchdown41": int(cycles)},
                    max_events=12 * cycles + 4, rtol=RTOL, atol=ATOL)


def basin(loop: Loop, d_theta, d_theta_dot, *, cycles: int = 6, tol: float = 1e-2, executor=None,
          progress: bool = True) -> dict:
    """Which starts (theta + d_theta, theta' + d_theta_dot) converge, on the grid of both arrays."""
    from ..analysis.sweep import run_tasks
    d_theta, d_theta_dot = np.asarray(d_theta, float), np.asarray(d_theta_dot, float)
    items = [(loop, {0: a, 5: b}, cycles, tol) for b in d_theta_dot for a in d_theta]
    runs = run_tasks(_basin_one, items, executor=executor, progress=progress, desc="basin")
    ok = np.array([r.survived for r in runs]).reshape(d_theta_dot.size, d_theta.size)
    return {"d_theta": d_theta, "d_theta_dot": d_theta_dot, "survived": ok, "runs": runs}


def _basin_one(item):
    loop, offs, cycles, tol = item
    return run(loop, offs, cycles=cycles, tol=tol)
