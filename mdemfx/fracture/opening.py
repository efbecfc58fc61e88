"""The opening of a crack from the displacement field beside it, and its traction-free part.

A cohesive crack is traction free where its opening w has passed the critical opening
``w_c = 2 G_f / f_t`` of linear softening (Hillerborg). A smeared or tracked crack in MDEM
holds its opening inside the clusters it crosses, so which clusters have turned discrete
depends on how the opening shares out among them (on a lattice column every second cluster
takes it), while the opening across the crack does not. This module measures that opening
the way a cohesive crack is measured: the displacement jump between two points on either
side of the crack line, at a distance ``offset`` from it, outside the cracked clusters
(the elastic stretch of the ``2 × offset`` between them is part of it; beside a
traction-free crack the bulk is unloaded and it is small).
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["locate", "sample_displacement", "crack_opening", "traction_free_extent"]


def locate(points: np.ndarray, triangles: np.ndarray, xy: np.ndarray,
           candidates: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """The triangle that holds each point, and the point's barycentric coordinates in it.

    Args:
        points: (n, 2) node coordinates [m].
        triangles: (nc, 3) node indices.
        xy: (m, 2) query points [m].
        candidates: triangles tried per point, nearest centroids first.

    Returns:
        (m,) triangle index (−1 where no triangle holds the point) and (m, 3) barycentric
        coordinates (of the nearest candidate where none holds it).
    """
    from scipy.spatial import cKDTree

    P = np.asarray(points, float)
    T = np.asarray(triangles)
    Q = np.atleast_2d(np.asarray(xy, float))
    if Q.ndim != 2 or Q.shape[1] != 2 or not np.all(np.isfinite(Q)):
        raise InputError(f"locate: points must be finite (m, 2), got shape {Q.shape}")
    k = int(min(candidates, T.shape[0]))
    _, near = cKDTree(P[T].mean(axis=1)).query(Q, k=k)
    near = near.reshape(Q.shape[0], k)
    a, b, c = P[T[near, 0]], P[T[near, 1]], P[T[near, 2]]        # (m, k, 2)
    det = (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) \
        - (c[..., 0] - a[..., 0]) * (b[..., 1] - a[..., 1])
    dx, dy = Q[:, None, 0] - a[..., 0], Q[:, None, 1] - a[..., 1]
    l1 = (dx * (c[..., 1] - a[..., 1]) - dy * (c[..., 0] - a[..., 0])) / det
    l2 = ((b[..., 0] - a[..., 0]) * dy - (b[..., 1] - a[..., 1]) * dx) / det
    lam = np.stack([1.0 - l1 - l2, l1, l2], axis=-1)             # (m, k, 3)
    worst = lam.min(axis=-1)                                     # ≥ 0 inside
    j = np.argmax(worst, axis=1)
    rows = np.arange(Q.shape[0])
    cell = np.where(worst[rows, j] >= -1e-12, near[rows, j], -1)
    return cell, lam[rows, j]


def sample_displacement(points: np.ndarray, triangles: np.ndarray, u: np.ndarray,
                        xy: np.ndarray) -> np.ndarray:
    """The P1 interpolation of the nodal displacement ``u`` (n, 2) [m] at the points ``xy``
    (m, 2) [m]; NaN rows where no triangle holds a point."""
    cell, lam = locate(points, triangles, xy)
    U = np.asarray(u, float)[np.asarray(triangles)[np.maximum(cell, 0)]]   # (m, 3, 2)
    out = np.einsum("mi,mij->mj", lam, U)
    out[cell < 0] = np.nan
    return out


def crack_opening(points: np.ndarray, triangles: np.ndarray, u: np.ndarray, path: np.ndarray,
                  offset: float, spacing: float) -> dict[str, np.ndarray]:
    """Opening and slip of a crack along its line, from the displacement field beside it.

    At stations every ``spacing`` of arc length along ``path``, the jump
    ``[u] = u(x + offset n) − u(x − offset n)`` with ``n`` the path's unit normal there
    (left of the direction of travel, +90°); opening ``w = [u]·n``, slip ``[u]·t``.

    Args:
        points, triangles: the mesh (as :func:`locate`).
        u: (n, 2) nodal displacements [m] (``sim.displacement``).
        path: (k, 2) the crack line, k ≥ 2 points in order [m].
        offset: distance of the two sample points from the line [m] (> 0; beyond the
            clusters the crack crosses, e.g. twice their size).
        spacing: arc length between stations [m] (> 0).

    Returns:
        ``s`` (arc length from the path's first point) [m], ``xy`` (stations) [m],
        ``opening`` and ``slip`` [m] (NaN where a sample point falls outside the mesh).

    Raises:
        InputError: a path with fewer than 2 distinct points, offset or spacing not > 0.
    """
    X = np.asarray(path, float)
    if X.ndim != 2 or X.shape[1] != 2 or X.shape[0] < 2 or not np.all(np.isfinite(X)):
        raise InputError(f"crack_opening: path must be finite (k >= 2, 2), got shape {X.shape}")
    if not (offset > 0 and spacing > 0):
        raise InputError(f"crack_opening: offset and spacing must be > 0, got {offset}, {spacing}")
    seg = np.diff(X, axis=0)
    L = np.hypot(seg[:, 0], seg[:, 1])
    keep = L > 0
    if not keep.any():
        raise InputError("crack_opening: the path has no length")
    seg, L = seg[keep], L[keep]
    X = np.vstack([X[:1], X[1:][keep]])
    s_node = np.concatenate([[0.0], np.cumsum(L)])
    s = np.arange(0.0, s_node[-1] + 1e-12 * s_node[-1], spacing)
    i = np.clip(np.searchsorted(s_node, s, side="right") - 1, 0, len(L) - 1)
    t = seg[i] / L[i, None]
    xy = X[i] + t * (s - s_node[i])[:, None]
    n = np.stack([-t[:, 1], t[:, 0]], axis=1)
    up = sample_displacement(points, triangles, u, xy + offset * n)
    um = sample_displacement(points, triangles, u, xy - offset * n)
    jump = up - um
    return {"s": s, "xy": xy, "opening": np.einsum("ij,ij->i", jump, n),
            "slip": np.einsum("ij,ij->i", jump, t)}


def traction_free_extent(s: np.ndarray, opening: np.ndarray, w_c: float) -> float:
    """Length of the crack from its first station on over which the opening stays ≥ ``w_c``
    [m]: the traction-free part of a linear-softening cohesive crack. The crossing is
    interpolated linearly between the last station at or past ``w_c`` and the next; 0 when
    the first station is below it.

    Args:
        s: (m,) arc length of the stations, increasing [m].
        opening: (m,) opening there [m] (NaN counts as below ``w_c``).
        w_c: critical opening [m], > 0.
    """
    s = np.asarray(s, float)
    w = np.nan_to_num(np.asarray(opening, float), nan=-np.inf)
    if s.shape != w.shape or s.ndim != 1 or s.size == 0:
        raise InputError(f"traction_free_extent: s and opening must be equal 1-D arrays, got "
                         f"{s.shape} and {w.shape}")
    if not (w_c > 0):
        raise InputError(f"traction_free_extent: w_c must be > 0, got {w_c}")
    below = np.flatnonzero(w < w_c)
    if below.size == 0:
        return float(s[-1] - s[0])
    j = int(below[0])
    if j == 0:
        return 0.0
    w0, w1 = w[j - 1], w[j]
    f = (w0 - w_c) / (w0 - w1) if np.isfinite(w1) and w0 > w1 else 0.0
    return float(s[j - 1] + f * (s[j] - s[j - 1]) - s[0])
