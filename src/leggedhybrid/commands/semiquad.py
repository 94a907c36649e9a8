"""``leggedhybrid semiquad ...``: Hareide 2014 -- Appendix A, gait design, full-dynamics simulation."""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .common import add_executor_arguments, emit, executor_from_args, json_safe, output_folder, shutdown_executor

ORDER = 40


def _fmt(v, spec=".4f"):
    return "   --  " if v is None or not np.isfinite(v) else format(v, spec)


def cmd_appendix_a(args) -> int:
    from ..studies.semiquad import appendix_a_id, appendix_a_study
    for g in args.gaits or []:                  # the thesis's ids or the library's names, checked before any run
        try:
            appendix_a_id(g)
        except ValueError as exc:
            raise ValueError(f"--gaits: {exc}") from None
    t0 = time.perf_counter()
    rows = appendix_a_study(tuple(args.touchdown), ids=args.gaits)
    wall = time.perf_counter() - t0
    out = json_safe({"rows": [r.to_json() for r in rows], "wall_time_s": wall})
    lines = [f"Appendix A gaits of Hareide (2014) under {' and '.join(args.touchdown)} touchdowns ({wall:.1f} s)",
             f"{'gait':20s} {'touchdown':19s} {'T_tot':>8s} {'thesis':>8s} {'err %':>7s} {'residual':>9s} "
             f"{'thd+ 2-3':>8s} {'peak tau':>8s} {'land m/s':>8s} {'lifts':>5s}  note"]
    for r in rows:
        lines.append(f"{r.id:20s} {r.touchdown:19s} {_fmt(r.T_tot, '8.4f')} {r.thesis_T_tot:8.4f} "
                     f"{_fmt(100 * r.T_rel_error, '7.2f')} {_fmt(r.periodicity_residual, '9.2e')} "
                     f"{_fmt(r.theta_dot_after_23, '8.3f')} {_fmt(r.peak_torque, '8.2f')} "
                     f"{_fmt(r.landing_speed_23, '8.2f')} "
                     f"{str(r.stance_lifts_23) if r.touchdown != 'velocity_preserving' else '--':>5s}  "
                     f"{r.message[:60]}{' [typo corrected: ' + ', '.join(r.typos) + ']' if r.typos else ''}")
    emit(out, args.json, lines)
    return 0


#: Bezier orders the gait design accepts (:class:`~leggedhybrid.studies.semiquad.GaitDesign`); 2..5 in the thesis
DESIGN_ORDERS = (2, 12)


def cmd_design(args) -> int:
    import sys

    from .. import io
    from ..studies.semiquad import design_from_library
    lo, hi = DESIGN_ORDERS
    if not lo <= args.order <= hi:
        raise ValueError(f"--order must be an integer in {lo}..{hi} (the thesis uses 2..5), got {args.order}")
    if args.maxiter < 1:
        raise ValueError(f"--maxiter must be an integer >= 1, got {args.maxiter}")
    if args.random_starts < 0:
        raise ValueError(f"--random-starts must be an integer >= 0, got {args.random_starts}")
    if args.out and Path(args.out).suffix not in (".json", ".npz"):
        raise ValueError(f"--out {args.out}: the gait file must end in .json or .npz")
    progress = not args.quiet              # progress bars go to stderr: stdout stays one JSON object
    if progress:
        print(f"semiquad design: order {args.order}, {args.step_length} step, {args.objective} objective; "
              f"up to {args.maxiter} SLSQP iterations per start, one progress step each"
              + (" (orders above 5: each iteration can take many seconds)" if args.order > 5 else ""),
              file=sys.stderr, flush=True)
    ex = executor_from_args(args)        # the Jacobians' columns on these workers (the same numbers)
    try:
        t0 = time.perf_counter()
        res = design_from_library(args.order, args.step_length, args.objective, maxiter=args.maxiter,
                                  progress=progress, n_random=args.random_starts, seed=args.seed, executor=ex)
        wall = time.perf_counter() - t0
    finally:
        shutdown_executor(ex)
    g = res.gait
    if args.out:
        io.save(g, args.out)
    d = g.to_json()
    d.update({"feasible": res.feasible, "wall_time_s": wall, "starts": res.starts, "file": args.out})
    emit(json_safe(d), args.json, [
        f"SemiQuad gait, order {g.order}, {g.step_length_name} step, {g.objective} objective "
        f"({'feasible' if res.feasible else 'NOT feasible'}, {wall:.1f} s, {len(res.starts)} start(s))",
        f"  theta0' = {g.theta_dot0:.6f} rad/s, theta_e1 = {g.theta_e1:.5f}, theta_e3 = {g.theta_e3:.5f}",
        f"  switches {np.round(g.switch_thetas, 5).tolist()}",
        f"  T_tot = {g.T_tot:.5f} s, step {g.step_length:.4f} m, speed {g.speed:.5f} m/s, Froude {g.froude:.5f}",
        f"  cost of transport {g.cost_of_transport:.5f}, energy {g.energy:.4f} J, peak |tau| {g.peak_torque:.3f} N m",
        f"  periodicity residual {g.periodicity_residual:.2e}, invariance residual {g.invariance_residual:.2e}",
        *( [f"  wrote {args.out}"] if args.out else []),
    ])
    return 0 if res.feasible else 1


