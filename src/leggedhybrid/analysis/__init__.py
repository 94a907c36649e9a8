"""Orbital stability: hybrid Poincaré maps, monodromy, limit cycles, sweeps, gait metrics."""
from .poincare import (LimitCycle, PoincareMap, PoincareMapError, PoincareReturn, Stability, find_limit_cycle,
                       stability)

__all__ = ["PoincareMap", "PoincareReturn", "PoincareMapError", "Stability", "stability", "LimitCycle",
           "find_limit_cycle"]
