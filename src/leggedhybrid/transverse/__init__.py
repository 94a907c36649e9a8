"""Transverse linearisation of hybrid virtual-constraint gaits (Hareide ch. 8), for any robot with one
passive degree of freedom: coordinates (I, y, y'), the control transform, A(t), B(t), the update laws at the
switching surfaces and the monodromy of the linear hybrid system."""
from .control import TransverseController
from .coordinates import TransversePhase
from .linearization import TransverseGait, jacobian_fd
from .riccati import Gain, Tabulated, periodic_riccati, pointwise_lqr, pole_placement
from .sdp import sdp_riccati

__all__ = ["TransversePhase", "TransverseGait", "jacobian_fd", "TransverseController", "Tabulated", "Gain",
           "pole_placement", "pointwise_lqr", "periodic_riccati", "sdp_riccati"]
