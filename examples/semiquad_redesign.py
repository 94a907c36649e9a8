"""Re-design the shipped SemiQuad gaits under the physical constraints (issue 11, part 1).

Friction cone |R_x| <= 0.8 R_y over every phase and for every impact impulse, R_y >= 0.1 m g,
|tau| <= 40 N m, swing clearance (``GaitDesign``). Pass 1 starts every gait from its old design,
the polish restores feasibility where the dense check fails between the samples, pass 2
(``--second-pass``) restarts the rest from feasible neighbours. The gaits that meet everything
are written to DIR/semiquad_gaits.json (``--install`` copies them into the package); the others
are listed with the requirement they miss (docs/semiquad_appendix_a.md, "Realisable gaits").

    MPLBACKEND=Agg python examples/semiquad_redesign.py --out DIR [--workers 2] [--second-pass] [--install]
"""
from __future__ import annotations

import argparse
import shutil
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from leggedhybrid import io
from leggedhybrid.studies import semiquad as sq


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="work folder (one NAME.json per gait; reruns reuse them)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--second-pass", action="store_true", help="restart the infeasible ones from neighbours")
    ap.add_argument("--install", action="store_true", help="copy the physical gaits into the package data")
    args = ap.parse_args(argv)
    out = Path(args.out)
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as ex:
        gaits = sq.redesign_library(executor=ex, workdir=out, second_pass=args.second_pass, progress=False)
    ok = [g for g in gaits if g.info.get("physical", {}).get("all")]
    io.save(ok, out / "semiquad_gaits.json")
    print(f"{len(ok)} of {len(gaits)} gaits are physical ({time.perf_counter() - t0:.0f} s); written to "
          f"{out / 'semiquad_gaits.json'}")
    for g in gaits:
        if g not in ok:
            miss = [k for k, v in g.info.get("physical", {}).items() if k != "all" and not v]
            print(f"  no physical {g.name}: misses {miss} (friction ratio {g.max_friction_ratio:.2f}, "
                  f"R_y/mg {g.min_normal_force_over_weight:.3f})")
    if args.install:
        shutil.copy(out / "semiquad_gaits.json", sq.shipped_gaits_path())
        print(f"installed {sq.shipped_gaits_path()}")


if __name__ == "__main__":
    main()
