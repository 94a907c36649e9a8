"""Switching between preplanned walking gaits of the gymnast while it walks (Sobotka 4.3.3, Fig. 4.15).

The thesis switches S1 = (0.64, 1.9) -> S2 = (0.72, 3.0) -> S3 = (0.92, 3.8); those plans are not feasible
in our model (the ZMP leaves the sole), so the run switches between the feasible gaits it has, at A = 0.56:
omega 1.9 -> 1.95 -> 1.9 rad/s, with the thesis's switching rule and times
(t_s,2 = 5 pi / (2 omega_1), t_s,3 = t_s,2 + 2 pi / (2 omega_2)). Prints the physical checks along the whole
run and the distance to the gait in force per step, and writes

    gymnast_switch.png    snapshots around the switches, the gaits in the (A, omega) plane, the distances
    gymnast_switch.json   the run (leggedhybrid gymnast switch writes the same)

    MPLBACKEND=Agg python examples/gymnast_switch.py [--out DIR] [--extra 16]

About 10 s.
"""
from __future__ import annotations

import argparse
import sys

from leggedhybrid.cli import main as cli


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures", help="folder for the figure and the JSON (default: figures)")
    ap.add_argument("--extra", default="16", help="seconds simulated after the last switch (default 16)")
    args = ap.parse_args(argv)
    return cli(["gymnast", "switch", "--out", args.out, "--extra", args.extra])


if __name__ == "__main__":
    sys.exit(main())
