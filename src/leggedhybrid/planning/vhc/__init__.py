"""Virtual holonomic constraints for robots with one passive degree of freedom (Hareide 4-6).

Bézier and other shape functions, the reduced (alpha-beta-gamma) dynamics and
torques, the integral of motion, multi-phase hybrid zero dynamics, touchdown maps
with impact invariance by construction, the gait's hybrid model, and gait design
by optimisation. The same calls design a gait for any such robot: the SemiQuad
(``studies.semiquad``) and the three-link walker (``examples/three_link_walker.py``).

``design`` is the module :mod:`leggedhybrid.planning.vhc.design`, callable as its function
``design()`` (``vhc.design(...)`` designs; ``import leggedhybrid.planning.vhc.design as m`` gives
the module).
"""
from .bezier import Bezier, FunctionShape, PolynomialShape, Shape, bernstein, bezier_from_ends, elevate
from .reduced import MinimalModel, ReducedDynamics, VirtualConstraint, annihilator
from .design import DesignOutcome, Layout, feasible_point
from .gait import GaitPhase, gait_system
from .hzd import HZDPhase, HZDSolution, PhaseCache, PhaseRecord, solve_hzd
from .zero_dynamics import PhaseFailure, ZeroDynamicsPhase, integral_of_motion_quad, solve_phase
from ...models.touchdown import Touchdown, TouchdownResult, post_impact_slope, release_directions
from ...models._compat import callable_module as _callable_module

_callable_module(f"{__name__}.design")   # the module ``design``, callable as its function design()

__all__ = ["Shape", "Bezier", "PolynomialShape", "FunctionShape", "bernstein", "bezier_from_ends", "elevate",
           "MinimalModel", "VirtualConstraint", "ReducedDynamics", "annihilator", "ZeroDynamicsPhase",
           "solve_phase", "integral_of_motion_quad", "PhaseFailure", "HZDPhase", "HZDSolution", "PhaseRecord",
           "PhaseCache", "solve_hzd", "GaitPhase", "gait_system", "Layout", "design", "feasible_point",
           "DesignOutcome", "Touchdown", "TouchdownResult", "post_impact_slope", "release_directions"]
