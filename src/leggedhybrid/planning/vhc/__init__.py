"""Virtual holonomic constraints for robots with one passive degree of freedom (Hareide 4-6).

Bézier and other shape functions, the reduced (alpha-beta-gamma) dynamics and
torques, the integral of motion, multi-phase hybrid zero dynamics and gait
optimisation.
"""
from .bezier import Bezier, FunctionShape, PolynomialShape, Shape, bernstein, bezier_from_ends, elevate
from .reduced import MinimalModel, ReducedDynamics, VirtualConstraint, annihilator
from .zero_dynamics import PhaseFailure, ZeroDynamicsPhase, integral_of_motion_quad, solve_phase

__all__ = ["Shape", "Bezier", "PolynomialShape", "FunctionShape", "bernstein", "bezier_from_ends", "elevate",
           "MinimalModel", "VirtualConstraint", "ReducedDynamics", "annihilator", "ZeroDynamicsPhase",
           "solve_phase", "integral_of_motion_quad", "PhaseFailure"]
