"""Stability, feasibility and speed maps of the actuated compass gait (Sobotka Figs. 4.5, 4.6).

For every (A, omega) of a grid the step of Sobotka 3.3 (beta_d = pi + A cos(omega t),
PFL with K_P = 100, K_D = 10 sqrt 2, flat ground) is planned as a BVP, checked
(R_y > 0, |R_x| < 0.8 R_y) and analysed with the phase-extended Poincaré map
(4.15)-(4.16): DP by central differences (4.14), eps = 1e-5, tolerances 1e-12.
Rows of constant A are solved by continuation along omega, in parallel with
``--workers`` processes (or on a Dask cluster with ``--scheduler``). Writes

    stability_map.npz   the StabilityMap (lh.io.load reads it back)
    fig4_5_stability.png  Fig. 4.5: stable / unstable / infeasible, marker size ~ 1 - max|lambda|
    fig4_6_speed.png      Fig. 4.6: walking speed (progression per period)
    summary.json        counts, wall time, the best point

    MPLBACKEND=Agg python examples/compass_gait_fig4_5_4_6_maps.py [--workers N] [--quick] [--out DIR]

The default grid A = 0.1:1.0:0.1 rad x omega = 3:12:1 rad/s is that of
``leggedhybrid compass-gait stability-map``; it takes a few minutes on 2 workers.
``--quick`` uses A = 0.3, 0.4, 0.5 and omega = 3, 4, 5 (a minute or less).
"""
from __future__ import annotations

import argparse
import json
import resource
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import leggedhybrid as lh
from leggedhybrid import viz
from leggedhybrid.studies import stability_map


def grid(lo, hi, step):
    return np.round(np.arange(lo, hi + step / 2, step), 10)


def make_executor(args):
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise SystemExit("--scheduler needs dask.distributed: pip install 'leggedhybrid[dist]'") from None
        return Client(args.scheduler).get_executor()
    if args.workers > 1:
        from concurrent.futures import ProcessPoolExecutor
        return ProcessPoolExecutor(args.workers)
    return None


def table(m, values, fmt):
    """Rows A (top = largest, as in the figures), columns omega."""
    head = "  A \\ omega " + "".join(f"{w:>7g}" for w in m.omega)
    lines = [head]
    for i in range(len(m.A) - 1, -1, -1):
        cells = "".join(f"{fmt(values[i, j], i, j):>7s}" for j in range(len(m.omega)))
        lines.append(f"  {m.A[i]:9.2f} " + cells)
    return lines


