"""The code paths before the engine work of issue 10, kept callable as the benchmarks' baseline.

Inside ``with baseline():``

* :class:`~leggedhybrid.mechanics.ModeDynamics` built there solve the KKT
  system (Sobotka (2.13)-(2.15)) at every call instead of evaluating the
  generated chart dynamics (:mod:`~leggedhybrid.mechanics.modecode`);

so ``make bench`` can time the previous path against the current one in the
same process, and the tests can check that both give the same numbers.
"""
from __future__ import annotations

from contextlib import contextmanager

__all__ = ["baseline", "active"]

_DEPTH = [0]


def active() -> bool:
    """True inside :func:`baseline`."""
    return _DEPTH[0] > 0


@contextmanager
def baseline():
    """Build objects with the previous code paths while the block runs."""
    _DEPTH[0] += 1
    try:
        yield
    finally:
        _DEPTH[0] -= 1
