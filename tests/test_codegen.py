"""Code generation and the on-disk cache: hits, untrusted files, concurrent builds."""
import os
import subprocess
import sys
import textwrap

import numpy as np
import sympy as sp

from leggedhybrid.mechanics import codegen

SCRIPT = textwrap.dedent("""
    import json, sys, time
    import leggedhybrid as lh
    t = time.perf_counter()
    r = lh.models.compass_gait()
    print(json.dumps({"origin": r.compiled.origin, "seconds": time.perf_counter() - t,
                      "M00": float(r.compiled.mass_matrix([0, 0, 1.0, 2.0], r.p)[2, 2])}))
""")


def _run(cache, n=1):
    env = {**os.environ, "LEGGEDHYBRID_CACHE": str(cache)}
    procs = [subprocess.Popen([sys.executable, "-c", SCRIPT], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(n)]
    out = []
    for p in procs:
        stdout, stderr = p.communicate(timeout=300)
        assert p.returncode == 0, stderr
        import json
        out.append(json.loads(stdout.strip().splitlines()[-1]))
    return out


def test_cold_build_then_cache_hit_and_concurrent_builds(tmp_path):
    # two processes building into an empty cache at once
    both = _run(tmp_path, n=2)
    assert {b["origin"] for b in both} == {"built"}
    files = list(tmp_path.glob("compass_gait-*.py"))
    assert len(files) == 1
    assert not list(tmp_path.glob("*.tmp"))
    again, = _run(tmp_path)
    assert again["origin"] == "disk"
    assert again["M00"] == both[0]["M00"] == both[1]["M00"]


def test_untrusted_cache_files_are_never_executed(tmp_path):
    _run(tmp_path)
    f, = tmp_path.glob("compass_gait-*.py")
    marker = tmp_path / "pwned"
    f.write_text(f.read_text() + f"\nopen({str(marker)!r}, 'w').write('x')\n")   # tampered body
    res, = _run(tmp_path)
    assert res["origin"] == "built" and not marker.exists()
    (tmp_path / ".hmac-key").write_text("00" * 32)    # another secret: the signature no longer holds
    res, = _run(tmp_path)
    assert res["origin"] == "built"
    f.chmod(0o666)                                     # writable by others: not trusted
    res, = _run(tmp_path)
    assert res["origin"] == "built"


def test_generated_code_uses_cse_and_matches_lambdify(tmp_path, monkeypatch):
    monkeypatch.setenv("LEGGEDHYBRID_CACHE", str(tmp_path))
    x, y = sp.symbols("x y")
    e = sp.Matrix([[sp.cos(x + y) ** 2 + sp.sin(x + y), sp.cos(x + y) * y], [y, 3]])
    src = codegen.generate_source({"f": (("q",), e)}, {"q": [x, y]})
    assert src.count("cos(") == 1            # cos(x + y) appears three times, computed once
    ns, origin = codegen.load_or_build("toy", "toy-key-1", lambda: src)
    assert origin == "built"
    ref = sp.lambdify([x, y], e, "numpy")
    for q in ([0.3, -1.2], [2.0, 0.5]):
        np.testing.assert_allclose(ns["f"](np.array(q)), ref(*q), rtol=1e-14)
    batch = ns["f"](np.array([[0.3, 2.0], [-1.2, 0.5]]))
    assert batch.shape == (2, 2, 2)
    np.testing.assert_allclose(batch[:, :, 1], ref(2.0, 0.5), rtol=1e-14)
    assert list(tmp_path.glob("toy-*.py"))


def test_damaged_key_is_replaced_and_models_still_build(tmp_path):
    _run(tmp_path)
    (tmp_path / ".hmac-key").write_text("not hex at all")
    res, = _run(tmp_path)
    assert res["origin"] == "built"
    res, = _run(tmp_path)
    assert res["origin"] == "disk"
