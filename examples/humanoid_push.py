"""Sobotka 5.3.3, Figs. 5.2 and 5.3: the humanoid balancing on one leg, pushed twice, with and without
ZMP invariance control (relative degree one, weighted law (5.13)).

    python examples/humanoid_push.py [--out OUT_DIR] [--shoulder-impulse 42]

(``OUT_DIR`` as a positional argument, the former form, still works.)

Writes fig5_2_zmp.png and fig5_3_snapshots.png and prints the headline numbers (about two minutes).
"""
import argparse
import json
import sys

from leggedhybrid.commands.balance import _figures
from leggedhybrid.studies import balance as B


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir", nargs="?", metavar="OUT_DIR", help="output folder (the former form of --out)")
    ap.add_argument("--out", help="output folder (default: figs/balance)")
    ap.add_argument("--shoulder-impulse", type=float, default=42.0)
    ap.add_argument("--foot-impulse", type=float, default=4.2)
    args = ap.parse_args(argv)
    if args.out and args.out_dir and args.out != args.out_dir:
        ap.error(f"give the output folder once: --out {args.out} or OUT_DIR {args.out_dir}")
    args.out = args.out or args.out_dir or "figs/balance"
    exp = B.push_experiment(shoulder_impulse=args.shoulder_impulse, foot_impulse=args.foot_impulse)
    from pathlib import Path
    _figures(exp, Path(args.out))
    print(json.dumps(exp.summary(), indent=1))
    for name, run in (("with control", exp.with_control), ("without control", exp.without_control)):
        print(name, [(round(e.t, 4), e.transition) for e in run.events])
    return 0


if __name__ == "__main__":
    sys.exit(main())
