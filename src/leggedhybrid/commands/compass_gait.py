"""``leggedhybrid compass-gait ...``: Sobotka 2.3.1 (passive), 3.3 (planning), 4.3.1 (stability maps)."""
from __future__ import annotations

import json
import time

from .common import (add_executor_arguments, describe_executor, emit, executor_from_args, fmt_eig, grid,
                     json_safe,
                     output_folder, param, shutdown_executor)

ORDER = 10


def cmd_passive(args) -> int:
    from ..studies import passive_gait
    params = dict(args.param or [])
    slope = params.pop("slope", None)
    if slope is not None and args.slope is not None and slope != args.slope:
        raise ValueError(f"the slope is given twice: --slope {args.slope:g} and --param slope={slope:g}")
    slope = args.slope if slope is None else slope
    slope = 0.0525 if slope is None else slope
    contact = getattr(args, "contact", "rigid")
    if contact != "rigid" or args.stiffness is not None or args.step is not None or args.mu is not None:
        _check_contact_args(args, contact)
    g = passive_gait(slope=slope, start=args.start, progress=not args.json, **params)
    if contact != "rigid":
        return _passive_alternative(args, g, slope, params, contact)
    fp = g.fixed_point
    how = (f"found by continuation from the default cycle in {g.continuation_steps} steps"
           if g.found_by == "continuation" else "found from the start")
    kind = ("one-step map with T_feet" if g.map == "step" else
            "exact two-step stride map (the legs are not mirror images, a + b != l)")
    emit({**g.to_json(), "contact": "rigid"}, args.json, [
        f"passive compass gait on slope {slope:g} rad ({kind}; {how})",
        f"  post-impact fixed point: alpha={fp['alpha']:.8f}  beta={fp['beta']:.8f}  "
        f"alpha_dot={fp['alpha_dot']:.8f}  beta_dot={fp['beta_dot']:.8f}",
        f"  step period {g.step_period:.6f} s, step length {g.step_length:.6f} m, speed {g.speed:.6f} m/s",
        f"  {g.map}-map eigenvalues: {fmt_eig(g.eigenvalues)}   (max |lambda| = {g.max_abs_eigenvalue:.6f}, "
        f"{'stable' if g.stable else 'unstable'})",
    ])
    return 0


def _check_contact_args(args, contact):
    from ..contact.common import check_mu, check_positive
    if args.stiffness is not None:
        if contact != "compliant":
            raise ValueError("--stiffness applies to --contact compliant only")
        check_positive("--stiffness", args.stiffness)
    if args.step is not None:
        if contact != "time-stepping":
            raise ValueError("--step applies to --contact time-stepping only")
        check_positive("--step", args.step)
    if args.mu is not None:
        if contact == "rigid":
            raise ValueError("--mu applies to --contact compliant, time-stepping or event-lcp (rigid contact does not slip)")
        try:
            check_mu(args.mu)
        except ValueError as exc:
            raise ValueError(f"--mu: {exc}") from None


