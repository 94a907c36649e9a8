"""A transverse gain schedule as a controller of the nonlinear system (Hareide (92), (118)).

u(t, x, mode) = N^-1 (v - R) of the phase ``mode`` with v = K(k, tau) x_perp(x), saturated at
``limit``. The time tau along the nominal phase is read off theta through the nominal time
solution (monotone within a phase; clamped to the phase's ends), not off the clock: a perturbed
motion reaches a phase's events at other times than the nominal one, and theta is where it is
on the orbit (Hareide uses the sample "closest to the actual time").
"""
from __future__ import annotations

import numpy as np

__all__ = ["TransverseController"]


class TransverseController:
    """``u(t, x, mode)`` for the phases named ``modes`` (default phase1..phaseN) of a gait system."""

    def __init__(self, tg, gain, *, limit: float | None = 40.0, modes=None, samples: int = 400):
        self.tg, self.gain = tg, gain
        if limit is not None and not (np.isfinite(limit) and limit > 0):
            raise ValueError(f"limit must be a positive torque or None, got {limit!r}")
        self.limit = limit
        modes = list(modes) if modes is not None else [f"phase{k + 1}" for k in range(len(tg.phases))]
        if len(modes) != len(tg.phases):
            raise ValueError(f"modes must name the {len(tg.phases)} phases, got {modes}")
        self.index = {m: k for k, m in enumerate(modes)}
        self._tau = []
        for p in tg.phases:
            T, sol = p.orbit()
            ts = np.linspace(0.0, T, samples)
            th = np.array([float(sol(t)[0]) for t in ts])
            if th[-1] < th[0]:
                th, ts = th[::-1], ts[::-1]
            self._tau.append((th, ts))
        self.saturated = 0

    def tau(self, k, theta):
        th, ts = self._tau[k]
        return float(np.interp(np.real(theta), th, ts))

    def __call__(self, t, x, mode):
        k = self.index.get(mode)
        m = self.tg.phases[0].model.B.shape[1]
        if k is None:
            return np.zeros(m)
        p = self.tg.phases[k]
        xp = np.real(p.coordinates(np.real(x)))
        v = self.gain(k, self.tau(k, x[p.ti])) @ xp
        u = p.control(np.real(x), v)
        if self.limit is not None and np.max(np.abs(u)) > self.limit:
            self.saturated += 1
            u = np.clip(u, -self.limit, self.limit)
        return u
