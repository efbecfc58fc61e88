"""ParaView views of a result folder: a ``view.py`` state script next to the XDMF files.

:func:`write_view` looks at the XDMF files of a result folder (what arrays they carry at their
last time step, the mesh size, the largest displacement) and writes ``view.py``, a ParaView
Python script for ``pvbatch``/``pvpython`` that opens them with a useful view and renders it:

* the mesh **warped by its displacement** (``displacement``, else ``displacement_mdem``/
  ``u_mdem`` or the first point vector named ``displacement*``/``u_*``), magnified so that the
  largest displacement at the last step is :data:`WARP_FRACTION` of the specimen's size (never
  less than true scale); the factor is in the picture's title and in ``SPEC`` (editable);
* the **cluster state** (cell ``state``: −1 cannot fail, 0 intact, 1 softening, 2 discrete) in
  fixed categorical colours (:data:`STATE_COLOURS`, the discrete state pure red
  ``(0.8, 0, 0)``), flat and unlit, so the colours in the PNG are exactly those;
* the **maximum principal stress** σ₁ [MPa] (tension positive) from the cluster stress (cell
  ``stress_xx/_yy/_xy``, the exact MDEM field, when the file has a failure state) or the
  recovered nodal stress (``stress_spr_*``, smooth, otherwise), on a diverging map centred at 0;
* the **tracked crack** (cell ``crack_length`` ℓᵉ [m] and ``crack_normal``, the tracked
  segment of each cracked cluster: ``TrackingState.cell_fields``) as black line segments of
  length ℓᵉ through the (warped) cluster centres, along the segment's direction (the files
  do not carry the segments' end points: a segment is drawn through the centre of the
  cluster it crosses, off the true one by less than the cluster's size);
* without a state or stress: the displacement magnitude [mm].

Run it as ``xvfb-run -a pvbatch view.py`` (or ``mdemfx view RESULTS_DIR``): one PNG per XDMF
file and picture, ``<stem>_state.png``, ``<stem>_stress.png`` (``<stem>_displacement.png``),
at the last time step, and beside each a ``.json`` with the picture's world frame:
``x_left``, ``y_bottom`` (the world coordinates of the image's lower-left corner [m]),
``pixel_size`` s [m], ``specimen_columns`` and ``specimen_rows`` (the pixels of the specimen:
the legend lies to their right, the title above). The pixel in row ``r`` (from the top) and
column ``c`` is at ``x = x_left + (c + ½) s``, ``y = y_bottom + (height − r − ½) s`` (warped
coordinates). ``pvbatch view.py --time all`` renders every time step
(``<stem>_state_0000.png``, ...), ``--time T`` the step nearest to T (in the series' own
clock: seconds for a lab test); ``--out DIR`` writes elsewhere. Opened in the ParaView GUI
(``paraview --script=view.py``) the script builds the same pipelines for interactive use. The
script refers to the XDMF files relative to its own folder, so the folder can be moved; every
PNG is written under a temporary name and renamed.

Only this module and :mod:`mdemfx.io.xdmf` know the file layout; the engine knows nothing of
it. Needs numpy and h5py (to read the displacement), no ParaView: ParaView runs the script.
"""
from __future__ import annotations

import os
import pprint
import shutil
import subprocess
from pathlib import Path
from typing import Iterable, Mapping, Sequence
from xml.etree import ElementTree as ET

import numpy as np

from ..errors import InputError
from .plots import CATEGORY_COLOURS, STATE_LABELS
from .results import _write_text_atomic

__all__ = ["write_view", "view_spec", "render_view", "pvbatch_command", "STATE_COLOURS",
           "WARP_FRACTION", "VIEW_SCRIPT", "DEFAULT_CLOCK"]

VIEW_SCRIPT = "view.py"
"""File name of the view script in a result folder."""

WARP_FRACTION = 0.05
"""Largest displacement shown, as a fraction of the specimen's largest side (magnified warp)."""