def _passive_alternative(args, g, slope, params, contact) -> int:
    """The same passive walk under compliant ground or time-stepping, from the rigid cycle (contact/walk.py)."""
    from ..contact.walk import compare_walk
    if params:
        raise ValueError("--param applies to --contact rigid only (the alternative models walk the default robot)")
    w = compare_walk(contact, slope=slope, steps=args.steps, stiffness=args.stiffness, step=args.step,
                     mu=1.0 if args.mu is None else args.mu, rigid=g)
    fp = dict(zip(["alpha", "beta", "alpha_dot", "beta_dot"], [float(v) for v in w.pre_impact[-1]])) \
        if len(w.pre_impact) else None
    d = {"contact": contact, "params": g.params, "setting": w.setting, "status": w.status, "message": w.message,
         "step_period": w.step_period, "step_length": w.step_length,
         "speed": w.step_length / w.step_period if w.step_period > 0 else None,
         "step_periods": [float(v) for v in w.periods], "step_lengths": [float(v) for v in w.lengths],
         "eigenvalues": None, "pre_impact_state": fp, "rigid_step_period": w.rigid_period,
         "rigid_step_length": w.rigid_length, "fixed_point_error": w.fixed_point_error,
         "step_residual": w.step_residual, "max_penetration": w.max_penetration,
         "wall_time_s": w.wall_time, "rigid_wall_time_s": w.rigid_wall_time}
    emit(d, args.json, [
        f"passive compass gait on slope {slope:g} rad, {contact} contact {w.setting}: status {w.status}",
        f"  last of {len(w.periods)} steps: period {w.step_period:.6f} s (rigid {w.rigid_period:.6f}), "
        f"length {w.step_length:.6f} m (rigid {w.rigid_length:.6f})",
        f"  pre-impact state vs the rigid cycle: {w.fixed_point_error:.3e} (last two steps differ by "
        f"{w.step_residual:.3e}); max penetration {w.max_penetration:.3e} m",
        f"  wall time {w.wall_time:.2f} s (the rigid step: {w.rigid_wall_time:.3f} s); no Poincare eigenvalues "
        f"for this contact model",
    ])
    return 0


def _start(text):
    import argparse
    try:
        v = [float(t) for t in text.split(",")]
    except ValueError:
        v = []
    if len(v) != 3:
        raise argparse.ArgumentTypeError(f"--start expects three numbers BETA,ALPHA_DOT,BETA_DOT, got {text!r}")
    return v


def cmd_plan(args) -> int:
    from ..studies import plan_gait
    plan = plan_gait(args.A, args.omega, jacobian_method=args.jacobian, progress=not args.json)
    if not plan.success:
        raise ValueError(f"no periodic step found for A={args.A}, omega={args.omega}: {plan.message}")
    d = plan.to_json()
    m = plan.metrics
    emit(d, args.json, [
        f"actuated compass gait, beta_d = pi + {args.A:g} cos({args.omega:g} t), K_P = 100, K_D = 10 sqrt 2",
        f"  t0 = {d['t0']:.10f}  beta0 = {d['beta0']:.10f}  alpha_dot0 = {d['alpha_dot0']:.10f}  "
        f"beta_dot0 = {d['beta_dot0']:.10f}",
        f"  eigenvalues: {fmt_eig(plan.eigenvalues)}",
        f"  max |lambda| = {plan.max_abs_eigenvalue:.6f} ({'stable' if plan.stable else 'unstable'})",
        f"  speed {m.speed:.4f} m/s, step length {m.step_length:.4f} m, min R_y {m.min_Ry:.2f} N, "
        f"max |R_x|/R_y {m.max_friction_ratio:.4f}, scuffing {m.scuffing} ({m.scuffing_duration:.3f} s), "
        f"peak torque {m.peak_torque:.2f} N m",
    ])
    return 0


