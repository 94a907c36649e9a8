"""The engine's fast paths against the previous ones, side by side (docs/engine.md).

Prints, for the compass gait of Sobotka 2.3.1 and 3.3:

* the generated chart dynamics of both stance modes against the KKT solve (2.15):
  largest difference in q'' and in the contact forces at random states;
* one passive step at slope 0.0525 rad with the fused right-hand side and with the KKT path:
  time per step and the difference in the post-impact state; and with the compiled
  integrator (``integrator="jit"``, numba) when numba is installed;
* one planned gait (A, omega) = (0.4, 4): collocation + one Newton step on the Poincaré map
  against collocation + shooting + a separate DP (the previous pipeline): time, max |lambda|
  and the largest difference in the planned parameters;
* the generated file of a mode, to read.

    MPLBACKEND=Agg python examples/engine_speed.py
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import leggedhybrid as lh
from leggedhybrid.baseline import baseline
from leggedhybrid.mechanics import codegen
from leggedhybrid.studies import plan_gait


def chart_dynamics():
    robot = lh.models.compass_gait(slope=0.0525)
    rng = np.random.default_rng(0)
    for mode in ("stance_ref", "stance_other"):
        dyn, chart = robot.dynamics(mode), robot.chart(mode)
        worst = [0.0, 0.0]
        for _ in range(20):
            x = chart.to_full(rng.uniform(-0.6, 0.6, 2 * chart.n))
            q, qd = x[:robot.n], x[robot.n:]
            fast, kkt = dyn._coded_affine(q, qd), dyn._kkt(q, qd)
            worst[0] = max(worst[0], float(np.max(np.abs(fast.a - kkt.a))))
            worst[1] = max(worst[1], float(np.max(np.abs(fast.lam_a - kkt.lam_a))))
        print(f"  {chart!r}: generated vs KKT, max |d q''| = {worst[0]:.1e}, max |d lambda| = {worst[1]:.1e}")


def passive_step(repeat: int = 10):
    z = np.array([2.59904342, -1.09286681, 0.71673222])
    out = {}
    for old in (False, True):
        if old:
            with baseline():
                robot = lh.models.compass_gait(slope=0.0525)
        else:
            robot = lh.models.compass_gait(slope=0.0525)
        system = robot.hybrid_system()
        x0 = robot.stance_state(*z)
        run = lambda: lh.simulate(system, x0, (0, 10), "stance_ref",  # noqa: E731
                                  stop_after={"touchdown:foot2@stance_ref": 1}, rtol=1e-10, atol=1e-12)
        traj = run()
        t = time.perf_counter()
        for _ in range(repeat):
            run()
        out[old] = ((time.perf_counter() - t) / repeat, traj.events[-1].x_plus)
    (t_new, x_new), (t_old, x_old) = out[False], out[True]
    print(f"  passive step: {t_new * 1e3:.2f} ms (generated) vs {t_old * 1e3:.2f} ms (KKT), "
          f"ratio {t_old / t_new:.2f}x; max |d x+| = {np.max(np.abs(x_new - x_old)):.1e}")
    from leggedhybrid.mechanics import jit
    if not jit.available():
        print("  compiled integrator: numba is not installed (pip install 'leggedhybrid[jit]')")
        return
    robot = lh.models.compass_gait(slope=0.0525)
    system = robot.hybrid_system()
    x0 = robot.stance_state(*z)
    run = lambda: lh.simulate(system, x0, (0, 10), "stance_ref", integrator="jit",  # noqa: E731
                              stop_after={"touchdown:foot2@stance_ref": 1}, rtol=1e-10, atol=1e-12)
    t = time.perf_counter()
    traj = run()
    t_compile = time.perf_counter() - t
    t = time.perf_counter()
    for _ in range(repeat):
        run()
    t_jit = (time.perf_counter() - t) / repeat
    print(f"  passive step, integrator='jit': {t_jit * 1e3:.2f} ms (compiled once in {t_compile:.1f} s), "
          f"{t_new / t_jit:.1f}x the generated scipy path; max |d x+| against it "
          f"{np.max(np.abs(traj.events[-1].x_plus - x_new)):.1e}; segments {[s.integrator for s in traj.segments]}")


def planned_gait():
    t = time.perf_counter()
    new = plan_gait(0.4, 4.0)
    t_new = time.perf_counter() - t
    with baseline():
        t = time.perf_counter()
        old = plan_gait(0.4, 4.0)
        t_old = time.perf_counter() - t
    dp = max(abs(new.params[k] - old.params[k]) for k in new.params)
    print(f"  plan (0.4, 4): {t_new:.2f} s ({new.motion.method}) vs {t_old:.2f} s ({old.motion.method}), "
          f"ratio {t_old / t_new:.2f}x")
    print(f"    max |lambda| {new.max_abs_eigenvalue:.10f} vs {old.max_abs_eigenvalue:.10f} (thesis 0.2606); "
          f"max |d p| = {dp:.1e}; residual |P(z*) - z*| {new.residual:.1e}")


def generated_file():
    files = sorted(codegen.cache_dir().glob("compass_gait-mode-2-*.py"))
    if files:
        lines = files[0].read_text().splitlines()
        print(f"  {files[0]} ({len(lines)} lines), its fused right-hand side ends with:")
        rhs = [i for i, s in enumerate(lines) if s.strip().startswith("def rhs(")][0]
        end = next(i for i in range(rhs, len(lines)) if lines[i].strip().startswith("return"))
        print("    " + lines[end].strip())


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    print("compass gait (Sobotka 2.3.1, 3.3): the engine's paths against the previous ones")
    chart_dynamics()
    passive_step()
    planned_gait()
    generated_file()
