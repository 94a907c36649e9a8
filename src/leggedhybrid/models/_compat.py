"""Names kept working: modules callable as the factory they share a name with, renamed keywords.

**Factory modules.**
``models/compass_gait.py`` defines ``compass_gait()``. A package can bind one object to the
name ``compass_gait``, and ``import leggedhybrid.models.compass_gait as m`` takes that object
(``getattr(leggedhybrid.models, "compass_gait")``), so it must be the module. The module is made
callable instead: ``lh.models.compass_gait(slope=0.05)`` and ``from leggedhybrid.models import
compass_gait; compass_gait()`` call the factory, ``inspect.signature`` shows the factory's
signature, the module pickles by name, and ``m.compass_gait`` is the plain function.

**Renamed keywords** (:func:`renamed_keywords`): the former name of a keyword still works, with a
``DeprecationWarning`` naming the new one (docs/vocabulary.md lists them).
"""
from __future__ import annotations

import functools
import importlib
import inspect
import sys
import types
import warnings

__all__ = ["FactoryModule", "callable_module", "renamed_keywords"]


class FactoryModule(types.ModuleType):
    """A module whose call is its factory's: ``module(*args, **kw)`` is ``module.<__factory__>(*args, **kw)``."""

    def __call__(self, *args, **kwargs):
        return getattr(self, self.__factory__)(*args, **kwargs)

    def __reduce__(self):
        return importlib.import_module, (self.__name__,)


def callable_module(name: str, factory: str | None = None) -> FactoryModule:
    """Make the imported module ``name`` callable as its function ``factory`` (default: the module's last name)."""
    module = sys.modules[name]
    factory = factory or name.rpartition(".")[2]
    fn = getattr(module, factory, None)
    if not callable(fn):
        raise AttributeError(f"module {name} defines no function {factory!r}")
    if not isinstance(module, FactoryModule):
        module.__class__ = FactoryModule
    module.__factory__ = factory
    module.__signature__ = inspect.signature(fn)
    return module


def renamed_keywords(**renames):
    """Decorator: the keywords ``{former: current}`` keep working, each with a ``DeprecationWarning`` naming the
    current one; giving both is a ``TypeError``. The signature shown is the function's (``__wrapped__``)."""
    def decorate(fn):
        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            for old, new in renames.items():
                if old in kwargs:
                    if new in kwargs:
                        raise TypeError(f"{fn.__qualname__}() got {new}= and its former name {old}=; give {new}= only")
                    warnings.warn(f"{fn.__qualname__}(): the keyword {old}= is deprecated, use {new}=",
                                  DeprecationWarning, stacklevel=2)
                    kwargs[new] = kwargs.pop(old)
            return fn(*args, **kwargs)
        wrapper.__renamed_keywords__ = dict(renames)
        return wrapper
    return decorate
