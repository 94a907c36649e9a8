"""``leggedhybrid gymnast ...``: the gymnast robot of Sobotka 2.3.3 (Fig. 2.14) and its contact modes (Fig. 2.15).

    leggedhybrid gymnast model [--param NAME=VALUE ...] [--json]
    leggedhybrid gymnast plan --A 0.72 --omega 1.9 --B 0.4 [--jacobian central|sensitivity|both] [--json]
    leggedhybrid gymnast stability-map --out DIR [--workers N] [--A-values ..] [--omega-values ..] [--B 0.4]
    leggedhybrid gymnast somersault|hop --out DIR [--fast] [--gif] [--json]   (our periodic hop, Fig. 3.14)
    leggedhybrid gymnast switch --out DIR [--schedule A:OMEGA,...] [--extra 16] [--json]   (Fig. 4.15)
"""
from __future__ import annotations

import json
import time

import numpy as np

from .common import (add_executor_arguments, describe_executor, emit, executor_from_args, fmt_eig, grid,
                     json_safe,
                     output_folder, param, shutdown_executor)

ORDER = 25


def cmd_model(args) -> int:
    from ..models import gymnast
    robot = gymnast(**dict(args.param or []))
    edges = robot.mode_graph()
    pairs = sorted({(e.source, e.target) for e in edges if e.target is not None})
    statuses = sorted({(e.source, e.status) for e in edges if e.status is not None})
    out = {"modes": {m: robot.contact_mode(m).code for m in robot.modes},
           "transitions": [list(p) for p in pairs],
           "terminal": [list(s) for s in statuses],
           "params": robot.params, "stretched_height": robot.stretched_height(),
           "hip_height_standing": float(robot.point("hip", robot.standing_configuration())[1]),
           "total_mass": robot.total_mass,
           "symmetries": {k: bool(s.exact) for k, s in robot.symmetries.items()}}
    lines = [f"gymnast (Sobotka 2.3.3): {robot.n} coordinates {list(robot.coordinates)}, {robot.m} inputs",
             f"  total mass {robot.total_mass:.3f} kg, stretched height {out['stretched_height']:.3f} m "
             f"(Fig. 2.14: about 0.9 m), hip standing {out['hip_height_standing']:.3f} m",
             "  modes (x_d): " + ", ".join(f"{m} ({c})" for m, c in out["modes"].items()),
             f"  {len(pairs)} transitions between modes (Fig. 2.15):"]
    for src in robot.modes:
        lines.append(f"    {src:>13} -> " + ", ".join(t for s, t in pairs if s == src))
    for st in sorted({st for _, st in statuses}):
        srcs = [s for s, t in statuses if t == st]
        what = " (a contact set of both feet: double support)" if st == "unmodelled_contact" else ""
        lines.append(f"  {st}{what} from: " + ", ".join(srcs))
    lines.append("  symmetries: " + ", ".join(f"{k} ({'exact' if v else 'not exact'})"
                                             for k, v in out["symmetries"].items()))
    emit(out, args.json, lines)
    return 0


