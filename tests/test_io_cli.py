"""Saved results round-trip exactly; the command line prints the passive cycle."""
import json
import subprocess
import sys

import numpy as np
import pytest

import leggedhybrid as lh
from leggedhybrid.studies import passive_gait


@pytest.fixture(scope="module")
def gait():
    return passive_gait(slope=0.0525)


@pytest.mark.parametrize("suffix", [".json", ".npz"])
def test_passive_gait_round_trips_exactly(gait, tmp_path, suffix):
    path = lh.io.save(gait, tmp_path / f"gait{suffix}")
    back = lh.io.load(path)
    assert type(back) is type(gait)
    for name in ("step_period", "step_length", "speed", "max_abs_eigenvalue", "residual", "params", "fixed_point"):
        assert getattr(back, name) == getattr(gait, name)
    assert back.eigenvalues.dtype == gait.eigenvalues.dtype
    np.testing.assert_array_equal(back.eigenvalues, gait.eigenvalues)
    np.testing.assert_array_equal(back.z, gait.z)


def test_io_rejects_unknown_files(tmp_path):
    p = tmp_path / "x.json"
    p.write_text(json.dumps({"hello": 1}))
    with pytest.raises(ValueError, match="leggedhybrid"):
        lh.io.load(p)
    with pytest.raises(ValueError, match="json or .npz"):
        lh.io.save({"a": 1}, tmp_path / "x.txt")


