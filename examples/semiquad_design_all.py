"""Design the library of physical SemiQuad gaits (orders 2-5, three step lengths, energy and speed).

The gaits of Appendix A close only under a velocity-preserving touchdown. The designs here
use the physical impact (27)-(30) with the participation check, and the impact invariance
of hybrid zero dynamics holds by construction (the second control columns of P1 and P3
come from the impacts), so every gait is an exact orbit of the full model. Starting from
one feasible order-2 short-step design (``SEED_2_SHORT``), every gait is continued from
those already found (other objective, neighbouring step length, order below by degree
elevation): feasibility first, then SLSQP on energy (cost of transport) or speed (cycle
time), then trust-box refinement. It writes

    <out>/work/*.json                 every finished gait as it completes (a rerun resumes)
    <out>/semiquad_gaits.json         all feasible gaits (leggedhybrid.io), what the package ships
    <out>/gaits.md                    the table: T_tot, speed, cost of transport, Froude, peak torque, wall time
    <out>/design_log.txt              what happened, with wall times

and with ``--install`` copies the gait file to ``src/leggedhybrid/data/semiquad_gaits.json``.
About an hour for all 24 gaits on one core (see docs/models/semiquad.md).

    MPLBACKEND=Agg python examples/semiquad_design_all.py [--out DIR] [--orders 2 3 4 5]
        [--steps short medium long] [--maxiter 60] [--minutes M] [--install]
"""
from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path

from leggedhybrid import io
from leggedhybrid.studies.semiquad import design_library, gait_table_markdown


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures/semiquad_design", help="output folder")
    ap.add_argument("--orders", type=int, nargs="+", default=[2, 3, 4, 5])
    ap.add_argument("--steps", nargs="+", default=["short", "medium", "long"], choices=["short", "medium", "long"])
    ap.add_argument("--objectives", nargs="+", default=["energy", "speed"], choices=["energy", "speed"])
    ap.add_argument("--maxiter", type=int, default=60, help="SLSQP iterations per start")
    ap.add_argument("--refine", type=int, default=20, help="trust-box refinement steps per start")
    ap.add_argument("--minutes", type=float, default=None, help="start no new design after this many minutes")
    ap.add_argument("--progress", action="store_true", help="tqdm bars on stderr")
    ap.add_argument("--install", action="store_true", help="copy the result into the package data")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    logf = open(out / "design_log.txt", "a")

    def log(msg):
        line = f"{time.strftime('%H:%M:%S')} {msg}"
        print(line, flush=True)
        logf.write(line + "\n")
        logf.flush()

    t0 = time.perf_counter()
    deadline = time.time() + 60 * args.minutes if args.minutes else None
    gaits = design_library(tuple(args.orders), tuple(args.steps), tuple(args.objectives), maxiter=args.maxiter,
                           refine=args.refine, progress=args.progress, workdir=out / "work", log=log,
                           deadline=deadline)
    ok = [g for g in gaits if g.info.get("feasible")]
    log(f"{len(ok)} feasible gaits of {len(gaits)} in {time.perf_counter() - t0:.0f} s")
    path = io.save(ok, out / "semiquad_gaits.json")
    (out / "gaits.md").write_text(gait_table_markdown(ok))
    log(f"wrote {path} and {out / 'gaits.md'}")
    if args.install:
        dest = Path(__file__).resolve().parents[1] / "src" / "leggedhybrid" / "data" / "semiquad_gaits.json"
        shutil.copy(path, dest)
        log(f"installed {dest}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
