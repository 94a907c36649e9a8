"""A Poincaré cross-section Sigma placed at a transition (Sobotka 4.2.2, Fig. 4.3/4.4)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

__all__ = ["Section"]


@dataclass
class Section:
    """Sigma right after ``transition`` fires, in coordinates of ``mode``.

    to_state:
        chart inverse psi^-1: local coordinates z -> state x on Sigma (4.6).
    from_state:
        chart psi: state x on Sigma -> z.
    relabel:
        map applied after the reset to return to ``mode``'s coordinates, e.g. the
        feet relabelling T_feet (2.31) of a symmetric walker; ``None`` if the
        orbit returns to ``mode`` by itself.
    count:
        how many occurrences of ``transition`` make one return (one step: 1).
    """

    transition: str
    mode: str
    to_state: Callable
    from_state: Callable
    relabel: Callable | None = None
    names: list = field(default_factory=list)
    count: int = 1