def cmd_plan(args) -> int:
    from ..studies.gymnast import check_inputs, plan_walking
    from ..models.gymnast import named_parameters
    check_inputs(args.A, args.omega, args.B)               # bad input fails before any work
    named_parameters(args.parameter_set)
    both = args.jacobian == "both"
    pl = plan_walking(args.A, args.omega, args.B, jacobian_method="central" if both else args.jacobian, both=both,
                      maxfev=args.maxfev, parameter_set=args.parameter_set, **dict(args.param or []))
    out_extra = {"parameter_set": args.parameter_set}
    out = {**pl.to_json(), **out_extra}
    lines = [f"gymnast walking (Sobotka 3.5) A={pl.A:g} rad, omega={pl.omega:g} rad/s, B={pl.B:g} rad "
             f"(parameter set {args.parameter_set!r}): "
             f"{'solved' if pl.success else 'NOT solved'} (max residual {pl.residual:.2e})", f"  {pl.message}"]
    if pl.success:
        p = pl.p
        lines += [f"  t0={p[0]:.6f} s, t1={p[1]:.6f} s, t2={p[2]:.6f} s (step pi/omega = {np.pi / pl.omega:.6f} s)",
                  f"  beta0     = {np.array2string(p[3:8], precision=6)}",
                  f"  beta_dot0 = {np.array2string(p[8:13], precision=6)}",
                  f"  speed {pl.speed:.4f} m/s, stable support {100 * pl.stable_support_ratio:.1f} % of the step, "
                  f"feasible: {pl.feasible}",
                  "  checks: " + ", ".join(f"{k}={'ok' if v else 'FAILS'}" for k, v in pl.flags.items())]
        lines.append(f"  ZMP in stable support {pl.info['min_zmp']:.4f} .. {pl.info['max_zmp']:.4f} m "
                     f"(sole 0 .. {pl.info.get('l_f', float('nan')):.3f} m)")
        if pl.eigenvalues_planned.size:
            lines += [f"  planned sequence's map: max |lambda| = {pl.max_abs_eigenvalue_planned:.4g} "
                      f"(eigenvalues {fmt_eig(pl.eigenvalues_planned[:3])} ...)"]
        if pl.eigenvalues.size:
            lines += [f"  hybrid model's map, eigenvalues (11): {fmt_eig(pl.eigenvalues)}",
                      f"  max |lambda| = {pl.max_abs_eigenvalue:.6g} ({'stable' if pl.stable else 'unstable'})"]
            if both:
                lines.append(f"  max |DP_central - DP_sensitivity| = {pl.DP_difference:.2e}")
    emit(out, args.json, lines)
    return 0 if pl.success else 1