def cmd_stability_map(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from .. import io, viz
    from ..studies import stability_map
    from ..studies.compass_gait import A_RANGE, OMEGA_RANGE
    A = grid(args.A_values, "A-values", *A_RANGE, "rad")
    W = grid(args.omega_values, "omega-values", *OMEGA_RANGE, "rad/s")
    ex = executor_from_args(args)
    try:
        ran_on = describe_executor(ex, args)
        out = output_folder(args.out)
        t0 = time.perf_counter()
        m = stability_map(A, W, executor=ex, progress=not args.json)
    finally:
        shutdown_executor(ex)
    wall = time.perf_counter() - t0
    data = io.save(m, out / "stability_map.npz")
    fig, _ = viz.stability_map_figure(m)
    f1 = viz.save_figure(fig, out / "stability_map.png", dpi=130)
    fig, _ = viz.speed_map_figure(m)
    f2 = viz.save_figure(fig, out / "speed_map.png", dpi=130)
    best = m.best("contact")
    summary = {"grid": [len(A), len(W)], "A": A.tolist(), "omega": W.tolist(), "wall_time_s": wall,
               **ran_on, "solved": int(m.success.sum()), "stable": int(m.stable.sum()),
               "contact_feasible": int((m.stable & m.contact_feasible).sum()),
               "friction_feasible": int((m.stable & m.friction_feasible).sum()),
               "best": None if best is None else {"A": best[0], "omega": best[1], "max_abs_eigenvalue": best[2]},
               "files": [str(data), str(f1), str(f2)]}
    (out / "summary.json").write_text(json.dumps(json_safe(summary), indent=1, allow_nan=False))
    emit(summary, args.json, [
        f"stability map {len(A)} x {len(W)} in {wall:.1f} s ({ran_on['workers']} worker(s), {ran_on['executor']})",
        f"  solved {summary['solved']}, stable {summary['stable']}, stable and feasible "
        f"{summary['contact_feasible']} (R_y > 0), {summary['friction_feasible']} (with friction)",
        f"  smallest max |lambda|: {best}",
        *[f"  wrote {f}" for f in summary["files"]],
    ])
    return 0



def register(sub):
    cg = sub.add_parser("compass-gait", help="compass gait studies (Sobotka 2.3.1, 3.3, 4.3.1)")
    cgs = cg.add_subparsers(dest="study", required=True)
    p = cgs.add_parser("passive", help="stable passive limit cycle on a slope")
    p.add_argument("--slope", type=float, default=None, help="walking plane inclination in rad (default 0.0525)")
    p.add_argument("--param", type=param, action="append", metavar="NAME=VALUE",
                   help="model parameter (m_l, m_h, l, a, b, g, slope); repeatable")
    p.add_argument("--start", type=_start, default=None, metavar="BETA,ALPHA_DOT,BETA_DOT",
                   help="post-impact state to walk from (default: near Goswami's cycle, then continuation "
                        "from the default cycle if that fails)")
    p.add_argument("--contact", choices=["rigid", "compliant", "time-stepping", "event-lcp"], default="rigid",
                   help="contact model (Sobotka 2.4, docs/contact_models.md); the alternatives walk from the "
                        "rigid cycle and compare with it (default %(default)s)")
    p.add_argument("--stiffness", type=float, default=None, metavar="K",
                   help="compliant ground stiffness k3 [N/m] (default 1e6; k1, k2, k4 scaled with it)")
    p.add_argument("--step", type=float, default=None, metavar="H", help="time-stepping step h [s] (default 1e-3)")
    p.add_argument("--mu", type=float, default=None, help="Coulomb friction of the alternative models (default 1)")
    p.add_argument("--steps", type=int, default=8, help="steps walked by the alternative models (default 8)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_passive)
    p = cgs.add_parser("plan", help="plan the actuated step (BVP, Sobotka 3.3) and analyse its stability (4.3.1)")
    p.add_argument("--A", type=float, default=0.4, help="step amplitude A of beta_d = pi + A cos(omega t) [rad] (default %(default)s)")
    p.add_argument("--omega", type=float, default=4.0, help="step frequency omega [rad/s] (default %(default)s)")
    p.add_argument("--jacobian", choices=["sensitivity", "central"], default="sensitivity",
                   help="DP by trajectory sensitivities (4.10) or central differences (4.14) (default %(default)s)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_plan)
    p = cgs.add_parser("stability-map", help="stability, feasibility and speed over an (A, omega) grid "
                                             "(Figs. 4.5, 4.6)")
    p.add_argument("--out", required=True, help="output folder for figures and data")
    p.add_argument("--A-values", default="0.1:1.0:0.1", help="START:STOP:STEP (default 0.1:1.0:0.1)")
    p.add_argument("--omega-values", default="3:12:1", help="START:STOP:STEP (default 3:12:1)")
    add_executor_arguments(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_stability_map)
