"""DP of the actuated compass gait's Poincaré map: trajectory sensitivities against central differences.

One eigenvalue computation at the planned step (A, omega) = (0.4 rad, 4 rad/s)
of Sobotka 4.3.1 (PFL, K_P = 100, K_D = 10 sqrt 2; Sigma of (4.15) with the
phase (4.16), chart z = (beta, alpha', beta', theta), tolerances 1e-12): DP
and its eigenvalues, ``stability(pm.jacobian(z, method))``. The baseline is
the thesis's method, central differences (4.14) with eps = 1e-5: 8 returns of
the hybrid simulator. Ours is one return with trajectory sensitivities and
saltation matrices (4.10). Both run in this process, alternately, ``--repeat``
times each; the medians are printed with the ratio baseline / ours (> 1: the
sensitivities are faster), next to the agreement of the two DPs.

    python benchmarks/bench_poincare.py [--repeat N]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from leggedhybrid.analysis import stability
from leggedhybrid.studies import ActuatedCompassGait

A, OMEGA = 0.4, 4.0


def main(repeat: int = 5):
    print(f"actuated compass gait (Sobotka 4.3.1), one eigenvalue computation of DP at (A, omega) = ({A}, {OMEGA}),"
          f" median of {repeat}")
    gait = ActuatedCompassGait(A, OMEGA)
    t = time.perf_counter()
    motion, _ = gait.plan(polish=True)
    plan_time = time.perf_counter() - t
    p = motion.p
    pm = gait.poincare_map(gait.direction(p[1]))
    z = np.array([p[1], p[2], p[3], p[0]])
    print(f"  planned step (BVP + shooting polish) in {plan_time:.2f} s; z* = ({', '.join(f'{v:.8f}' for v in z)})")

    runs = {"central": [], "sensitivity": []}
    results = {}
    for _ in range(repeat):
        for method in ("central", "sensitivity"):      # alternate, so load changes affect both alike
            t = time.perf_counter()
            DP = pm.jacobian(z, method)
            st = stability(DP)
            runs[method].append(time.perf_counter() - t)
            results[method] = (DP, st)
    base, ours = np.median(runs["central"]), np.median(runs["sensitivity"])
    print(f"  {'central differences (4.14), 8 returns':<44s} median {base:8.3f} s  "
          f"(min {min(runs['central']):.3f}, max {max(runs['central']):.3f})")
    print(f"  {'sensitivities (4.10), 1 return':<44s} median {ours:8.3f} s  "
          f"(min {min(runs['sensitivity']):.3f}, max {max(runs['sensitivity']):.3f})")
    print(f"  {'ratio central / sensitivity':<44s} {base / ours:8.2f}x")
    (Dc, sc), (Ds, ss) = results["central"], results["sensitivity"]
    ev_diff = np.abs(np.sort_complex(sc.eigenvalues) - np.sort_complex(ss.eigenvalues)).max()
    print(f"  max|lambda|: central {sc.max_abs_eigenvalue:.8f}, sensitivity {ss.max_abs_eigenvalue:.8f}; "
          f"max |DP_c - DP_s| = {np.abs(Dc - Ds).max():.1e}, max eigenvalue difference {ev_diff:.1e}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    main(ap.parse_args().repeat)
