"""SemiQuad gait design (Hareide 6, ``leggedhybrid semiquad design``) per gait, against the previous code path.

For every shipped gait (order 2..5 x short/medium/long x energy/speed) the design warm-started from the
library (:func:`~leggedhybrid.studies.semiquad.design_from_library`, what ``semiquad design`` runs) is timed,
with its objective beside the shipped gait's (the start: an optimum already, so the design must not lose
it, unless the shipped gait lies outside the design's margins -- mu 2 % inside the friction cone --, which
is then printed) and whether the result is physical by the dense check. ``--baseline`` also times the previous code path
(``with leggedhybrid.baseline.baseline():``) on the same gaits and prints the ratio baseline / ours; the
median over the gaits is the issue's measure.

    python benchmarks/bench_design.py [--baseline] [--workers 2] [--gaits 2-energy-short 3-energy-long ...]
"""
from __future__ import annotations

import argparse
import statistics
import time

from leggedhybrid.baseline import baseline
from leggedhybrid.planning.vhc.optimize import violation
from leggedhybrid.studies import semiquad as sq


def design(g, old: bool, executor=None):
    """(wall s, CPU s of this process, result): the CPU time is what a busy machine does not inflate."""
    t, c = time.perf_counter(), time.process_time()
    if old:
        with baseline():
            r = sq.design_from_library(g.order, g.step_length_name, g.objective, progress=False)
    else:
        r = sq.design_from_library(g.order, g.step_length_name, g.objective, progress=False, executor=executor)
    return time.perf_counter() - t, time.process_time() - c, r


def main(names=None, with_baseline: bool = False, workers: int = 1):
    gaits = [g for g in sq.load_gaits() if not names or g.name in names]
    unknown = set(names or ()) - {g.name for g in gaits}
    if unknown:
        raise SystemExit(f"unknown gait(s) {sorted(unknown)}; shipped: {[g.name for g in sq.load_gaits()]}")
    print("SemiQuad design from the library (semiquad design), per gait; objective: the shipped gait's -> ours")
    ours, cpus, ratios, pars = [], [], [], []
    pool = None
    if workers > 1:
        from concurrent.futures import ProcessPoolExecutor
        pool = ProcessPoolExecutor(workers)
        list(pool.map(abs, range(workers)))            # start the workers before any timing
    for g in gaits:
        D = sq.GaitDesign(g.order, g.step_length_name, g.objective)
        P0 = D.problem()
        J0, v0 = P0.evaluate(D.from_gait(g)).objective, violation(P0, D.from_gait(g))
        t, c, r = design(g, False)
        J = D.problem().evaluate(r.x).objective
        phys = r.gait.physical(D.mu, D.min_normal, D.torque_limit)["all"]
        ours.append(t)
        cpus.append(c)
        text = (f"{g.name:16s} {t:7.1f} s (CPU {c:6.1f} s)  J {J0:.6g} -> {J:.6g} ({(J - J0) / J0:+.1e})  "
                f"feasible {r.feasible}  physical {phys}"
                + (f"  (the shipped gait is outside the design's margins by {v0:.1e})" if v0 > 1e-8 else ""))
        if pool is not None:
            tp, _, rp = design(g, False, pool)
            pars.append(tp)
            text += (f"  | Jacobians on {workers} workers + this process: {tp:7.1f} s wall, ratio {t / tp:5.2f}x, "
                     f"same design {bool((rp.x == r.x).all())}")
        if with_baseline:
            tb, _, rb = design(g, True)
            Jb = D.problem().evaluate(rb.x).objective
            ratios.append(tb / t)
            text += f"  | baseline {tb:7.1f} s  J {Jb:.6g}  ratio {tb / t:5.2f}x"
        print(text, flush=True)
    print(f"median per gait: {statistics.median(ours):.1f} s wall, {statistics.median(cpus):.1f} s CPU, over "
          f"{len(ours)} gaits (wall min {min(ours):.1f} s, max {max(ours):.1f} s)"
          + (f"; median ratio baseline / ours {statistics.median(ratios):.2f}x" if ratios else "")
          + (f"; with {workers} workers median {statistics.median(pars):.1f} s wall" if pars else ""))
    if pool is not None:
        pool.shutdown()


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gaits", nargs="+", help="shipped gait names (default: all)")
    ap.add_argument("--baseline", action="store_true", help="also time the previous code path (slow)")
    ap.add_argument("--workers", type=int, default=1,
                    help="also time each design with its Jacobians on a pool of this many processes (default 1: no)")
    a = ap.parse_args()
    if a.workers < 1:
        raise SystemExit(f"--workers must be an integer >= 1, got {a.workers}")
    main(a.gaits, a.baseline, a.workers)
