"""leggedhybrid: planar legged robots as hybrid systems.

    import leggedhybrid as lh
    robot = lh.models.compass_gait(slope=0.0525)
    gait = lh.studies.passive_gait(slope=0.0525)          # the stable passive cycle
    x0 = robot.stance_state(*gait.z)                        # its post-impact state
    traj = lh.simulate(robot.hybrid_system(), x0, (0, 10), "stance_ref")
"""
__version__ = "0.1.0"

#: every room loads on first use (``lh.models``, ...): ``import leggedhybrid`` itself imports neither sympy nor
#: scipy nor matplotlib, so ``leggedhybrid --version`` and scripts that need one room start quickly
_LAZY = ("analysis", "baseline", "control", "hybrid", "io", "mechanics", "models", "viz", "studies", "planning",
         "transverse", "contact")
_FROM_HYBRID = ("simulate", "HybridSystem", "HybridTrajectory")


def __getattr__(name):
    """The rooms and ``simulate``, ``HybridSystem``, ``HybridTrajectory`` load on first use."""
    import importlib
    if name in _LAZY:
        return importlib.import_module(f"{__name__}.{name}")
    if name in _FROM_HYBRID:
        return getattr(importlib.import_module(f"{__name__}.hybrid"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    """The public names, the lazily loaded rooms included (``dir(lh)`` before their first use)."""
    return sorted(set(__all__) | set(_LAZY))
__all__ = ["mechanics", "baseline", "hybrid", "models", "control", "analysis", "io", "simulate", "HybridSystem", "HybridTrajectory", "__version__"]
