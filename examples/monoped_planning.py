"""Planned rocking of the monoped (Sobotka 3.4): Figs. 3.8 and 3.10.

Fig. 3.8: the one-phase problem (3.4.1) at A = 0.05 rad, omega = 7 rad/s has two
solutions, t0 = 0.0398 pi/omega (type 1) and t0 = 0.9341 pi/omega (type 2) in
the thesis. Both are simulated in the full hybrid model for two periods: tilt
angle alpha (left tilting positive, right tilting negative) and beta against
beta_d.

Fig. 3.10: the two-phase problem (3.4.2) at A = 0.2 rad, omega = 5 rad/s:
stable support until the ZMP reaches the left edge, then tilting; alpha, beta
and the ZMP during stable support with the foot area shaded.

    MPLBACKEND=Agg python examples/monoped_planning.py [--out DIR]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from leggedhybrid import viz
from leggedhybrid.studies.monoped import MonopedRocking, plan_rocking


def _series(gait, traj, dt=0.002):
    t, X, modes = traj.sample(dt)
    beta_d = np.array([gait.reference(tk)[0][0] for tk in t])
    zmp = np.full(t.shape, np.nan)
    for k, (tk, x, m) in enumerate(zip(t, X.T, modes)):
        if m == "support":
            zmp[k] = gait.robot.zmp(x, gait.controller(tk, x, "support"))
    return t, X, beta_d, zmp, modes


def fig_3_8(out: Path):
    plans = plan_rocking(0.05, 7.0, 1)
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex="col")
    for col, pl in enumerate(plans):
        gait = MonopedRocking(pl.A, pl.omega)
        traj = gait.simulate(pl.motion.p, 1, half_periods=4)
        t, X, beta_d, _, _ = _series(gait, traj)
        print(f"  {pl.family}: t0 = {pl.t0_fraction:.4f} pi/omega (thesis {'0.0398' if col == 0 else '0.9341'}), "
              f"beta0 = {pl.beta0:.6f}, beta_dot0 = {pl.beta_dot0:.6f}, max |lambda| = {pl.max_abs_eigenvalue:.4f}, "
              f"hybrid run: {traj.status} after {len(traj.events)} events")
        axes[0, col].plot(t, X[2], "k")
        axes[0, col].axhline(0, color="0.6", lw=0.7)
        axes[0, col].set_ylabel("alpha [rad]")
        axes[0, col].set_title(f"{pl.family}: t0 = {pl.t0_fraction:.4f} pi/omega", fontsize=10)
        axes[1, col].plot(t, X[3], "k", label="beta")
        axes[1, col].plot(t, beta_d, "k--", lw=0.9, label="beta_d")
        axes[1, col].set_ylabel("beta [rad]")
        axes[1, col].set_xlabel("t [s]")
    axes[1, 0].legend(fontsize=8)
    fig.suptitle("Fig. 3.8: one-phase monoped trajectories, A = 0.05 rad, omega = 7 rad/s", fontsize=10)
    fig.tight_layout()
    return viz.save_figure(fig, out / "fig_3_8.png", dpi=130)


def fig_3_10(out: Path):
    pl = plan_rocking(0.2, 5.0, 2)[0]
    if not pl.success:
        raise SystemExit(f"no two-phase solution at (0.2, 5): {pl.message}")
    gait = MonopedRocking(pl.A, pl.omega)
    traj = gait.simulate(pl.motion.p, 2, half_periods=4)
    t, X, beta_d, zmp, _ = _series(gait, traj)
    print(f"  two phases: t0 = {pl.t0_fraction:.4f} pi/omega, t1 - t0 = {100 * pl.support_share:.1f} % of pi/omega, "
          f"ZMP in support within [{pl.min_zmp:.4f}, {pl.max_zmp:.4f}] m, max alpha = {pl.max_alpha:.5f} rad, "
          f"max |lambda| = {pl.max_abs_eigenvalue:.4f}, feasible: {pl.feasible}")
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    axes[0].plot(t, X[2], "k")
    axes[0].set_ylabel("alpha [rad]")
    axes[1].plot(t, X[3], "k", label="beta")
    axes[1].plot(t, beta_d, "k--", lw=0.9, label="beta_d")
    axes[1].set_ylabel("beta [rad]")
    axes[1].legend(fontsize=8)
    axes[2].axhspan(0, gait.robot.foot_length, color="0.85", label="foot")
    axes[2].plot(t, zmp, "k")
    axes[2].set_ylabel("r_zmp [m]")
    axes[2].set_xlabel("t [s]")
    fig.suptitle("Fig. 3.10: two-phase monoped trajectory, A = 0.2 rad, omega = 5 rad/s", fontsize=10)
    fig.tight_layout()
    return viz.save_figure(fig, out / "fig_3_10.png", dpi=130)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures/monoped/planning", help="output folder")
    args = ap.parse_args(argv)
    out = Path(args.out)
    print("monoped planning (Sobotka 3.4)")
    for f in (fig_3_8(out), fig_3_10(out)):
        print(f"  wrote {f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
