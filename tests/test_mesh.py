"""Meshes: groups, node/cell maps after reordering, locality, and clear errors."""
from __future__ import annotations

import numpy as np
import pytest

from mdemfx.errors import MeshError
from mdemfx.mesh import generate, read_msh, reorder

from conftest import MESHES


def test_groups_and_boundaries(rect_mesh):
    m = rect_mesh
    assert {"bottom", "top", "left", "right", "domain", "corner"} <= set(m.groups)
    assert m.groups["domain"].dim == 2 and m.groups["left"].dim == 1
    assert np.allclose(m.points[m.nodes["bottom"], 1], 0.0)
    assert np.allclose(m.points[m.nodes["right"], 0], 2.0)
    assert np.allclose(m.points[m.nodes["corner"]], [[0.0, 0.0]])
    # Counter-clockwise triangles covering the 2 x 1 rectangle.
    p = m.points[m.triangles]
    a2 = ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
          - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    assert (a2 > 0).all() and np.isclose(a2.sum() / 2, 2.0)


def test_reorder_keeps_file_maps(make_mesh):
    raw = make_mesh("notched_plate.geo", locality=False, h=0.06, h_tip=0.006)
    m = reorder(raw)
    assert np.array_equal(m.points, raw.points[m.file_node])
    # Each reordered triangle is the file's triangle mapped through file_node.
    assert np.array_equal(m.file_node[m.triangles], raw.triangles[m.file_cell])
    for name, nodes in raw.nodes.items():
        assert np.array_equal(np.sort(m.file_node[m.nodes[name]]), np.sort(nodes))
    # Locality: neighbouring clusters reference nearby particle indices.
    span = lambda mesh: np.median(np.ptp(mesh.triangles, axis=1))   # noqa: E731
    assert span(m) < 0.1 * span(raw) or span(m) < 50


def test_plate_regions(plate_mesh):
    m = plate_mesh
    assert m.n_cells > 5000
    inc = m.cells_in("inclusion")
    c = m.points[m.triangles[inc]].mean(axis=1)
    assert (c[:, 0] > 0.9).all() and (c[:, 0] < 1.8).all() and (c[:, 1] < 0.24).all()
    assert inc.size + m.cells_in("rock").size == m.n_cells
    hole = m.points[m.nodes["hole"]] - [1.35, 0.55]
    assert np.allclose(np.hypot(hole[:, 0], hole[:, 1]), 0.18, rtol=1e-6)


def test_parameters_change_the_mesh(make_mesh):
    a = make_mesh("rectangle.geo", h=0.2)
    b = make_mesh("rectangle.geo", h=0.1)
    assert b.n_cells > 3 * a.n_cells


def test_errors(tmp_path):
    with pytest.raises(MeshError, match="does not exist"):
        generate(tmp_path / "nothing.geo")
    geo = tmp_path / "nosurf.geo"
    geo.write_text("Point(1)={0,0,0,0.1};Point(2)={1,0,0,0.1};Point(3)={0,1,0,0.1};"
                   "Line(1)={1,2};Line(2)={2,3};Line(3)={3,1};Curve Loop(1)={1,2,3};"
                   "Plane Surface(1)={1};Physical Curve(\"edge\")={1};\n")
    with pytest.raises(MeshError, match="no Physical Surface"):
        generate(geo, tmp_path / "x.msh")
    m = read_msh(generate(MESHES / "rectangle.geo", tmp_path / "r.msh", {"h": 0.5}))
    with pytest.raises(MeshError, match=r"no point/curve/surface physical group named 'hole'.*"
                                        r"available: \['bottom', 'corner'"):
        m.group("hole")
