"""The API's names: modules reachable as modules, one keyword per concept (old ones warn), named results."""
import importlib
import inspect
import pickle
import types

import pytest

import leggedhybrid as lh

FACTORIES = ["compass_gait", "gymnast", "humanoid", "monoped", "rimless_wheel", "semiquad"]


@pytest.mark.parametrize("name", FACTORIES)
def test_model_modules_stay_modules_and_call_as_their_factories(name):
    full = f"leggedhybrid.models.{name}"
    m = importlib.import_module(full)
    exec(f"import {full} as alias", g := {})                 # what `import a.b.c as m` binds: getattr(a.b, "c")
    assert g["alias"] is m and isinstance(m, types.ModuleType) and m.__name__ == full
    fn = getattr(m, name)
    assert isinstance(fn, types.FunctionType) and fn.__module__ == full
    exec(f"from leggedhybrid.models import {name} as f", g)
    assert g["f"] is m and callable(m)
    assert inspect.signature(m) == inspect.signature(fn)
    assert pickle.loads(pickle.dumps(m)) is m


def test_calling_a_model_module_builds_the_same_robot_as_its_function():
    import leggedhybrid.models.compass_gait as m
    a, b = lh.models.compass_gait(slope=0.05, a=0.45), m.compass_gait(slope=0.05, a=0.45)
    assert type(a) is type(b) is m.CompassGait and a.params == b.params
    assert lh.models.rimless_wheel(N=6).params == m.__class__.__call__(lh.models.rimless_wheel, N=6).params


def test_vhc_design_is_the_module_and_designs():
    import leggedhybrid.planning.vhc.design as d
    from leggedhybrid.planning import vhc
    assert vhc.design is d and isinstance(d, types.ModuleType) and d.__name__ == "leggedhybrid.planning.vhc.design"
    assert isinstance(d.design, types.FunctionType)
    assert inspect.signature(vhc.design) == inspect.signature(d.design)
    assert vhc.Layout is d.Layout and vhc.feasible_point is d.feasible_point


# ------------------------------------------------------------------ the impact law: impact_law= everywhere
def _edges(robot, **kw):
    return set(robot.mode_graph(**kw))          # Edge is frozen: hashable


def test_impact_law_selects_the_landing_and_the_former_landing_law_still_works():
    """Gymnast Fig. 2.15: under the thesis law (2.40) a tilt never turns into a tilt about the other edge;
    the participation law (2.19) allows it, so the two graphs differ, and landing_law= means impact_law=."""
    robot = lh.models.gymnast()
    thesis, part = _edges(robot), _edges(robot, impact_law="participation")
    assert thesis != part and thesis == _edges(robot, impact_law="thesis")
    with pytest.warns(DeprecationWarning, match="impact_law="):
        assert _edges(robot, landing_law="participation") == part
    with pytest.raises(TypeError, match="impact_law= only"):
        robot.mode_graph(impact_law="thesis", landing_law="thesis")
    with pytest.raises(ValueError, match="impact_law"):
        robot.hybrid_system(impact_law="elastic")


def test_a_robot_declaring_the_former_option_key_keeps_its_law():
    from leggedhybrid.models.monoped import Monoped

    class OldMonoped(Monoped):
        system_options = {"landing_law": "participation"}

    old = OldMonoped()
    with pytest.warns(DeprecationWarning, match="'impact_law'"):
        got = _edges(old)
    assert got == _edges(lh.models.monoped(), impact_law="participation") != _edges(lh.models.monoped())


def test_touchdown_impact_law_and_its_former_name_model():
    """SemiQuad (27)-(30): the former model= gives the same impact; the result names its law."""
    import numpy as np
    sq = lh.models.semiquad()
    q = np.array([2.2, -1.3, -0.9, -0.9, -1.3])
    q5 = q.copy()
    new = sq.touchdown(q5, np.array([-1.0, 0.5, 0.2, 0.1, 0.3]), 1, impact_law="velocity_preserving")
    with pytest.warns(DeprecationWarning, match="impact_law="):
        old = sq.touchdown(q5, np.array([-1.0, 0.5, 0.2, 0.1, 0.3]), 1, model="velocity_preserving")
    np.testing.assert_array_equal(new.qd_new, old.qd_new)
    assert new.impact_law == new.model == "velocity_preserving"
    td = sq.touchdown_map(1, impact_law="physical")
    assert td.impact_law == td.model == "physical"
    with pytest.warns(DeprecationWarning):
        assert td.with_model("free").impact_law == "free"
    with pytest.raises(ValueError, match="impact_law"):
        sq.touchdown_map(1, impact_law="elastic")


def test_monoped_study_takes_impact_law():
    from leggedhybrid.studies.monoped import MonopedRocking
    g = MonopedRocking(0.05, 7.0, impact_law="participation")
    assert g.impact_law == "participation"
    with pytest.warns(DeprecationWarning, match="impact_law="):
        assert MonopedRocking(0.05, 7.0, landing_law="participation").impact_law == "participation"
    with pytest.warns(DeprecationWarning, match="impact_law"):
        assert g.landing_law == "participation"


