"""ParaView views (mdemfx.io.paraview_view, ``mdemfx view``): the view script of a result
folder, rendered by pvbatch, shows the crack of a tracked run where the data put it; what
each file's view shows; the command's one-line errors."""
from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest

from mdemfx import cli, io
from mdemfx.errors import InputError
from mdemfx.io.paraview_view import STATE_COLOURS, render_view, view_spec, write_view

from conftest import grid_mesh

NO_PARAVIEW = shutil.which("pvbatch") is None or shutil.which("xvfb-run") is None
needs_paraview = pytest.mark.skipif(
    NO_PARAVIEW, reason="ParaView's pvbatch or xvfb-run is not on PATH (Debian: apt-get "
                        "install paraview python3-paraview xvfb)")

ANGLE = 15.0          # the inclined strip: a crack line that no image axis follows
H = 2e-3              # cluster size [m]: the quickest strip


def _rgb(code: int) -> np.ndarray:
    return np.round(np.array(STATE_COLOURS[code][1]) * 255).astype(int)


def _image(path) -> np.ndarray:
    from matplotlib.image import imread
    return np.round(imread(path)[..., :3] * 255).astype(int)


def _world(rows: np.ndarray, cols: np.ndarray, frame: dict) -> np.ndarray:
    """Pixel centres -> warped world coordinates [m] (the frame of view.py's JSON)."""
    s = frame["pixel_size"]
    return np.column_stack([frame["x_left"] + (cols + 0.5) * s,
                            frame["y_bottom"] + (frame["height"] - rows - 0.5) * s])


@pytest.fixture(scope="module")
def tracked_strip(tmp_path_factory):
    """The tension strip's tracked run at 15° (its workflow's series writer), then view.py."""
    import workflows.tension_strip as ts
    from mdemfx.mesh import mesh_from_geo

    out = tmp_path_factory.mktemp("strip_view")
    En = 1.0 / np.linalg.inv(ts.ROCK.C)[0, 0]
    elongation = ts.WEAK * ts.FT * ts.L / En + 2.2 * 2 * ts.GF / ts.FT
    mesh = mesh_from_geo(ts.INCLINED_GEO, {"L": ts.L, "W": ts.W, "h": H, "angle": ANGLE})
    series, writer = ts._tracked_series(io, out / "strip.xdmf", mesh)
    with series:
        r = ts.strip_run(H, True, elongation=elongation, tracking=True, angle=ANGLE,
                         xdmf=writer, duration=3e-3, viscous=1e4, progress=False)
    script = write_view(out, title="strip")
    return out, script, r["sim"], series.times[-1]


def test_view_script_of_a_tracked_run(tracked_strip):
    """view.py names the series, the warp, the state and stress pictures and the crack."""
    out, script, sim, _ = tracked_strip
    assert script == out / "view.py" and script.is_file()
    spec = view_spec(out / "strip.xdmf")
    assert spec["series"] and spec["warp"] == "displacement"
    assert spec["pictures"] == ["state", "stress"] and spec["crack"]
    assert spec["stress"] == {"center": "CELLS", "base": "stress"}
    # the warp: the largest displacement at the last frame, magnified to 5 % of the size
    size = max(spec["bounds"][1] - spec["bounds"][0], spec["bounds"][3] - spec["bounds"][2])
    assert spec["warp_scale"] * spec["max_displacement"] == pytest.approx(0.05 * size,
                                                                          rel=2e-3)
    compile(script.read_text(), str(script), "exec")       # valid Python for pvbatch
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


