"""``leggedhybrid demo``: the main job."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

ORDER = 0


def cmd_demo(args) -> int:
    """Walk the passive compass gait and draw it: snapshots, phase portrait, GIF."""
    import matplotlib
    matplotlib.use("Agg")
    from .. import viz
    from ..hybrid import simulate
    from ..studies import passive_gait

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    print("leggedhybrid demo: the passive compass gait on a 0.0525 rad slope (Sobotka 2.3.1)")
    g = passive_gait(slope=0.0525)
    print(f"  limit cycle: step period {g.step_period:.4f} s, speed {g.speed:.4f} m/s, "
          f"max |lambda| = {g.max_abs_eigenvalue:.4f} ({'stable' if g.stable else 'unstable'})")
    from ..models import compass_gait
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



def register(sub):
    d = sub.add_parser("demo", help="walk the compass gait and write figures and an animation")
    d.add_argument("--out", default="leggedhybrid-demo", help="output folder (default: ./leggedhybrid-demo)")
    d.add_argument("--steps", type=int, default=20, help="number of steps to walk (default 20)")
    d.set_defaults(func=cmd_demo)
