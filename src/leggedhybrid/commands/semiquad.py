"""``leggedhybrid semiquad ...``: Hareide 2014 -- Appendix A, gait design, full-dynamics simulation."""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .common import emit, json_safe

ORDER = 40


def _fmt(v, spec=".4f"):
    return "   --  " if v is None or not np.isfinite(v) else format(v, spec)


def cmd_appendix_a(args) -> int:
    from ..studies.semiquad import appendix_a_study
    t0 = time.perf_counter()
    rows = appendix_a_study(tuple(args.touchdown))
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


def cmd_design(args) -> int:
    from .. import io
    from ..studies.semiquad import design_from_library
    t0 = time.perf_counter()
    res = design_from_library(args.order, args.step_length, args.objective, maxiter=args.maxiter,
                              progress=not args.json and not args.quiet, n_random=args.random_starts,
                              seed=args.seed)
    wall = time.perf_counter() - t0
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


def cmd_simulate(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from .. import io
    from ..studies.semiquad import gait_by_name, simulate_gait, simulation_figures
    path = Path(args.gait)
    gait = io.load(path) if path.suffix in (".json", ".npz") and path.exists() else gait_by_name(args.gait)
    if isinstance(gait, list):
        raise ValueError(f"{args.gait} holds {len(gait)} gaits; pass one (or its name, e.g. {gait[0].name!r})")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    offsets = {}
    if args.q2_offset:
        offsets[1] = args.q2_offset
    if args.q5_offset:
        offsets[4] = args.q5_offset
    t0 = time.perf_counter()
    sim, traj = simulate_gait(gait, controller=args.controller, cycles=args.cycles,
                              delta_theta_dot=args.delta_theta_dot, q_offsets=offsets, return_trajectory=True)
    wall = time.perf_counter() - t0
    files = simulation_figures(gait, sim, traj, out, gif=args.gif)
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
    lines = [f"{'gait':20s} {'T_tot':>8s} {'speed':>8s} {'c_t':>8s} {'Froude':>8s} {'peak':>7s} {'residual':>9s} "
             f"{'wall[s]':>8s}"]
    for r in rows:
        lines.append(f"{r['name']:20s} {r['T_tot']:8.4f} {r['speed']:8.5f} {r['cost_of_transport']:8.4f} "
                     f"{r['froude']:8.5f} {r['peak_torque']:7.2f} {r['periodicity_residual']:9.1e} "
                     f"{(r['wall_time_s'] or 0):8.0f}")
    emit(json_safe({"gaits": rows}), args.json, lines)
    return 0


def register(sub):
    sq = sub.add_parser("semiquad", help="SemiQuad studies (Hareide 2014: VHC gaits, Appendix A, chapter 7)")
    sqs = sq.add_subparsers(dest="study", required=True)
    p = sqs.add_parser("appendix-a", help="every gait of Appendix A under the physical and the velocity-preserving "
                                          "touchdown, beside the thesis's T_tot")
    p.add_argument("--touchdown", nargs="+", choices=["velocity_preserving", "inelastic"],
                   default=["velocity_preserving", "inelastic"])
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_appendix_a)

    p = sqs.add_parser("design", help="optimise a physical gait (inelastic impacts with the participation check, "
                                      "impact invariance by construction, |tau| <= 40), warm-started from the library")
    p.add_argument("--order", type=int, required=True, help="Bezier order N (2..5 in the thesis)")
    p.add_argument("--step-length", choices=["short", "medium", "long"], required=True)
    p.add_argument("--objective", choices=["energy", "speed"], required=True)
    p.add_argument("--out", default=None, help="save the gait here (.json or .npz, leggedhybrid.io)")
    p.add_argument("--maxiter", type=int, default=50, help="SLSQP iterations per start (default 50)")
    p.add_argument("--random-starts", type=int, default=0, help="extra perturbed starts (default 0)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_design)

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