@needs_paraview
def test_view_shows_the_crack(tracked_strip, capsys):
    """``mdemfx view``: the state picture has discrete-red pixels over the discrete clusters
    (as many as their warped area), along the crack line across the strip, and nowhere
    else; the tracked crack is drawn in black on that line; intact clusters elsewhere."""
    out, _, sim, t_last = tracked_strip
    assert cli.main(["view", str(out)]) == 0
    printed = capsys.readouterr().out.split()
    assert str(out / "strip_state.png") in printed and str(out / "strip_stress.png") in printed
    frame = json.loads((out / "strip_state.json").read_text())
    assert frame["time"] == pytest.approx(t_last)
    img = _image(out / "strip_state.png")
    assert img.shape[:2] == (frame["height"], frame["width"])
    r0 = frame["specimen_rows"][0]
    spec_cols = img[r0:frame["specimen_rows"][1], :frame["specimen_columns"][1]]

    # The crack from the data: the discrete clusters, warped as the picture warps them.
    disc = np.flatnonzero(sim.state == 2)
    assert disc.size >= 5
    k = frame["warp_scale"]
    P = sim.model.mesh.points + k * sim.displacement()
    tri = sim.model.mesh.triangles[disc]
    cen = P[tri].mean(axis=1)
    c0 = cen.mean(axis=0)
    d = np.linalg.svd(cen - c0)[2][0]                       # the crack line's direction
    n = np.array([-d[1], d[0]])
    a = math.radians(ANGLE)
    assert abs(d @ [math.cos(a), math.sin(a)]) < math.sin(math.radians(15))  # across the strip
    reach = np.abs((P[tri].reshape(-1, 2) - c0) @ n).max()  # half width of the warped band
    e = P[tri[:, 1]] - P[tri[:, 0]], P[tri[:, 2]] - P[tri[:, 0]]
    area = 0.5 * np.abs(e[0][:, 0] * e[1][:, 1] - e[0][:, 1] * e[1][:, 0]).sum()
    s = frame["pixel_size"]

    rows, cols = np.nonzero(np.all(spec_cols == _rgb(2), axis=2))
    red = _world(rows + r0, cols, frame)
    # as many red pixels as the discrete clusters cover (the crack's black line hides some)
    assert 0.75 * area / s**2 < len(red) < 1.02 * area / s**2
    off = (red - c0) @ n
    along = (red - c0) @ d
    assert np.abs(off).max() < reach + 2 * s                # nowhere but the band
    span = along.max() - along.min()
    from workflows.tension_strip import W
    assert span > 0.9 * W                                   # across the whole strip

    rows, cols = np.nonzero(np.all(spec_cols == 0, axis=2))
    black = _world(rows + r0, cols, frame)
    assert len(black) > 0.5 * W / s                         # the crack line, drawn
    assert np.abs((black - c0) @ n).max() < reach + 2 * s

    rows, cols = np.nonzero(np.all(spec_cols == _rgb(0), axis=2))
    intact = _world(rows + r0, cols, frame)
    assert len(intact) > len(red)
    assert np.abs((intact - c0) @ n).max() > 3 * reach      # the rest of the strip, intact
    # the stress picture exists, with a colour bar (non-white pixels right of the specimen)
    st = _image(out / "strip_stress.png")
    assert (st[:, frame["specimen_columns"][1]:] != 255).any()


def _static(folder, cells=None):
    m = grid_mesh(6, 3, 0.3, 0.15)
    rng = np.random.default_rng(0)
    u = 1e-5 * rng.standard_normal((m.n_points, 2))
    io.write_xdmf_static(folder / "plate.xdmf", m.points, m.triangles, {"displacement": u},
                         cells or {"stress": 1e6 * rng.standard_normal((m.n_cells, 3))})
    return m


def test_view_spec_of_files_without_failure(tmp_path):
    """An elastic snapshot: warped, the recovered nodal stress; a file with displacement
    only: its magnitude."""
    _static(tmp_path)
    spec = view_spec(tmp_path / "plate.xdmf")
    assert not spec["series"] and spec["pictures"] == ["stress"] and not spec["crack"]
    assert spec["stress"] == {"center": "POINTS", "base": "stress_spr"}
    m = grid_mesh(6, 3, 0.3, 0.15)
    io.write_xdmf_static(tmp_path / "u.xdmf", m.points, m.triangles,
                         {"displacement_mdem": np.zeros((m.n_points, 2))})
    spec = view_spec(tmp_path / "u.xdmf")
    assert spec["pictures"] == ["displacement"] and spec["warp_scale"] == 1.0
    text = write_view(tmp_path).read_text()
    assert "'plate.xdmf'" in text and "'u.xdmf'" in text