STATE_COLOURS: dict[int, tuple[str, tuple[float, float, float]]] = {
    k: (STATE_LABELS[k], CATEGORY_COLOURS[k]) for k in sorted(STATE_LABELS)}
"""Cluster state code -> (legend label, RGB in [0, 1]) used by every view (fixed, categorical)."""

DEFAULT_CLOCK: tuple[str, float, str] = ("t", 1e3, "ms")
"""How a series' time values are shown in the titles: (label, factor, unit); XDMF time in s."""

_WARP_NAMES = ("displacement", "displacement_mdem", "u_mdem", "u")
_STRESS_NAMES = ("stress", "stress_mdem", "sigma")


def _attributes(grid: ET.Element) -> dict[str, dict]:
    """name -> {center, type, data (the DataItem text 'file.h5:/path'), dims} of a Grid."""
    out = {}
    for a in grid.findall("Attribute"):
        item = a.find("DataItem")
        out[a.get("Name")] = {"center": a.get("Center"), "type": a.get("AttributeType"),
                              "data": (item.text or "").strip() if item is not None else "",
                              "dims": (item.get("Dimensions") if item is not None else "")}
    return out


def _read_item(folder: Path, text: str) -> np.ndarray:
    import h5py

    fname, _, h5path = text.partition(":")
    try:
        with h5py.File(folder / fname, "r") as f:
            return np.asarray(f[h5path])
    except (OSError, KeyError) as e:
        raise InputError(f"cannot read {h5path!r} from {str(folder / fname)!r} ({e})") from None


