"""PNG figures without a display: run histories, mesh fields, and pyvista renderings.

matplotlib is used through its Agg canvas directly (:class:`matplotlib.figure.Figure` +
``FigureCanvasAgg``), never through ``pyplot``: no window, no global backend switch, no figure
left open. pyvista renders off screen (``pyvista.OFF_SCREEN = True``, ``Plotter(off_screen=True)``);
with no ``DISPLAY`` the VTK window class defaults to ``vtkEGLRenderWindow`` (the VTK 9.4+ wheels
render with EGL on Mesa's llvmpipe, no X server needed), unless ``VTK_DEFAULT_OPENGL_WINDOW``
is already set.

Every PNG is written atomically (temporary name in the same folder, then :func:`os.replace`).
Coordinates are in metres; field values in whatever unit ``label`` says (SI: Pa, m, ...).
"""
from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .results import atomic_output

__all__ = ["plot_history", "plot_mesh_field", "render_pyvista", "STATE_LABELS",
           "CATEGORY_COLOURS"]

#: Cluster state codes (``FractureSimulation.state``) and their names, for ``categories=``.
STATE_LABELS: dict[int, str] = {-1: "cannot fail", 0: "intact", 1: "softening", 2: "discrete"}

#: Fixed colours of the cluster states (the same in the ParaView views,
#: :data:`mdemfx.io.paraview_view.STATE_COLOURS`): RGB in [0, 1].
CATEGORY_COLOURS: dict[int, tuple[float, float, float]] = {
    -1: (0.55, 0.55, 0.55), 0: (0.80, 0.86, 0.93), 1: (1.00, 0.65, 0.00), 2: (0.80, 0.00, 0.00)}
_FALLBACK_COLOURS = ((0.12, 0.47, 0.71), (0.17, 0.63, 0.17), (0.58, 0.40, 0.74),
                     (0.55, 0.34, 0.29))


def _figure(figsize: tuple[float, float]):
    with warnings.catch_warnings():
        # A Debian python3-matplotlib next to the venv's matplotlib (pulled in by the
        # paraview package) makes matplotlib warn that mplot3d cannot be imported; 3D axes are
        # not used here.
        warnings.filterwarnings("ignore", message="Unable to import Axes3D")
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    fig = Figure(figsize=figsize, dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path_png: str | os.PathLike, dpi: int) -> Path:
    path = Path(path_png)
    with atomic_output(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)
    return path


def plot_history(path_png: str | os.PathLike, x: Sequence[float] | np.ndarray,
                 ys: Mapping[str, Sequence[float] | np.ndarray], xlabel: str, ylabel: str,
                 logy: bool = False, title: str | None = None, *,
                 markers: Mapping[str, tuple[Sequence[float], Sequence[float]]] | None = None,
                 span: tuple[float, float] | None = None,
                 references: Mapping[str, Sequence[float] | np.ndarray] | None = None,
                 figsize: tuple[float, float] = (6.4, 4.0), dpi: int = 120) -> Path:
    """Line plot of one or more curves against a common x (e.g. load-displacement, energies).

    Args:
        path_png: output PNG file.
        x: (m,) abscissa values (e.g. time [s], displacement [m]).
        ys: legend label -> (m,) ordinate values. NaN values leave gaps.
        xlabel: x-axis label (with unit, e.g. ``"time [s]"``).
        ylabel: y-axis label (with unit).
        logy: logarithmic y axis (non-positive values are not drawn).
        title: figure title.
        markers: legend label -> (x, y) point sets drawn as markers only (e.g. computed
            values over an analytical curve).
        span: an x interval to shade (e.g. a fit range).
        references: legend label -> (m,) reference or analytical values on the same x, drawn
            as dashed lines without markers (e.g. the exact K a fit should reach).
        figsize: figure size [inch].
        dpi: resolution of the PNG.

    Returns:
        ``path_png`` as a Path.

    Raises:
        ValueError: if ``ys`` is empty or a curve's length differs from ``x``.
    """
    xa = np.asarray(x, dtype=np.float64).ravel()
    if not ys:
        raise ValueError("plot_history needs at least one curve in ys")
    fig = _figure(figsize)
    ax = fig.add_subplot()
    for label, y in ys.items():
        ya = np.asarray(y, dtype=np.float64).ravel()
        if ya.shape != xa.shape:
            raise ValueError(f"curve {label!r} has {ya.size} values, x has {xa.size}")
        ax.plot(xa, ya, label=str(label), marker="." if xa.size < 40 else None)
    for k, (label, y) in enumerate((references or {}).items()):
        ya = np.asarray(y, dtype=np.float64).ravel()
        if ya.shape != xa.shape:
            raise ValueError(f"reference {label!r} has {ya.size} values, x has {xa.size}")
        ax.plot(xa, ya, label=str(label), linestyle="--", color=("k", "0.45", "0.7")[k % 3])
    symbols = "osd^v<>px*"
    for k, (label, (mx, my)) in enumerate((markers or {}).items()):
        mx = np.asarray(mx, dtype=np.float64).ravel()
        my = np.asarray(my, dtype=np.float64).ravel()
        if mx.shape != my.shape:
            raise ValueError(f"markers {label!r}: x and y differ in length")
        ax.plot(mx, my, linestyle="none", marker=symbols[k % len(symbols)], label=str(label),
                markerfacecolor="none")
    if span is not None:
        ax.axvspan(float(span[0]), float(span[1]), color="0.85", zorder=0)
    if logy:
        ax.set_yscale("log", nonpositive="mask")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, which="both" if logy else "major", alpha=0.3)
    if len(ys) > 1 or next(iter(ys)):
        ax.legend(loc="best", fontsize="small")
    return _save(fig, path_png, dpi)


