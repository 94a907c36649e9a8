"""Code generation and the on-disk cache: hits, untrusted files, concurrent builds.

The cache behaviour does not depend on the model, so these tests use a one-body
pendulum (built in milliseconds) instead of a robot: M = m l^2 + I exactly.
"""
import multiprocessing as mp
import os
import stat
import warnings

import numpy as np
import pytest
import sympy as sp

from leggedhybrid.mechanics import Body, MechanicalModel, codegen, compile_model

MASS, LENGTH, INERTIA = 2.0, 0.5, 0.1
M00 = MASS * LENGTH ** 2 + INERTIA           # pendulum about its pivot


def pendulum() -> MechanicalModel:
    th = sp.Symbol("th")
    m, l, inertia, g = sp.symbols("m l I g")
    bob = sp.Matrix([l * sp.sin(th), -l * sp.cos(th)])
    return MechanicalModel("pendulum", [th], {m: MASS, l: LENGTH, inertia: INERTIA, g: 9.81},
                           [Body("bob", m, bob, inertia, th)], sp.Matrix([[1]]), points={"bob": bob})


def _build_in_child(cache, barrier, conn):
    """A second process (forked: it starts with this one's imports, not its code table) compiling the pendulum.

    All processes meet at ``barrier`` before compiling, and each build() meets the others again after
    generating its code and before anything is written, so the builds overlap by construction."""
    try:
        os.environ["LEGGEDHYBRID_CACHE"] = str(cache)
        codegen._MEMO.clear()
        generate = codegen.generate_source

        def generate_then_wait(*args, **kwargs):
            src = generate(*args, **kwargs)
            barrier.wait(timeout=120)
            return src

        codegen.generate_source = generate_then_wait
        barrier.wait(timeout=120)
        r = compile_model(pendulum())
        conn.send({"origin": r.origin, "M00": float(np.ravel(r.mass_matrix([0.3], r.default_parameters))[0])})
    except BaseException as exc:  # noqa: BLE001 - reported to the parent
        conn.send({"error": repr(exc)})
    finally:
        conn.close()


def _run_concurrently(cache, n=2):
    """Compile the pendulum in n new processes at once; their (origin, M00) reports."""
    ctx = mp.get_context("fork")
    barrier = ctx.Barrier(n)
    pipes = [ctx.Pipe(duplex=False) for _ in range(n)]
    procs = [ctx.Process(target=_build_in_child, args=(cache, barrier, w)) for _, w in pipes]
    for p in procs:
        p.start()
    out = []
    for p, (r, _) in zip(procs, pipes):
        assert r.poll(300), "child process did not report"
        out.append(r.recv())
        p.join(60)
        assert p.exitcode == 0
    assert not [o for o in out if "error" in o], out
    return out


def _load(cache, monkeypatch):
    """Compile the pendulum as a new process would: code only from ``cache``, nothing in memory."""
    monkeypatch.setenv("LEGGEDHYBRID_CACHE", str(cache))
    monkeypatch.setattr(codegen, "_MEMO", {})
    r = compile_model(pendulum())
    return r.origin, float(np.ravel(r.mass_matrix([0.3], r.default_parameters))[0])


def test_cold_build_then_cache_hit_and_concurrent_builds(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    # two processes building into an empty cache at once (both generate before either writes)
    both = _run_concurrently(cache, n=2)
    assert [b["origin"] for b in both] == ["built", "built"]
    files = list(cache.glob("pendulum-*.py"))
    assert len(files) == 1
    assert not list(cache.glob("*.tmp")) and not list(cache.glob(".*.tmp"))
    assert stat.S_IMODE((cache / ".hmac-key").stat().st_mode) == 0o600
    origin, m00 = _load(cache, monkeypatch)
    assert origin == "disk"
    assert m00 == both[0]["M00"] == both[1]["M00"]
    assert m00 == pytest.approx(M00, rel=1e-14)


def test_untrusted_cache_files_are_never_executed(tmp_path, monkeypatch):
    assert _load(tmp_path, monkeypatch) == ("built", pytest.approx(M00, rel=1e-14))
    assert _load(tmp_path, monkeypatch)[0] == "disk"
    f, = tmp_path.glob("pendulum-*.py")
    marker = tmp_path / "pwned"
    f.write_text(f.read_text() + f"\nopen({str(marker)!r}, 'w').write('x')\n")   # tampered body
    with pytest.warns(UserWarning, match="untrusted"):
        origin, m00 = _load(tmp_path, monkeypatch)
    assert origin == "built" and not marker.exists() and m00 == pytest.approx(M00, rel=1e-14)
    (tmp_path / ".hmac-key").write_text("00" * 32)    # another secret: the signature no longer holds
    with pytest.warns(UserWarning, match="untrusted"):
        assert _load(tmp_path, monkeypatch)[0] == "built"
    assert _load(tmp_path, monkeypatch)[0] == "disk"  # re-signed with the new secret
    f.chmod(0o666)                                     # writable by others: not trusted
    with pytest.warns(UserWarning, match="untrusted"):
        assert _load(tmp_path, monkeypatch)[0] == "built"
    assert not marker.exists()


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


def test_damaged_key_is_replaced_and_models_still_build(tmp_path, monkeypatch):
    assert _load(tmp_path, monkeypatch)[0] == "built"
    (tmp_path / ".hmac-key").write_text("not hex at all")
    with pytest.warns(UserWarning) as caught:
        origin, m00 = _load(tmp_path, monkeypatch)
    said = " ".join(str(w.message) for w in caught)
    assert "damaged cache key" in said and "untrusted cache file" in said   # the old signature is void
    assert origin == "built" and m00 == pytest.approx(M00, rel=1e-14)
    assert stat.S_IMODE((tmp_path / ".hmac-key").stat().st_mode) == 0o600
    assert _load(tmp_path, monkeypatch)[0] == "disk"


def test_key_written_by_another_process_meanwhile_is_kept(tmp_path, monkeypatch):
    """The race CI hit: the key appears between this process's first read and its check."""
    real_read = codegen._read_key
    theirs = "ab" * 32
    calls = []

    def read_then_lose_race(path):
        calls.append(path)
        if len(calls) == 1:            # first look: no key yet; then the other process links its key
            path.write_text(theirs)
            return None
        return real_read(path)

    monkeypatch.setattr(codegen, "_read_key", read_then_lose_race)
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # replacing a key would warn "damaged"
        key = codegen._secret(tmp_path)
    assert key == bytes.fromhex(theirs)
    assert (tmp_path / ".hmac-key").read_text() == theirs
