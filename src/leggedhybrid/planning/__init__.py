"""Periodic motion planning: multi-point BVPs (solve_bvp), shooting, continuation."""
from .bvp import BVPDimensionError, BVPResult, MultiPhaseBVP, Phase, PhaseSolution
from .closed_loop import ReducedClosedLoop
from .periodic import PeriodicMotion, PeriodicSolution, continuation, solve_periodic

__all__ = ["Phase", "MultiPhaseBVP", "BVPResult", "PhaseSolution", "BVPDimensionError", "ReducedClosedLoop",
           "PeriodicMotion", "PeriodicSolution", "solve_periodic", "continuation"]