def _check_mesh(points: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    p = np.asarray(points, dtype=np.float64)
    t = np.asarray(triangles)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"points must have shape (n, 2), got {p.shape}")
    if t.ndim != 2 or t.shape[1] != 3 or not np.issubdtype(t.dtype, np.integer):
        raise ValueError(f"triangles must be an integer array of shape (nc, 3), got "
                         f"{t.shape} {t.dtype}")
    if t.size and (t.min() < 0 or t.max() >= len(p)):
        raise ValueError(f"triangle node indices must lie in [0, {len(p)})")
    return p[:, :2], t


def _where(values: np.ndarray, n: int, nc: int) -> str:
    v = np.asarray(values)
    if v.ndim != 1:
        raise ValueError(f"values must be 1-D, (nc,) per cell or (n,) per node; got {v.shape}")
    if v.shape[0] == nc:          # cell values win when n == nc (ambiguous: rare)
        return "cell"
    if v.shape[0] == n:
        return "point"
    raise ValueError(f"values have {v.shape[0]} entries; the mesh has {nc} cells and {n} points")


def plot_mesh_field(path_png: str | os.PathLike, points: np.ndarray, triangles: np.ndarray,
                    values: np.ndarray, title: str | None = None, cmap: str = "viridis",
                    label: str = "", *, vmin: float | None = None, vmax: float | None = None,
                    edges: bool = False, figsize: tuple[float, float] = (6.4, 5.0),
                    dpi: int = 120, categories: Mapping[int, str] | None = None) -> Path:
    """A field on the triangle mesh with matplotlib ``tripcolor`` (fast, no OpenGL).

    Args:
        path_png: output PNG file.
        points: (n, 2) node coordinates [m].
        triangles: (nc, 3) integer node indices.
        values: (nc,) one value per triangle (flat colours) or (n,) one per node (Gouraud
            shading). If ``n == nc`` the values are taken per cell. NaN cells are left blank.
        title: figure title.
        cmap: matplotlib colour map name.
        label: colour-bar label (with unit, e.g. ``"σxx [Pa]"``).
        vmin: lower end of the colour scale (default: the finite minimum).
        vmax: upper end of the colour scale (default: the finite maximum).
        edges: draw the triangle edges.
        figsize: figure size [inch].
        dpi: resolution of the PNG.
        categories: integer code -> label of a categorical cell field (e.g.
            :data:`STATE_LABELS`): the fixed colours of :data:`CATEGORY_COLOURS` and a colour
            bar of labels; ``cmap``, ``vmin``, ``vmax`` are then ignored.

    Returns:
        ``path_png`` as a Path.
    """
    from matplotlib.tri import Triangulation

    norm = None
    if categories is not None:
        from matplotlib.colors import BoundaryNorm, ListedColormap

        categories = {int(k): str(v) for k, v in categories.items()}
        span = list(range(min(categories), max(categories) + 1))
        cmap = ListedColormap([CATEGORY_COLOURS.get(c, _FALLBACK_COLOURS[i % len(
            _FALLBACK_COLOURS)]) for i, c in enumerate(span)])
        norm = BoundaryNorm(np.arange(span[0] - 0.5, span[-1] + 1.0), len(span))
        vmin = vmax = None

    p, t = _check_mesh(points, triangles)
    v = np.asarray(values, dtype=np.float64)
    where = _where(v, len(p), len(t))
    fig = _figure(figsize)
    ax = fig.add_subplot()
    bad = ~np.isfinite(v)
    if where == "cell":
        tri = Triangulation(p[:, 0], p[:, 1], t, mask=bad if bad.any() else None)
        art = ax.tripcolor(tri, facecolors=np.where(bad, 0.0, v), cmap=cmap, vmin=vmin,
                           vmax=vmax, shading="flat", norm=norm,
                           edgecolors="k" if edges else "face", linewidth=0.2 if edges else 0)
    else:
        mask = bad[t].any(axis=1) if bad.any() else None
        tri = Triangulation(p[:, 0], p[:, 1], t, mask=mask)
        art = ax.tripcolor(tri, np.where(bad, 0.0, v), cmap=cmap, vmin=vmin, vmax=vmax,
                           shading="gouraud")
        if edges:
            ax.triplot(tri, color="k", linewidth=0.2)
    if norm is None and (vmin is None or vmax is None) and np.isfinite(v).any():
        lo, hi = np.nanmin(v[np.isfinite(v)]), np.nanmax(v[np.isfinite(v)])
        art.set_clim(lo if vmin is None else vmin, hi if vmax is None else vmax)
    bar = fig.colorbar(art, ax=ax, label=label)
    if categories is not None:
        bar.set_ticks(sorted(categories), labels=[categories[c] for c in sorted(categories)])
        bar.ax.tick_params(length=0)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if title:
        ax.set_title(title)
    return _save(fig, path_png, dpi)


