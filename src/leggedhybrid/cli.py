"""The ``leggedhybrid`` command: one subcommand per study of the theses.

    leggedhybrid demo [--out DIR]
    leggedhybrid compass-gait passive [--slope S] [--param NAME=VALUE ...] [--json]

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
