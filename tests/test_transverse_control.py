"""Controllers on the transverse system (Hareide ch. 9): Riccati solutions checked on their equations, and the
full nonlinear closed loop's Poincaré eigenvalues."""
import numpy as np
import pytest

from leggedhybrid.studies import semiquad as sq
from leggedhybrid.studies import semiquad_hzd as hz
from leggedhybrid.studies import semiquad_transverse as st
from leggedhybrid.transverse import TransverseController
from leggedhybrid.transverse.riccati import Tabulated, periodic_riccati, pointwise_lqr, pole_placement


@pytest.fixture(scope="module")
def setup():
    gaits = sq.load_gaits()
    g = next((g for g in gaits if g.objective == "energy" and g.step_length_name == "medium"), gaits[0])
    T = st.transverse_gait(g)
    tab = Tabulated(T, 101)
    return g, T, tab, periodic_riccati(tab)


def test_periodic_riccati_solves_its_equation_and_jumps(setup):
    g, T, tab, G = setup
    d = tab.dim
    for k, (ts, P) in enumerate(G.P):
        # -P' = A^T P + P A - P B B^T P + I in the interior (central differences of the dense solution)
        Pt = G.P_dense[k]
        for t in ts[[20, 50, 80]]:
            h = 1e-6
            dP = (Pt(t + h) - Pt(t - h)) / (2 * h)
            A, B = tab(k, t)
            P0 = Pt(t)
            res = dP + A.T @ P0 + P0 @ A - P0 @ B @ B.T @ P0 + np.eye(d)
            assert np.max(np.abs(res)) < 1e-5 * max(1.0, np.max(np.abs(P0))), (k, t)
        nxt = G.P[(k + 1) % len(G.P)][1][0]
        np.testing.assert_allclose(P[-1], tab.J[k].T @ nxt @ tab.J[k], rtol=1e-6, atol=1e-6 * np.max(np.abs(P[-1])))
        assert np.min(np.linalg.eigvalsh(P[0])) > 0                   # positive definite
    assert np.max(np.abs(np.linalg.eigvals(tab.monodromy(G)))) < 1     # the linear hybrid loop is stable


def test_pole_placement_and_pointwise_lqr_do_what_they_say(setup):
    g, T, tab, _ = setup
    G = pole_placement(tab)
    A, B = tab(0, 0.0)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A + B @ G(0, 0.0)).real), np.linspace(-10, -6, tab.dim),
                               atol=1e-5)
    L = pointwise_lqr(tab)
    from scipy.linalg import solve_continuous_are
    A, B = tab(1, tab.t[1][30])
    P = solve_continuous_are(A + 1e-6 * np.eye(tab.dim), B, np.eye(tab.dim), np.eye(tab.m))
    np.testing.assert_allclose(L(1, tab.t[1][30]), -B.T @ P, rtol=1e-8, atol=1e-8)
    with pytest.raises(ValueError, match="poles must hold"):
        pole_placement(tab, [-1.0, -2.0])
    with pytest.raises(ValueError, match="Q must be"):
        periodic_riccati(tab, Q=-np.eye(tab.dim))


@pytest.mark.slow   # 20 s; the Riccati equation and jumps, and the three-link closed loop, run by default
def test_riccati_controller_stabilises_the_full_nonlinear_gait_within_the_torque_limit(setup):
    """The tracker Kp = 400, Kd = 40 alone: max |lambda| > 1 (Hareide ch. 7, x1.8 per cycle); with the periodic
    Riccati controller through (92), saturated at 40 N m, the full 10-state Poincaré map has max |lambda| < 1,
    as the linear hybrid monodromy predicts."""
    g, T, tab, G = setup
    tracker = np.max(np.abs(hz.full_model_eigenvalues(g, 400.0, 40.0)[0]))
    ctrl = TransverseController(T, G, limit=40.0)
    ev, res = hz.full_model_eigenvalues(g, controller=ctrl, method="central", rtol=1e-10)
    lin = np.max(np.abs(np.linalg.eigvals(tab.monodromy(G))))
    assert res < 1e-8
    assert tracker > 1.0 or g.name != "2-energy-medium"
    assert np.max(np.abs(ev)) < 1.0
    assert abs(np.max(np.abs(ev)) - lin) < 0.02 * lin
    # saturation: no command beyond the limit at perturbed states
    rng = np.random.default_rng(2)
    p = T.phases[1]
    for _ in range(20):
        th, thd, _ = p.nominal(rng.uniform(0, p.orbit()[0]))
        x = p.state(th, thd + rng.normal(0, 0.5), rng.normal(0, 0.1, 4), rng.normal(0, 1.0, 4))
        assert np.max(np.abs(ctrl(0.0, x, "phase2"))) <= 40.0 + 1e-12


