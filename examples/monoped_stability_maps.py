"""Stability maps of the rocking monoped (Sobotka 4.3.2): Figs. 4.8, 4.10 and 4.11.

Fig. 4.8: type-2 solutions of the one-phase problem over (A, omega); Fig. 4.10:
the two-phase problem, with the post-checks of 4.3.2 (squares: not feasible);
Fig. 4.11: stable-support share and maximum tilt against max |lambda|. The
type-1 map (all unstable in the thesis) is added with --maps type1,type2,support.
Every map is saved (.npz) and timed.

    MPLBACKEND=Agg python examples/monoped_stability_maps.py [--out DIR] [--workers N]
        [--A-values 0.05:0.35:0.05] [--omega-values 0.5:7:0.5] [--maps type2,support]
"""
from __future__ import annotations

import argparse
import sys

from leggedhybrid import cli


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures/monoped/stability", help="output folder")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--A-values", default="0.05:0.35:0.05")
    ap.add_argument("--omega-values", default="0.5:7:0.5")
    ap.add_argument("--maps", default="type2,support")
    args = ap.parse_args(argv)
    return cli.main(["monoped", "stability-map", "--out", args.out, "--workers", str(args.workers),
                     "--A-values", args.A_values, "--omega-values", args.omega_values, "--maps", args.maps])


if __name__ == "__main__":
    sys.exit(main())
