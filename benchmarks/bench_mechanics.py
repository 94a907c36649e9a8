"""Generated code (cse, whole matrices per call, disk cache) against plain sympy.lambdify.

Every measurement is printed next to the same measurement for a baseline built
in the same process with ``sympy.lambdify`` (no cse, one lambdified function per
matrix, nothing cached), as a ratio baseline / ours (> 1: ours is faster).

    python benchmarks/bench_mechanics.py [--repeat N]
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
import timeit

import numpy as np
import sympy as sp

import leggedhybrid as lh
from leggedhybrid.baseline import baseline
from leggedhybrid.mechanics import CompiledModel, codegen, compile_model
from leggedhybrid.mechanics.lagrange import derive_christoffel


def lambdify_namespace(model):
    """The plain pipeline: derive, then lambdify every function without cse."""
    eom = derive_christoffel(model)
    q, qd, qdd, p = model.coordinates, model.velocities, model.accelerations, model.parameter_symbols
    names = list(model.points)
    J = sp.Matrix.vstack(*[model.point_jacobian(k) for k in names])
    Jd = sp.Matrix.vstack(*[model.point_bias(k) for k in names])
    P = sp.Matrix([[model.points[k][0], model.points[k][1]] for k in names])
    syms = {"q": q, "qd": qd, "qdd": qdd, "p": p}
    exprs = {"M": (("q", "p"), eom.M), "h": (("q", "qd", "p"), eom.h), "C": (("q", "qd", "p"), eom.C),
             "G": (("q", "p"), eom.G), "B": (("p",), model.actuation), "D": (("q", "p"), model.damping_matrix()),
             "points": (("q", "p"), P),
             "point_jacobians": (("q", "p"), J), "point_bias": (("q", "qd", "p"), Jd)}
    ns = {}
    for name, (groups, e) in exprs.items():
        f = sp.lambdify([s for g in groups for s in syms[g]], e, "numpy", cse=False)
        shape = (e.shape[0],) if e.shape[1] == 1 and name not in ("B", "D") else e.shape
        ns[name] = (lambda f, shape: lambda *args: np.array(
            f(*[v for a in args for v in np.asarray(a)])).reshape(shape))(f, shape)
    ns["energy"] = lambda *a: np.zeros(2)
    ns["bodies"] = ns["points"]
    ns["wrench"] = lambda *a: np.zeros(3)
    ns["dynamics"] = lambda q, qd, p: (ns["M"](q, p), ns["h"](q, qd, p), ns["point_jacobians"](q, p),
                                       ns["point_bias"](q, qd, p))
    return ns


def ratio_line(label, ours, base, unit):
    print(f"  {label:<34s} ours {ours:10.3f} {unit:<3s} baseline {base:10.3f} {unit:<3s} ratio {base / ours:7.2f}x")


def main(repeat: int = 2000):
    robot = lh.models.compass_gait(slope=0.0525)
    model = robot.mechanical_model
    print("compass gait (Sobotka 2.3.1): generated code vs plain sympy.lambdify, same process")

    with tempfile.TemporaryDirectory() as tmp:
        os.environ["LEGGEDHYBRID_CACHE"] = tmp
        codegen._MEMO.clear()
        t = time.perf_counter()
        compile_model(model)
        cold = time.perf_counter() - t
        codegen._MEMO.clear()
        t = time.perf_counter()
        cm = compile_model(model)
        cached = time.perf_counter() - t
        assert cm.origin == "disk"
    t = time.perf_counter()
    ns = lambdify_namespace(model)
    base_build = time.perf_counter() - t
    ratio_line("cold build (derive x2 + cse + write)", cold, base_build, "s")
    ratio_line("cached build (signed file)", cached, base_build, "s")

    base = CompiledModel(model, ns, "lambdify", base_build)
    rng = np.random.default_rng(0)
    q, qd, p = rng.normal(size=4), rng.normal(size=4), robot.p
    for name, ours, theirs in [
        ("M(q)", lambda: cm.mass_matrix(q, p), lambda: base.mass_matrix(q, p)),
        ("M, h, J, Jdot qd (one call)", lambda: cm.dynamics(q, qd, p), lambda: base.dynamics(q, qd, p)),
    ]:
        a = timeit.timeit(ours, number=repeat) / repeat * 1e6
        b = timeit.timeit(theirs, number=repeat) / repeat * 1e6
        ratio_line(f"{name} per evaluation", a, b, "us")

    dyn_ours = robot.dynamics("stance_ref")
    # distinct states in turn, so no evaluation is a repeat of the one before
    states = [robot.stance_state(2.6 + 1e-3 * k, -1.09, 0.71) for k in range(16)]
    u0 = np.zeros(1)

    def each(dyn):
        for x in states:
            dyn.vector_field(x, u0)
    reps = max(1, repeat // len(states))
    a = timeit.timeit(lambda: each(dyn_ours), number=reps) / (reps * len(states)) * 1e6
    robot_base = lh.models.compass_gait(slope=0.0525)
    robot_base.compiled = base
    robot_base._dynamics = {}
    with baseline():            # the KKT solve per call on the lambdified functions, no generated mode code
        dyn_base = robot_base.dynamics("stance_ref")
        robot_base.dynamics("stance_other")
    b = timeit.timeit(lambda: each(dyn_base), number=reps) / (reps * len(states)) * 1e6
    ratio_line("stance vector field per evaluation", a, b, "us")

    z = np.array([2.59904342, -1.09286681, 0.71673222])
    rates = []
    for r in (robot, robot_base):
        sysm = r.hybrid_system()
        t = time.perf_counter()
        traj = lh.simulate(sysm, r.stance_state(*z), (0, 100), "stance_ref", stop_after={"touchdown:foot1@stance_other": 10},
                           max_events=100)
        steps = len(lh.models.CompassGait.exchanges(traj))
        rates.append(steps / (time.perf_counter() - t))
    print(f"  {'passive walking, steps per second':<34s} ours {rates[0]:10.1f} /s  baseline {rates[1]:10.1f} /s"
          f"  ratio {rates[0] / rates[1]:7.2f}x")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2000)
    main(ap.parse_args().repeat)
