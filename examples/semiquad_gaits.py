"""The shipped physical SemiQuad gaits: table, phase portraits (cf. Hareide Figs. 6-8), torques and a GIF.

Loads ``data/semiquad_gaits.json`` (designed by ``examples/semiquad_design_all.py``),
re-solves every gait's hybrid zero dynamics with the physical impact (inelastic, with the participation check), prints the table
(T_tot, speed, cost of transport, Froude number, peak torque, periodicity residual) and writes

    gaits.md              the table as Markdown
    phase_portraits.png   theta-theta' of every gait, one panel per step length
    torques_<name>.png    tau_1..tau_4 over one cycle of the gait ``--gait``
    snapshots_<name>.png  stick figures over one cycle of the full model
    cycle_<name>.gif      the cycle animated (full 10-state model under VHC control)

    MPLBACKEND=Agg python examples/semiquad_gaits.py [--gait 3-energy-long] [--out DIR] [--no-gif]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from leggedhybrid import viz
from leggedhybrid.models.semiquad import TORQUE_LIMIT
from leggedhybrid.studies.semiquad import _robot, gait_by_name, gait_table_markdown, load_gaits, nominal, simulate_gait


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures/semiquad_gaits", help="output folder")
    ap.add_argument("--gait", default=None, help="gait for the torque plot and the animation (default: first)")
    ap.add_argument("--no-gif", action="store_true", help="skip the animation")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    gaits = load_gaits()
    md = gait_table_markdown(gaits)
    print(md)
    (out / "gaits.md").write_text(md)

    steps = ("short", "medium", "long")
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for ax, step in zip(axes, steps):
        for k, g in enumerate([g for g in gaits if g.step_length_name == step]):
            viz.hzd_phase_portrait(nominal(g), ax=ax, color=f"C{k}", label=g.name)
        ax.set_title(f"{step} step")
        ax.legend(fontsize="x-small")
    viz.save_figure(fig, out / "phase_portraits.png", dpi=120)
    plt.close(fig)

    g = gait_by_name(args.gait) if args.gait else gaits[0]
    sol = nominal(g)
    fig, ax = plt.subplots(figsize=(8, 4))
    t0 = 0.0
    for rec in sol.phases:
        s = rec.solution.samples(150)
        for i in range(4):
            ax.plot(t0 + s["t"], s["u"][i], color=f"C{i}", label=f"tau{i + 1}" if t0 == 0 else None)
        t0 += rec.duration
        ax.axvline(t0, color="0.7", ls=":", lw=0.8)
    for lim in (-TORQUE_LIMIT, TORQUE_LIMIT):
        ax.axhline(lim, color="k", ls="--", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("torque [N m]")
    ax.set_title(f"{g.name}: torques (35) over one cycle")
    ax.legend(fontsize="small")
    viz.save_figure(fig, out / f"torques_{g.name}.png", dpi=120)
    plt.close(fig)

    sim = simulate_gait(g, cycles=1)
    traj = sim.trajectory
    print(f"{g.name}: full model under VHC control, status {sim.status}, max |y| = {sim.constraint_errors.max():.2e}, "
          f"|x_1 - x*| = {sim.section_errors[-1]:.2e}")
    world = viz.world_trajectory(traj, _robot(), "stance")
    robot = _robot()
    fig, ax = viz.snapshot_series(robot, world, n=12)
    viz.save_figure(fig, out / f"snapshots_{g.name}.png", dpi=120)
    plt.close(fig)
    if not args.no_gif:
        path = viz.animate(robot, world, out / f"cycle_{g.name}.gif", fps=20, speed=0.5)
        print(f"wrote {path}")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
