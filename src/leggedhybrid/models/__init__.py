"""Robot models: a robot is a declaration (geometry, parameters, contact modes); the rest is derived.

See docs/writing_a_robot.md for the declaration and :mod:`leggedhybrid.models.graph`
for the hybrid graph the library builds from it. The factories ``compass_gait``, ``monoped``,
``gymnast``, ``humanoid``, ``rimless_wheel`` and ``semiquad`` are their modules, made callable:
``lh.models.compass_gait(slope=0.05)`` calls the factory, ``import leggedhybrid.models.compass_gait
as m`` gives the module (``m.compass_gait`` is the plain function).
"""
from ..mechanics import Body, ContactMode
from ..mechanics.terrain import Flat, Slope, Steps, Terrain
from .compass_gait import CompassGait
from .declare import Foot, Geometry, Parameter, Symmetry
from .gymnast import Gymnast
from .humanoid import Humanoid
from .monoped import Monoped
from .rimless_wheel import RimlessWheel
from .robot import Push, Robot, SymmetryMap
from .semiquad import SemiQuad
from .three_link import ThreeLinkWalker, three_link_walker
from ._compat import callable_module as _callable_module

# each factory shares its name with its module: the package attribute is the module (so that
# ``import leggedhybrid.models.compass_gait as m`` gives the module), callable as the factory
for _name in ("compass_gait", "gymnast", "humanoid", "monoped", "rimless_wheel", "semiquad"):
    _callable_module(f"{__name__}.{_name}")
del _name

__all__ = ["Robot", "Parameter", "Foot", "Symmetry", "Geometry", "Body", "ContactMode", "Push", "SymmetryMap",
           "Terrain", "Flat", "Slope", "Steps",
           "CompassGait", "compass_gait", "Monoped", "monoped", "Gymnast", "gymnast", "SemiQuad", "semiquad",
           "Humanoid", "humanoid", "RimlessWheel", "rimless_wheel", "ThreeLinkWalker", "three_link_walker"]