# ------------------------------------------------------------------ the DP derivative: jacobian_method=
@pytest.mark.parametrize("func, old", [
    ("leggedhybrid.studies.compass_gait:passive_gait", "jacobian"),
    ("leggedhybrid.studies.compass_gait:plan_gait", "method"),
    ("leggedhybrid.studies.compass_gait:stability_map", "method"),
    ("leggedhybrid.studies.compass_gait:analyse_plan", "method"),
    ("leggedhybrid.studies.monoped:plan_rocking", "method"),
    ("leggedhybrid.studies.monoped:stability_map", "method"),
    ("leggedhybrid.studies.monoped:analyse", "method"),
    ("leggedhybrid.studies.gymnast:plan_walking", "method"),
    ("leggedhybrid.studies.gymnast:stability_map", "method"),
    ("leggedhybrid.studies.gymnast:analyse", "method"),
])
def test_the_dp_method_is_jacobian_method_everywhere(func, old):
    mod, name = func.split(":")
    f = getattr(importlib.import_module(mod), name)
    params = inspect.signature(f).parameters
    assert "jacobian_method" in params and old not in params
    assert f.__renamed_keywords__ == {old: "jacobian_method"}


def test_one_dp_default_everywhere():
    """One default for DP: the library's Poincaré map, its Newton, and every study's plan, analysis and map."""
    from leggedhybrid.analysis import PoincareMap, continue_limit_cycle, find_limit_cycle
    from leggedhybrid.studies import compass_gait as cg
    from leggedhybrid.studies import gymnast as gy
    from leggedhybrid.studies import monoped as mo
    defaults = {inspect.signature(f).parameters["jacobian_method"].default
                for f in (cg.passive_gait, cg.plan_gait, cg.stability_map, cg.analyse_plan, cg.ActuatedCompassGait.polish,
                          cg.ActuatedCompassGait.stability, mo.plan_rocking, mo.analyse, mo.stability_map,
                          gy.plan_walking, gy.analyse, find_limit_cycle, continue_limit_cycle)}
    defaults.add(inspect.signature(PoincareMap.jacobian).parameters["method"].default)
    assert defaults == {"sensitivity"}


def test_plan_gait_former_method_keyword_warns_and_gives_the_same_plan():
    """Sobotka Fig. 4.5's reference step (0.4, 4): the same eigenvalues through the former keyword."""
    import numpy as np
    from leggedhybrid.studies.compass_gait import plan_gait
    new = plan_gait(0.4, 4.0, jacobian_method="central")
    with pytest.warns(DeprecationWarning, match="jacobian_method="):
        old = plan_gait(0.4, 4.0, method="central")
    np.testing.assert_array_equal(np.sort_complex(new.eigenvalues), np.sort_complex(old.eigenvalues))
    assert new.success     # equal to the bit: the alias is central differences too (sensitivities differ by ~1e-8)


# ------------------------------------------------------------------ named results
def test_solve_periodic_returns_a_named_result_that_unpacks_like_the_tuple(tmp_path):
    from leggedhybrid.planning.periodic import PeriodicSolution
    from leggedhybrid.studies.compass_gait import REFERENCE_POINT, ActuatedCompassGait
    sol = ActuatedCompassGait(*REFERENCE_POINT).plan()
    assert isinstance(sol, PeriodicSolution) and len(sol) == 2
    motion, raw = sol
    assert motion is sol.motion is sol[0] and raw is sol.collocation is sol[1]
    assert raw.success and motion.success and motion.residual <= raw.bc_residual     # the polish only improves
    back = lh.io.load(lh.io.save(sol, tmp_path / "sol.npz"))
    assert type(back) is PeriodicSolution and back.motion.params == motion.params


# ------------------------------------------------------------------ examples: --out like the others
def _load_example(name):
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "examples" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"_example_{name}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("name, study, figure", [("monoped_zmp_switching", "MZ", "_monoped_figure"),
                                                 ("humanoid_push", "B", "_figures")])
def test_balance_examples_take_out_and_the_former_positional_folder(name, study, figure, tmp_path, monkeypatch,
                                                                    capsys):
    """The output folder by --out (as every other example) or positionally (the former form); both at
    once, differing, is refused before any work (the study is replaced by a stub that records calls)."""
    import types as _t
    mod = _load_example(name)
    calls, folders = [], []

    class Result:
        with_control = without_control = _t.SimpleNamespace(events=[])

        def summary(self):
            return {"ok": True}

    stub = _t.SimpleNamespace(switching_study=lambda **kw: calls.append(kw) or Result(),
                              push_experiment=lambda **kw: calls.append(kw) or Result())
    monkeypatch.setattr(mod, study, stub)
    monkeypatch.setattr(mod, figure, lambda res, out: folders.append(out) or out)
    assert mod.main(["--out", str(tmp_path / "a")]) == 0
    assert mod.main([str(tmp_path / "b")]) == 0
    assert [str(f) for f in folders] == [str(tmp_path / "a"), str(tmp_path / "b")] and len(calls) == 2
    with pytest.raises(SystemExit) as e:
        mod.main(["--out", str(tmp_path / "a"), str(tmp_path / "b")])
    assert e.value.code == 2 and "once" in capsys.readouterr().err and len(calls) == 2