@pytest.fixture(scope="module")
def small_sdps(setup):
    """The SDP with M = 1, N = 4 on one polynomial per phase and on two segments per phase (3 s each)."""
    from leggedhybrid.transverse import sdp_riccati
    tab = setup[2]
    return sdp_riccati(tab, degree=1, samples=4, segments=1), sdp_riccati(tab, degree=1, samples=4, segments=2)


def test_sdp_solution_lies_below_the_periodic_riccati_solution(setup, small_sdps):
    """Proposition 1 (133): every solution of the Riccati inequality is <= the stabilising H+; the SDP's
    optimum is one, so H_{M,N}(t) - P(t) is negative semidefinite (up to the solver's tolerance)."""
    from leggedhybrid.transverse import sdp_riccati
    g, T, tab, G = setup
    S = small_sdps[0]
    assert S.info["status"] in ("optimal", "optimal_inaccurate")
    for (ts, H), (_, P) in zip(S.H, G.P):
        for j in (0, 50, 100):
            assert np.max(np.linalg.eigvalsh(H[j] - P[j])) < 1e-3 * np.max(np.abs(P[j])), j
    with pytest.raises(ValueError, match="samples must be"):
        sdp_riccati(tab, degree=4, samples=3)
    with pytest.raises(ValueError, match=r"samples must be an integer >= segments \* \(degree \+ 1\) = 20"):
        sdp_riccati(tab, degree=4, samples=16, segments=4)
    with pytest.raises(ValueError, match="segments must be"):
        sdp_riccati(tab, segments=0)
    with pytest.raises(ValueError, match="grading must lie"):
        sdp_riccati(tab, grading=1.5)


def _lmi_min_eig(tab, S, k, t, s):
    """lambda_min of the LMI (134) at H = S.H_at(k, ., s), H' by central differences, over the size of its terms:
    an evaluation of the Riccati inequality independent of the SDP's assembly."""
    h = 1e-7 * tab.T[k]
    H = S.H_at(k, t, s)
    dH = (S.H_at(k, t + h, s) - S.H_at(k, t - h, s)) / (2 * h)
    A, B = tab(k, t)
    top = dH + A.T @ H + H @ A + np.eye(tab.dim)
    L = np.block([[top, H @ B], [B.T @ H, np.eye(tab.m)]])
    size = np.abs(dH).max() + 2 * np.abs(A.T @ H).max() + 1
    return np.linalg.eigvalsh((L + L.T) / 2).min() / size


def test_sdp_on_segments_is_continuous_solves_its_lmis_and_lies_below_riccati(setup, small_sdps):
    """H piecewise polynomial on two segments per phase: equal from both sides at the segment ends; the Riccati
    LMI (134) holds at its sample times (evaluated here from H, not from the solver); H <= P (133); and two
    segments fit P better than one polynomial of the same degree and sample count."""
    g, T, tab, G = setup
    one, two = small_sdps
    assert two.info["status"] in ("optimal", "optimal_inaccurate") and two.info["lmi_residual"] < 1e-6
    for k, b in enumerate(two.breakpoints):
        assert len(b) == 3 and b[0] == 0.0 and b[-1] == tab.T[k]
        left, right = two.H_at(k, b[1], 0), two.H_at(k, b[1], 1)
        assert np.max(np.abs(left - right)) < 1e-8 * np.max(np.abs(left)), k
        for t in two.lmi_times[k]:
            s = int(t > b[1])
            assert _lmi_min_eig(tab, two, k, t, s) > -1e-7, (k, t)     # between them: ~ -1e-3
    for (ts, H), (_, P) in zip(two.H, G.P):
        for j in (0, 30, 60, 100):
            assert np.max(np.linalg.eigvalsh(H[j] - P[j])) < 1e-3 * np.max(np.abs(P[j])), j
    trP = sum(np.trapezoid([np.trace(p) for p in P], ts) for ts, P in G.P)
    tr = [sum(np.trapezoid([np.trace(h) for h in H], ts) for ts, H in S.H) for S in (one, two)]
    assert tr[0] < tr[1] <= trP * (1 + 1e-3), (tr, trP)


@pytest.mark.slow
def test_sdp_approaches_the_riccati_solution_from_below_as_the_degree_grows(setup):
    """With the sample times fixed (N = 24) the polynomial spaces are nested, so the SDP's optimum cannot
    fall as M grows, and it stays below the stabilising solution (133)."""
    from leggedhybrid.transverse import sdp_riccati
    g, T, tab, G = setup
    trP = sum(np.trapezoid([np.trace(p) for p in P], ts) for ts, P in G.P)
    tr = []
    for M in (2, 4):
        S = sdp_riccati(tab, degree=M, samples=24, segments=1)
        tr.append(sum(np.trapezoid([np.trace(h) for h in H], ts) for ts, H in S.H))
    assert tr[0] <= tr[1] * (1 + 1e-3) and tr[1] <= trP * (1 + 1e-3), (tr, trP)


