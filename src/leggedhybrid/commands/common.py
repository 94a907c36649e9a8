"""Helpers shared by the subcommands: argument types, output, executors, grids."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

__all__ = ["param", "emit", "json_safe", "fmt_eig", "executor_from_args", "grid", "add_executor_arguments",
           "describe_executor", "shutdown_executor", "output_folder"]


def param(text: str):
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"--param expects NAME=VALUE, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--param {name}: value must be a number, got {value!r}") from None


def json_safe(obj):
    """obj as strict JSON (non-finite floats, "not computed", as None): :func:`leggedhybrid.io.plain` with
    ``strict=True``, the one conversion every command's output goes through."""
    from .. import io
    return io.plain(obj, strict=True)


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


def grid(text, name, low: float = -np.inf, high: float = np.inf, unit: str = ""):
    """START:STOP:STEP as the values START, START + STEP, ... <= STOP, each inside (``low``, ``high``).

    Checked here, in the parent, before any output folder or worker exists.
    """
    from ..analysis.sweep import check_grid
    try:
        lo, hi, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise ValueError(f"--{name} expects START:STOP:STEP, got {text!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and np.isfinite(step)):
        raise ValueError(f"--{name}: START, STOP and STEP must be finite, got {text!r}")
    if not step > 0 or hi < lo:
        raise ValueError(f"--{name}: need STEP > 0 and STOP >= START, got {text!r}")
    return check_grid(np.round(np.arange(lo, hi + step / 2, step), 10), f"--{name}", low, high, unit)


def output_folder(path) -> Path:
    """Create the output folder: call it only once every input has been checked (nothing written before)."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    return out


def shutdown_executor(executor) -> None:
    """Shut a pool from :func:`executor_from_args` down (and close the Dask client it opened)."""
    if executor is None:
        return
    executor.shutdown()
    client = getattr(executor, "_client", None)
    if client is not None:
        client.close()


def describe_executor(executor, args=None) -> dict:
    """``{"workers": N, "executor": text}`` of what ran a sweep (serial, a process pool, a Dask cluster)."""
    if executor is None:
        return {"workers": 1, "executor": "serial"}
    client = getattr(executor, "_client", None)          # distributed.Client(...).get_executor()
    if client is not None:
        info = client.scheduler_info()
        workers = info.get("workers", {})
        threads = sum(int(w.get("nthreads", 1)) for w in workers.values())
        return {"workers": len(workers), "threads": threads,
                "executor": f"dask.distributed ({client.scheduler.address})"}
    n = getattr(executor, "_max_workers", None)
    if n is None:
        n = getattr(args, "workers", None) or 1
    return {"workers": int(n), "executor": type(executor).__name__}


def _workers(text):
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return n


def add_executor_arguments(p):
    """--workers N (process pool) and --scheduler ADDRESS (a Dask cluster)."""
    p.add_argument("--workers", type=_workers, default=1, help="processes, an integer >= 1 (default 1: serial)")
    p.add_argument("--scheduler", default=None, help="address of a Dask scheduler (needs leggedhybrid[dist])")