def _cpu_seconds():
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def draw(m, out):
    """Fig. 4.5 (two panels) and Fig. 4.6; returns the written paths."""
    # A planned step whose contact force R_y reaches zero cannot be repeated by the
    # hybrid simulator (the foot lifts off), so its max|lambda| is NaN; it is
    # infeasible and drawn as such (a square), not as an unstable cross.
    not_analysed = m.success & ~np.isfinite(m.max_abs_eigenvalue) & ~m.contact_feasible
    max_abs = np.where(not_analysed, 0.0, m.max_abs_eigenvalue)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.6), sharey=True)
    for ax, feasible, title in ((axes[0], m.contact_feasible, r"infeasible if $R_y \leq 0$"),
                                (axes[1], m.friction_feasible,
                                 rf"infeasible if $R_y \leq 0$ or $|R_x| \geq {m.friction:g}\,R_y$")):
        viz.stability_panel(ax, m.omega, m.A, max_abs, m.success, feasible, title=title,
                            xlabel=r"step frequency $\omega$ [rad/s]", ylabel="")
    axes[0].set_ylabel("step amplitude A [rad]")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle("Stability and feasibility of compass gait trajectories (cf. Sobotka Fig. 4.5); "
                 "larger circles: smaller max|$\\lambda_i$|", fontsize=11)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    paths = [viz.save_figure(fig, out / "fig4_5_stability.png", dpi=130)]
    fig, ax = plt.subplots(figsize=(7.5, 5.6))
    viz.speed_map_figure(m, ax=ax)
    ax.set_xlabel(r"step frequency $\omega$ [rad/s]")
    ax.set_ylabel("step amplitude A [rad]")
    ax.set_title("Walking velocity v [m/s] = progression in x per period (cf. Sobotka Fig. 4.6)", fontsize=10)
    fig.tight_layout()
    paths.append(viz.save_figure(fig, out / "fig4_6_speed.png", dpi=130))
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures/compass_gait_maps", help="output folder")
    ap.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    ap.add_argument("--scheduler", default=None, help="address of a Dask scheduler (instead of --workers)")
    ap.add_argument("--quick", action="store_true", help="3 x 3 grid A = 0.3, 0.4, 0.5 x omega = 3, 4, 5")
    ap.add_argument("--method", choices=["central", "sensitivity"], default="central",
                    help="DP by central differences (4.14, the thesis's choice) or sensitivities (4.10)")
    ap.add_argument("--from-file", default=None, metavar="NPZ",
                    help="redraw and summarise a saved map instead of computing one")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    cpu0 = _cpu_seconds()
    t0 = time.perf_counter()
    if args.from_file:
        m = lh.io.load(args.from_file)
        A, W = m.A, m.omega
        wall, workers, cpu = float("nan"), 0, float("nan")
        paths = []
    else:
        if args.quick:
            A, W = np.array([0.3, 0.4, 0.5]), np.array([3.0, 4.0, 5.0])
        else:
            A, W = grid(0.1, 1.0, 0.1), grid(3.0, 12.0, 1.0)
        ex = make_executor(args)
        try:
            m = stability_map(A, W, executor=ex, jacobian_method=args.method)
        finally:
            if ex is not None and hasattr(ex, "shutdown"):
                ex.shutdown()
        wall = time.perf_counter() - t0
        cpu = _cpu_seconds() - cpu0          # this process and its (finished) worker processes
        workers = "dask" if args.scheduler else max(args.workers, 1)
        paths = [lh.io.save(m, out / "stability_map.npz")]

    paths += draw(m, out)

    stable, cf, ff = m.stable, m.stable & m.contact_feasible, m.stable & m.friction_feasible
    best_c, best_f = m.best("contact"), m.best("friction")
    summary = {"grid": [len(A), len(W)], "A": A.tolist(), "omega": W.tolist(), "method": m.method,
               "wall_time_s": wall, "cpu_time_s": cpu, "workers": workers, "solved": int(m.success.sum()),
               "stable": int(stable.sum()), "stable_contact_feasible": int(cf.sum()),
               "stable_friction_feasible": int(ff.sum()),
               "best_contact_feasible": best_c, "best_friction_feasible": best_f,
               "files": [str(p) for p in paths]}
    if 0.4 in A and 4.0 in W:
        i, j = list(A).index(0.4), list(W).index(4.0)
        names = ["t0", "beta0", "alpha_dot0", "beta_dot0"]
        summary["at_0.4_4"] = {"max_abs_eigenvalue": float(m.max_abs_eigenvalue[i, j]), "speed": float(m.speed[i, j]),
                               **{k: float(v) for k, v in zip(names, m.params[i, j])}}
    if not args.from_file:
        (out / "summary.json").write_text(json.dumps(summary, indent=1))
        paths.append(out / "summary.json")

    print(f"stability map {len(A)} x {len(W)} ({m.method} DP) in {wall:.1f} s on {workers} worker(s), "
          f"{cpu:.1f} s CPU")
    print(f"  solved {summary['solved']}, stable {summary['stable']}, stable and R_y > 0: {int(cf.sum())}, "
          f"stable and |R_x| < {m.friction:g} R_y: {int(ff.sum())}")
    print(f"  smallest max|lambda| (stable, R_y > 0): {best_c}")
    print(f"  smallest max|lambda| (stable, with friction): {best_f}")
    if "at_0.4_4" in summary:
        s = summary["at_0.4_4"]
        print(f"  at (0.4, 4): max|lambda| = {s['max_abs_eigenvalue']:.6f}, v = {s['speed']:.4f} m/s, "
              f"t0 = {s['t0']:.8f}, beta0 = {s['beta0']:.8f}, alpha_dot0 = {s['alpha_dot0']:.8f}, "
              f"beta_dot0 = {s['beta_dot0']:.8f}")

    def lam(v, i, j):
        if not m.success[i, j]:
            return "-"
        tag = "c" if not m.contact_feasible[i, j] else ("f" if not m.friction_feasible[i, j] else "")
        return (f"{v:.3f}" if np.isfinite(v) else "nan") + tag
    print("max|lambda| (-: no solution; c: R_y <= 0 somewhere; f: R_y > 0 but |R_x| >= 0.8 R_y somewhere; "
          "nan: the simulator cannot repeat the step):")
    for line in table(m, m.max_abs_eigenvalue, lam):
        print(line)
    print("walking speed v [m/s]:")
    for line in table(m, m.speed, lambda v, i, j: "-" if not m.success[i, j] else f"{v:.3f}"):
        print(line)
    for p in paths:
        print(f"  wrote {p}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