@pytest.mark.slow   # 30-80 s: three SDPs of 8 to 32 LMIs per phase and their monodromies
def test_sdp_converges_to_the_riccati_solution_as_the_segments_grow(setup):
    """M = 3 with 8 LMI times per segment, S = 1, 2, 4 segments per phase: int tr H rises towards int tr P and
    stays below it (133), the largest error |H - P| / |P| over the cycle falls, and once H is close the gain
    stabilises the linear hybrid loop (the single polynomial's does not)."""
    from leggedhybrid.transverse import sdp_riccati
    g, T, tab, G = setup
    trP = sum(np.trapezoid([np.trace(p) for p in P], ts) for ts, P in G.P)
    tr, err, lam = [], [], []
    for S in (1, 2, 4):
        H = sdp_riccati(tab, degree=3, samples=8 * S, segments=S)
        tr.append(sum(np.trapezoid([np.trace(h) for h in Hk], ts) for ts, Hk in H.H))
        err.append(max(np.abs(h - p).max() / np.abs(p).max() for (_, Hk), (_, P) in zip(H.H, G.P)
                       for h, p in zip(Hk, P)))
        lam.append(np.max(np.abs(np.linalg.eigvals(tab.monodromy(H)))))
    assert tr[0] < tr[1] < tr[2] <= trP * (1 + 1e-3), (tr, trP)
    assert err[0] > err[1] > err[2], err
    assert lam[0] > 1 > lam[2], lam


@pytest.mark.slow   # 70-150 s: the default SDP (35-65 s CPU) and two Poincaré maps of the full model
def test_default_sdp_gain_stabilises_the_full_nonlinear_gait(setup):
    """The default SDP (M = 4, N = 40, 4 segments): its linear hybrid loop is stable, like that of the periodic
    Riccati gain it approximates, and so is the full 10-state Poincaré map with the torque saturated at 40 N m,
    where the tracker alone is unstable."""
    from leggedhybrid.transverse import sdp_riccati
    g, T, tab, G = setup
    H = sdp_riccati(tab)
    assert H.info["status"] in ("optimal", "optimal_inaccurate") and H.info["lmi_residual"] < 1e-6
    lin = np.max(np.abs(np.linalg.eigvals(tab.monodromy(H))))
    ric = np.max(np.abs(np.linalg.eigvals(tab.monodromy(G))))
    assert lin < 1 and abs(lin - ric) < 0.1 * ric, (lin, ric)
    tracker = np.max(np.abs(hz.full_model_eigenvalues(g, 400.0, 40.0)[0]))
    ev, res = hz.full_model_eigenvalues(g, controller=TransverseController(T, H, limit=40.0), method="central",
                                        rtol=1e-10)
    assert res < 1e-8
    assert tracker > 1.0 or g.name != "2-energy-medium"
    assert np.max(np.abs(ev)) < 1.0 and abs(np.max(np.abs(ev)) - lin) < 0.02 * lin


@pytest.mark.slow   # a closed-loop cycle through the CLI (10 s)
def test_cli_stabilize_reports_the_issue_keys(setup, capsys, tmp_path):
    import json
    from leggedhybrid import cli
    g = setup[0]
    assert cli.main(["semiquad", "stabilize", "--gait", g.name, "--controller", "none", "--cycles", "1",
                     "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("gait", "controller", "open_loop_max_abs_eigenvalue", "closed_loop_eigenvalues",
                "closed_loop_max_abs_eigenvalue", "peak_torque", "cycles", "section_errors"):
        assert key in data, key
    assert len(data["closed_loop_eigenvalues"]) == 10 and data["cycles"] == 1
    assert data["peak_torque"] <= 40.0 + 1e-9
    (tmp_path / "x.json").write_text('{"a": 1}')
    assert cli.main(["semiquad", "stabilize", "--gait", str(tmp_path / "x.json")]) == 2
    assert cli.main(["semiquad", "stabilize", "--gait", "no-such-gait"]) == 2
    err = capsys.readouterr().err
    assert "'no-such-gait': no shipped gait of that name" in err and "2-energy-short" in err   # names the valid ones
    # the SDP's options are checked before any work, and only go with --controller sdp
    assert cli.main(["semiquad", "stabilize", "--gait", g.name, "--controller", "sdp", "--sdp-segments", "0"]) == 2
    assert cli.main(["semiquad", "stabilize", "--gait", g.name, "--controller", "riccati", "--sdp-degree", "3"]) == 2
    err = capsys.readouterr().err
    assert "--sdp-segments must be an integer >= 1" in err and "apply to --controller sdp, not riccati" in err
