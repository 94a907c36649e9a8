"""Sobotka Fig. 5.5 (right) as a closed loop: the monoped under ZMP control switching between its foot
edges at beta = pi/2 -- bounded trajectories over the zero-dynamics portraits of both edges.

    python examples/monoped_zmp_switching.py [--out OUT_DIR] [--t-end 4]

(``OUT_DIR`` as a positional argument, the former form, still works.)

Writes fig5_5_switching.png and prints, per initial condition, the bounds, the switches and the
difference to the switched zero dynamics (about 20 s of CPU).
"""
import argparse
import json
import sys
from pathlib import Path

from leggedhybrid.commands.balance import _monoped_figure
from leggedhybrid.commands.common import json_safe
from leggedhybrid.studies import monoped_zmp_switching as MZ


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir", nargs="?", metavar="OUT_DIR", help="output folder (the former form of --out)")
    ap.add_argument("--out", help="output folder (default: figs/balance)")
    ap.add_argument("--t-end", type=float, default=4.0)
    args = ap.parse_args(argv)
    if args.out and args.out_dir and args.out != args.out_dir:
        ap.error(f"give the output folder once: --out {args.out} or OUT_DIR {args.out_dir}")
    args.out = args.out or args.out_dir or "figs/balance"
    study = MZ.switching_study(t_end=args.t_end)
    print("figure:", _monoped_figure(study, Path(args.out)))
    print(json.dumps(json_safe(study.summary()), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
