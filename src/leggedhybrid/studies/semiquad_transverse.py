"""The SemiQuad's gaits in transverse coordinates (Hareide ch. 8): the linear hybrid system of a gait."""
from __future__ import annotations

import numpy as np

from ..transverse import TransverseGait
from . import semiquad as sq
from .semiquad_hzd import full_system

__all__ = ["transverse_gait", "PHASE_ENDS"]

#: the transitions of :func:`~leggedhybrid.studies.semiquad.gait_system` that end the four phases
PHASE_ENDS = ("shift12", "touchdown23", "shift34", "touchdown41")


def transverse_gait(gait, robot=None) -> TransverseGait:
    """:class:`~leggedhybrid.transverse.TransverseGait` of a saved gait on its nominal cycle."""
    robot = robot or sq._robot()
    system, sol = full_system(gait, robot=robot)       # its guards and resets; the controller does not matter
    return TransverseGait(sq._minimal(robot), sol, system, PHASE_ENDS)


def transverse_controller(T: TransverseGait, v_of=None):
    """u(t, x, mode) of the control transform (92) in each phase, with y'' = v_of(k, t, x_perp) (default 0)."""
    index = {f"phase{k + 1}": k for k in range(len(T.phases))}

    def u(t, x, mode):
        k = index.get(mode)
        if k is None:
            return np.zeros(T.phases[0].model.B.shape[1])
        p = T.phases[k]
        v = np.zeros(len(p.act)) if v_of is None else np.asarray(v_of(k, t, p.coordinates(x)), dtype=float)
        return p.control(x, v)
    return u


def compare_linear_nonlinear(gait, *, delta_theta_dot: float = 0.01, v=None, phases: int = 2, samples: int = 120,
                             robot=None, T: TransverseGait | None = None) -> dict:
    """Hareide 8.3 (Figs 18-21): transverse coordinates of the full model and of the linear system (100).

    The full model starts at the gait's start with theta_0' + ``delta_theta_dot`` under the control
    transform (92) with y'' = ``v`` (a constant vector, default 0); the linear system starts at
    L(0) dx(0) and runs with the same v, its jumps (104)-(117) between the phases. Returns per phase
    the times (since the phase start) and both x_perp, shape (2n-1, samples).
    """
    from ..hybrid import simulate
    robot = robot or sq._robot()
    T = T or transverse_gait(gait, robot)
    m = len(T.phases[0].act)
    vv = np.zeros(m) if v is None else np.broadcast_to(np.asarray(v, dtype=float), (m,)).copy()
    system, _ = full_system(gait, transverse_controller(T, lambda k, t, xp: vv), robot=robot)
    x0 = sq.initial_state(T.solution, delta_theta_dot)
    traj = simulate(system, x0, (0.0, 3.0 * T.solution.T), "phase1", max_events=2 * phases + 2,
                    stop_after={PHASE_ENDS[phases - 1]: 1}, rtol=1e-11, atol=1e-12)
    out = {"status": traj.status, "message": traj.message, "phases": []}
    d = T.dim
    xp = T.phases[0].coordinates(x0)                # x_perp(0) of the nonlinear start (its linear part is L dx)
    from scipy.integrate import solve_ivp
    for k in range(phases):
        p = T.phases[k]
        seg = [s for s in traj.segments if s.mode == f"phase{k + 1}"]
        dur = p.orbit()[0]

        def rhs(t, z, k=k):
            A, B = T.matrices(k, t)
            return A @ z + B @ vv
        lin = solve_ivp(rhs, (0.0, dur), xp, method="DOP853", rtol=1e-10, atol=1e-12, dense_output=True)
        row = {"t_linear": np.linspace(0.0, dur, samples)}
        row["linear"] = lin.sol(row["t_linear"])
        if seg:
            t0, t1 = seg[0].t_start, seg[-1].t_end
            ts = np.linspace(t0, t1, samples)
            X = np.real(np.column_stack([next(s for s in seg if s.t_start <= t <= s.t_end + 1e-12)(t) for t in ts]))
            row["t_nonlinear"] = ts - t0
            row["nonlinear"] = np.column_stack([p.coordinates(X[:, j]) for j in range(samples)])
        out["phases"].append(row)
        xp = T.jump(k) @ lin.y[:, -1]
    assert xp.shape == (d,)
    return out
