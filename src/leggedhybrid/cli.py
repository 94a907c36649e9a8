"""The ``leggedhybrid`` command: one subcommand per study of the theses.

    leggedhybrid demo [--out DIR]
    leggedhybrid compass-gait passive [--slope S] [--param NAME=VALUE ...] [--json]
    leggedhybrid compass-gait plan --A 0.4 --omega 4 [--json]
    leggedhybrid compass-gait stability-map --out DIR [--workers N]

``--json`` prints the headline numbers as one JSON object on stdout.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["main"]


def _param(text: str):
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"--param expects NAME=VALUE, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--param {name}: value must be a number, got {value!r}") from None


def _print(obj, as_json: bool, lines):
    if as_json:
        print(json.dumps(obj, indent=1))
    else:
        for line in lines:
            print(line)


def _fmt_eig(ev):
    return ", ".join(f"{v.real:+.6f}{v.imag:+.6f}j" if abs(v.imag) > 0 else f"{v.real:+.6f}" for v in ev)


# ------------------------------------------------------------------ commands
def cmd_passive(args) -> int:
    from .studies import passive_gait
    g = passive_gait(slope=args.slope, **dict(args.param or []))
    fp = g.fixed_point
    _print(g.to_json(), args.json, [
        f"passive compass gait on slope {args.slope:g} rad",
        f"  post-impact fixed point: alpha={fp['alpha']:.8f}  beta={fp['beta']:.8f}  "
        f"alpha_dot={fp['alpha_dot']:.8f}  beta_dot={fp['beta_dot']:.8f}",
        f"  step period {g.step_period:.6f} s, step length {g.step_length:.6f} m, speed {g.speed:.6f} m/s",
        f"  step-map eigenvalues: {_fmt_eig(g.eigenvalues)}   (max |lambda| = {g.max_abs_eigenvalue:.6f}, "
        f"{'stable' if g.stable else 'unstable'})",
    ])
    return 0


def cmd_plan(args) -> int:
    from .studies import plan_gait
    plan = plan_gait(args.A, args.omega, method=args.jacobian)
    if not plan.success:
        raise ValueError(f"no periodic step found for A={args.A}, omega={args.omega}: {plan.message}")
    d = plan.to_json()
    m = plan.metrics
    _print(d, args.json, [
        f"actuated compass gait, beta_d = pi + {args.A:g} cos({args.omega:g} t), K_P = 100, K_D = 10 sqrt 2",
        f"  t0 = {d['t0']:.10f}  beta0 = {d['beta0']:.10f}  alpha_dot0 = {d['alpha_dot0']:.10f}  "
        f"beta_dot0 = {d['beta_dot0']:.10f}",
        f"  eigenvalues: {_fmt_eig(plan.eigenvalues)}",
        f"  max |lambda| = {plan.max_abs_eigenvalue:.6f} ({'stable' if plan.stable else 'unstable'})",
        f"  speed {m.speed:.4f} m/s, step length {m.step_length:.4f} m, min R_y {m.min_Ry:.2f} N, "
        f"max |R_x|/R_y {m.max_friction_ratio:.4f}, scuffing {m.scuffing} ({m.scuffing_duration:.3f} s), "
        f"peak torque {m.peak_torque:.2f} N m",
    ])
    return 0


def _executor(args):
    if getattr(args, "scheduler", None):
        try:
            from distributed import Client
        except ImportError:
            raise ValueError("--scheduler needs dask.distributed: pip install 'leggedhybrid[dist]'") from None
        return Client(args.scheduler).get_executor()
    if args.workers and args.workers > 1:
        from concurrent.futures import ProcessPoolExecutor
        return ProcessPoolExecutor(args.workers)
    return None


def _grid(text, name):
    try:
        lo, hi, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise ValueError(f"--{name} expects START:STOP:STEP, got {text!r}") from None
    if not step > 0 or hi < lo:
        raise ValueError(f"--{name}: need STEP > 0 and STOP >= START, got {text!r}")
    return np.round(np.arange(lo, hi + step / 2, step), 10)


def cmd_stability_map(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from . import io, viz
    from .studies import stability_map
    A = _grid(args.A_values, "A-values")
    W = _grid(args.omega_values, "omega-values")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ex = _executor(args)
    t0 = time.perf_counter()
    try:
        m = stability_map(A, W, executor=ex, progress=not args.json)
    finally:
        if ex is not None and hasattr(ex, "shutdown"):
            ex.shutdown()
    wall = time.perf_counter() - t0
    data = io.save(m, out / "stability_map.npz")
    fig, _ = viz.stability_map_figure(m)
    f1 = viz.save_figure(fig, out / "stability_map.png", dpi=130)
    fig, _ = viz.speed_map_figure(m)
    f2 = viz.save_figure(fig, out / "speed_map.png", dpi=130)
    best = m.best("contact")
    summary = {"grid": [len(A), len(W)], "A": A.tolist(), "omega": W.tolist(), "wall_time_s": wall,
               "workers": args.workers, "solved": int(m.success.sum()), "stable": int(m.stable.sum()),
               "contact_feasible": int((m.stable & m.contact_feasible).sum()),
               "friction_feasible": int((m.stable & m.friction_feasible).sum()),
               "best": None if best is None else {"A": best[0], "omega": best[1], "max_abs_eigenvalue": best[2]},
               "files": [str(data), str(f1), str(f2)]}
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    _print(summary, args.json, [
        f"stability map {len(A)} x {len(W)} in {wall:.1f} s ({args.workers or 1} worker(s))",
        f"  solved {summary['solved']}, stable {summary['stable']}, stable and feasible "
        f"{summary['contact_feasible']} (R_y > 0), {summary['friction_feasible']} (with friction)",
        f"  smallest max |lambda|: {best}",
        *[f"  wrote {f}" for f in summary["files"]],
    ])
    return 0


def cmd_demo(args) -> int:
    """Walk the passive compass gait and draw it: snapshots, phase portrait, GIF."""
    import matplotlib
    matplotlib.use("Agg")
    from . import viz
    from .hybrid import simulate
    from .studies import passive_gait

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    print("leggedhybrid demo: the passive compass gait on a 0.0525 rad slope (Sobotka 2.3.1)")
    g = passive_gait(slope=0.0525)
    print(f"  limit cycle: step period {g.step_period:.4f} s, speed {g.speed:.4f} m/s, "
          f"max |lambda| = {g.max_abs_eigenvalue:.4f} ({'stable' if g.stable else 'unstable'})")
    from .models import compass_gait
    robot = compass_gait(slope=0.0525)
    z0 = g.z + np.array([0.02, -0.05, 0.05])        # start off the cycle: watch it converge
    traj = simulate(robot.hybrid_system(), robot.stance_state(*z0), (0, 60), "stance_ref",
                    stop_after={"exchange_to_ref": args.steps // 2}, max_events=4 * args.steps)
    print(f"  walked {sum(e.transition.startswith('exchange') for e in traj.events)} steps "
          f"in {traj.final_time:.2f} s of simulated time ({traj.status})")
    first = simulate(robot.hybrid_system(), robot.stance_state(*g.z), (0, 60), "stance_ref",
                     stop_after={"exchange_to_ref": 2}, max_events=20)
    fig, _ = viz.snapshot_series(robot, first, dt=0.1)
    fig.suptitle("Passive compass gait, slope 0.0525 rad: four steps (cf. Sobotka Fig. 3.5)")
    p1 = viz.save_figure(fig, out / "snapshots.png", dpi=120)
    stance_frame = traj.relabelled({"stance_other": robot.T_feet})   # stance-leg coordinates
    fig, _ = viz.phase_portrait(stance_frame, robot=robot)
    fig.suptitle(f"Stance-leg phase portrait: {args.steps} steps from a perturbed start converge to the cycle")
    p2 = viz.save_figure(fig, out / "phase_portrait.png", dpi=120)
    short = simulate(robot.hybrid_system(), robot.stance_state(*g.z), (0, 4.0), "stance_ref", max_events=40)
    p3 = viz.animate(robot, short, out / "walk.gif", fps=20)
    for p in (p1, p2, p3):
        print(f"  wrote {p}")
    print(f"done in {time.perf_counter() - t0:.1f} s")
    return 0


# ------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="leggedhybrid", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)

    d = sub.add_parser("demo", help="walk the compass gait and write figures and an animation")
    d.add_argument("--out", default="leggedhybrid-demo", help="output folder (default: ./leggedhybrid-demo)")
    d.add_argument("--steps", type=int, default=20, help="number of steps to walk (default 20)")
    d.set_defaults(func=cmd_demo)

    cg = sub.add_parser("compass-gait", help="compass gait studies (Sobotka 2.3.1, 3.3, 4.3.1)")
    cgs = cg.add_subparsers(dest="study", required=True)
    p = cgs.add_parser("passive", help="stable passive limit cycle on a slope")
    p.add_argument("--slope", type=float, default=0.0525, help="walking plane inclination in rad (default 0.0525)")
    p.add_argument("--param", type=_param, action="append", metavar="NAME=VALUE",
                   help="model parameter (m_l, m_h, l, a, b, g); repeatable")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_passive)
    p = cgs.add_parser("plan", help="plan the actuated step (BVP, Sobotka 3.3) and analyse its stability (4.3.1)")
    p.add_argument("--A", type=float, default=0.4, help="step amplitude A of beta_d = pi + A cos(omega t) [rad]")
    p.add_argument("--omega", type=float, default=4.0, help="step frequency omega [rad/s]")
    p.add_argument("--jacobian", choices=["sensitivity", "central"], default="sensitivity",
                   help="DP by trajectory sensitivities (4.10) or central differences (4.14)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_plan)
    p = cgs.add_parser("stability-map", help="stability, feasibility and speed over an (A, omega) grid "
                                             "(Figs. 4.5, 4.6)")
    p.add_argument("--out", required=True, help="output folder for figures and data")
    p.add_argument("--A-values", default="0.1:1.0:0.1", help="START:STOP:STEP (default 0.1:1.0:0.1)")
    p.add_argument("--omega-values", default="3:12:1", help="START:STOP:STEP (default 3:12:1)")
    p.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    p.add_argument("--scheduler", default=None, help="address of a Dask scheduler (needs leggedhybrid[dist])")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_stability_map)
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"leggedhybrid: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