def _prefer_egl() -> None:
    """With no X display, let VTK pick its EGL window (unless the user chose a window class)."""
    if os.environ.get("DISPLAY") or os.environ.get("VTK_DEFAULT_OPENGL_WINDOW"):
        return
    try:
        from vtkmodules import vtkRenderingOpenGL2 as gl
    except ImportError:
        return
    if hasattr(gl, "vtkEGLRenderWindow"):
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"


#: Modules whose shared libraries clash with the VTK wheel's C++ runtime in one process (a
#: segfault inside VTK's std::regex was seen with dolfinx/PETSc loaded): render elsewhere then.
_CLASHING_MODULES = ("dolfinx", "petsc4py")


def _render_in_subprocess(path_png, points, triangles, values, name, displacement, scale,
                          **kw) -> Path:
    """Run :func:`render_pyvista` in a fresh Python process (arrays passed through an .npz)."""
    import json
    import subprocess
    import tempfile

    path = Path(path_png)
    with tempfile.TemporaryDirectory() as tmp:
        arrays = {"points": np.asarray(points), "triangles": np.asarray(triangles),
                  "values": np.asarray(values)}
        if displacement is not None:
            arrays["displacement"] = np.asarray(displacement)
        np.savez(Path(tmp) / "in.npz", **arrays)
        opts = {"path": str(path.resolve()), "name": name, "scale": float(scale),
                **{k: (list(v) if isinstance(v, tuple) else v) for k, v in kw.items()}}
        code = ("import json, sys, numpy as np\n"
                "from mdemfx.io.plots import render_pyvista\n"
                "d = np.load(sys.argv[1]); o = json.loads(sys.argv[2])\n"
                "ws = o.pop('window_size'); cl = o.pop('clim')\n"
                "render_pyvista(o.pop('path'), d['points'], d['triangles'], d['values'], "
                "o.pop('name'), d['displacement'] if 'displacement' in d else None, "
                "o.pop('scale'), window_size=tuple(ws), clim=tuple(cl) if cl else None, **o)\n")
        r = subprocess.run([sys.executable, "-c", code, str(Path(tmp) / "in.npz"),
                            json.dumps(opts)], capture_output=True, text=True)
    if r.returncode != 0:
        tail = (r.stderr or r.stdout).strip().splitlines()[-3:]
        raise RuntimeError(f"pyvista rendering in a subprocess failed: {' | '.join(tail)}")
    return path


