"""The studies of the theses, one function each, on top of the library's rooms.

Used by the command line, the example scripts and the regression tests.
"""
from .compass_gait import PassiveGait, passive_gait

__all__ = ["PassiveGait", "passive_gait"]