def test_view_bad_input(tmp_path, capsys, monkeypatch):
    """One-line errors: no folder, a folder with nothing to view, a file that is not XDMF,
    pvbatch missing; nothing written."""
    assert cli.main(["view", str(tmp_path / "nope")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "does not exist" in err
    assert cli.main(["view", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "no view.py and no XDMF file" in err
    assert cli.main(["view", str(tmp_path), "--time", "late"]) == 2
    assert "--time must be last, all or a time" in capsys.readouterr().err
    with pytest.raises(InputError, match="holds no XDMF file"):
        write_view(tmp_path)
    assert write_view(tmp_path, required=False) is None
    assert not list(tmp_path.iterdir())
    (tmp_path / "bad.xdmf").write_text("<Xdmf><Domain>")
    (tmp_path / "bad.h5").write_bytes(b"")
    with pytest.raises(InputError, match="bad.xdmf.*not a readable XDMF"):
        write_view(tmp_path)
    assert not (tmp_path / "view.py").exists()
    (tmp_path / "bad.xdmf").unlink()
    (tmp_path / "bad.h5").unlink()
    _static(tmp_path)
    monkeypatch.setenv("PATH", str(tmp_path / "no_bin"))
    assert cli.main(["view", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "pvbatch is not on PATH" in err


@needs_paraview
def test_view_reports_a_failing_script(tmp_path):
    """A view.py that fails in pvbatch: a one-line InputError naming it."""
    _static(tmp_path)
    (tmp_path / "view.py").write_text("import sys\nraise RuntimeError('no such array: foo')\n")
    with pytest.raises(InputError, match=r"pvbatch failed on .*view.py.*no such array: foo"):
        render_view(tmp_path)


def test_pyvista_picture_cuts_nothing(tmp_path):
    """render_pyvista: a long title and colour-bar title and wide labels stay inside the
    picture (a margin of background all round), the bar's title apart from its labels; a
    categorical field shows the fixed state colours."""
    pytest.importorskip("pyvista")
    from mdemfx.io.plots import STATE_LABELS, render_pyvista

    m = grid_mesh(30, 10, 0.3, 0.1)
    c = m.points[m.triangles].mean(axis=1)
    v = -2.3456e-7 + 1e-6 * c[:, 0]
    for size in ((1024, 768), (480, 360)):
        p = render_pyvista(tmp_path / "f.png", m.points, m.triangles, v,
                           "maximum principal stress sigma_1 [MPa] (tension positive)",
                           title="Three-point bend, h = 3 mm, at the end of the unloading "
                                 "(displacement x 50)", window_size=size)
        img = _image(p)
        assert img.shape[:2] == size[::-1]
        white = np.all(img == 255, axis=2)
        for border in (white[:4], white[-4:], white[:, :4], white[:, -4:]):
            assert border.all()                            # nothing touches the edges
        # rows below the mesh: the bar's title, white rows, then the bar with its labels
        rows = ~white[int(0.75 * size[1]):].all(axis=1)
        runs = np.flatnonzero(np.diff(rows.astype(int)) == 1)
        assert len(runs) >= 2, runs
    state = np.where(np.abs(c[:, 0] - 0.15) < 0.01, 2, 0).astype(float)
    img = _image(render_pyvista(tmp_path / "s.png", m.points, m.triangles, state,
                                "cluster state", categories=STATE_LABELS))
    for code in (0, 2):
        assert np.all(img == _rgb(code), axis=2).sum() > 1000