def test_cli_passive_json_matches_the_library(gait, capsys):
    # in this process: the command's wiring (the numbers themselves are the library's, tested in
    # test_compass_gait.py); the `python -m leggedhybrid` entry point: test_module_entry_point_runs
    from leggedhybrid import cli
    assert cli.main(["compass-gait", "passive", "--slope", "0.0525", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("fixed_point", "step_period", "step_length", "speed", "eigenvalues"):
        assert key in data
    assert data["step_period"] == pytest.approx(gait.step_period, rel=1e-9)
    ev = np.array([complex(re, im) for re, im in data["eigenvalues"]])
    np.testing.assert_allclose(np.sort_complex(ev), np.sort_complex(gait.eigenvalues), atol=1e-9)
    # the step length follows from the fixed point: 2 l sin((pi - beta)/2)... chord of the isosceles triangle
    beta = data["fixed_point"]["beta"]
    assert data["step_length"] == pytest.approx(2 * np.sin((np.pi - beta) / 2), rel=1e-6)
    assert data["speed"] == pytest.approx(data["step_length"] / data["step_period"], rel=1e-12)


def test_module_entry_point_runs():
    """``python -m leggedhybrid`` (what the console script runs) starts and parses its arguments."""
    import leggedhybrid as lh
    out = subprocess.run([sys.executable, "-m", "leggedhybrid", "--version"], capture_output=True, text=True,
                         timeout=120, check=True)
    assert out.stdout.strip() == f"leggedhybrid {lh.__version__}"


def test_cli_reports_bad_parameters(capsys):
    from leggedhybrid import cli
    assert cli.main(["compass-gait", "passive", "--param", "m_h=-2"]) == 2     # the exit status of the command
    assert "m_h" in capsys.readouterr().err


def test_demo_writes_its_figures(tmp_path, capsys):
    # in this process (which has the models' code loaded already); the `python -m leggedhybrid`
    # entry point itself is run by test_module_entry_point_runs above
    from leggedhybrid import cli
    assert cli.main(["demo", "--out", str(tmp_path), "--steps", "6"]) == 0
    assert "done in" in capsys.readouterr().out
    for name in ("actuated_snapshots.png", "actuated_phase_portrait.png", "actuated_walk.gif", "passive_snapshots.png",
                 "passive_phase_portrait.png", "passive_walk.gif"):
        assert (tmp_path / name).stat().st_size > 1000


def test_cli_json_is_strict_json_with_null_for_missing_numbers(capsys):
    """NaN/inf ("not computed") must come out as null: strict JSON readers reject NaN."""
    import json

    import numpy as np

    from leggedhybrid.commands.common import emit

    def reject(token):
        raise ValueError(f"non-standard JSON constant {token}")

    emit({"a": float("nan"), "b": [1.0, np.inf, np.float64(2.5)], "c": np.array([np.nan, 3.0]), "d": np.int64(4)},
         True, [])
    d = json.loads(capsys.readouterr().out, parse_constant=reject)
    assert d == {"a": None, "b": [1.0, None, 2.5], "c": [None, 3.0], "d": 4}


def test_public_namespaces_and_version(capsys):
    import leggedhybrid as lh
    from leggedhybrid.cli import main
    assert {"viz", "studies", "planning", "transverse", "contact"} <= set(dir(lh))      # lazy rooms listed
    assert not {"np", "json", "Path", "dataclasses"} & set(dir(lh.io))
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.strip() == f"leggedhybrid {lh.__version__}"


def test_import_leggedhybrid_loads_no_heavy_dependency_until_a_room_is_used():
    # in a fresh interpreter: the package alone imports neither sympy, scipy nor matplotlib; the first use
    # of a room (or of simulate) loads it, and every listed name resolves
    import subprocess
    import sys
    code = ("import sys, leggedhybrid as lh; heavy = ('sympy', 'scipy', 'matplotlib');"
            "print(sorted(m for m in heavy if m in sys.modules));"
            "lh.simulate; print('scipy.integrate' in sys.modules, all(getattr(lh, n) is not None for n in dir(lh)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == "[]" and out[1] == "True True"


def test_the_package_docstring_example_runs():
    # help(lh) shows it: it must run as printed (it once used an undefined x0)
    import leggedhybrid as lh
    code = "\n".join(line[4:] for line in lh.__doc__.splitlines() if line.startswith("    "))
    env = {}
    exec(code, env)
    assert env["traj"].status == "completed" and len(env["traj"].events) >= 10


# ------------------------------------------------------------------ semiquad commands (Hareide 2014)
def _chord(params, shape):
    """Distance between the feet of the SemiQuad with joint angles ``shape`` = (q2..q5), Hareide (19)."""
    rel = np.concatenate([[0.0], np.cumsum(shape)])
    return float(np.hypot(sum(params[f"l{i + 1}"] * np.cos(rel[i]) for i in range(5)),
                          sum(params[f"l{i + 1}"] * np.sin(rel[i]) for i in range(5))))


def test_semiquad_gaits_table_steps_follow_the_appendix_a_postures(capsys):
    """Every shipped gait steps from Appendix A's start posture P1[:, 0] to its step length's impact
    posture P2[:, -1]: the step is the difference of the two foot chords (Table 1 link lengths)."""
    from leggedhybrid.cli import main
    from leggedhybrid.models.semiquad import semiquad
    from leggedhybrid.studies.semiquad import THESIS_STEP_NAMES, load_appendix_a
    assert main(["semiquad", "gaits", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["gaits"]
    p = semiquad().params
    steps = {}
    for g in load_appendix_a()["gaits"]:
        steps[THESIS_STEP_NAMES[g["step_length"]]] = (_chord(p, np.array(g["P2"])[:, -1])
                                                      - _chord(p, np.array(g["P1"])[:, 0]))
    assert len(rows) >= 18 and {r["step_length_name"] for r in rows} == set(steps)
    for r in rows:
        assert r["step_length"] == pytest.approx(steps[r["step_length_name"]], abs=1e-9), r["name"]
        assert r["speed"] == pytest.approx(r["step_length"] / r["T_tot"], rel=1e-9)
        assert r["froude"] == pytest.approx(r["speed"] / np.sqrt(p["g"] * (p["l1"] + p["l2"])), rel=1e-9)  # (62)
        assert r["periodicity_residual"] < 1e-6 and r["peak_torque"] <= 40 + 1e-6
    assert steps["short"] < steps["medium"] < steps["long"]


def test_semiquad_appendix_a_command_reproduces_a_table_cycle_time(capsys):
    """Hareide Appendix A, 2nd-order velocity gait, Long step: T_tot = 1.6648 s under the
    velocity-preserving touchdown, which closes the cycle up to the tables' rounding."""
    from leggedhybrid.cli import main
    assert main(["semiquad", "appendix-a", "--touchdown", "velocity_preserving", "--gaits", "2-velocity-long",
                 "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)["rows"]
    assert row["id"] == "2-velocity-long" and row["touchdown"] == "velocity_preserving"
    assert row["thesis_T_tot"] == 1.6648
    assert row["complete"] and row["T_tot"] == pytest.approx(1.6648, rel=0.01)
    assert row["periodicity_residual"] < 0.01
    assert main(["semiquad", "appendix-a", "--gaits", "2-velocity-large"]) == 2
    assert "2-velocity-large" in capsys.readouterr().err
    # the library's names of the same gaits (speed = the thesis's velocity, short = its small step)
    from leggedhybrid.studies.semiquad import appendix_a_id, appendix_a_study
    assert appendix_a_id("2-speed-long") == "2-velocity-long" and appendix_a_id("3-energy-short") == "3-energy-small"
    with pytest.raises(ValueError, match="no Appendix A gait '2-speed-huge'"):
        appendix_a_study(ids=["2-speed-huge"])             # the study itself no longer returns an empty table


def test_semiquad_simulate_command_runs_one_cycle_of_a_shipped_gait(tmp_path, capsys):
    """Hareide chapter 7: the full 10-state model under the VHC feedback runs the four phases of a
    designed gait and returns to its start (theta = 2.2, P1[:, 0] of Appendix A) after T_tot."""
    from leggedhybrid.cli import main
    from leggedhybrid.studies.semiquad import gait_by_name
    gait = gait_by_name("2-energy-short")
    out = tmp_path / "sim"
    assert main(["semiquad", "simulate", "--gait", "2-energy-short", "--out", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["cycles_completed"] == 1 and d["status"] == "stopped"
    assert d["events"] == ["shift12", "touchdown23", "shift34", "touchdown41"]
    assert d["event_times"][-1] == pytest.approx(gait.T_tot, rel=1e-6)      # the design's reduced dynamics
    np.testing.assert_allclose(d["section_states"][0][:5], [2.2, -1.3, -0.9, -0.9, -1.3], atol=1e-9)
    assert d["section_errors"][0] < 1e-8 and d["constraint_errors"][0] < 1e-8
    for name in ("phase_portrait.png", "joints.png", "snapshots.png", "simulation.npz", "summary.json"):
        assert (out / name).stat().st_size > 1000 or name == "summary.json"
    back = lh.io.load(out / "simulation.npz")
    np.testing.assert_array_equal(back.section_errors, d["section_errors"])


# ------------------------------------------------------------------ one JSON path: io.plain / io.plain_fields
def _results():
    """One instance of every result class whose ``to_json`` goes through ``io.plain_fields`` (synthetic values:
    numpy scalars, complex eigenvalues, NaN, tuples, nested dataclasses: what the conversions must keep)."""
    from leggedhybrid.analysis.metrics import GaitMetrics
    from leggedhybrid.studies.compass_gait import CompassGaitPlan
    from leggedhybrid.studies.gymnast import GymnastWalkingPlan
    from leggedhybrid.studies.gymnast_hop import HopCycle
    from leggedhybrid.studies.monoped import MonopedPlan
    from leggedhybrid.studies.semiquad_robustness import Run
    ev = np.array([0.5 + 0.1j, 0.5 - 0.1j, 0.2])
    gm = GaitMetrics(np.float64(1.5), 0.3, 0.8, np.bool_(True), True, -0.01, False, 0.0, 0.4, 0.3, 2.0)
    return {
        "Run": Run("a", {"1": 0.1}, "completed", "ok", 3, [np.float64(1e-3), 2e-3], np.bool_(True), 3.2, 5, 1.5,
                   [("hind", 0.1, 0.0)], {"t": np.linspace(0, 1, 70), "phase": np.arange(70)}),
        "MonopedPlan": MonopedPlan(1.0, 2.0, 2, "b", True, "m", 0.1, 0.2, t1=0.5, eigenvalues=ev,
                                   flags={"zmp_inside": np.bool_(True), "contact": False}, min_zmp=-0.1, max_zmp=0.1),
        "HopCycle": HopCycle(np.array([1.0, 2, 3]), np.zeros(10), 1.2, 1e-9, ev, 0.6, ev, 1e-6, ("a", "b"), 0.1, 0.2,
                             0.7, {"friction": np.bool_(True)}, {"min_Ry": np.float64(0.5)}, 4, "msg"),
        "CompassGaitPlan": CompassGaitPlan(1.0, 2.0, True, "m", {"beta0": 3.0}, ev, 0.6, np.array([1.0, 2]), True, gm,
                                           1e-9, 1),
        "GymnastWalkingPlan": GymnastWalkingPlan(1.0, 2.0, 0.4, True, "m", p=np.arange(13.0), residual=1e-9,
                                                 flags={"a": np.bool_(True)}, info={"x": np.float64(0.2)},
                                                 eigenvalues=ev, eigenvalues_sensitivity=ev, eigenvalues_planned=ev),
        "GaitMetrics": gm,
    }


def _assert_identical(a, b, where="result"):
    import dataclasses
    a, b = (v.item() if isinstance(v, np.generic) else v for v in (a, b))   # io writes numpy scalars as numbers
    assert type(a) is type(b), where
    if dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            _assert_identical(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, where
        np.testing.assert_array_equal(a, b, err_msg=where)
    elif isinstance(a, dict):
        assert list(a) == list(b), where
        for k in a:
            _assert_identical(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_identical(x, y, f"{where}[{i}]")
    else:
        assert a == b or (a != a and b != b), where          # NaN == NaN here


@pytest.mark.parametrize("name", list(_results()))
@pytest.mark.parametrize("suffix", [".json", ".npz"])
def test_every_result_class_round_trips_exactly(name, suffix, tmp_path):
    obj = _results()[name]
    _assert_identical(lh.io.load(lh.io.save(obj, tmp_path / f"r{suffix}")), obj, name)


@pytest.mark.parametrize("name", list(_results()))
def test_to_json_is_plain_json_and_agrees_with_the_fields(name):
    """Every ``to_json`` is plain JSON (no numpy types left: the standard encoder takes it) and states the
    fields' values: eigenvalues as [re, im] pairs, the numbers unchanged."""
    obj = _results()[name]
    d = obj.to_json()
    def kinds(v):
        if isinstance(v, dict):
            return set().union({type(k) for k in v}, *(kinds(x) for x in v.values()))
        if isinstance(v, list):
            return set().union({list}, *(kinds(x) for x in v))
        return {type(v)}
    assert kinds(d) <= {dict, list, str, int, float, bool, type(None)}, kinds(d)   # plain types, not numpy's
    json.dumps(d)
    if hasattr(obj, "eigenvalues"):
        np.testing.assert_array_equal([complex(*v) for v in d["eigenvalues"]], obj.eigenvalues)
    for k, v in d.items():
        if k in getattr(obj, "__dataclass_fields__", {}) and isinstance(v, (int, float, str)) and v == v:
            assert v == getattr(obj, k), k


def test_plain_converts_and_rejects():
    d = lh.io.plain({"c": 1 + 2j, "t": (np.int64(3), np.float32(0.5)), "a": np.array([[1, 2]]), "n": np.nan})
    assert d["c"] == [1.0, 2.0] and d["t"] == [3, 0.5] and d["a"] == [[1, 2]] and d["n"] != d["n"]
    assert lh.io.plain({"n": np.inf}, strict=True) == {"n": None}
    with pytest.raises(TypeError, match="object"):
        lh.io.plain(object())
    with pytest.raises(ValueError, match="no field"):
        lh.io.plain_fields(_results()["GaitMetrics"], exclude=("nope",))


def test_the_cli_json_keys_of_the_result_classes():
    """The keys each ``to_json`` (the CLI's --json) prints: renamed, split and merged fields included."""
    r = _results()
    assert set(r["Run"].to_json()) == set(r["Run"].__dataclass_fields__) - {"trace"}
    assert {"checks", "details", "stable", "physical"} <= set(r["HopCycle"].to_json())
    assert not {"flags", "info", "x", "settle_hops"} & set(r["HopCycle"].to_json())
    w = r["GymnastWalkingPlan"].to_json()
    assert w["t2"] == 2.0 and w["beta0"] == [3.0, 4, 5, 6, 7] and w["beta_dot0"] == [8.0, 9, 10, 11, 12]
    assert "p" not in w and w["checks"] == {"a": True}
    m = r["MonopedPlan"].to_json()
    assert m["t1_fraction"] == pytest.approx(0.5 / (np.pi / 2.0)) and m["zmp_inside"] is True
    assert {"min_zmp", "max_zmp", "support_share"} <= set(m) and "flags" not in m and "motion" not in m
    c = r["CompassGaitPlan"].to_json()
    assert c["beta0"] == 3.0 and c["peak_torque"] == 2.0 and "friction_coefficient" not in c and "metrics" not in c


def test_every_cli_option_has_help_and_shows_its_default():
    """Every option of every subcommand says what it is, and one with a default says which (the issue's
    "CLI help with defaults for every option")."""
    import argparse

    from leggedhybrid.cli import build_parser
    missing = []

    def walk(parser, path):
        for a in parser._actions:
            if isinstance(a, argparse._SubParsersAction):
                for name, sub in a.choices.items():
                    walk(sub, path + [name])
            elif a.option_strings and a.dest not in ("help", "version"):
                text = a.help or ""
                if not text:
                    missing.append(f"{' '.join(path)} {a.option_strings[0]}: no help")
                elif a.default not in (None, False, argparse.SUPPRESS) and "default" not in text:
                    missing.append(f"{' '.join(path)} {a.option_strings[0]}: default {a.default!r} not shown")
    walk(build_parser(), [])
    assert not missing, missing
