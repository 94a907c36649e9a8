"""Controllers: computed torque, partial feedback linearisation tracking, saturation."""
from .tracking import ComputedTorque, CosineReference, PFLTracking, Reference, Saturated, SineReference

__all__ = ["PFLTracking", "ComputedTorque", "Saturated", "Reference", "CosineReference", "SineReference"]
