"""Cost of the contact models (Sobotka 2.4.3): the same passive compass-gait walk under each.

From the rigid cycle's post-impact state on the slope 0.0525, ``--steps`` steps (default 2) with

* the rigid hybrid model (``lh.simulate``, events per mode, impacts (2.19)) — the baseline;
* the event-based complementarity model (the modes' charts between events, LCPs at events, HiGHS);
* compliant ground at k3 = 1e7 N/m (the stiffness at which the period is within 1e-3 of the rigid
  cycle, docs/contact_models.md), Radau, rtol 1e-8, and the same on its former path (scipy's num_jac
  in the flight coordinates: ``jacobian="numeric", anchored=False``), with the ratio of the two;
* Stewart-Trinkle time-stepping at h = 1e-3 s (first order; state error ~9e-3 before the exchange)
  and, with ``--full``, at h = 5e-4 s and compliant ground at k3 = 1e6, and the SemiQuad's first
  half step (gait 2-energy-short under its virtual-constraint controller) rigid, compliant, time-stepping.

Each run's CPU time (``time.process_time``) and wall time, and their ratios to the rigid walk run in
the same process (the rigid walk is repeated ``--repeat`` times, its median taken). The machine may be
shared: the CPU-time ratio is the one to quote.

    python benchmarks/bench_contact.py [--steps N] [--full] [--repeat N]
    python benchmarks/bench_contact.py --paths 1e6,1e7,1e8     # compliant: former path against the new
"""
from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

SLOPE = 0.0525


def _timed(fn):
    c, w = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.process_time() - c, time.perf_counter() - w


def _after(steps):
    """stop(event) after ``steps`` swing-foot contacts (the event-based model's steps)."""
    from leggedhybrid.contact.walk import _is_step
    count, last = [0], ["foot1"]

    def stop(ev):
        count[0] += _is_step(ev, last)
        return count[0] >= steps
    return stop


def semiquad(repeat: int = 3):
    """One half step of the SemiQuad gait 2-energy-short (phases 1-2, VHC) rigid vs alternative models."""
    import leggedhybrid as lh
    from leggedhybrid.contact import CompliantGround, TimeStepping
    from leggedhybrid.contact.gaits import semiquad_step_slip
    from leggedhybrid.studies import semiquad as sq
    r = sq._robot()
    g = sq.gait_by_name("2-energy-short")
    sol = sq.nominal(g, r)
    system = sq.gait_system(r, sq.vhc_controller(sol, r), impact_law=g.touchdown)
    x0 = sq.initial_state(sol)
    cpu = []
    for _ in range(repeat):
        _, c, _ = _timed(lambda: lh.simulate(system, x0, (0, 1.0), "phase1", stop_after={"touchdown23": 1},
                                             rtol=1e-8, atol=1e-10))
        cpu.append(c)
    rc = float(np.median(cpu))
    print("SemiQuad 2-energy-short, the first half step (lift and place the front leg, VHC, mu = 0.8):")
    print(f"  {'rigid hybrid (median of %d)' % repeat:<36s} {rc:9.3f} s CPU")
    for label, model in (("compliant k3=1e6", CompliantGround.for_robot(r, 1e6, mu=0.8)),
                         ("time-stepping h=1e-3", TimeStepping(1e-3, mu=0.8))):
        res = semiquad_step_slip(g, model)
        print(f"  {label:<36s} {res.cpu_time:9.3f} s CPU {res.cpu_time / rc:8.1f}x  slip {res.slip:.1e} m", flush=True)


def compliant_paths(stiffnesses, steps: int = 2):
    """Compliant ground's former path (scipy's num_jac in the flight coordinates), the analytic Jacobian
    alone, and the new path (analytic Jacobian, anchored chart) in one process: CPU time, integrator
    steps, and the largest difference of the swing-foot touchdowns (time, state) from the former path."""
    from leggedhybrid.contact import CompliantGround
    from leggedhybrid.contact.walk import step_events, walk_run
    from leggedhybrid.models.compass_gait import compass_gait
    from leggedhybrid.studies import passive_gait
    robot = compass_gait(slope=SLOPE)
    g = passive_gait(slope=SLOPE)
    x0 = robot.stance_state(*g.z)
    walk_run(robot, CompliantGround.for_robot(robot, 1e5), x0, 1, g.step_period)     # warm up
    paths = (("former (num_jac, flight coordinates)", dict(jacobian="numeric", anchored=False)),
             ("analytic Jacobian, flight coordinates", dict(anchored=False)),
             ("new (analytic Jacobian, anchored)", {}))
    print(f"compliant ground, passive compass gait, {steps} steps from the rigid fixed point")
    for k3 in stiffnesses:
        first = None
        for label, kw in paths:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)     # num_jac's factor on the accumulator columns
                run, c, _ = _timed(lambda: walk_run(robot, CompliantGround.for_robot(robot, k3, **kw), x0, steps,
                                                    g.step_period))
            td = step_events(run.events)
            line = f"  k3={k3:.0e} {label:<38s} {c:8.2f} s CPU {len(run.t):6d} steps {run.status}, {len(td)} touchdowns"
            if first is None:
                first = (c, td)
            else:
                dt = max(abs(a.t - b.t) for a, b in zip(td, first[1]))
                dx = max(float(np.max(np.abs(a.x - b.x))) for a, b in zip(td, first[1]))
                line += f"  former/this {first[0] / c:5.2f}  touchdowns differ by {dt:.1e} s, state {dx:.1e}"
            print(line, flush=True)


