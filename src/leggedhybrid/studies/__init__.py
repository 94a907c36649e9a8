"""The studies of the theses, one module per robot, on top of the library's rooms.

Used by the command line, the example scripts and the regression tests:
``studies.compass_gait`` (Sobotka 3.3, 4.3.1), ``studies.monoped`` (Sobotka 3.4, 4.3.2,
5.3.4) and ``studies.semiquad`` (Hareide 4-7).
"""
from . import monoped, semiquad
from .compass_gait import (ActuatedCompassGait, CompassGaitPlan, PassiveGait, StabilityMap, analyse_plan, passive_gait,
                           plan_gait, stability_map)

__all__ = ["PassiveGait", "passive_gait", "ActuatedCompassGait", "CompassGaitPlan", "plan_gait", "analyse_plan",
           "StabilityMap", "stability_map", "monoped", "semiquad"]