def render_pyvista(path_png: str | os.PathLike, points: np.ndarray, triangles: np.ndarray,
                   values: np.ndarray, name: str, displacement: np.ndarray | None = None,
                   scale: float = 1.0, *, cmap: str = "viridis", show_edges: bool = False,
                   window_size: tuple[int, int] = (1024, 768), title: str | None = None,
                   clim: tuple[float, float] | None = None,
                   categories: Mapping[int, str] | None = None) -> Path:
    """Render a mesh field off screen with pyvista (VTK) and save a screenshot.

    Args:
        path_png: output PNG file.
        points: (n, 2) node coordinates [m].
        triangles: (nc, 3) integer node indices.
        values: (nc,) per-cell or (n,) per-node scalar field (cell wins when n == nc).
        name: the field's name, used as the scalar-bar title (put the unit in it).
        displacement: optional (n, 2) nodal displacements [m]; the mesh is drawn at
            ``points + scale * displacement``.
        scale: displacement magnification factor [-].
        cmap: colour map name.
        show_edges: draw triangle edges.
        window_size: image size (width, height) [pixel].
        title: text drawn centred above the mesh (its font shrinks to fit the width).
        clim: colour range (min, max); default the data range.
        categories: integer code -> label of a categorical field (e.g.
            :data:`STATE_LABELS`): one fixed colour per code (:data:`CATEGORY_COLOURS`,
            the cluster-state colours of the ParaView views) and a legend of labels instead
            of a continuous colour bar; ``clim`` is then ignored.

    The picture is laid out so that nothing is cut: the mesh in the upper part (flat,
    unlit colours), the colour bar horizontal below it with its title above the bar and
    at most five labels in ``%.3g``, the title centred on top.

    Returns:
        ``path_png`` as a Path.

    Raises:
        ValueError: on inconsistent shapes.
        RuntimeError: if pyvista/VTK cannot render off screen here (no usable EGL/OSMesa/X),
            or the rendered image comes out blank.
    """
    p, t = _check_mesh(points, triangles)
    v = np.asarray(values, dtype=np.float64)
    where = _where(v, len(p), len(t))
    xyz = np.column_stack([p, np.zeros(len(p))])
    if displacement is not None:
        d = np.asarray(displacement, dtype=np.float64)
        if d.shape not in ((len(p), 2), (len(p), 3)):
            raise ValueError(f"displacement must have shape ({len(p)}, 2), got {d.shape}")
        xyz[:, :2] += float(scale) * d[:, :2]
    if any(m in sys.modules for m in _CLASHING_MODULES):
        cats = None if categories is None else {str(int(k)): str(v)
                                                for k, v in categories.items()}
        return _render_in_subprocess(path_png, points, triangles, values, name, displacement,
                                     scale, cmap=cmap, show_edges=show_edges,
                                     window_size=window_size, title=title, clim=clim,
                                     categories=cats)
    path = Path(path_png)

    _prefer_egl()
    try:
        import pyvista as pv
    except ImportError as e:          # pragma: no cover - pyvista is a dependency
        raise RuntimeError(f"render_pyvista needs pyvista: {e}") from e
    pv.OFF_SCREEN = True
    faces = np.column_stack([np.full(len(t), 3, dtype=np.int64), t.astype(np.int64)]).ravel()
    mesh = pv.PolyData(xyz, faces)
    if where == "cell":
        mesh.cell_data[name] = v
    else:
        mesh.point_data[name] = v

    width, height = (int(window_size[0]), int(window_size[1]))
    # The colour bar: labels below it, its title drawn as a text of its own above it (VTK
    # puts a bar's title right against its labels, and they overlapped at this size).
    bar = {"title": "", "color": "black", "vertical": False, "fmt": "%.3g",
           "n_labels": 5 if width >= 600 else 3, "position_x": 0.15, "position_y": 0.045,
           "width": 0.70, "height": 0.10, "label_font_size": max(9, min(15, width // 64)),
           "font_family": "arial", "unconstrained_font_size": True}
    bar_title_y = (0.045 + 0.10) * height + 4       # above the bar [pixel]
    extra: dict = {}
    if categories is not None:
        categories = {int(k): str(v) for k, v in categories.items()}
        codes = sorted(categories)
        from matplotlib.colors import ListedColormap

        span = range(codes[0], codes[-1] + 1)
        cmap = ListedColormap([CATEGORY_COLOURS.get(c, _FALLBACK_COLOURS[i % len(
            _FALLBACK_COLOURS)]) for i, c in enumerate(span)])
        clim = (codes[0] - 0.5, codes[-1] + 0.5)
        extra = {"annotations": {float(c): categories[c] for c in codes},
                 "n_colors": len(span)}
        bar.update(n_labels=0, position_y=0.095, height=0.09)
        bar_title_y = 0.11 * height                     # below it: the labels are above
    plotter = None
    try:
        plotter = pv.Plotter(off_screen=True, window_size=[width, height])
        plotter.set_background("white")
        plotter.add_mesh(mesh, scalars=name, preference=where, cmap=cmap, clim=clim,
                         show_edges=show_edges, nan_color="lightgray", lighting=False,
                         scalar_bar_args=bar, **extra)
        for sb in plotter.scalar_bars.values():
            sb.SetTextPositionToPrecedeScalarBar()      # labels below, annotations above
        bt_size = max(10, min(18, int(0.92 * width / (0.55 * max(len(name), 1)))))
        bt = plotter.add_text(name, position=(0.5 * width, bar_title_y),
                              font_size=bt_size // 2, color="black")
        bt.GetTextProperty().SetJustificationToCentered()
        if title:
            # VTK text does not wrap: shrink the font until the title fits the width
            # (size in pixels; pyvista's font_size is half of it for positioned text).
            size = max(12, min(28, int(0.92 * width / (0.55 * max(len(title), 1)))))
            text = plotter.add_text(title, position=(0.5 * width, height - 1.6 * size),
                                    font_size=size // 2, color="black")
            text.GetTextProperty().SetJustificationToCentered()
        _frame_camera(plotter, xyz, width, height)
        image = plotter.screenshot(None, return_img=True)
    except Exception as e:  # noqa: BLE001 - any VTK/GL failure means "cannot render here"
        raise RuntimeError(
            "pyvista could not render off screen in this environment "
            f"({type(e).__name__}: {e}). It needs VTK with EGL or OSMesa (VTK >= 9.4 wheels), "
            "or an X server: install xvfb and call pyvista.start_xvfb() first, or set "
            "VTK_DEFAULT_OPENGL_WINDOW. plot_mesh_field() works without OpenGL.") from e
    finally:
        if plotter is not None:
            plotter.close()
    if image is None or np.asarray(image).std() == 0:
        raise RuntimeError("pyvista rendered a blank image: off-screen OpenGL does not work "
                           "here; use plot_mesh_field() instead")
    _write_png(path, np.asarray(image))
    return path


def _frame_camera(plotter, xyz: np.ndarray, width: int, height: int) -> None:
    """Parallel view from +z with the mesh in the band between the colour bar (bottom 22 %)
    and the title (top 10 %), 4 % margins left and right."""
    lo, hi = xyz.min(axis=0), xyz.max(axis=0)
    w, h = max(hi[0] - lo[0], 1e-30), max(hi[1] - lo[1], 1e-30)
    area_w, area_h = 0.92 * width, 0.68 * height
    s = max(w / area_w, h / area_h)                  # metres per pixel
    cx = 0.5 * (lo[0] + hi[0])
    # the mesh's centre at 22 % + 34 % of the height from the bottom
    cy = 0.5 * (lo[1] + hi[1]) + (0.5 - 0.56) * height * s
    cam = plotter.camera
    cam.parallel_projection = True
    cam.focal_point = (cx, cy, 0.0)
    cam.position = (cx, cy, 1.0)
    cam.up = (0.0, 1.0, 0.0)
    cam.parallel_scale = 0.5 * height * s
    plotter.renderer.ResetCameraClippingRange()


def _write_png(path: Path, image: np.ndarray) -> None:
    """Write an (h, w, 3|4) uint8 image as PNG, atomically."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Unable to import Axes3D")
        from matplotlib.image import imsave
    with atomic_output(path) as tmp:
        imsave(tmp, image, format="png")


def plot_curves_regions(path_png: str | os.PathLike,
                        curves: Mapping[str, tuple[Sequence[float], Sequence[float]]],
                        xlabel: str, ylabel: str, title: str | None = None, *,
                        regions: Mapping[str, np.ndarray] | None = None,
                        band: tuple[str, Sequence[float], Sequence[float], Sequence[float]]
                        | None = None,
                        outlines: Mapping[str, np.ndarray] | None = None,
                        references: Mapping[str, tuple[Sequence[float], Sequence[float]]]
                        | None = None,
                        equal_aspect: bool = False,
                        figsize: tuple[float, float] = (6.4, 4.4), dpi: int = 120) -> Path:
    """Curves, each with its own x, over shaded regions: test bands, envelopes, outlines.

    For example computed load–displacement curves over an experimental band, or computed
    crack paths over a specimen's outline and an experimental crack envelope.

    Args:
        path_png: output PNG file.
        curves: legend label -> (x, y), each (m,) (lengths may differ between curves).
        xlabel, ylabel: axis labels (with units).
        title: figure title.
        regions: legend label -> (k, 2) polygon vertices (x, y), drawn filled (light, with
            its edge).
        band: (label, x, low, high): the band ``low(x) ≤ y ≤ high(x)`` shaded.
        outlines: legend label -> (k, 2) closed polylines drawn as thin black lines.
        references: legend label -> (x, y) reference or analytical curves, drawn as dashed
            lines without markers (e.g. an elastic compliance, an LEFM limit).
        equal_aspect: the same scale on both axes (a drawing of a specimen).
        figsize: figure size [inch].
        dpi: resolution of the PNG.

    Returns:
        ``path_png`` as a Path.

    Raises:
        ValueError: no curve, a curve whose x and y differ in length, a polygon that is not
            (k ≥ 3, 2), or a band whose arrays differ in length.
    """
    if not curves:
        raise ValueError("plot_curves_regions needs at least one curve")
    fig = _figure(figsize)
    ax = fig.add_subplot()
    shades = ("tab:orange", "tab:green", "tab:purple", "tab:gray")
    if band is not None:
        label, bx, lo, hi = band
        bx, lo, hi = (np.asarray(a_, dtype=np.float64).ravel() for a_ in (bx, lo, hi))
        if not (bx.shape == lo.shape == hi.shape):
            raise ValueError("plot_curves_regions: band x, low and high differ in length")
        ax.fill_between(bx, lo, hi, color="0.8", label=str(label), zorder=0)
    for k, (label, poly) in enumerate((regions or {}).items()):
        p = np.asarray(poly, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 3:
            raise ValueError(f"plot_curves_regions: region {label!r} must be (k >= 3, 2)")
        ax.fill(p[:, 0], p[:, 1], color=shades[k % len(shades)], alpha=0.3, label=str(label),
                zorder=1)
    for label, poly in (outlines or {}).items():
        p = np.asarray(poly, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 2:
            raise ValueError(f"plot_curves_regions: outline {label!r} must be (k >= 2, 2)")
        ax.plot(p[:, 0], p[:, 1], color="k", lw=0.8, label=str(label), zorder=2)
    for label, (cx, cy) in curves.items():
        cx = np.asarray(cx, dtype=np.float64).ravel()
        cy = np.asarray(cy, dtype=np.float64).ravel()
        if cx.shape != cy.shape:
            raise ValueError(f"plot_curves_regions: curve {label!r}: x and y differ in length")
        ax.plot(cx, cy, label=str(label), marker="." if cx.size < 40 else None, zorder=3)
    for k, (label, (rx, ry)) in enumerate((references or {}).items()):
        rx = np.asarray(rx, dtype=np.float64).ravel()
        ry = np.asarray(ry, dtype=np.float64).ravel()
        if rx.shape != ry.shape:
            raise ValueError(f"plot_curves_regions: reference {label!r}: x and y differ in "
                             "length")
        ax.plot(rx, ry, label=str(label), linestyle="--", color=("k", "0.45", "0.7")[k % 3],
                zorder=2.5)
    if equal_aspect:
        ax.set_aspect("equal")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return _save(fig, path_png, dpi)
