"""Controllers: computed torque and PFL tracking, saturation, ZMP invariance control, virtual constraints."""
from .tracking import ComputedTorque, CosineReference, PFLTracking, Reference, Saturated, SineReference
from .vhc import PhaseFeedForward, VirtualConstraintController
from .zmp import Equilibrium, Separatrix, ZMPHold, ZMPZeroDynamics, zmp_affine, zmp_hold_input

__all__ = ["PFLTracking", "ComputedTorque", "Saturated", "Reference", "CosineReference", "SineReference",
           "zmp_affine", "zmp_hold_input", "ZMPHold", "Equilibrium", "Separatrix", "ZMPZeroDynamics",
           "VirtualConstraintController", "PhaseFeedForward"]
