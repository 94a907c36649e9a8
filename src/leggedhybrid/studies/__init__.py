"""The studies of the theses, one function each, on top of the library's rooms.

Used by the command line, the example scripts and the regression tests.
"""
from .compass_gait import (ActuatedCompassGait, CompassGaitPlan, PassiveGait, StabilityMap, analyse_plan, passive_gait,
                           plan_gait, stability_map)

__all__ = ["PassiveGait", "passive_gait", "ActuatedCompassGait", "CompassGaitPlan", "plan_gait", "analyse_plan",
           "StabilityMap", "stability_map"]
