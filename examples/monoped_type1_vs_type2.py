"""Type-1 against type-2 trajectories of the monoped (Sobotka Fig. 4.9).

A = 0.05 rad, omega = 5.5 rad/s: both one-phase solutions, their stability, and
along the left tilt alpha, alpha', alpha'', beta against beta_d, and the split
of alpha'' by the first row of (4.17):
    alpha'' = -n_1 / m_11 (gravity, Coriolis, centrifugal) - m_12 / m_11 beta'' (coupling).

    MPLBACKEND=Agg python examples/monoped_type1_vs_type2.py [--out DIR]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from leggedhybrid import viz
from leggedhybrid.studies.monoped import MonopedRocking, acceleration_split, plan_rocking


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures/monoped/fig_4_9", help="output folder")
    ap.add_argument("--A", type=float, default=0.05)
    ap.add_argument("--omega", type=float, default=5.5)
    args = ap.parse_args(argv)
    plans = plan_rocking(args.A, args.omega, 1)
    fig, axes = plt.subplots(5, 2, figsize=(10, 10), sharex="col")
    print(f"monoped type 1 vs type 2 at A = {args.A}, omega = {args.omega} (Fig. 4.9)")
    for col, pl in enumerate(plans):
        if not pl.success:
            print(f"  {pl.family}: {pl.message}")
            continue
        gait = MonopedRocking(args.A, args.omega)
        s = acceleration_split(gait, pl.motion)
        tail = s.t > s.t[-1] - 0.25 * (s.t[-1] - s.t[0])
        print(f"  {pl.family}: t0 = {pl.t0_fraction:.4f} pi/omega, max |lambda| = {pl.max_abs_eigenvalue:.4f} "
              f"({'stable' if pl.stable else 'unstable'}); last quarter of the tilt: mean coupling part "
              f"{s.coupling_part[tail].mean():+.3f}, mean gravity part {s.gravity_part[tail].mean():+.3f} rad/s^2")
        ax = axes[:, col]
        ax[0].plot(s.t, s.alpha, "k")
        ax[0].set_ylabel("alpha")
        ax[0].set_title(f"{pl.family}, max |lambda| = {pl.max_abs_eigenvalue:.3f}", fontsize=10)
        ax[1].plot(s.t, s.alpha_dot, "k")
        ax[1].set_ylabel("alpha_dot")
        ax[2].plot(s.t, s.alpha_ddot, "k")
        ax[2].set_ylabel("alpha_ddot")
        ax[3].plot(s.t, s.beta, "k")
        ax[3].plot(s.t, s.beta_d, "k--", lw=0.9)
        ax[3].axhline(np.pi / 2, color="0.6", lw=0.7)
        ax[3].set_ylabel("beta, beta_d")
        ax[4].plot(s.t, s.coupling_part, "k-", label="-m12/m11 beta''")
        ax[4].plot(s.t, s.gravity_part, "k-.", label="-n1/m11")
        ax[4].axhline(0, color="0.6", lw=0.7)
        ax[4].set_ylabel("alpha'' parts")
        ax[4].set_xlabel("t [s]")
        ax[4].legend(fontsize=7)
    fig.tight_layout()
    f = viz.save_figure(fig, Path(args.out) / "fig_4_9.png", dpi=130)
    print(f"  wrote {f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