def _gait(arg):
    """A gait from a file (leggedhybrid.io) or a shipped gait's name; else an error naming the file and the fault."""
    import os

    from .. import io
    from ..studies.semiquad import SemiQuadGait, load_gaits
    path = Path(arg)
    if path.suffix not in (".json", ".npz") and os.sep not in arg and not path.exists():
        shipped = load_gaits()
        for g in shipped:
            if g.name == arg:
                return g
        raise ValueError(f"--gait {arg!r}: no shipped gait of that name (shipped: {', '.join(g.name for g in shipped)})"
                         f" and no such file")
    if not path.is_file():
        raise ValueError(f"--gait {arg}: no such file")
    try:
        obj = io.load(path)
    except json.JSONDecodeError as exc:
        raise ValueError(f"--gait {arg}: not valid JSON ({exc})") from None
    except Exception as exc:           # a damaged .npz, a file of another program, a newer format
        raise ValueError(f"--gait {arg}: not a readable leggedhybrid result file ({type(exc).__name__}: {exc})") \
            from None
    gaits = list(obj) if isinstance(obj, (list, tuple)) else [obj]
    others = sorted({type(g).__name__ for g in gaits if not isinstance(g, SemiQuadGait)})
    if others or not gaits:
        raise ValueError(f"--gait {arg}: the file holds {' and '.join(others) or 'nothing'}, not a SemiQuadGait")
    if len(gaits) > 1:
        raise ValueError(f"--gait {arg}: the file holds {len(gaits)} gaits; pass a file with one, or a shipped "
                         f"gait's name (e.g. {gaits[0].name!r})")
    return gaits[0]


def _check_finite(args, *names):
    for name in names:
        v = getattr(args, name)
        if not np.isfinite(v):
            raise ValueError(f"--{name.replace('_', '-')} must be a finite number, got {v}")


def _sdp_options(args) -> dict:
    """--sdp-degree, --sdp-samples, --sdp-segments as :func:`~leggedhybrid.studies.semiquad_transverse.gain`'s
    keywords (those not given keep the defaults of :func:`~leggedhybrid.transverse.sdp_riccati`), checked here."""
    flags = {"degree": ("--sdp-degree", args.sdp_degree), "sdp_samples": ("--sdp-samples", args.sdp_samples),
             "sdp_segments": ("--sdp-segments", args.sdp_segments)}
    opts = {k: v for k, (_, v) in flags.items() if v is not None}
    for k, v in opts.items():
        if v < 1:
            raise ValueError(f"{flags[k][0]} must be an integer >= 1, got {v}")
    if opts and args.controller != "sdp":
        raise ValueError(f"--sdp-degree/--sdp-samples/--sdp-segments apply to --controller sdp, not {args.controller}")
    return opts


