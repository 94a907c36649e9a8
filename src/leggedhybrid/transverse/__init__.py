"""Transverse linearisation of hybrid virtual-constraint gaits (Hareide ch. 8), for any robot with one
passive degree of freedom: coordinates (I, y, y'), the control transform, A(t), B(t), the update laws at the
switching surfaces and the monodromy of the linear hybrid system."""
from .coordinates import TransversePhase
from .linearization import TransverseGait, jacobian_fd

__all__ = ["TransversePhase", "TransverseGait", "jacobian_fd"]
