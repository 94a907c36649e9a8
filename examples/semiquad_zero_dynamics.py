"""Why the SemiQuad's gaits grow their errors although their zero dynamics contract (docs/semiquad_zero_dynamics.md).

For every shipped gait: the slope of the one-dimensional hybrid-zero-dynamics return map
theta_0' -> theta' under the three re-entry rules of ``leggedhybrid.studies.semiquad_hzd``
(the classical projection "fixed", Appendix A's "stretched", and the high-gain limit
"momentum"). For one gait (default 2-energy-medium): the full 10-state model's largest
Poincaré eigenvalue as the critically damped tracking gains grow, beside the three slopes,
drawn as a figure.

    MPLBACKEND=Agg python examples/semiquad_zero_dynamics.py [--gait NAME] [--quick] [--out DIR]

``--quick`` uses two gains (about 1 minute); the default four (about 3 minutes on one core).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from leggedhybrid.studies import semiquad as sq
from leggedhybrid.studies import semiquad_hzd as hz


def slopes_table():
    print(f"{'gait':18s} {'fixed':>9s} {'stretched':>10s} {'momentum':>9s}   (d theta'_end / d theta'_0)")
    for g in sq.load_gaits():
        s = {r: hz.return_slope(g, reentry=r) for r in hz.REENTRY}
        print(f"{g.name:18s} {s['fixed']:9.4f} {s['stretched']:10.4f} {s['momentum']:9.4f}")


def gains(name, quick, out):
    g = sq.gait_by_name(name)
    pairs = ((1600.0, 80.0), (25600.0, 320.0)) if quick else ((400.0, 40.0), (1600.0, 80.0), (6400.0, 160.0),
                                                              (25600.0, 320.0))
    t = time.perf_counter()
    study = hz.gain_study(g, pairs)
    s = study["hzd_slopes"]
    print(f"\n{name}: HZD slopes fixed {s['fixed']:.4f}, stretched {s['stretched']:.4f}, momentum {s['momentum']:.4f}")
    print(f"{'Kp':>8s} {'Kd':>6s} {'max |lambda|':>13s} {'|P(x*) - x*|':>13s}")
    for r in study["rows"]:
        print(f"{r.Kp:8.0f} {r.Kd:6.0f} {r.max_abs_eigenvalue:13.6f} {r.fixed_point_residual:13.1e}")
    print(f"({time.perf_counter() - t:.0f} s)")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    K = [r.Kp for r in study["rows"]]
    ax.semilogx(K, [r.max_abs_eigenvalue for r in study["rows"]], "ko-", label="full model, max |λ| of DP")
    for key, style in (("fixed", "b--"), ("momentum", "r-")):
        ax.axhline(s[key], color=style[0], ls=style[1:], label=f"HZD slope, {key} re-entry ({s[key]:.3f})")
    ax.axhline(1.0, color="0.6", lw=0.8)
    from matplotlib.ticker import NullFormatter
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(r"tracking gain $K_P$ [s$^{-2}$] ($K_D = 2\sqrt{K_P}$)")
    ax.set_ylabel(r"largest Poincaré eigenvalue $|\lambda|$")
    ax.set_title(f"{name}: the high-gain limit is the momentum re-entry")
    ax.legend(fontsize=8)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"zero_dynamics_gains_{name}.png"
    fig.savefig(path, dpi=150)
    print(f"figure: {path}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gait", default="2-energy-medium", help="gait of the gain study (default 2-energy-medium)")
    ap.add_argument("--quick", action="store_true", help="two gains instead of four")
    ap.add_argument("--out", default="figures", help="folder of the figure (default ./figures)")
    args = ap.parse_args(argv)
    np.set_printoptions(precision=4)
    slopes_table()
    gains(args.gait, args.quick, Path(args.out))


if __name__ == "__main__":
    main()
