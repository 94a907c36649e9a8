"""A minimal HybridSystem: a ball bouncing with restitution e (one mode, one transition).

State x = (y, v), mode "air" with y'' = -g; the guard s = y crossed downwards
(direction -1) fires the reset v+ = -e v-. The bounce times are known in closed
form, t_k = t_1 + (2 v_1 / g)(e + e^2 + ... + e^k) with t_1 = sqrt(2 h0 / g) and
v_1 = sqrt(2 g h0), and they accumulate at t_inf = t_1 (1 + e) / (1 - e) (Zeno).
The simulator does not pass through the accumulation point: it stops with status
"max_events", naming the chattering. Writes a height-vs-time plot (height.png).

    MPLBACKEND=Agg python examples/hybrid_bouncing_ball.py [--e 0.8] [--out DIR]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import leggedhybrid as lh
from leggedhybrid.hybrid import HybridSystem, Mode, Reset, Transition

G = 9.81


def ball(e: float) -> HybridSystem:
    # Callables are written with numpy operations on x only, so the complex-step
    # derivatives used for sensitivities pass through them ("0 * x[0]" keeps the
    # dtype of x in an otherwise constant entry).
    air = Mode("air", lambda t, x, u: np.array([x[1], -G + 0 * x[0]]))
    bounce = Transition("bounce", "air", guard=lambda t, x, u: x[0], direction=-1,
                        reset=lambda t, x, u: Reset(np.array([0 * x[0], -e * x[1]]), "air"))
    return HybridSystem([air], [bounce], state_names=["y", "v"], name="bouncing ball")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--e", type=float, default=0.8, help="coefficient of restitution, 0 < e < 1 (default 0.8)")
    ap.add_argument("--h0", type=float, default=1.0, help="drop height in m (default 1)")
    ap.add_argument("--out", default="figures/hybrid_bouncing_ball", help="output folder")
    args = ap.parse_args(argv)
    e, h0 = args.e, args.h0
    if not 0 < e < 1 or not h0 > 0:
        ap.error("need 0 < e < 1 and h0 > 0")

    system = ball(e)
    t1, v1 = np.sqrt(2 * h0 / G), np.sqrt(2 * G * h0)
    t_inf = t1 * (1 + e) / (1 - e)

    # 1. the first bounces against the closed form
    traj = lh.simulate(system, [h0, 0.0], (0, 3.0), "air", max_events=50)
    print(f"ball dropped from {h0} m, e = {e}: {len(traj.events)} bounces in [0, 3] s, status {traj.status!r}")
    print("   k   analytic t_k [s]   simulated t_k [s]   difference")
    for k, ev in enumerate(traj.events[:6]):
        exact = t1 + 2 * v1 / G * sum(e ** j for j in range(1, k + 1))
        print(f"  {k + 1:2d}   {exact:.12f}     {ev.t:.12f}      {ev.t - exact:+.1e}")
    ev = traj.events[0]
    print(f"  event 1: {ev.transition} {ev.source} -> {ev.target}, v- = {ev.x_minus[1]:+.6f}, "
          f"v+ = {ev.x_plus[1]:+.6f} m/s")

    # 2. sensitivity of the state at t = 1.3 s to the initial state, through every bounce
    sens = lh.simulate(system, [h0, 0.0], (0, 1.3), "air", sensitivity=True, rtol=1e-12, atol=1e-12)
    print(f"  d x(1.3) / d x0 through {sens.count('bounce')} bounces (saltation matrices):")
    for row in sens.sensitivity:
        print("    [" + "  ".join(f"{v:+.6f}" for v in row) + "]")

    # 3. run into the Zeno point: the run ends, it does not sink through the floor
    zeno = lh.simulate(system, [h0, 0.0], (0, 2 * t_inf), "air", max_events=1000)
    print(f"  long run: status {zeno.status!r} after {len(zeno.events)} bounces at t = {zeno.final_time:.9f} s "
          f"(accumulation point t_inf = {t_inf:.9f} s)")
    print(f"  {zeno.message}")

    # height against time
    out = Path(args.out)
    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    for s in zeno.segments:
        tt = np.linspace(s.t_start, s.t_end, 60)
        ax.plot(tt, [s(t)[0] for t in tt], "C0-", lw=1.3)
    ax.plot([ev.t for ev in zeno.events], [0.0] * len(zeno.events), "C3o", ms=3,
            label=f"{len(zeno.events)} bounce events")
    ax.axvline(t_inf, color="0.5", ls=":", label=r"Zeno point $t_\infty$")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("height y [m]")
    ax.set_title(f"Bouncing ball, e = {e}: simulated up to the chattering stop")
    ax.legend(fontsize="small")
    out.mkdir(parents=True, exist_ok=True)
    path = out / "height.png"
    fig.savefig(path, dpi=120, bbox_inches="tight")
    print(f"  wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
