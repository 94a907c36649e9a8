"""``leggedhybrid monoped ...``: Sobotka 3.4 (planning), 4.3.2 (stability maps), 5.3.4 (ZMP zero dynamics).

The figure helpers here (``map_figure``, ``support_figure``, ``zero_dynamics_figure``,
``switching_figure``, ``admissible_figure``) are shared with the example scripts.
"""
from __future__ import annotations

import json
import time

import numpy as np

from .common import (add_executor_arguments, describe_executor, emit, executor_from_args, fmt_eig, grid,
                     json_safe,
                     output_folder, shutdown_executor)

ORDER = 20
MAPS = {"type2": (1, "type2", "Fig. 4.8: one phase, type 2"), "type1": (1, "type1", "one phase, type 1"),
        "support": (2, "support", "Fig. 4.10: two phases")}


# ------------------------------------------------------------------ figures
def map_figure(m, ax=None, title=None):
    """Figs. 4.8/4.10: circles stable (larger = smaller max |lambda|), crosses unstable, squares infeasible.

    Diamonds: feasible but not analysed (Sigma not reached or the plan not repeated); dots: no solution.
    """
    import matplotlib.pyplot as plt

    from ..viz import stability_panel
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.6, 4.4))
    fig = ax.figure
    analysed = m.success & m.poincare_ok
    # squares: solved but not feasible (4.3.2); diamonds: feasible, but the hybrid model does not repeat
    # the plan or never reaches Sigma (no eigenvalues)
    stability_panel(ax, m.omega, m.A, np.where(analysed, m.max_abs_eigenvalue, np.nan), m.success, m.feasible,
                    title=title or f"monoped, {m.phases} phase(s), {m.family}")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.8)   # outside: no overlap
    fig.tight_layout()
    return fig, ax


def support_figure(m):
    """Fig. 4.11: stable-support share and maximum tilt against max |lambda| (feasible two-phase solutions)."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    ok = m.success & m.feasible & m.poincare_ok
    lam = m.max_abs_eigenvalue[ok]
    for ax, x, label in ((axes[0], 100 * m.support_share[ok], "stable support [% of the half period]"),
                         (axes[1], m.max_alpha[ok], "max tilt angle alpha [rad]")):
        st = lam < 1
        ax.scatter(x[st], lam[st], marker="o", facecolors="none", edgecolors="tab:blue", label="stable")
        ax.scatter(x[~st], lam[~st], marker="x", color="tab:red", label="unstable")
        ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
        ax.set_xlabel(label)
    axes[0].set_ylabel("max |lambda|")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig, axes


def zero_dynamics_figure(portraits, axes=None, velocity=10.0):
    """Fig. 5.4: phase portraits of the ZMP-held zero dynamics, one panel per edge."""
    import matplotlib.pyplot as plt

    from ..studies.monoped import zero_dynamics
    if axes is None:
        fig, axes = plt.subplots(1, len(portraits), figsize=(5.2 * len(portraits), 4.3), squeeze=False)
        axes = axes[0]
    fig = axes[0].figure
    for ax, por in zip(axes, portraits):
        zd = zero_dynamics(por.edge)
        lo, hi = por.centre[0] - np.pi - 0.9, por.centre[0] + np.pi + 0.9
        b = np.linspace(lo, hi, 71)
        v = np.linspace(-velocity, velocity, 41)
        B, V = np.meshgrid(b, v)
        U = V
        W = np.vectorize(lambda bb, vv: zd.acceleration(np.array([bb, vv])))(B, V)
        ax.streamplot(B, V, U, W, density=1.1, color="0.75", linewidth=0.7, arrowsize=0.7)
        for z, k in zip(por.separatrices, por.kinds):
            ax.plot(z[0], z[1], "-" if k.startswith("stable") else "--", color="tab:red", lw=1.4)
        for z in por.orbits:
            ax.plot(z[0], z[1], color="tab:blue", lw=0.9)
        for k in (0, -1):
            ax.plot(por.saddle[0] + 2 * np.pi * k, 0, "o", color="tab:red",
                    label="saddle (CoM above the edge)" if k == 0 else None)
        ax.plot(*por.centre, "o", mfc="none", color="tab:green", label="centre (link hanging)")
        ax.set_xlim(lo, hi)
        ax.set_ylim(-velocity, velocity)
        ax.set_xlabel("beta [rad]")
        ax.set_ylabel("beta_dot [rad/s]")
        ax.set_title(f"ZMP on the {por.edge} foot edge", fontsize=10)
    axes[0].legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    return fig, axes


def switching_figure(portraits, trajectories):
    """Fig. 5.5: the two zero dynamics' separatrices (left: solid, right: dashed) and switched orbits."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.3))
    for por in portraits:
        ls = "-" if por.edge == "left" else "--"
        for z in por.separatrices:
            # up to where the branch first leaves (0, pi): beyond it the homoclinic loop comes back
            # over the same curve, and two overlapping dash patterns would look solid
            out = np.nonzero((z[0] < 0) | (z[0] > np.pi))[0]
            z = z[:, : out[0] + 1] if out.size else z
            axes[0].plot(z[0], z[1], ls, color="k", lw=1.1)
    axes[0].axvline(np.pi / 2, color="tab:purple", lw=1, label="switching surface beta = pi/2")
    for t, z in trajectories:
        axes[1].plot(z[0], z[1], lw=1.0)
    axes[1].axvline(np.pi / 2, color="tab:purple", lw=1)
    for ax in axes:
        ax.set_xlim(0, np.pi)
        ax.set_ylim(-8, 8)
        ax.set_xlabel("beta [rad]")
        ax.set_ylabel("beta_dot [rad/s]")
    axes[0].set_title("separatrices: left edge (solid), right edge (dashed)", fontsize=9)
    axes[1].set_title("switched ZMP control: bounded orbits", fontsize=9)
    axes[0].legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    return fig, axes


