"""Every example script starts: its imports resolve and its command line parses (``--help``).

Run in this process with ``runpy`` (the library is imported once), so the whole set costs about a second;
the examples' numbers are the studies' and are tested there. A script that breaks on import, names a
function the library no longer has at module level, or whose argparse set-up fails, fails here.
"""
import runpy
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))


def test_there_are_examples():
    assert len(EXAMPLES) >= 20


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_imports_and_its_command_line_parses(path, monkeypatch, capsys):
    import matplotlib
    matplotlib.use("Agg")
    monkeypatch.setattr(sys, "argv", [str(path), "--help"])
    monkeypatch.syspath_prepend(str(path.parent))           # as `python examples/x.py` puts it first
    with pytest.raises(SystemExit) as ex:
        runpy.run_path(str(path), run_name="__main__")
    assert ex.value.code in (0, None)
    out = capsys.readouterr().out
    assert "usage:" in out and "--help" in out
    first = (runpy.run_path(str(path), run_name="not_main").get("__doc__") or "").strip().splitlines()
    assert first and first[0], f"{path.name} has no module docstring"
