"""Symbolic mechanics: model definition, Euler-Lagrange equations, contacts, impacts, codegen."""
from .compiled import CompiledModel, compile_model
from .contact import AffineDynamics, ContactMode, ModeDynamics
from .impact import ImpactResult, impact_law, resolve_impact
from .lagrange import EquationsOfMotion, derive_christoffel, derive_direct
from .model import Body, MechanicalModel

__all__ = ["Body", "MechanicalModel", "CompiledModel", "compile_model", "ContactMode", "ModeDynamics",
           "AffineDynamics", "ImpactResult", "impact_law", "resolve_impact", "EquationsOfMotion",
           "derive_direct", "derive_christoffel"]
