"""ZMP zero dynamics of the monoped (Sobotka 5.3.4): Figs. 5.4, 5.5 and 5.6.

With the ZMP held on a foot edge (relative degree zero: the torque solves
T_z / R_y = edge), the link's internal dynamics in stable support have a saddle
where the mass centre is above the edge and a centre with the link hanging
down (Fig. 5.4). Switching the held ZMP between the edges at beta = pi/2 gives
bounded orbits (Fig. 5.5); the separatrices of both bound the admissible region
of balance control (Fig. 5.6). All curves are computed (equilibria by root
finding, separatrices by integrating the saddles' eigendirections).

    MPLBACKEND=Agg python examples/monoped_zero_dynamics.py [--out DIR]
"""
from __future__ import annotations

import argparse
import sys

from leggedhybrid import cli


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="figures/monoped/zero_dynamics", help="output folder")
    args = ap.parse_args(argv)
    return cli.main(["monoped", "zero-dynamics", "--out", args.out])


if __name__ == "__main__":
    sys.exit(main())
