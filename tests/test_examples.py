"""The user examples run as shipped."""
from __future__ import annotations

import runpy

from conftest import ROOT


def test_plate_with_hole_example(capsys):
    runpy.run_path(str(ROOT / "examples" / "plate_with_hole.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert "MDEM vs FEM displacement difference" in out
    diff = float(out.split("displacement difference")[1].split()[0])
    assert diff < 1e-4
    assert (ROOT / "results" / "examples" / "plate_with_hole" / "plate.xdmf").is_file()
