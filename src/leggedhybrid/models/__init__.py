"""Robot models: geometry, published default parameters, contact modes, guards, resets."""
from .base import Parameter, Robot
from .compass_gait import CompassGait, compass_gait
from .monoped import Monoped, monoped
from .semiquad import SemiQuad, semiquad

__all__ = ["Robot", "Parameter", "CompassGait", "compass_gait", "Monoped", "monoped", "SemiQuad", "semiquad"]