def admissible_figure(region, ax=None):
    """Fig. 5.6: the admissible region A, B, C between the separatrices."""
    import matplotlib.pyplot as plt
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.2, 4.4))
    fig = ax.figure
    ax.fill_between(region.beta, region.lower, region.upper, color="tab:blue", alpha=0.18, lw=0)
    ax.plot(region.beta, region.upper, "-", color="k", label="separatrix, ZMP on the left edge")
    ax.plot(region.beta, region.lower, "--", color="k", label="separatrix, ZMP on the right edge")
    for b in (region.beta_right_saddle, region.beta_left_saddle):
        ax.axvline(b, color="0.6", lw=0.7, ls=":")
    top = np.nanmax(region.upper[np.isfinite(region.upper)])
    for name, b in (("A", 0.5 * region.beta_right_saddle),
                    ("B", 0.5 * (region.beta_right_saddle + region.beta_left_saddle)),
                    ("C", 0.5 * (region.beta_left_saddle + np.pi))):
        ax.text(b, 0.5 * (np.interp(b, region.beta, region.upper) + np.interp(b, region.beta, region.lower)), name,
                ha="center", va="center", fontsize=12, weight="bold")
    ax.set_xlim(0, np.pi)
    ax.set_ylim(-min(top, 15), min(top, 15))
    ax.set_xlabel("beta [rad]")
    ax.set_ylabel("beta_dot [rad/s]")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    return fig, ax


# ----------------------------------------------------------------- commands
def _plan_line(pl):
    d = pl.to_json()
    head = f"  {pl.family}: " + ("no solution: " + pl.message if not pl.success else
                                 f"t0 = {pl.t0:.8f} s = {pl.t0_fraction:.4f} pi/omega")
    if not pl.success:
        return [head]
    lines = [head]
    if pl.phases == 2:
        lines.append(f"    t1 = {pl.t1:.8f} s, stable support {100 * pl.support_share:.1f} % of pi/omega")
    lines.append(f"    beta0 = {pl.beta0:.8f}, beta_dot0 = {pl.beta_dot0:.8f}, max alpha = {pl.max_alpha:.5f} rad")
    if pl.poincare_ok:
        lines.append(f"    eigenvalues: {fmt_eig(pl.eigenvalues)}   max |lambda| = {pl.max_abs_eigenvalue:.6f} "
                     f"({'stable' if pl.stable else 'unstable'})")
    else:
        lines.append(f"    {pl.message}")
    flags = [k for k in ("causal", "zmp_inside", "alpha_nonnegative", "no_topple", "contact", "starts_as_planned")
             if k in d]
    lines.append("    checks: " + ", ".join(f"{k}={'yes' if d[k] else 'NO'}" for k in flags))
    return lines


