"""Transverse linearisation of a SemiQuad gait (Hareide ch. 8, docs/transverse.md).

1. The monodromy of the linear hybrid transverse system (100)-(117) under the tracker
   v = -400 y - 40 y' against the full 10-state Poincaré map linearised by sensitivities.
2. Hareide 8.3, Figs 18-20: the transverse coordinates I, y, y' of the full model and of the
   linear system over the first two phases, with theta_0' + delta (v = 0).
3. Fig 21: I with a constant transverse input v (delta = 0).

    MPLBACKEND=Agg python examples/semiquad_transverse.py [--gait NAME] [--delta 0.01] [--v 0.1] [--out DIR]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from leggedhybrid.studies import semiquad as sq
from leggedhybrid.studies import semiquad_hzd as hz
from leggedhybrid.studies import semiquad_transverse as st


def monodromy(g, T):
    t = time.perf_counter()
    lin = np.linalg.eigvals(T.monodromy(T.pd_gain(4, 400.0, 40.0)))
    t_lin = time.perf_counter() - t
    t = time.perf_counter()
    full, res = hz.full_model_eigenvalues(g, 400.0, 40.0)
    t_full = time.perf_counter() - t
    lin = lin[np.argsort(-np.abs(lin))]
    print(f"{g.name}, Kp = 400, Kd = 40: |eigenvalues|")
    print("  linear transverse (9):", " ".join(f"{abs(v):.3e}" for v in lin), f"({t_lin:.1f} s)")
    print("  full model (10)      :", " ".join(f"{abs(v):.3e}" for v in full), f"({t_full:.1f} s, |P(x*)-x*| {res:.1e})")
    print(f"  largest: {abs(lin[0]):.9f} vs {abs(full[0]):.9f}")


def figures(g, T, delta, v, out):
    import matplotlib.pyplot as plt
    names = ["q2", "q3", "q4", "q5"]
    r = st.compare_linear_nonlinear(g, delta_theta_dot=delta, T=T)
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    t_off = 0.0
    for k, ph in enumerate(r["phases"]):
        tl, L = ph["t_linear"] + t_off, ph["linear"]
        tn, N = ph["t_nonlinear"] + t_off, ph["nonlinear"]
        axes[0].plot(tn, N[0], "k-", label="nonlinear" if k == 0 else None)
        axes[0].plot(tl, L[0], "r--", label="linear (100)" if k == 0 else None)
        for i in range(4):
            col = f"C{i}"
            axes[1].plot(tn, N[1 + i], "-", color=col, label=f"$y_{{{names[i]}}}$" if k == 0 else None)
            axes[1].plot(tl, L[1 + i], "--", color=col)
            axes[2].plot(tn, N[5 + i], "-", color=col, label=rf"$\dot y_{{{names[i]}}}$" if k == 0 else None)
            axes[2].plot(tl, L[5 + i], "--", color=col)
        t_off += ph["t_nonlinear"][-1]
        for ax in axes:
            ax.axvline(t_off, color="0.7", lw=0.8)
    axes[0].set_ylabel(r"$I$ [rad$^2$/s$^2$]")
    axes[1].set_ylabel(r"$y$ [rad]")
    axes[2].set_ylabel(r"$\dot y$ [rad/s]")
    axes[2].set_xlabel("t [s] (phases 1 and 2; solid: full model, dashed: linear)")
    for ax in axes:
        ax.legend(fontsize=7, ncol=4)
        ax.grid(alpha=0.3)
    fig.suptitle(rf"{g.name}: transverse coordinates with $\dot\theta_0 + {delta:g}$ (Hareide Figs 18-20)")
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    p1 = out / f"transverse_coordinates_{g.name}.png"
    fig.savefig(p1, dpi=150)
    r = st.compare_linear_nonlinear(g, delta_theta_dot=0.0, v=v, T=T)
    fig, ax = plt.subplots(figsize=(7, 3.2))
    t_off = 0.0
    for k, ph in enumerate(r["phases"]):
        ax.plot(ph["t_nonlinear"] + t_off, ph["nonlinear"][0], "k-", label="nonlinear" if k == 0 else None)
        ax.plot(ph["t_linear"] + t_off, ph["linear"][0], "r--", label="linear (100)" if k == 0 else None)
        t_off += ph["t_nonlinear"][-1]
        ax.axvline(t_off, color="0.7", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$I$ [rad$^2$/s$^2$]")
    ax.set_title(rf"{g.name}: $I$ under a constant $v = {v:g}$ rad/s$^2$ on every joint" "\n(Hareide Fig 21)",
                 fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    p2 = out / f"transverse_constant_v_{g.name}.png"
    fig.savefig(p2, dpi=150)
    print(f"figures: {p1}, {p2}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gait", default=None, help="gait name (default: the first medium-step energy gait)")
    ap.add_argument("--delta", type=float, default=0.01, help="error on theta_0' [rad/s] (default 0.01)")
    ap.add_argument("--v", type=float, default=0.1, help="constant transverse input for Fig 21 (default 0.1)")
    ap.add_argument("--out", default="figures", help="folder of the figures (default ./figures)")
    args = ap.parse_args(argv)
    gaits = sq.load_gaits()
    g = sq.gait_by_name(args.gait) if args.gait else next(
        (h for h in gaits if h.objective == "energy" and h.step_length_name == "medium"), gaits[0])
    T = st.transverse_gait(g)
    monodromy(g, T)
    figures(g, T, args.delta, args.v, Path(args.out))


if __name__ == "__main__":
    main()
