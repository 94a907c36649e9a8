"""Closed-loop vector fields of a contact mode in minimal coordinates (Sobotka 3.2.2).

The planner integrates each phase in the coordinates the mode leaves free
(alpha, beta and their rates for the compass gait's stance), with the
feedback-linearising controller substituted: the phase vector field of the
multi-point BVP.
"""
from __future__ import annotations

import numpy as np

__all__ = ["ReducedClosedLoop"]


class ReducedClosedLoop:
    """f(t, z, p) on the free coordinates of ``mode`` under ``controller(t, x, mode)``.

    ``fixed`` gives the values of the constrained coordinates (default 0); their
    velocities are zero. ``full(z)`` and ``reduce(x)`` convert between z and the
    full state x = (q, q').
    """

    def __init__(self, robot, mode, controller, fixed=None):
        self.robot = robot
        self.dyn = robot.dynamics(mode)
        self.mode = self.dyn.name
        self.controller = controller
        n = robot.n
        self.free = list(self.dyn.free)
        self.index = self.free + [n + i for i in self.free]
        self.fixed_values = np.zeros(n) if fixed is None else np.asarray(fixed, float)
        self.n = len(self.index)
        names = robot.state_names
        self.state_names = [names[i] for i in self.index]

    def full(self, z):
        n = self.robot.n
        x = np.zeros(2 * n, dtype=np.result_type(z, float))
        x[:n] = self.fixed_values
        x[self.index] = z
        return x

    def reduce(self, x):
        return np.asarray(x)[self.index]

    def input(self, t, z):
        x = self.full(z)
        return self.controller(t, x, self.mode)

    def __call__(self, t, z, p=None):
        x = self.full(z)
        u = self.controller(t, x, self.mode)
        return self.dyn.vector_field(x, u)[self.index]