def cmd_stabilize(args) -> int:
    from ..studies.semiquad_transverse import stabilize
    gait = _gait(args.gait)
    if args.cycles < 1:
        raise ValueError(f"--cycles must be a positive integer, got {args.cycles}")
    _check_finite(args, "delta_theta_dot")
    r = stabilize(gait, args.controller, cycles=args.cycles, delta_theta_dot=args.delta_theta_dot,
                  sdp_options=_sdp_options(args))
    errs = " ".join(f"{e:.2e}" for e in r["section_errors"])
    emit(json_safe(r), args.json, [
        f"gait {gait.name}, controller {args.controller}: tracker alone max|lambda| "
        f"{r['open_loop_max_abs_eigenvalue']:.4f}, closed loop {r['closed_loop_max_abs_eigenvalue']:.4f}"
        + (f" (linear prediction {r['linear_max_abs_eigenvalue']:.4f})" if "linear_max_abs_eigenvalue" in r else ""),
        f"  {r['cycles_completed']}/{r['cycles']} cycles from theta'(0) + {args.delta_theta_dot:g}: status "
        f"{r['status']}; section errors {errs}; peak torque {r['peak_torque']:.2f} N m ({r['wall_time']:.0f} s)",
    ])
    return 0


def cmd_robustness(args) -> int:
    from ..studies import semiquad_robustness as rb
    gait = _gait(args.gait)
    if args.cycles < 1:
        raise ValueError(f"--cycles must be a positive integer, got {args.cycles}")
    out = output_folder(args.out)
    t0 = time.perf_counter()
    loop = rb.closed_loop(gait, args.controller)
    result = {"gait": gait.name, "controller": args.controller, "study": args.study, "cycles": args.cycles}
    lines = [f"gait {gait.name}, controller {args.controller}, study {args.study} ({args.cycles} cycles per run, "
             f"torques saturated at 40 N m; survived: all cycles done, last section error < 1e-2)"]
    runs = []
    if args.study == "theta-dot":
        for sign, key in ((+1, "delta_max_plus"), (-1, "delta_max_minus")):
            m = rb.theta_dot_margin(loop, sign, cycles=args.cycles)
            result[key] = m["delta_max"]
            runs += m["runs"]
        lines.append(f"  delta+max = {result['delta_max_plus']:+.3f} rad/s, delta-max = {result['delta_max_minus']:+.3f} rad/s")
    elif args.study == "floor":
        runs = rb.floor_study(loop, cycles=args.cycles)
    else:
        keys = {"configuration": ("theta", "q2+", "q3-", "q4+", "q5-"), "velocity": ("q2'",), "all": ("all",)}[args.study]
        devs = {k: v for k, v in rb.THESIS_DEVIATIONS.items() if k.startswith(keys)}
        runs = rb.deviation_study(loop, devs, cycles=args.cycles)
    result["rows"] = [r.to_json() for r in runs]
    result["wall_time_s"] = time.perf_counter() - t0
    for r in runs:
        errs = " ".join(f"{e:.1e}" for e in r.section_errors)
        lines.append(f"  {r.label:22s} {'survived' if r.survived else 'failed  '} {r.status:18s} {errs}")
    path = out / f"robustness_{gait.name}_{args.controller}_{args.study}.json"
    path.write_text(json.dumps(json_safe(result), indent=1))
    lines.append(f"  wrote {path} ({result['wall_time_s']:.0f} s)")
    emit(json_safe(result), args.json, lines)
    return 0