def main(quick: bool = True, steps: int = 2, repeat: int = 5):
    from leggedhybrid.contact import CompliantGround, EventLCP, TimeStepping, simulate_event_lcp
    from leggedhybrid.contact.walk import step_events, rigid_walk, walk_run
    from leggedhybrid.models.compass_gait import compass_gait
    from leggedhybrid.studies import passive_gait

    robot = compass_gait(slope=SLOPE)
    g = passive_gait(slope=SLOPE)
    x0 = robot.stance_state(*g.z)
    rigid_walk(robot, x0, steps, g.step_period)               # warm up (generated code, caches)
    rc, rw = [], []
    for _ in range(repeat):
        traj, c, w = _timed(lambda: rigid_walk(robot, x0, steps, g.step_period))
        rc.append(c)
        rw.append(w)
    rc, rw = float(np.median(rc)), float(np.median(rw))
    print(f"contact models (Sobotka 2.4.3): passive compass gait, slope {SLOPE}, {steps} steps "
          f"({steps * g.step_period:.3f} s of walking) from the rigid fixed point")
    print(f"  {'model':<36s} {'CPU [s]':>9s} {'wall [s]':>9s} {'CPU/rigid':>10s} {'wall/rigid':>10s}  status")
    print(f"  {'rigid hybrid (median of %d)' % repeat:<36s} {rc:9.3f} {rw:9.3f} {1.0:10.1f} {1.0:10.1f}  "
          f"{traj.status}, {len(traj.events)} impacts")
    models = [("event-based LCP (DOP853, HiGHS)", EventLCP()),
              ("compliant k3=1e7 (Radau)", CompliantGround.for_robot(robot, 1e7)),
              ("compliant k3=1e7, former path", CompliantGround.for_robot(robot, 1e7, jacobian="numeric",
                                                                         anchored=False)),
              ("time-stepping h=1e-3 (Clarabel)", TimeStepping(1e-3))]
    if not quick:
        models = [("compliant k3=1e6 (Radau)", CompliantGround.for_robot(robot, 1e6)), *models,
                  ("time-stepping h=5e-4 (Clarabel)", TimeStepping(5e-4))]
    cpu = {}
    for label, model in models:
        if isinstance(model, EventLCP):
            run, c, w = _timed(lambda: simulate_event_lcp(robot, x0, (0, steps * g.step_period * 1.1), model,
                                                          contacts=("foot1",), stop=_after(steps)))
        else:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)   # the former path's num_jac on the accumulators
                run, c, w = _timed(lambda: walk_run(robot, model, x0, steps, g.step_period))
        made = len(step_events(run.events))
        cpu[label] = c
        print(f"  {label:<36s} {c:9.3f} {w:9.3f} {c / rc:10.1f} {w / rw:10.1f}  {run.status}, {made} steps, "
              f"t_end {run.final_time:.3f} s", flush=True)
    old, new = cpu["compliant k3=1e7, former path"], cpu["compliant k3=1e7 (Radau)"]
    print(f"  compliant k3=1e7: the former path (num_jac, flight coordinates) costs {old / new:.1f}x the "
          f"analytic Jacobian in the anchored chart (same process)")
    if not quick:
        print()
        semiquad()


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--full", action="store_true", help="also compliant 1e6 and time-stepping h = 5e-4")
    ap.add_argument("--paths", help="stiffnesses (comma-separated): compliant former path against the new one")
    a = ap.parse_args()
    if a.paths:
        compliant_paths([float(v) for v in a.paths.split(",")], steps=a.steps)
    else:
        main(quick=not a.full, steps=a.steps, repeat=a.repeat)
