"""Hareide chapter 7: the full 10-state model on a designed gait, with and without initial errors.

For one shipped physical gait (default ``2-energy-medium``) runs the full model

* from the exact initial state under (a) the nominal torques replayed per phase and
  (b) constraint-enforcing feedback (VHC): the reduced gait is reproduced;
* with theta'(0) + delta, delta in {0.02, 0.05, 0.2, 0.7} (7.2.1), over ``--cycles`` cycles;
* with q2(0), q5(0) + (0.01, 0.055) and (0.02, 0.11) (7.2.2),

prints the error after every cycle (max |x_k - x*| at the section after the touchdown 4-1,
max |y| and max |I| along the cycle) and writes

    errors.json                  every run's numbers
    fig9_phase_portraits.png     theta-theta' for the delta runs (cf. Hareide Fig. 9)
    fig10_configuration.png      the posture after the first cycle for delta = 0.05 (Fig. 10)
    fig11_joints.png             q2..q5 against time with the q2/q5 offsets (Fig. 11)
    fig12_phase_portrait.png     theta-theta' with the q2/q5 offsets (Fig. 12)
    error_growth.png             |x_k - x*| against the cycle k

    MPLBACKEND=Agg python examples/semiquad_errors.py [--gait NAME] [--cycles K] [--controller vhc] [--out DIR]
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from leggedhybrid import viz
from leggedhybrid.studies.semiquad import _robot, gait_by_name, load_gaits, nominal, simulate_gait

DELTAS = (0.02, 0.05, 0.2, 0.7)
OFFSETS = ((0.01, 0.055), (0.02, 0.11))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gait", default=None, help="shipped gait name (default 2-energy-medium, else the first)")
    ap.add_argument("--cycles", type=int, default=4, help="cycles per perturbed run (default 4)")
    ap.add_argument("--controller", choices=["vhc", "feedforward"], default="vhc")
    ap.add_argument("--out", default="figures/semiquad_errors", help="output folder")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    names = [g.name for g in load_gaits()]
    name = args.gait or ("2-energy-medium" if "2-energy-medium" in names else names[0])
    gait = gait_by_name(name)
    sol = nominal(gait)
    robot = _robot()
    runs = {}

    def run(label, **kw):
        t0 = time.perf_counter()
        sim = simulate_gait(gait, **kw)
        traj = sim.trajectory
        runs[label] = (sim, traj)
        print(f"{label:34s} {sim.status:18s} cycles {sim.cycles_completed}/{sim.cycles}  ({time.perf_counter() - t0:.0f} s)")
        for k, (e, c, i) in enumerate(zip(sim.section_errors, sim.constraint_errors, sim.integral_errors)):
            print(f"    cycle {k + 1}: |x_k - x*| = {e:.3e}   max|y| = {c:.3e}   max|I| = {i:.3e}")
        return sim

    print(f"gait {name}: T_tot = {gait.T_tot:.4f} s, theta0' = {gait.theta_dot0:.4f} rad/s")
    run("exact, feed-forward", controller="feedforward", cycles=1)
    run("exact, VHC", controller="vhc", cycles=1)
    for d in DELTAS:
        run(f"theta'(0) + {d}, {args.controller}", controller=args.controller, cycles=args.cycles, delta_theta_dot=d)
    for d1, d2 in OFFSETS:
        run(f"q2 + {d1}, q5 + {d2}, {args.controller}", controller=args.controller, cycles=args.cycles,
            q_offsets={1: d1, 4: d2})
    (out / "errors.json").write_text(json.dumps({k: v[0].to_json() for k, v in runs.items()}, indent=1))

    fig, ax = plt.subplots(figsize=(7, 4.5))
    viz.hzd_phase_portrait(sol, ax=ax, color="k", label="designed")
    for k, d in enumerate(DELTAS):
        sim, traj = runs[f"theta'(0) + {d}, {args.controller}"]
        for s in traj.segments:
            ax.plot(np.real(s.x[0]), np.real(s.x[5]), "-", color=f"C{k}", lw=1.0)
        ax.plot([], [], color=f"C{k}", label=f"delta = {d} ({sim.status}, {sim.cycles_completed} cycles)")
    ax.set_title(f"{name}: theta'(0) + delta, {args.controller} control (cf. Hareide Fig. 9)")
    ax.legend(fontsize="x-small")
    viz.save_figure(fig, out / "fig9_phase_portraits.png", dpi=120)
    plt.close(fig)

    sim, traj = runs[f"theta'(0) + 0.05, {args.controller}"]
    world = viz.world_trajectory(traj, robot, "stance")
    sec = [e for e in traj.events if e.transition in ("touchdown41", "early41")]
    t_end = sec[0].t if sec else traj.final_time
    fig, ax = plt.subplots(figsize=(6, 3))
    viz.draw_robot(ax, robot, world(0.0)[:7], color="0.6", label="start")
    viz.draw_robot(ax, robot, world(t_end)[:7], color="C0", label="after the first cycle")
    viz.draw_ground(ax, robot, (-0.3, 1.0))
    ax.set_aspect("equal")
    ax.legend(fontsize="small")
    ax.set_title("theta'(0) + 0.05 (cf. Hareide Fig. 10)")
    viz.save_figure(fig, out / "fig10_configuration.png", dpi=120)
    plt.close(fig)

    nom = viz.nominal_samples(sol)
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for k, a in enumerate(axes.ravel()):
        a.plot(nom["t"], nom["q"][k + 1], "k-", lw=1.6, label="nominal")
        for j, (d1, d2) in enumerate(OFFSETS):
            s = runs[f"q2 + {d1}, q5 + {d2}, {args.controller}"][0]
            a.plot(s.t, s.x[k + 1], "-", color=f"C{j}", lw=1.0, label=f"q2 + {d1}, q5 + {d2}")
        a.set_ylabel(f"q{k + 2} [rad]")
    for a in axes[1]:
        a.set_xlabel("t [s]")
    axes[0, 0].legend(fontsize="x-small")
    viz.save_figure(fig, out / "fig11_joints.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    viz.hzd_phase_portrait(sol, ax=ax, color="k", label="designed")
    for j, (d1, d2) in enumerate(OFFSETS):
        _, traj = runs[f"q2 + {d1}, q5 + {d2}, {args.controller}"]
        for s in traj.segments:
            ax.plot(np.real(s.x[0]), np.real(s.x[5]), "-", color=f"C{j}", lw=1.0)
        ax.plot([], [], color=f"C{j}", label=f"q2 + {d1}, q5 + {d2}")
    ax.legend(fontsize="small")
    ax.set_title("initial joint errors (cf. Hareide Fig. 12)")
    viz.save_figure(fig, out / "fig12_phase_portrait.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    for label, (sim, _) in runs.items():
        if len(sim.section_errors) and "exact" not in label:
            ax.semilogy(np.arange(1, len(sim.section_errors) + 1), sim.section_errors, "o-", label=label)
    ax.set_xlabel("cycle k")
    ax.set_ylabel("max |x_k - x*|")
    ax.legend(fontsize="x-small")
    viz.save_figure(fig, out / "error_growth.png", dpi=120)
    plt.close(fig)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
