"""Hybrid state model (Sobotka 2.1.2), event-driven simulation and sensitivities."""
from .derivatives import derivative, jacobian
from .section import Section
from .simulate import simulate
from .system import STATUSES, HybridSystem, Mode, Reset, Transition
from .trajectory import Event, HybridTrajectory, Segment

__all__ = ["HybridSystem", "Mode", "Transition", "Reset", "simulate", "HybridTrajectory", "Segment", "Event",
           "jacobian", "derivative", "STATUSES", "Section"]
