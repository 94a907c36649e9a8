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
    return out


CONTROLLERS = ("none", "place", "lqr", "riccati", "sdp")


def gain(T: TransverseGait, controller: str, *, samples: int = 101, degree: int | None = None,
         sdp_samples: int | None = None, sdp_segments: int | None = None, tab=None):
    """The transverse gain of ``controller`` (one of :data:`CONTROLLERS` but "none") and its tabulation;
    ``degree``, ``sdp_samples``, ``sdp_segments`` go to :func:`~leggedhybrid.transverse.sdp_riccati` (None: its
    defaults, the stabilising setting M = 4, N = 40, 4 segments per phase)."""
    from ..transverse import Tabulated, periodic_riccati, pointwise_lqr, pole_placement, sdp_riccati
    if controller not in CONTROLLERS or controller == "none":
        raise ValueError(f"controller must be one of {CONTROLLERS[1:]}, got {controller!r}")
    tab = tab or Tabulated(T, samples)
    if controller == "place":
        return pole_placement(tab), tab
    if controller == "lqr":
        return pointwise_lqr(tab), tab
    if controller == "riccati":
        return periodic_riccati(tab), tab
    opts = {k: v for k, v in (("degree", degree), ("samples", sdp_samples), ("segments", sdp_segments))
            if v is not None}
    return sdp_riccati(tab, **opts), tab


def stabilize(gait, controller: str = "riccati", *, cycles: int = 10, delta_theta_dot: float = 0.05,
              limit: float = 40.0, Kp: float = 400.0, Kd: float = 40.0, robot=None, eigenvalues: bool = True,
              sdp_options: dict | None = None) -> dict:
    """Hareide ch. 9-10 for one gait: the tracker's Poincaré eigenvalues (Kp, Kd; the "open loop" of the
    transverse controllers), the closed loop's with ``controller`` (full model, central differences), and
    ``cycles`` cycles from theta_0' + ``delta_theta_dot`` with the section error max |x_k - x*| per cycle.
    ``sdp_options`` (``degree``, ``sdp_samples``, ``sdp_segments``) go to :func:`gain` for "sdp".
    A run that falls is reported by its ``status``, not raised."""
    import time
    from ..hybrid import simulate
    from ..transverse import TransverseController
    from .semiquad_hzd import full_model_eigenvalues
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    if not isinstance(cycles, (int, np.integer)) or cycles < 1:
        raise ValueError(f"cycles must be a positive integer, got {cycles!r}")
    unknown = set(sdp_options or {}) - {"degree", "sdp_samples", "sdp_segments"}
    if unknown:
        raise ValueError(f"sdp_options takes degree, sdp_samples, sdp_segments, got {sorted(unknown)}")
    robot = robot or sq._robot()
    t0 = time.perf_counter()
    out = {"gait": gait.name, "controller": controller, "cycles": int(cycles), "delta_theta_dot": float(delta_theta_dot)}
    if eigenvalues:
        ev, _ = full_model_eigenvalues(gait, Kp, Kd, robot=robot)
        out["open_loop_max_abs_eigenvalue"] = float(np.max(np.abs(ev)))
    T = transverse_gait(gait, robot)
    if controller == "none":
        system, sol = full_system(gait, Kp=Kp, Kd=Kd, robot=robot, torque_limit=limit)
        ctrl = None
    else:
        G, tab = gain(T, controller, **((sdp_options or {}) if controller == "sdp" else {}))
        ctrl = TransverseController(T, G, limit=limit)
        system, sol = full_system(gait, ctrl, robot=robot)
        out["gain_info"] = G.info
        out["linear_max_abs_eigenvalue"] = float(np.max(np.abs(np.linalg.eigvals(tab.monodromy(G)))))
    if eigenvalues:
        t1 = time.perf_counter()
        if ctrl is None:
            cl = ev
        else:
            cl, _ = full_model_eigenvalues(gait, controller=ctrl, method="central", rtol=1e-10, robot=robot)
        out["closed_loop_eigenvalues"] = [[float(z.real), float(z.imag)] for z in cl]
        out["closed_loop_max_abs_eigenvalue"] = float(np.max(np.abs(cl)))
        out["poincare_wall_time"] = time.perf_counter() - t1
    x_star = sq.initial_state(sol)
    x0 = sq.initial_state(sol, delta_theta_dot)
    traj = simulate(system, x0, (0.0, 3.0 * cycles * sol.T + 1.0), "phase1", stop_after={"touchdown41": int(cycles)},
                    max_events=12 * cycles + 4, rtol=1e-10, atol=1e-12)
    sec = [e for e in traj.events if e.transition == "touchdown41"]
    out["section_errors"] = [float(np.max(np.abs(e.x_plus - x_star))) for e in sec]
    out["cycles_completed"] = len(sec)
    out["status"], out["message"] = traj.status, traj.message
    peak = 0.0
    for s in traj.segments:
        law = ctrl if ctrl is not None else system.controller
        for j in range(0, s.x.shape[1], max(1, s.x.shape[1] // 40)):
            peak = max(peak, float(np.max(np.abs(law(s.t[j], np.real(s.x[:, j]), s.mode)))))
    out["peak_torque"] = peak
    out["wall_time"] = time.perf_counter() - t0
    return out