def cmd_plan(args) -> int:
    from ..studies.monoped import plan_rocking
    plans = plan_rocking(args.A, args.omega, args.phases, jacobian_method=args.jacobian)
    out = {"A": args.A, "omega": args.omega, "phases": args.phases, "solutions": [pl.to_json() for pl in plans]}
    lines = [f"monoped, beta_d = pi/2 + {args.A:g} sin({args.omega:g} t), K_P = 100, K_D = 10 sqrt 2, "
             f"{args.phases}-phase problem (Sobotka 3.4.{args.phases})"]
    for pl in plans:
        lines += _plan_line(pl)
    emit(out, args.json, lines)
    return 0 if any(pl.success for pl in plans) else 1


def cmd_stability_map(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from .. import io, viz
    from ..studies.monoped import A_RANGE, OMEGA_RANGE, stability_map
    A = grid(args.A_values, "A-values", *A_RANGE, "rad")
    W = grid(args.omega_values, "omega-values", *OMEGA_RANGE, "rad/s")
    which = [w.strip() for w in args.maps.split(",") if w.strip()]
    unknown = [w for w in which if w not in MAPS]
    if unknown or not which:
        raise ValueError(f"--maps must list some of {list(MAPS)}, got {args.maps!r}")
    ex = executor_from_args(args)
    ran_on = describe_executor(ex, args)
    summary = {"grid": [len(A), len(W)], "A": A.tolist(), "omega": W.tolist(), **ran_on, "maps": {}}
    try:
        out = output_folder(args.out)
        for name in which:
            phases, family, title = MAPS[name]
            saved = out / f"map_{name}.npz"
            if args.reuse and saved.exists():
                m = io.load(saved)           # redraw a saved map; its wall_time is that of the run that made it
                if m.A.shape != A.shape or not (np.allclose(m.A, A) and np.allclose(m.omega, W)):
                    raise ValueError(f"--reuse: {saved} holds another grid (A {m.A.tolist()}, omega "
                                     f"{m.omega.tolist()}); pass the same --A-values/--omega-values or drop --reuse")
                wall = float(m.wall_time)
                files = [str(saved)]
            else:
                t0 = time.perf_counter()
                m = stability_map(A, W, phases, family, executor=ex, progress=not args.json, jacobian_method=args.jacobian)
                wall = time.perf_counter() - t0
                files = [str(io.save(m, saved))]
            fig, _ = map_figure(m, title=title)
            files.append(str(viz.save_figure(fig, out / f"map_{name}.png", dpi=130)))
            if phases == 2:
                fig, _ = support_figure(m)
                files.append(str(viz.save_figure(fig, out / "fig_4_11.png", dpi=130)))
            ok = m.stable & m.feasible
            best = None
            if ok.any():
                i, j = np.unravel_index(np.argmin(np.where(ok, m.max_abs_eigenvalue, np.inf)), ok.shape)
                best = {"A": float(A[i]), "omega": float(W[j]), "max_abs_eigenvalue": float(m.max_abs_eigenvalue[i, j])}
            summary["maps"][name] = {"wall_time_s": wall, **m.counts(), "best": best,
                                     "stable_points": [[float(A[i]), float(W[j])] for i, j in zip(*np.nonzero(ok))],
                                     "files": files}
    finally:
        shutdown_executor(ex)
    (out / "summary.json").write_text(json.dumps(json_safe(summary), indent=1, allow_nan=False))
    lines = []
    for name, s in summary["maps"].items():
        lines += [f"{MAPS[name][2]}: {len(A)} x {len(W)} grid in {s['wall_time_s']:.1f} s "
                  f"({ran_on['workers']} worker(s), {ran_on['executor']})",
                  f"  solved {s['solved']}, feasible {s['feasible']}, infeasible {s['infeasible']}, "
                  f"stable {s['stable_feasible']}, unstable {s['unstable_feasible']}, Sigma not reached "
                  f"{s['no_return']}", f"  smallest max |lambda|: {s['best']}",
                  *[f"  wrote {f}" for f in s["files"]]]
    emit(summary, args.json, lines)
    return 0


def cmd_zero_dynamics(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from .. import viz
    from ..studies.monoped import admissible_region, switched_zmp_trajectory, zero_dynamics_portrait
    out = output_folder(args.out)
    pors = [zero_dynamics_portrait(e) for e in ("left", "right")]
    reg = admissible_region()
    trajs = [switched_zmp_trajectory(np.pi / 2 + d, 0.0, t_max=3.0) for d in (0.1, 0.25, 0.35)]
    files = []
    fig, _ = zero_dynamics_figure(pors)
    files.append(str(viz.save_figure(fig, out / "fig_5_4.png", dpi=130)))
    # Fig. 5.5 needs both edges' separatrices over the whole of (0, pi): a window holding both saddles
    wide = [zero_dynamics_portrait(e, beta_range=(-2.5, np.pi + 0.5), orbit_starts=[]) for e in ("left", "right")]
    fig, _ = switching_figure(wide, trajs)
    files.append(str(viz.save_figure(fig, out / "fig_5_5.png", dpi=130)))
    fig, _ = admissible_figure(reg)
    files.append(str(viz.save_figure(fig, out / "fig_5_6.png", dpi=130)))
    res = {"edges": {p.edge: {"zmp": p.r, "saddle_beta": float(p.saddle[0]),
                              "saddle_eigenvalues": [float(np.real(v)) for v in p.saddle_eigenvalues],
                              "com_x_at_saddle": p.com_x_at_saddle, "centre_beta": float(p.centre[0]),
                              "centre_frequency": float(np.max(np.abs(np.imag(p.centre_eigenvalues))))}
                     for p in pors},
           "admissible_at_upright": [float(np.interp(np.pi / 2, reg.beta, reg.lower)),
                                     float(np.interp(np.pi / 2, reg.beta, reg.upper))],
           "files": files}
    lines = ["ZMP-held zero dynamics of the monoped in stable support (Sobotka 5.3.4)"]
    for e, d in res["edges"].items():
        lines.append(f"  {e} edge (r_zmp = {d['zmp']:g} m): saddle at beta = {d['saddle_beta']:.6f} rad "
                     f"(CoM x = {d['com_x_at_saddle']:.2e} m from the left edge), eigenvalues "
                     f"{d['saddle_eigenvalues'][0]:+.4f}, {d['saddle_eigenvalues'][1]:+.4f}; centre at beta = "
                     f"{d['centre_beta']:.6f} rad, {d['centre_frequency']:.4f} rad/s")
    lo, up = res["admissible_at_upright"]
    lines.append(f"  admissible beta_dot at beta = pi/2: [{lo:.4f}, {up:.4f}] rad/s")
    lines += [f"  wrote {f}" for f in files]
    emit(res, args.json, lines)
    return 0


def register(sub):
    mo = sub.add_parser("monoped", help="monoped studies (Sobotka 2.3.2, 3.4, 4.3.2, 5.3.4)")
    mos = mo.add_subparsers(dest="study", required=True)
    p = mos.add_parser("plan", help="plan the rocking motion (BVP of 3.4.1 / 3.4.2), check it and analyse its "
                                    "stability (4.3.2)")
    p.add_argument("--A", type=float, default=0.05, help="amplitude A of beta_d = pi/2 + A sin(omega t) [rad] (default %(default)s)")
    p.add_argument("--omega", type=float, default=7.0, help="frequency omega [rad/s] (default %(default)s)")
    p.add_argument("--phases", type=int, choices=[1, 2], default=1,
                   help="1: tilting only (3.4.1, two families), 2: stable support then tilting (3.4.2) (default %(default)s)")
    p.add_argument("--jacobian", choices=["sensitivity", "central"], default="sensitivity",
                   help="DP by trajectory sensitivities (4.10) or central differences (as the thesis, (4.14)); "
                        "default sensitivity")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_plan)
    p = mos.add_parser("stability-map", help="stability and feasibility over an (A, omega) grid (Figs. 4.8, "
                                             "4.10, 4.11)")
    p.add_argument("--out", required=True, help="output folder for figures and data")
    p.add_argument("--maps", default="type2,support",
                   help=f"comma-separated maps among {list(MAPS)} (default type2,support)")
    p.add_argument("--A-values", default="0.05:0.35:0.05", help="START:STOP:STEP (default 0.05:0.35:0.05)")
    p.add_argument("--omega-values", default="0.5:7:0.5", help="START:STOP:STEP (default 0.5:7:0.5)")
    p.add_argument("--jacobian", choices=["sensitivity", "central"], default="sensitivity",
                   help="DP by trajectory sensitivities (4.10) or central differences (4.14); default sensitivity")
    p.add_argument("--reuse", action="store_true",
                   help="reload OUT/map_NAME.npz where it exists (same grid) and only redraw the figures")
    add_executor_arguments(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_stability_map)
    p = mos.add_parser("zero-dynamics", help="ZMP-held zero dynamics, switching and the admissible region "
                                             "(Figs. 5.4-5.6)")
    p.add_argument("--out", required=True, help="output folder for figures")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_zero_dynamics)