def _grids(path: Path) -> tuple[list[ET.Element], bool]:
    """The uniform grids of an mdemfx XDMF file and whether it is a time series."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise InputError(f"{str(path)!r} is not a readable XDMF file ({e})") from None
    domain = root.find("Domain")
    top = domain.find("Grid") if domain is not None else None
    if top is None:
        raise InputError(f"{str(path)!r} holds no XDMF grid")
    if top.get("GridType") == "Collection":
        grids = top.findall("Grid")
        if not grids:
            raise InputError(f"{str(path)!r}: its time series holds no step")
        return grids, top.get("CollectionType") == "Temporal"
    return [top], False


def _voigt_base(attrs: dict[str, dict], center: str, names: Sequence[str],
                suffix: str = "") -> str | None:
    """The first Voigt stress array (split into _xx/_yy/_xy scalars) among ``names`` (then
    any name with 'stress' or 'sigma'), of the given center."""
    def has(base):
        return all(attrs.get(f"{base}{suffix}_{c}", {}).get("center") == center
                   for c in ("xx", "yy", "xy"))
    for base in names:
        if has(base):
            return base
    for name in attrs:
        if name.endswith(f"{suffix}_xx"):
            base = name[:-len(f"{suffix}_xx")]
            low = base.lower()
            if ("stress" in low or "sigma" in low) and "total" not in low and has(base):
                return base
    return None


def view_spec(xdmf: str | os.PathLike) -> dict:
    """What the view of one XDMF file shows (the entry of ``SPEC["files"]`` in ``view.py``).

    Args:
        xdmf: an ``.xdmf`` file written by :mod:`mdemfx.io.xdmf` (its ``.h5`` beside it).

    Returns:
        A dict of plain values: ``file`` (the bare name), ``series`` (bool), ``n_steps``,
        ``bounds`` (xmin, xmax, ymin, ymax) [m], ``warp`` (point vector name or None),
        ``warp_scale`` (the magnification), ``max_displacement`` [m] (last step),
        ``pictures`` (``"state"``, ``"stress"``, ``"displacement"``), ``stress`` (
        ``{"center": "CELLS"|"POINTS", "base": array base name}`` or None) and ``crack``
        (bool: tracked-crack segments drawn).

    Raises:
        InputError: the file is not an mdemfx XDMF file (unreadable XML, no grid).
    """
    path = Path(xdmf)
    folder = path.parent
    grids, series = _grids(path)
    last = grids[-1]
    attrs = _attributes(last)
    geo = last.find("Geometry/DataItem")
    if geo is None:
        raise InputError(f"{str(path)!r}: its grid has no geometry")
    points = _read_item(folder, geo.text.strip())
    xmin, ymin = points[:, 0].min(), points[:, 1].min()
    xmax, ymax = points[:, 0].max(), points[:, 1].max()
    size = float(max(xmax - xmin, ymax - ymin))

    def is_vector(n):
        a = attrs.get(n)
        return a is not None and a["center"] == "Node" and a["type"] == "Vector"

    warp = next((n for n in _WARP_NAMES if is_vector(n)), None)
    if warp is None:
        warp = next((n for n in attrs if is_vector(n) and
                     (n.startswith("displacement") or n.startswith("u_"))), None)
    umax = 0.0
    if warp is not None:
        u = _read_item(folder, attrs[warp]["data"])
        umax = float(np.sqrt((u.astype(float) ** 2).sum(axis=1)).max())
    # Magnify so that the largest displacement is WARP_FRACTION of the size, never below 1.
    scale = 1.0 if umax == 0.0 or size == 0.0 else max(1.0, WARP_FRACTION * size / umax)
    scale = float(f"{scale:.3g}")
    has_state = attrs.get("state", {}).get("center") == "Cell"
    cell_base = _voigt_base(attrs, "Cell", _STRESS_NAMES)
    point_base = _voigt_base(attrs, "Node", _STRESS_NAMES, "_spr")
    stress = None
    if cell_base is not None and (has_state or point_base is None):
        stress = {"center": "CELLS", "base": cell_base}
    elif point_base is not None:
        stress = {"center": "POINTS", "base": f"{point_base}_spr"}
    pictures = []
    if has_state:
        pictures.append("state")
    if stress is not None:
        pictures.append("stress")
    if not pictures and warp is not None:
        pictures.append("displacement")
    crack = (attrs.get("crack_length", {}).get("center") == "Cell"
             and attrs.get("crack_normal", {}).get("center") == "Cell")
    return {"file": path.name, "series": bool(series), "n_steps": len(grids),
            "bounds": [float(xmin), float(xmax), float(ymin), float(ymax)],
            "warp": warp, "warp_scale": scale, "max_displacement": umax,
            "pictures": pictures, "stress": stress, "crack": bool(crack)}


def _xdmf_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.glob("*.xdmf")
                  if not p.name.startswith(".") and p.with_suffix(".h5").is_file())


def write_view(folder: str | os.PathLike, xdmf_files: Iterable[str | os.PathLike] | None = None,
               *, title: str | None = None, required: bool = True,
               clocks: Mapping[str, tuple[str, float, str]] | None = None) -> Path | None:
    """Write ``view.py`` (a ParaView state script) for the XDMF results in ``folder``.

    Call it after the XDMF files are written (a workflow's last step). The script is written
    atomically; an existing ``view.py`` is replaced.

    Args:
        folder: the result folder.
        xdmf_files: the XDMF files to show (in that order); default every ``*.xdmf`` in
            ``folder`` whose ``.h5`` is there, sorted by name.
        title: the study's name for the pictures' titles (default: the folder's name).
        required: raise when there is no XDMF file; False: write nothing and return None
            (a workflow whose options wrote no XDMF file).
        clocks: XDMF file name -> (label, factor, unit) of its time values in the titles
            (``label = time × factor unit``); default :data:`DEFAULT_CLOCK`, time in
            seconds shown in ms. For series whose clock is not a time: a step number
            (``("step", 1, "")``) or a load (``("dP", 1, "MPa")``).

    Returns:
        The path of ``view.py`` (None: no XDMF file and ``required=False``).

    Raises:
        InputError: ``folder`` is not a folder, holds no XDMF file (``required``), or one is
            not readable.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"result folder {str(folder)!r} does not exist")
    files = [Path(f) if Path(f).is_absolute() else folder / Path(f).name
             for f in xdmf_files] if xdmf_files is not None else _xdmf_files(folder)
    if not files and not required:
        return None
    if not files:
        raise InputError(f"result folder {str(folder)!r} holds no XDMF file (with its .h5) "
                         "to view")
    for f in files:
        if f.parent.resolve() != folder.resolve():
            raise InputError(f"XDMF file {str(f)!r} is not in the result folder {str(folder)!r}")
    spec = {"title": title or folder.resolve().name,
            "state_colours": {str(k): [lbl, list(rgb)] for k, (lbl, rgb) in STATE_COLOURS.items()},
            "files": [view_spec(f) for f in files]}
    for entry in spec["files"]:
        label, factor, unit = (clocks or {}).get(entry["file"], DEFAULT_CLOCK)
        entry["clock"] = [str(label), float(factor), str(unit)]
    text = _TEMPLATE.replace("@SPEC@", pprint.pformat(spec, indent=1, width=96, sort_dicts=False))
    return _write_text_atomic(folder / VIEW_SCRIPT, text)


def pvbatch_command(script: Path, *args: str) -> list[str]:
    """The command that runs ``script`` in ParaView's batch client, under a virtual X server.

    Raises:
        InputError: ``pvbatch`` is not installed, or no display is there to use (no
            ``xvfb-run`` and no ``$DISPLAY``).
    """
    if shutil.which("pvbatch") is None:
        raise InputError("ParaView's pvbatch is not on PATH (Debian: apt-get install paraview "
                         "python3-paraview xvfb)")
    if shutil.which("xvfb-run") is not None:
        return ["xvfb-run", "-a", "pvbatch", str(script), *args]
    if os.environ.get("DISPLAY"):
        return ["pvbatch", str(script), *args]
    raise InputError("xvfb-run is not on PATH and no $DISPLAY is set: pvbatch needs an X "
                     "server (Debian: apt-get install xvfb)")


def render_view(folder: str | os.PathLike, *args: str, timeout: float | None = 600.0
                ) -> list[Path]:
    """Render the pictures of a result folder's ``view.py`` with pvbatch (``mdemfx view``).

    A folder with XDMF files but no ``view.py`` (results of an older mdemfx) gets one first.

    Args:
        folder: the result folder.
        *args: passed to ``view.py`` (``--time all``, ``--out DIR``).
        timeout: seconds before pvbatch is stopped.

    Returns:
        The PNG files written, as ``view.py`` reports them.

    Raises:
        InputError: no such folder, no XDMF file and no ``view.py`` in it, pvbatch or an X
            server missing, or pvbatch failed (its last error line in the message).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"result folder {str(folder)!r} does not exist")
    script = folder / VIEW_SCRIPT
    if not script.is_file():
        if not _xdmf_files(folder):
            raise InputError(f"result folder {str(folder)!r} holds no {VIEW_SCRIPT} and no XDMF "
                             "file: nothing to view (run a workflow with --out there first)")
        write_view(folder)
    cmd = pvbatch_command(script.resolve(), *args)
    for attempt in range(_X_TRIES):
        try:
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                               cwd=folder)
        except subprocess.TimeoutExpired:
            raise InputError(f"pvbatch on {str(script)!r} did not finish in {timeout:g} s"
                             ) from None
        # A virtual X server that another xvfb-run took or dropped at the same moment (seen
        # on a shared, loaded machine: "bad X server connection"): start a fresh one.
        if r.returncode == 0 or not any(m in r.stderr + r.stdout for m in _X_FAILURES):
            break
    written = [Path(line[len("wrote "):].strip()) for line in r.stdout.splitlines()
               if line.startswith("wrote ")]
    if r.returncode != 0:
        lines = [ln for ln in (r.stderr + "\n" + r.stdout).splitlines() if ln.strip()]
        last = next((ln for ln in reversed(lines) if "Error" in ln), lines[-1] if lines else "")
        raise InputError(f"pvbatch failed on {str(script)!r} (exit {r.returncode}): "
                         f"{last.strip()}")
    return written


_X_TRIES = 3
_X_FAILURES = ("bad X server connection", "Xvfb failed to start", "cannot open display")

# The script written into each result folder. It runs under ParaView's own Python (pvbatch,
# pvpython, the GUI's script runner), so it uses paraview.simple and the standard library only.
_TEMPLATE = r'''"""ParaView view of these mdemfx results (written by mdemfx.io.paraview_view).

Render:      xvfb-run -a pvbatch view.py [--time last|all|T] [--out DIR] [--width PX]
             (or: mdemfx view THIS_FOLDER)
Interactive: paraview --script=view.py

Pictures per XDMF file: <stem>_state.png (cluster state: intact / softening / discrete, the
tracked crack in black), <stem>_stress.png (maximum principal stress [MPa], tension positive),
or <stem>_displacement.png; each on the mesh warped by its displacement x SPEC's warp_scale,
with a <png>.json giving the picture's world frame. Edit SPEC to change what is shown.
"""
import argparse
import json
import os
import sys

import paraview.simple as pvs

HERE = os.path.dirname(os.path.abspath(__file__))

SPEC = @SPEC@


def _set(proxy, **props):
    """Set the properties this ParaView version has (the names moved between versions)."""
    for k, v in props.items():
        try:
            setattr(proxy, k, v)
        except Exception:   # noqa: BLE001 - a property this version lacks or renamed
            pass


def _new_view(width, height):
    view = pvs.CreateView("RenderView")
    view.ViewSize = [width, height]
    _set(view, UseColorPaletteForBackground=0, BackgroundColorMode="Single Color")
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 0
    view.CameraParallelProjection = 1
    _set(view, EnableRenderOnInteraction=0)
    return view


def _flat(display):
    """Unlit flat colours: the PNG shows exactly the colours of the map."""
    _set(display, Ambient=1.0, Diffuse=0.0, Specular=0.0, Interpolation="Flat")


def _bar(lut, view, title):
    bar = pvs.GetScalarBar(lut, view)
    _set(bar, Title=title, ComponentTitle="", TitleColor=[0, 0, 0], LabelColor=[0, 0, 0],
         TitleFontSize=18, LabelFontSize=16, TitleBold=0, Orientation="Vertical",
         WindowLocation="Any Location", Position=[0.86, 0.12], ScalarBarLength=0.72,
         ScalarBarThickness=18, DrawTickMarks=1, AddRangeLabels=1, RangeLabelFormat="%-#.3g",
         HorizontalTitle=0, TextPosition="Ticks left/bottom, annotations right/top")
    bar.Visibility = 1
    return bar


def _state_lut():
    lut = pvs.GetColorTransferFunction("state")
    lut.InterpretValuesAsCategories = 1
    _set(lut, AnnotationsInitialized=1)
    codes = sorted(SPEC["state_colours"], key=int)
    lut.Annotations = [x for c in codes for x in (c, SPEC["state_colours"][c][0])]
    lut.IndexedColors = [x for c in codes for x in SPEC["state_colours"][c][1]]
    return lut


def _stress_calc(src, stress):
    b = stress["base"]
    xx, yy, xy = f"{b}_xx", f"{b}_yy", f"{b}_xy"
    calc = pvs.Calculator(Input=src)
    _set(calc, AttributeType="Cell Data" if stress["center"] == "CELLS" else "Point Data")
    calc.ResultArrayName = "max_principal_stress_MPa"
    calc.Function = (f"(0.5*({xx}+{yy})+sqrt((0.5*({xx}-{yy}))^2+({xy})^2))/1e6")
    return calc


def _crack(src):
    """Black segments of length crack_length along each cracked cluster's tracked segment."""
    thr = pvs.Threshold(Input=src)
    thr.Scalars = ["CELLS", "crack_length"]
    _set(thr, LowerThreshold=1e-30, UpperThreshold=1e30, ThresholdMethod="Between")
    centres = pvs.CellCenters(Input=thr)
    tangent = pvs.Calculator(Input=centres)
    _set(tangent, AttributeType="Point Data")
    tangent.ResultArrayName = "crack_direction"
    tangent.Function = "-crack_normal_Y*iHat+crack_normal_X*jHat"
    glyph = pvs.Glyph(Input=tangent, GlyphType="Line")
    glyph.OrientationArray = ["POINTS", "crack_direction"]
    glyph.ScaleArray = ["POINTS", "crack_length"]
    glyph.ScaleFactor = 1.0
    _set(glyph, GlyphMode="All Points")
    return glyph


def _frame(spec, width, height):
    """Camera and world frame: the undeformed specimen, with room for the warp, in the left
    80 % of the picture (the colour bar on the right), below the title."""
    x0, x1, y0, y1 = spec["bounds"]
    grow = spec["warp_scale"] * spec["max_displacement"] if spec["warp"] else 0.0
    x0, x1, y0, y1 = x0 - grow, x1 + grow, y0 - grow, y1 + grow
    w, h = max(x1 - x0, 1e-30), max(y1 - y0, 1e-30)
    area_w, area_h = 0.80 * width, 0.86 * height      # pixels for the specimen
    s = max(w / area_w, h / area_h)                   # metres per pixel
    cx = 0.5 * (x0 + x1) + (0.5 * width - 0.42 * width) * s
    cy = 0.5 * (y0 + y1) + (0.5 * height - 0.45 * height) * s
    return {"pixel_size": s, "x_left": cx - 0.5 * width * s, "y_bottom": cy - 0.5 * height * s,
            "width": width, "height": height, "focal_point": [cx, cy],
            "specimen_columns": [0, int(0.82 * width)],
            "specimen_rows": [int(0.10 * height), height]}


def _height(spec, width):
    x0, x1, y0, y1 = spec["bounds"]
    aspect = (y1 - y0) / max(x1 - x0, 1e-30)
    return int(min(max(round(width * 0.80 * aspect / 0.86), 0.4 * width), 1.2 * width))


def _save(view, path, width, height, frame):
    tmp = os.path.join(os.path.dirname(path), "." + os.path.basename(path)[:-4] + ".tmp.png")
    pvs.SaveScreenshot(tmp, view, ImageResolution=[width, height], TransparentBackground=0)
    os.replace(tmp, path)
    with open(tmp[:-4] + ".json", "w") as f:
        json.dump(frame, f, indent=1)
    os.replace(tmp[:-4] + ".json", path[:-4] + ".json")
    print("wrote", path)
    sys.stdout.flush()


def show_file(spec, out, times_wanted, width):
    reader = pvs.Xdmf3ReaderT(FileName=[os.path.join(HERE, spec["file"])])
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues or []) if spec["series"] else []
    if isinstance(times, float):
        times = [times]
    if not times:
        steps = [(None, None)]
    elif times_wanted == "last":
        steps = [(None, times[-1])]
    elif times_wanted == "all":
        steps = list(enumerate(times))
    else:
        t = float(times_wanted)
        steps = [(None, min(times, key=lambda v: abs(v - t)))]
    src = reader
    if spec["warp"]:
        src = pvs.WarpByVector(Input=reader)
        src.Vectors = ["POINTS", spec["warp"]]
        src.ScaleFactor = spec["warp_scale"]
    height = _height(spec, width)
    frame = _frame(spec, width, height)
    stem = os.path.splitext(spec["file"])[0]
    warp_note = (f", displacement x {spec['warp_scale']:g}" if spec["warp"]
                 and spec["warp_scale"] != 1 else "")
    for picture in spec["pictures"]:
        view = _new_view(width, height)
        pvs.SetActiveView(view)
        if picture == "stress":
            shown = _stress_calc(src, spec["stress"])
        elif picture == "displacement":
            shown = pvs.Calculator(Input=src)
            _set(shown, AttributeType="Point Data")
            shown.ResultArrayName = "displacement_mm"
            shown.Function = f"mag({spec['warp']})*1e3"
        else:
            shown = src
        d = pvs.Show(shown, view)
        _flat(d)
        if picture == "state":
            pvs.ColorBy(d, ("CELLS", "state"))
            lut = _state_lut()
            d.LookupTable = lut
            _bar(lut, view, "cluster state")
            what = "cluster state"
        elif picture == "stress":
            assoc = spec["stress"]["center"]
            pvs.ColorBy(d, (assoc, "max_principal_stress_MPa"))
            lut = pvs.GetColorTransferFunction("max_principal_stress_MPa")
            lut.ApplyPreset("Cool to Warm", True)
            _bar(lut, view, "max principal stress [MPa]")
            what = "max principal stress"
        else:
            pvs.ColorBy(d, ("POINTS", "displacement_mm"))
            lut = pvs.GetColorTransferFunction("displacement_mm")
            lut.ApplyPreset("Viridis (matplotlib)", True)
            _bar(lut, view, "displacement [mm]")
            what = "displacement magnitude"
        if spec["crack"]:
            glyph = _crack(src)
            g = pvs.Show(glyph, view)
            g.ColorArrayName = ["POINTS", ""]
            g.AmbientColor = [0.0, 0.0, 0.0]
            g.DiffuseColor = [0.0, 0.0, 0.0]
            _flat(g)
            g.LineWidth = 3.0
        title = pvs.Text()
        tdisp = pvs.Show(title, view)
        _set(tdisp, WindowLocation="Upper Center", FontSize=20, Color=[0, 0, 0])
        view.CameraPosition = [frame["focal_point"][0], frame["focal_point"][1], 1.0]
        view.CameraFocalPoint = [frame["focal_point"][0], frame["focal_point"][1], 0.0]
        view.CameraViewUp = [0.0, 1.0, 0.0]
        view.CameraParallelScale = 0.5 * height * frame["pixel_size"]
        for k, t in steps:
            if t is not None:
                view.ViewTime = t
            shown.UpdatePipeline(t) if t is not None else shown.UpdatePipeline()
            if picture in ("stress", "displacement"):
                name = "max_principal_stress_MPa" if picture == "stress" else "displacement_mm"
                info = (shown.CellData if picture == "stress" and
                        spec["stress"]["center"] == "CELLS" else shown.PointData)[name]
                lo, hi = info.GetRange()
                if picture == "stress":
                    m = max(abs(lo), abs(hi), 1e-12)
                    lut.RescaleTransferFunction(-m, m)
                else:
                    lut.RescaleTransferFunction(0.0, max(hi, 1e-12))
            label, factor, unit = spec.get("clock", ["t", 1e3, "ms"])
            when = "" if t is None else f", {label} = {t * factor:.4g} {unit}".rstrip()
            title.Text = f"{SPEC['title']}: {stem}, {what}{when}{warp_note}"
            pvs.Render(view)
            suffix = "" if k is None else f"_{k:04d}"
            png = os.path.join(out, f"{stem}_{picture}{suffix}.png")
            _save(view, png, width, height, {**frame, "time": t, "file": spec["file"],
                                             "picture": picture,
                                             "warp": spec["warp"],
                                             "warp_scale": spec["warp_scale"]})
        pvs.Delete(title)
        pvs.Delete(view)


def main(argv):
    # The camera is set from SPEC's frame: no automatic reset at a view's first render.
    pvs._DisableFirstRenderCameraReset()
    ap = argparse.ArgumentParser(description="Render the mdemfx views of this folder.")
    ap.add_argument("--time", default="last", help="last (default), all, or a time [s]")
    ap.add_argument("--out", default=HERE, help="folder for the PNGs (default: this one)")
    ap.add_argument("--width", type=int, default=1600, help="picture width [pixels]")
    a = ap.parse_args(argv)
    if a.time not in ("last", "all"):
        try:
            float(a.time)
        except ValueError:
            print(f"view.py: --time must be last, all or a number, not {a.time!r}",
                  file=sys.stderr)
            return 2
    os.makedirs(a.out, exist_ok=True)
    for spec in SPEC["files"]:
        show_file(spec, os.path.abspath(a.out), a.time, a.width)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
'''
