"""The hybrid state model of Sobotka 2.1.2 (2.2)-(2.4).

A :class:`HybridSystem` has discrete modes x_d, each with a vector field
x' = f(t, x, u), and transitions with a guard s(t, x, u) = 0, a crossing
direction and a reset (jump map) x+ = g(t, x-, u). The input u comes from an
optional controller u = k(t, x, mode), so guards may depend on it (contact-force
sign, ZMP at a foot edge).

Callables should be written with numpy operations only (no ``float()``,
``math``, comparisons on values that are differentiated): sensitivities use
complex-step derivatives of them.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = ["Mode", "Transition", "Reset", "HybridSystem", "STATUSES"]

#: Outcome codes of :func:`leggedhybrid.simulate`.
STATUSES = ("completed", "stopped", "fell", "unmodelled_contact", "max_events", "integration_failed")


@dataclass
class Reset:
    """What a reset map returns: the new state and mode, and what happened.

    ``status`` other than ``None`` ends the simulation after this event with that
    status (e.g. ``"unmodelled_contact"`` for a double support the model lacks).
    """

    x: np.ndarray
    mode: str
    impulse: dict | None = None
    status: str | None = None
    info: dict = field(default_factory=dict)


@dataclass
class Mode:
    """A discrete state: name, integer code x_d and vector field f(t, x, u).

    ``autonomous``: optionally f(t, x) = f(t, x, 0), a faster path the simulator
    takes when the system has no controller (generated code without wrappers).
    """

    name: str
    vector_field: Callable
    code: int | None = None
    description: str = ""
    autonomous: Callable | None = None


@dataclass
class Transition:
    """A transition surface s(t, x, u) = 0 out of mode ``source``.

    direction:
        -1 fires when s goes from positive to negative, +1 the reverse, 0 both.
    reset:
        ``reset(t, x, u) -> Reset``; ``None`` keeps x and switches to ``target``.
    terminal:
        a status name (e.g. ``"fell"``): reaching this surface ends the run.
    enabled:
        optional ``enabled(t, x) -> bool``; a crossing where it is False is
        ignored (e.g. the swing foot scuffing while the legs pass each other).
    fire_on_entry:
        if True and the guard is already past zero (on the firing side) when the
        mode is entered, the transition fires at once: a contact force that is
        negative right after an impact means the contact cannot hold.
    kind, points:
        what the transition is (``"touchdown"``, ``"liftoff"``, ``"tilt"``,
        ``"fall"``, ``"push"`` for the graphs robots derive) and the points it
        concerns; informative.
    """

    name: str
    source: str
    guard: Callable
    direction: int = -1
    target: str | None = None
    reset: Callable | None = None
    terminal: str | None = None
    enabled: Callable | None = None
    fire_on_entry: bool = False
    description: str = ""
    kind: str = ""
    points: tuple = ()

    def __post_init__(self):
        if self.direction not in (-1, 0, 1):
            raise ValueError(f"transition {self.name!r}: direction must be -1, 0 or 1, got {self.direction!r}")
        if self.reset is None and self.target is None and self.terminal is None:
            raise ValueError(f"transition {self.name!r} needs a reset, a target or a terminal status")


class HybridSystem:
    """Modes, transitions and an optional controller u = k(t, x, mode)."""

    def __init__(self, modes, transitions, controller: Callable | None = None, n_inputs: int = 0,
                 state_names=None, name: str = "hybrid system"):
        self.modes = {m.name: m for m in modes}
        if len(self.modes) != len(modes):
            raise ValueError("mode names must be unique")
        self.transitions = list(transitions)
        names = [t.name for t in self.transitions]
        if len(set(names)) != len(names):
            raise ValueError("transition names must be unique")
        for tr in self.transitions:
            if tr.source not in self.modes:
                raise ValueError(f"transition {tr.name!r}: unknown source mode {tr.source!r}; "
                                 f"valid: {list(self.modes)}")
            if tr.target is not None and tr.target not in self.modes:
                raise ValueError(f"transition {tr.name!r}: unknown target mode {tr.target!r}; "
                                 f"valid: {list(self.modes)}")
        self.controller = controller
        self.n_inputs = n_inputs
        self.state_names = list(state_names) if state_names is not None else None
        self.name = name

    # ------------------------------------------------------------------
    def mode(self, name) -> Mode:
        """The mode called ``name`` (its integer code x_d is accepted too)."""
        if isinstance(name, Mode):
            return name
        if name in self.modes:
            return self.modes[name]
        for m in self.modes.values():
            if m.code is not None and not isinstance(name, str) and m.code == name:
                return m
        raise ValueError(f"unknown mode {name!r}; valid: {list(self.modes)}"
                         + (f" or codes {[m.code for m in self.modes.values()]}" if any(
                             m.code is not None for m in self.modes.values()) else ""))

    def transition(self, name: str) -> Transition:
        for tr in self.transitions:
            if tr.name == name:
                return tr
        raise ValueError(f"unknown transition {name!r}; valid: {[t.name for t in self.transitions]}")

    def outgoing(self, mode: str) -> list[Transition]:
        return [t for t in self.transitions if t.source == mode]

    def find(self, kind: str | None = None, source: str | None = None, point: str | None = None) -> list[Transition]:
        """Transitions by kind, source mode and point, e.g. ``find("touchdown", "stance_ref")``."""
        return [t for t in self.transitions if (kind is None or t.kind == kind)
                and (source is None or t.source == source) and (point is None or point in t.points)]

    def input(self, t, x, mode: str):
        if self.controller is None:
            return np.zeros(self.n_inputs, dtype=np.result_type(x, float))
        return self.controller(t, x, mode)

    def closed_loop(self, mode: str) -> Callable:
        """f(t, x) = f_mode(t, x, k(t, x, mode))."""
        m = self.mode(mode)
        if self.controller is None and m.autonomous is not None:
            return m.autonomous
        f = m.vector_field

        def rhs(t, x):
            return f(t, x, self.input(t, x, mode))
        return rhs

    def guard_value(self, tr: Transition, t, x):
        return tr.guard(t, x, self.input(t, x, tr.source))

    def apply_reset(self, tr: Transition, t, x) -> Reset:
        if tr.reset is None:
            return Reset(x=np.array(x), mode=tr.target)
        r = tr.reset(t, x, self.input(t, x, tr.source))
        if r.mode is None:
            r.mode = tr.target
        return r

    def with_controller(self, controller: Callable | None, n_inputs: int | None = None) -> "HybridSystem":
        """The same modes and transitions under another controller."""
        return HybridSystem(list(self.modes.values()), self.transitions, controller,
                            self.n_inputs if n_inputs is None else n_inputs, self.state_names, self.name)