def cmd_stability_map(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from .. import io, viz
    from ..models.gymnast import named_parameters
    from ..studies.gymnast import check_inputs, stability_map
    named_parameters(args.parameter_set)
    p_start = None
    if args.p_start:
        try:
            p_start = [float(v) for v in args.p_start.split(",")]
        except ValueError:
            raise ValueError(f"--p-start must be 13 comma-separated numbers, got {args.p_start!r}") from None
        if len(p_start) != 13:
            raise ValueError(f"--p-start must be 13 comma-separated numbers (t0, t1, t2, beta0, beta_dot0), "
                             f"got {len(p_start)}")
    A = grid(args.A_values, "A-values")
    W = grid(args.omega_values, "omega-values")
    for a in A:
        for w in W:
            check_inputs(a, w, args.B)
    out = output_folder(args.out)                      # only now: every input has been checked
    ex = executor_from_args(args)
    workers = describe_executor(ex, args)
    t0 = time.perf_counter()
    try:
        m = stability_map(A, W, args.B, executor=ex, progress=not args.json, jacobian_method=args.jacobian,
                          parameter_set=args.parameter_set, p_start=p_start)
    finally:
        shutdown_executor(ex)
    wall = time.perf_counter() - t0
    files = [str(io.save(m, out / "gymnast_map.npz"))]
    fig, _ = map_figures(m)
    files.append(str(viz.save_figure(fig, out / "fig_4_13.png", dpi=130)))
    fig, _ = support_figure(m)
    files.append(str(viz.save_figure(fig, out / "fig_4_14.png", dpi=130)))
    ok = m.stable & m.feasible
    summary = {"A": A.tolist(), "omega": W.tolist(), "B": args.B, **workers, "wall_time_s": wall,
               **m.counts(), "best": None, "files": files,
               "stable_points": [[float(A[i]), float(W[j])] for i, j in zip(*np.nonzero(ok))],
               "speed_range_stable": [float(np.min(m.speed[ok])), float(np.max(m.speed[ok]))] if ok.any() else None,
               "omega_range_stable": [float(np.min(np.broadcast_to(W, ok.shape)[ok])),
                                      float(np.max(np.broadcast_to(W, ok.shape)[ok]))] if ok.any() else None,
               "failed_checks": {k: int((m.success & ~v).sum()) for k, v in m.flags.items()},
               "parameter_set": args.parameter_set, "cpu_time_main_s": m.cpu_time, "method": m.method,
               "points": [{"A": float(A[i]), "omega": float(W[j]), "solved": bool(m.success[i, j]),
                           "feasible": bool(m.feasible[i, j]), "analysed": bool(m.analysed[i, j]),
                           "max_abs_eigenvalue": float(m.max_abs_eigenvalue[i, j]),
                           "max_abs_eigenvalue_planned": float(m.max_abs_eigenvalue_planned[i, j]),
                           "max_zmp": float(m.max_zmp[i, j]), "speed": float(m.speed[i, j]),
                           "support_share": float(m.support_share[i, j]), "message": m.messages[i][j]}
                          for i in range(len(A)) for j in range(len(W))]}
    b = m.best()
    if b is not None:
        summary["best"] = {"A": b[0], "omega": b[1], "max_abs_eigenvalue": b[2]}
    (out / "summary.json").write_text(json.dumps(json_safe(summary), indent=1, allow_nan=False))
    lines = [f"gymnast walking map (Fig. 4.13) B={args.B:g}: {len(A)} x {len(W)} grid in {wall:.1f} s "
             f"({workers['workers']} worker(s), {workers['executor']})",
             f"  solved {summary['solved']}, feasible {summary['feasible']}, infeasible {summary['infeasible']}, "
             f"stable {summary['stable_feasible']}, unstable {summary['unstable_feasible']}, feasible but not "
             f"analysed {summary['feasible_not_analysed']}",
             f"  failed checks (solved points): {summary['failed_checks']}",
             f"  smallest max |lambda|: {summary['best']}; stable omega range {summary['omega_range_stable']}, "
             f"speeds {summary['speed_range_stable']}", *[f"  wrote {f}" for f in files]]
    emit(summary, args.json, lines)
    return 0


def cmd_hop(args) -> int:
    """The periodic hop of :mod:`leggedhybrid.studies.gymnast_hop` (our design in the spirit of Fig. 3.14)."""
    import matplotlib
    matplotlib.use("Agg")
    from ..studies import gymnast_hop as gh
    from .common import output_folder
    if not args.duration > 0:
        raise ValueError(f"--duration must be positive, got {args.duration!r}")
    out = output_folder(args.out)
    t0 = time.perf_counter()
    hop = gh.GymnastHop(**dict(args.param or []))
    try:
        cyc = gh.find_hop(hop, central=not args.fast)
    except (RuntimeError, gh.PoincareMapError) as exc:
        emit({"success": False, "message": str(exc)}, args.json, [f"gymnast hop: no cycle: {exc}"])
        return 1
    run = gh.hop_run(hop, cyc, duration=args.duration)
    fig, _ = gh.snapshot_figure(hop, run, dt=0.25)
    files = [str(out / "gymnast_hop_snapshots.png")]
    fig.savefig(files[0], dpi=120, bbox_inches="tight")
    if args.gif:
        files.append(str(gh.animate_hop(hop, run, out / "gymnast_hop.gif", fps=20)))
    res = {"success": True, **cyc.to_json(), "run_status": run.status, "run_duration": args.duration,
           "eigenvalue_method": "sensitivity" if args.fast else "central", "files": files,
           "wall_time_s": time.perf_counter() - t0}
    lines = [f"gymnast hop (our design, Fig. 3.14): period {cyc.period:.6f} s, |P(z*) - z*| = {cyc.residual:.1e}",
             f"  sequence: {' -> '.join(cyc.sequence)}",
             f"  flight {cyc.flight_time:.3f} s, stable support {100 * cyc.support_share:.1f} %, stride "
             f"{cyc.stride:+.4f} m per hop",
             f"  eigenvalues ({res['eigenvalue_method']}): {fmt_eig(cyc.eigenvalues)}",
             f"  max |lambda| = {cyc.max_abs_eigenvalue:.3e} ({'stable' if cyc.stable else 'UNSTABLE'})"
             + ("" if args.fast else f", max |DP_central - DP_sensitivity| = {cyc.DP_difference:.2e}"),
             "  checks: " + ", ".join(f"{k}={'ok' if v else 'FAILS'}" for k, v in cyc.flags.items()),
             f"  {args.duration:g} s run: {run.status}", *[f"  wrote {f}" for f in files]]
    emit(res, args.json, lines)
    return 0 if cyc.stable else 2


def map_figures(m):
    """Fig. 4.13: stability (left) and speed (right) over (A, omega)."""
    import matplotlib.pyplot as plt
    from ..viz.maps import speed_map_figure, stability_panel
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.3), sharey=True)
    stability_panel(axes[0], m.omega, m.A, m.max_abs_eigenvalue, m.success, m.feasible,
                    title=f"gymnast walking, B = {m.B:g} rad")
    axes[0].legend(loc="upper left", fontsize=7, framealpha=0.8)
    speed_map_figure(m, ax=axes[1])
    axes[1].set_ylabel("")
    fig.tight_layout()
    return fig, axes


