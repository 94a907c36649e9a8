"""Orbital stabilisation and robustness of SemiQuad gaits (Hareide ch. 9-10; docs/semiquad_robustness.md).

For each gait (default: three shipped energy gaits, one per step length where they exist):
the HZD return-map slopes, the tracker's and each controller's full-model Poincaré max |lambda|,
20 cycles from theta_0' + 0.05 per controller (section error per cycle, figure), and for the
periodic Riccati controller delta+max / delta-max on theta_0' (bisection) and the floor-height
cases. Everything with the torques saturated at 40 N m. Gaits run in parallel (--workers).

    MPLBACKEND=Agg python examples/semiquad_stabilize.py [--gaits A B C] [--cycles 20] [--workers 2]
                                                          [--controllers none riccati sdp] [--out DIR]
"""
from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np


def study(task):
    name, controllers, cycles, margins = task
    from leggedhybrid.commands.common import json_safe
    from leggedhybrid.studies import semiquad as sq
    from leggedhybrid.studies import semiquad_hzd as hz
    from leggedhybrid.studies import semiquad_robustness as rb
    from leggedhybrid.studies import semiquad_transverse as st
    g = sq.gait_by_name(name)
    out = {"gait": name, "hzd_slopes": {r: hz.return_slope(g, reentry=r) for r in hz.REENTRY}, "controllers": {}}
    for c in controllers:
        t0 = time.perf_counter()
        try:
            r = st.stabilize(g, c, cycles=cycles, delta_theta_dot=0.05)
        except (RuntimeError, ValueError) as exc:
            r = {"error": str(exc)}
        r["wall_time"] = time.perf_counter() - t0
        out["controllers"][c] = r
    if margins:
        loop = rb.closed_loop(g, "riccati")
        t0 = time.perf_counter()
        out["delta_max_plus"] = rb.theta_dot_margin(loop, +1, cycles=6, hi=0.4, tol_delta=0.01)["delta_max"]
        out["delta_max_minus"] = rb.theta_dot_margin(loop, -1, cycles=6, hi=0.4, tol_delta=0.01)["delta_max"]
        out["margin_wall_time"] = time.perf_counter() - t0
        out["floor"] = [r.to_json() for r in rb.floor_study(loop, cycles=6)]
    return json_safe(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gaits", nargs="+", default=None, help="gait names (default: an energy gait per step length)")
    ap.add_argument("--controllers", nargs="+", default=["none", "place", "lqr", "riccati", "sdp"])
    ap.add_argument("--cycles", type=int, default=20, help="cycles from the perturbed start (default 20)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-margins", action="store_true", help="skip the bisections and the floor study")
    ap.add_argument("--out", default="figures")
    args = ap.parse_args(argv)
    from leggedhybrid.studies import semiquad as sq
    gaits = sq.load_gaits()
    names = args.gaits or [next((g.name for g in gaits if g.objective == "energy" and g.step_length_name == s
                                 and g.order == 2), None) for s in ("short", "medium", "long")]
    names = [n for n in names if n]
    t0 = time.perf_counter()
    tasks = [(n, args.controllers, args.cycles, not args.no_margins) for n in names]
    with ProcessPoolExecutor(args.workers) as ex:
        results = list(ex.map(study, tasks))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "semiquad_stabilize.json").write_text(json.dumps(results, indent=1))
    for r in results:
        s = r["hzd_slopes"]
        print(f"{r['gait']}: HZD slopes fixed {s['fixed']:.3f}, stretched {s['stretched']:.3f}, momentum {s['momentum']:.3f}")
        for c, v in r["controllers"].items():
            if "error" in v:
                print(f"  {c:8s} {v['error']}")
                continue
            errs = v["section_errors"]
            print(f"  {c:8s} tracker {v['open_loop_max_abs_eigenvalue']:.4f} closed loop "
                  f"{v['closed_loop_max_abs_eigenvalue']:.4f} | {v['cycles_completed']}/{v['cycles']} cycles "
                  f"{v['status']}, error {errs[0] if errs else float('nan'):.2e} -> {errs[-1] if errs else float('nan'):.2e}, "
                  f"peak {v['peak_torque']:.1f} N m, Poincare {v.get('poincare_wall_time', 0):.0f} s, "
                  f"total {v['wall_time']:.0f} s")
        if "delta_max_plus" in r:
            print(f"  riccati: delta+max {r['delta_max_plus']:+.3f}, delta-max {r['delta_max_minus']:+.3f} "
                  f"({r['margin_wall_time']:.0f} s); floor: "
                  + ", ".join(f"{f['label']} {'survives' if f['survived'] else f['status']}" for f in r["floor"]))
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(results), figsize=(4.5 * len(results), 3.6), squeeze=False)
    for ax, r in zip(axes[0], results):
        for c, v in r["controllers"].items():
            if v.get("section_errors"):
                ax.semilogy(np.arange(1, len(v["section_errors"]) + 1), v["section_errors"], "o-", ms=3, label=c)
        ax.set_title(r["gait"], fontsize=10)
        ax.set_xlabel("cycle")
        ax.set_ylabel(r"$\max|x_k - x^*|$")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle(r"section error per cycle from $\dot\theta_0 + 0.05$ (torques saturated at 40 N m)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "semiquad_stabilize.png", dpi=150)
    print(f"wrote {out / 'semiquad_stabilize.json'}, {out / 'semiquad_stabilize.png'} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
