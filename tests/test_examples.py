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


def test_notched_beam_example(capsys):
    """The failure example: a peak, unloading at half of it, a crack above the notch, energy
    closed."""
    runpy.run_path(str(ROOT / "examples" / "notched_beam.py"), run_name="__main__")
    out = capsys.readouterr().out
    peak = float(out.split("peak ")[1].split()[0])
    assert 3.0 < peak < 5.5                          # kN: between the ligament's limits
    assert "; unloaded;" in out
    crack = float(out.split("; crack ")[1].split()[0])
    assert 5 < crack < 85                            # mm above the notch
    assert float(out.split("energy closure ")[1].split()[0]) < 1e-3
    assert (ROOT / "results" / "examples" / "notched_beam" / "history.csv").is_file()