def support_figure(m):
    """Fig. 4.14: the stable-support share over (A, omega) and against max |lambda|."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.3))
    X, Y = np.meshgrid(m.omega, m.A)
    ok = m.success & m.feasible
    share = np.where(ok, m.support_share, np.nan)
    axes[0].scatter(X[ok], Y[ok], s=10 + 300 * np.clip(share[ok], 0, 1), facecolors="none", edgecolors="tab:purple")
    axes[0].set_xlabel("omega [rad/s]")
    axes[0].set_ylabel("A [rad]")
    axes[0].set_title("stable-support share of the step (marker size)", fontsize=10)
    an = ok & m.analysed
    axes[1].semilogx(m.max_abs_eigenvalue[an], 100 * m.support_share[an], "o", mfc="none")
    axes[1].axvline(1.0, color="0.5", ls="--")
    axes[1].axhline(25.0, color="0.8", ls=":")
    axes[1].set_xlabel("max |lambda|")
    axes[1].set_ylabel("stable support [% of the step]")
    fig.tight_layout()
    return fig, axes


def _schedule(text):
    """A:OMEGA,A:OMEGA,... as a list of (A, omega) pairs (argparse type of ``gymnast switch --schedule``)."""
    import argparse
    try:
        pairs = [tuple(float(v) for v in item.split(":")) for item in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expects A:OMEGA,A:OMEGA,..., got {text!r}") from None
    if len(pairs) < 2 or any(len(g) != 2 for g in pairs):
        raise argparse.ArgumentTypeError(f"expects at least two gaits A:OMEGA,A:OMEGA, got {text!r}")
    return pairs


def cmd_switch(args) -> int:
    """Switching between preplanned gaits (Sobotka 4.3.3, Fig. 4.15) with the gaits our model has."""
    import matplotlib
    matplotlib.use("Agg")
    from ..studies import gymnast_switch as gs
    try:                                               # every gait known before any work or output
        gs.check_schedule(args.schedule)
    except ValueError as exc:
        raise ValueError(f"--{exc}") from None
    if not args.extra > 0:
        raise ValueError(f"--extra must be a positive time in seconds, got {args.extra}")
    out = output_folder(args.out)
    t0 = time.perf_counter()
    run = gs.switching_study(args.schedule, extra=args.extra)
    wall = time.perf_counter() - t0
    fig, _ = gs.switching_figure(run)
    files = [str(out / "gymnast_switch.png")]
    fig.savefig(files[0], dpi=120)
    d = run.to_json()
    (out / "gymnast_switch.json").write_text(json.dumps(json_safe(d), indent=1))
    files.append(str(out / "gymnast_switch.json"))
    d.update({"wall_time_s": wall, "files": files})
    last = [s["distance"] for s in run.steps if s["gait"] == len(run.gaits) - 1]
    lines = [f"gymnast switching run (Sobotka 4.3.3, Fig. 4.15): gaits {run.gaits}, switches at t = "
             + ", ".join(f"{t:.3f}" for t in run.times[1:]) + f" s; {run.status} ({wall:.1f} s)",
             f"  physical {run.physical}: max |R_x|/R_y {run.max_friction_ratio:.3f} (mu {run.friction:g}), "
             f"min R_y {run.min_normal_force:.2f} N, peak |u| {run.peak_torque:.2f} N m",
             "  transitions as planned" if run.events_as_planned else
             "  transitions not in the planned step: " + ", ".join(run.unplanned_events),
             "  distance to the last gait per step: " + ", ".join(f"{v:.1e}" for v in last),
             f"  lands in the basin of each next gait (tol 1e-3): {run.basin}",
             *[f"  wrote {f}" for f in files]]
    emit(d, args.json, lines)
    return 0 if run.physical else 1


def register(sub):
    gy = sub.add_parser("gymnast", help="gymnast robot (Sobotka 2.3.3)")
    gys = gy.add_subparsers(dest="study", required=True)
    p = gys.add_parser("model", help="the model: modes, the transitions of Fig. 2.15, dimensions, symmetries")
    p.add_argument("--param", type=param, action="append", metavar="NAME=VALUE",
                   help="model parameter (m_f, m_l, l_l, l_f, h_f, a_f, h_cm_f, I_f, I_l, g); repeatable")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_model)
    p = gys.add_parser("plan", help="plan a walking step (Sobotka 3.5), check it, Poincare eigenvalues (4.3.3)")
    p.add_argument("--A", type=float, default=0.72, help="hip amplitude A of (3.8) [rad], in (0, pi/2) (default %(default)s)")
    p.add_argument("--omega", type=float, default=1.9, help="step frequency omega [rad/s], in (0, 20) (default %(default)s)")
    p.add_argument("--B", type=float, default=0.4, help="knee parameter B of (3.8) [rad], in [0, pi/4) (default %(default)s)")
    p.add_argument("--jacobian", choices=("sensitivity", "central", "both", "planned"), default="sensitivity",
                   help="the hybrid model's DP by sensitivities (4.10, the default), central differences (eps 1e-4, "
                        "4.14), both, or none (planned: only the planned sequence's map, always computed)")
    p.add_argument("--maxfev", type=int, default=400, help="evaluations of the 13 conditions at most (default %(default)s)")
    p.add_argument("--parameter-set", default="uniform",
                   help="named set of our choices for the unprinted parameters (docs/models/gymnast.md) (default %(default)s)")
    p.add_argument("--param", type=param, action="append", metavar="NAME=VALUE", help="model parameter")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_plan)
    p = gys.add_parser("stability-map", help="stability over (A, omega) at constant B (Figs. 4.13, 4.14)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--A-values", default="0.4:1.0:0.12", help="START:STOP:STEP (default 0.4:1.0:0.12)")
    p.add_argument("--omega-values", default="1.5:4.5:0.5", help="START:STOP:STEP (default 1.5:4.5:0.5)")
    p.add_argument("--B", type=float, default=0.4, help="knee parameter B [rad] (default 0.4)")
    p.add_argument("--jacobian", choices=("planned", "central", "sensitivity"), default="planned",
                   help="eigenvalues of the planned sequence's map (default, 27 steps a point) or the hybrid "
                        "model's DP by central differences / sensitivities (about 20 s a point)")
    p.add_argument("--parameter-set", default="uniform", help="named set of our parameter choices (default %(default)s)")
    p.add_argument("--p-start", default=None, help="a rough p_out (13 comma-separated values) for the grid point "
                                                   "nearest (0.72, 1.9); default: a seed by simulation (slow)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_executor_arguments(p)
    p.set_defaults(func=cmd_stability_map)
    for name in ("somersault", "hop"):
        p = gys.add_parser(name, help="the periodic hop (our reference in the spirit of Fig. 3.14): limit cycle, "
                                      "eigenvalues, snapshots every 0.25 s" + (" (alias of hop)" if name != "hop" else ""))
        p.add_argument("--out", required=True, help="output folder")
        p.add_argument("--fast", action="store_true", help="eigenvalues by sensitivities only (no central differences)")
        p.add_argument("--gif", action="store_true", help="also write the animation gymnast_hop.gif")
        p.add_argument("--duration", type=float, default=4.4, help="length of the snapshot run [s] (default 4.4)")
        p.add_argument("--param", type=param, action="append", metavar="NAME=VALUE", help="model parameter")
        p.add_argument("--json", action="store_true", help="print one JSON object")
        p.set_defaults(func=cmd_hop)
    p = gys.add_parser("switch", help="switch between preplanned walking gaits while walking (4.3.3, Fig. 4.15)")
    p.add_argument("--out", required=True, help="output folder (figure and JSON)")
    p.add_argument("--schedule", type=_schedule, default="0.56:1.9,0.56:1.95,0.56:1.9",
                   help="the gaits A:OMEGA,... in order, each a known feasible gait (default 0.56:1.9,0.56:1.95,0.56:1.9)")
    p.add_argument("--extra", type=float, default=16.0, help="seconds simulated after the last switch (default 16)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_switch)
