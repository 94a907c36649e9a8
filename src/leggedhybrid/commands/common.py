"""Helpers shared by the subcommands: argument types, output, executors, grids."""
from __future__ import annotations

import argparse
import json

import numpy as np

__all__ = ["param", "emit", "json_safe", "fmt_eig", "executor_from_args", "grid", "add_executor_arguments"]


def param(text: str):
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"--param expects NAME=VALUE, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--param {name}: value must be a number, got {value!r}") from None


def json_safe(obj):
    """obj with every non-finite float (NaN, inf: "not computed") as None, so the output is strict JSON."""
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    return obj


def emit(obj, as_json: bool, lines):
    """Print ``obj`` as strict JSON (non-finite numbers as null) or the human-readable ``lines``."""
    if as_json:
        print(json.dumps(json_safe(obj), indent=1, allow_nan=False))
    else:
        for line in lines:
            print(line)


def fmt_eig(ev):
    return ", ".join(f"{v.real:+.6f}{v.imag:+.6f}j" if abs(v.imag) > 0 else f"{v.real:+.6f}" for v in ev)


def executor_from_args(args):
    if getattr(args, "scheduler", None):
        try:
            from distributed import Client
        except ImportError:
            raise ValueError("--scheduler needs dask.distributed: pip install 'leggedhybrid[dist]'") from None
        return Client(args.scheduler).get_executor()
    if args.workers and args.workers > 1:
        from concurrent.futures import ProcessPoolExecutor
        return ProcessPoolExecutor(args.workers)
    return None


def grid(text, name):
    try:
        lo, hi, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise ValueError(f"--{name} expects START:STOP:STEP, got {text!r}") from None
    if not step > 0 or hi < lo:
        raise ValueError(f"--{name}: need STEP > 0 and STOP >= START, got {text!r}")
    return np.round(np.arange(lo, hi + step / 2, step), 10)



def add_executor_arguments(p):
    """--workers N (process pool) and --scheduler ADDRESS (a Dask cluster)."""
    p.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    p.add_argument("--scheduler", default=None, help="address of a Dask scheduler (needs leggedhybrid[dist])")
