"""Details of the planned compass gait steps (Sobotka 3.3, Fig. 3.6).

For the three walks of Fig. 3.5 (A = 0.2, 0.4, 0.6 rad at omega = 4.5 rad/s,
PFL with K_P = 100, K_D = 10 sqrt 2) this draws the planned step, i.e. the
solution of the BVP (rho_1..rho_8) read from ``PeriodicMotion.state(t)``:

    upper left   phase plots alpha vs alpha_dot and beta vs beta_dot for the
                 large (dashed), medium (solid) and small (dash-dotted) amplitude;
                 the thin dotted lines are the impact with relabelling,
                 T_feet(g_{1,-1}(x^-)) = x0, that closes each orbit
    upper right  small amplitude:  contact force R_y(t) (top), swing-foot height (bottom)
    lower left   medium amplitude: the same
    lower right  large amplitude:  the same

A negative swing-foot height is foot scuffing: the straight swing leg passes
through the ground around mid-step, so the planned steps are not feasible
without foot lifting, as the thesis remarks. R_y stays positive.

    MPLBACKEND=Agg python examples/compass_gait_fig3_6_details.py [--out DIR]

writes ``fig3_6_details.png`` (default folder ``figures/compass_gait_planned/``).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from leggedhybrid import viz

# the planning of the three walks is shared with the Fig. 3.5 script next to this one
from compass_gait_fig3_5_snapshots import OMEGA, plan_amplitudes  # noqa: E402

STYLES = {"large": "--", "medium": "-", "small": "-."}


def step_details(gait, motion, samples=801):
    """t, reduced states z = (alpha, beta, alpha', beta'), R_x, R_y, swing-foot height along the planned step."""
    robot = gait.robot
    dyn = robot.dynamics("stance_ref")
    rx, ry = dyn.mode.rows.index(("foot1", 0)), dyn.mode.rows.index(("foot1", 1))
    t = np.linspace(motion.transition_times[0], motion.transition_times[-1], samples)
    Z, Rx, Ry, H = [], [], [], []
    for tk in t:
        z = motion.state(tk)
        x = gait.closed_loop.full(z)
        u = gait.controller(tk, x, "stance_ref")
        lam = dyn.contact_forces(x[:4], x[4:], u)
        Z.append(z)
        Rx.append(lam[rx])
        Ry.append(lam[ry])
        H.append(robot.height("foot2", x))
    return t, np.array(Z).T, np.array(Rx), np.array(Ry), np.array(H)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures/compass_gait_planned", help="output folder")
    args = ap.parse_args(argv)

    plans = plan_amplitudes()
    fig = plt.figure(figsize=(11, 8.2))
    outer = fig.add_gridspec(2, 2, hspace=0.32, wspace=0.25)
    cells = {"phase": outer[0, 0], "small": outer[0, 1], "medium": outer[1, 0], "large": outer[1, 1]}
    g = cells["phase"].subgridspec(1, 2, wspace=0.42)
    ax_a, ax_b = fig.add_subplot(g[0]), fig.add_subplot(g[1])

    print(f"planned compass gait steps, omega = {OMEGA} rad/s (BVP solution, PeriodicMotion.state)")
    for label in ("large", "medium", "small"):
        gait, motion = plans[label]
        t, Z, Rx, Ry, H = step_details(gait, motion)
        ls = STYLES[label]
        ax_a.plot(Z[0], Z[2], ls, color="k", lw=1.2, label=f"{label} (A = {gait.A:g})")
        ax_b.plot(Z[1], Z[3], ls, color="k", lw=1.2, label=f"{label} (A = {gait.A:g})")
        # the impact and relabelling close the orbit: end of the step -> its start
        for ax, i, j in ((ax_a, 0, 2), (ax_b, 1, 3)):
            ax.plot([Z[i, -1], Z[i, 0]], [Z[j, -1], Z[j, 0]], ":", color="0.45", lw=0.8)

        sub = cells[label].subgridspec(2, 1, hspace=0.08)
        a1 = fig.add_subplot(sub[0])
        a2 = fig.add_subplot(sub[1], sharex=a1)
        a1.plot(t, Ry, ls, color="k", lw=1.2)
        a1.set_ylabel(r"$R_y$ [N]")
        a1.set_title(f"{label} step amplitude A = {gait.A:g} rad", fontsize=10)
        a1.tick_params(labelbottom=False)
        a1.set_ylim(0, 1.1 * Ry.max())
        a2.plot(t, 1000 * H, ls, color="k", lw=1.2)
        a2.axhline(0, color="0.5", lw=0.7)
        below = H < 0
        a2.fill_between(t, 1000 * H, 0, where=below, color="tab:red", alpha=0.3, lw=0, label="scuffing")
        a2.set_ylabel("swing foot height [mm]")
        a2.set_xlabel("t [s]")
        a2.legend(loc="upper center", fontsize=7)
        inner = slice(1, -1)
        scuff = t[inner][below[inner]]
        print(f"  {label:6s} A = {gait.A:g}: t = {t[0]:.4f} ... {t[-1]:.4f} s; "
              f"R_y in [{Ry.min():.1f}, {Ry.max():.1f}] N, "
              f"max |R_x|/R_y {np.max(np.abs(Rx) / Ry):.4f}; swing foot height min {1000 * H[inner].min():.3f} mm, "
              f"max {1000 * H.max():.1f} mm; below ground for t in [{scuff.min():.4f}, {scuff.max():.4f}] s")
    ax_a.set_xlabel(r"$\alpha$ [rad]")
    ax_a.set_ylabel(r"$\dot\alpha$ [rad/s]")
    ax_b.set_xlabel(r"$\beta$ [rad]")
    ax_b.set_ylabel(r"$\dot\beta$ [rad/s]")
    ax_a.set_title("phase plots", fontsize=10, loc="left")
    ax_a.legend(fontsize=7, loc="best")
    fig.suptitle(rf"Details of the planned compass gait steps, $\omega$ = {OMEGA} rad/s (cf. Sobotka Fig. 3.6)",
                 fontsize=11)
    path = viz.save_figure(fig, Path(args.out) / "fig3_6_details.png", dpi=130)
    print(f"  wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