def cmd_simulate(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from .. import io
    from ..studies.semiquad import simulate_gait, simulation_figures
    gait = _gait(args.gait)
    if args.cycles < 1:
        raise ValueError(f"--cycles must be a positive integer, got {args.cycles}")
    _check_finite(args, "delta_theta_dot", "q2_offset", "q5_offset")
    out = output_folder(args.out)
    offsets = {}
    if args.q2_offset:
        offsets[1] = args.q2_offset
    if args.q5_offset:
        offsets[4] = args.q5_offset
    t0 = time.perf_counter()
    sim = simulate_gait(gait, controller=args.controller, cycles=args.cycles,
                        delta_theta_dot=args.delta_theta_dot, q_offsets=offsets)
    wall = time.perf_counter() - t0
    files = simulation_figures(gait, sim, sim.trajectory, out, gif=args.gif)
    data = io.save(sim, out / "simulation.npz")
    summary = sim.to_json()
    summary.update({"wall_time_s": wall, "files": [str(f) for f in files] + [str(data)]})
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    summary = json_safe(summary)
    emit(summary, args.json, [
        f"gait {gait.name}: {args.controller} control, theta'(0) + {args.delta_theta_dot:g}, offsets {offsets}, "
        f"{sim.cycles_completed}/{args.cycles} cycles, status {sim.status} ({wall:.1f} s)",
        "  cycle   |x_k - x*|     max|y|       max|I|     theta'+",
        *[f"  {k + 1:5d}   {e:10.3e}   {c:10.3e}   {i:10.3e}   {w:8.4f}" for k, (e, c, i, w) in
          enumerate(zip(sim.section_errors, sim.constraint_errors, sim.integral_errors, sim.section_theta_dot))],
        *[f"  wrote {f}" for f in summary["files"]],
    ])
    return 0


def cmd_gaits(args) -> int:
    from ..studies.semiquad import gait_table, load_gaits
    gaits = load_gaits(args.file)
    rows = gait_table(gaits)
    from ..studies.semiquad import FRICTION, NORMAL_MARGIN
    lines = [f"friction coefficient mu = {FRICTION:g}, normal-force margin {NORMAL_MARGIN:g} m g; "
             "|Rx|/Ry: the largest friction ratio of the ground reaction, impact: of the impulses",
             f"{'gait':20s} {'T_tot':>8s} {'speed':>8s} {'c_t':>8s} {'Froude':>8s} {'peak':>7s} {'|Rx|/Ry':>8s} "
             f"{'impact':>7s} {'Ry/mg':>6s} {'residual':>9s} {'wall[s]':>8s}"]
    for r in rows:
        lines.append(f"{r['name']:20s} {r['T_tot']:8.4f} {r['speed']:8.5f} {r['cost_of_transport']:8.4f} "
                     f"{r['froude']:8.5f} {r['peak_torque']:7.2f} {r['max_friction_ratio']:8.3f} "
                     f"{r['impact_friction_ratio']:7.3f} {r['min_normal_force_over_weight']:6.3f} "
                     f"{r['periodicity_residual']:9.1e} {(r['wall_time_s'] or 0):8.0f}")
    emit(json_safe({"gaits": rows, "mu": FRICTION, "normal_margin": NORMAL_MARGIN}), args.json, lines)
    return 0


def register(sub):
    sq = sub.add_parser("semiquad", help="SemiQuad studies (Hareide 2014: VHC gaits, Appendix A, chapter 7)")
    sqs = sq.add_subparsers(dest="study", required=True)
    p = sqs.add_parser("appendix-a", help="every gait of Appendix A under the physical and the velocity-preserving "
                                          "touchdown, beside the thesis's T_tot")
    p.add_argument("--impact-law", "--touchdown", dest="touchdown", nargs="+", choices=["velocity_preserving", "inelastic"],
                   default=["velocity_preserving", "inelastic"],
                   help="impact laws of the touchdowns (default both; --touchdown is the former name)")
    p.add_argument("--gaits", nargs="+", default=None, metavar="ID",
                   help="only these gaits of Appendix A, e.g. 2-velocity-long or, in the library's names, "
                        "2-speed-long (default all 18)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_appendix_a)

    p = sqs.add_parser("design", help="optimise a physical gait (inelastic impacts with the participation check, "
                                      "impact invariance by construction, |tau| <= 40), warm-started from the library")
    p.add_argument("--order", type=int, required=True, help="Bezier order N (2..5 in the thesis)")
    p.add_argument("--step-length", choices=["short", "medium", "long"], required=True,
                   help="step length of the gait (Hareide Appendix A)")
    p.add_argument("--objective", choices=["energy", "speed"], required=True,
                   help="energy: cost of transport; speed: cycle time T_tot")
    p.add_argument("--out", default=None, help="save the gait here (.json or .npz, leggedhybrid.io)")
    p.add_argument("--maxiter", type=int, default=50, help="SLSQP iterations per start (default 50)")
    p.add_argument("--random-starts", type=int, default=0, help="extra perturbed starts (default 0)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random starts" + " (default %(default)s)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_executor_arguments(p)
    p.set_defaults(func=cmd_design)

    p = sqs.add_parser("stabilize", help="orbital stabilisation by transverse linearisation (Hareide ch. 8-9): "
                                         "closed-loop Poincare eigenvalues and cycles from a perturbed start")
    p.add_argument("--gait", required=True, help="a gait file (leggedhybrid.io) or a shipped gait's name")
    p.add_argument("--controller", choices=["none", "place", "lqr", "riccati", "sdp"], default="riccati",
                   help="none: the tracker Kp=400, Kd=40 alone; place: constant gain (9.2.1); lqr: pointwise "
                        "CARE (9.2.2); riccati: periodic hybrid Riccati; sdp: Gusev's SDP (9.3) (default riccati)")
    p.add_argument("--cycles", type=int, default=10, help="gait cycles to run (default 10)")
    p.add_argument("--delta-theta-dot", type=float, default=0.05,
                   help="error added to theta'(0) [rad/s] (default 0.05, Hareide 9.2)")
    p.add_argument("--sdp-degree", type=int, default=None, help="sdp: polynomial degree M per segment (default 4)")
    p.add_argument("--sdp-samples", type=int, default=None, help="sdp: LMI sample times N per phase (default 40)")
    p.add_argument("--sdp-segments", type=int, default=None, help="sdp: polynomial pieces per phase (default 4)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_stabilize)

    p = sqs.add_parser("robustness", help="robustness of a stabilised gait (Hareide ch. 10): errors on theta'(0), "
                                          "the configuration, the velocities, all at once, floor height")
    p.add_argument("--gait", required=True, help="a gait file (leggedhybrid.io) or a shipped gait's name")
    p.add_argument("--controller", choices=["none", "place", "lqr", "riccati", "sdp"], default="riccati",
                   help="the controller (default riccati; none: the tracker alone)")
    p.add_argument("--study", choices=["theta-dot", "configuration", "velocity", "all", "floor"], required=True,
                   help="theta-dot: bisection for delta+max, delta-max (10.2.1); configuration (10.2.2); "
                        "velocity (10.2.3); all (10.2.4, delta_tot); floor (10.3)")
    p.add_argument("--cycles", type=int, default=6, help="cycles per run (default 6)")
    p.add_argument("--out", required=True, help="output folder (the table as JSON)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_robustness)

    p = sqs.add_parser("simulate", help="run the full 10-state model on a gait (Hareide chapter 7)")
    p.add_argument("--gait", required=True, help="a gait file (leggedhybrid.io) or a shipped gait's name, "
                                                 "e.g. 3-energy-long")
    p.add_argument("--delta-theta-dot", type=float, default=0.0, help="error added to theta'(0) [rad/s]")
    p.add_argument("--q2-offset", type=float, default=0.0, help="error added to q2(0) [rad] (7.2.2)")
    p.add_argument("--q5-offset", type=float, default=0.0, help="error added to q5(0) [rad] (7.2.2)")
    p.add_argument("--cycles", type=int, default=1, help="gait cycles to run (default 1)")
    p.add_argument("--controller", choices=["vhc", "feedforward"], default="vhc",
                   help="constraint-enforcing feedback (default) or the nominal torques replayed per phase")
    p.add_argument("--gif", action="store_true", help="also write a stick-figure animation")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_simulate)

    p = sqs.add_parser("gaits", help="table of the shipped physical gaits")
    p.add_argument("--file", default=None, help="another gait file instead of the shipped one")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_gaits)
