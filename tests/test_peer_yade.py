"""benchmarks/peer_yade.py's pieces: the YADE layer's particle count matched to mdemfx's, the
bisection count, and (where Debian's yade is installed) one tiny YADE disc that peaks and
breaks (the benchmark itself prints timings; nothing here times)."""
from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import peer_yade as py  # noqa: E402


def test_radius_for_matches_the_particle_count():
    for n in (200, 2700):
        r = py.radius_for(0.052, n)
        assert abs(py.hexagonal_count(0.052, r) / n - 1) < 0.02
    # the hexagonal layer fills π(R − r)² at 2√3 r² per sphere
    r = 1e-3
    assert py.hexagonal_count(0.052, r) == pytest.approx(math.pi * 0.051 ** 2 / (2 * math.sqrt(3) * r * r), rel=0.02)


def test_bisection_runs():
    assert py.bisection_runs(0.75, 0.01) == 7          # 0.75 / 2^7 < 0.01 <= 0.75 / 2^6
    assert py.bisection_runs(1.0, 0.5) == 1


@pytest.mark.skipif(shutil.which("yade") is None, reason="Debian's yade is not installed")
def test_tiny_yade_disc_peaks_and_breaks(tmp_path):
    out = tmp_path / "d.json"
    p = subprocess.run(["yade", "-n", "-x", "-j1", str(ROOT / "benchmarks" / "yade_disc.py"),
                        "--R", "0.008", "--out", str(out)], capture_output=True, text=True,
                       cwd=tmp_path, timeout=300)
    assert p.returncode == 0, p.stderr[-500:]
    d = json.loads(out.read_text())
    assert d["stopped"] == "drop" and d["peak_N"] > 0 and d["broken_bonds"] > 0
    assert d["spheres"] == py.hexagonal_count(0.008, 0.95e-3)
    assert d["curve"]["load"][-1] <= 0.5 * d["peak_N"]
