"""Colours and Rerun column builders the recording's series share (no physics here)."""

from __future__ import annotations

import numpy as np

from c3bf_mj.geometry import circle_polygon

OBSTACLE_RGBA = (217, 51, 51, 220)
SAFE_RGBA = (40, 170, 80, 255)
UNSAFE_RGBA = (230, 40, 40, 255)
CIRCLE_RGBA = (240, 150, 30, 255)
SENSING_RGBA = (150, 150, 150, 140)
ARROW_RGBA = (150, 60, 200, 255)
FOOTPRINT_RGBA = (235, 235, 235, 255)
PATH_RGBA = (120, 120, 120, 255)
TRAIL_RGBA = (40, 90, 200, 255)
ESTIMATE_RGBA = (0, 175, 215, 255)  # tracker estimates: centre, velocity, 2 sigma circle
SIGMA_RGBA = (0, 175, 215, 170)
REFERENCE_RGB = (150, 150, 150)  # the u_ref series
SERIES = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75)]
CIRCLE_N = 48  # segments of drawn circles
UNIT_CIRCLE = circle_polygon(1.0, CIRCLE_N)


def part(name: str) -> str:
    """``name`` escaped as one entity-path part."""
    import rerun as rr

    return rr.escape_entity_path_part(str(name))


def series_color(i: int) -> tuple[int, int, int]:
    return SERIES[i % len(SERIES)]


def closed(strips: np.ndarray) -> np.ndarray:
    """Strips (S, P, 2) with their first point repeated at the end."""
    return np.concatenate([strips, strips[:, :1]], axis=1)


def planar_pose(xy: np.ndarray, yaw: np.ndarray):
    """Transform3D columns (N rows) of planar poses: translation (x, y, 0), rotation yaw about z."""
    import rerun as rr

    z = np.zeros(len(yaw))
    return rr.Transform3D.columns(translation=np.c_[xy, z], quaternion=np.c_[z, z, np.sin(yaw / 2), np.cos(yaw / 2)])


def strips_from(points: np.ndarray, lengths: np.ndarray):
    """Flat points (P, 2) cut into strips of ``lengths`` -> Arrow list<vec2> array."""
    import pyarrow as pa
    import rerun as rr

    dtype = rr.components.LineStrip2DBatch._ARROW_DATATYPE
    offsets = np.zeros(len(lengths) + 1, dtype=np.int32)
    np.cumsum(lengths, out=offsets[1:])
    flat = pa.array(np.ascontiguousarray(points, dtype=np.float32).reshape(-1), type=pa.float32())
    inner = pa.FixedSizeListArray.from_arrays(flat, type=dtype.value_type)
    return pa.ListArray.from_arrays(pa.array(offsets, type=pa.int32()), inner, type=dtype)


def rings(centres: np.ndarray, radii: np.ndarray):
    """LineStrips2D columns: one closed circle of radius (N,) about each centre (N, 2)."""
    import rerun as rr

    ring = closed(centres[:, None, :] + radii[:, None, None] * UNIT_CIRCLE[None])
    return rr.LineStrips2D.columns(strips=strips_from(ring.reshape(-1, 2), np.full(len(centres), ring.shape[1])))


def tangent_edges(apex: np.ndarray, c: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cone's edges [T1', apex, T2'] (N, 3, 2), a little past the tangent points, for
    apexes (N, 2), centres (N, 2) and radii (N,); and whether the apex is outside the circle (N,)."""
    p = c - apex
    dist = np.linalg.norm(p, axis=1)
    axis = np.arctan2(p[:, 1], p[:, 0])
    phi = np.arcsin(np.clip(r / np.maximum(dist, 1e-12), 0.0, 1.0))
    reach = np.sqrt(np.maximum(dist**2 - r**2, 0.0)) + r
    e1 = np.stack([np.cos(axis + phi), np.sin(axis + phi)], axis=1)
    e2 = np.stack([np.cos(axis - phi), np.sin(axis - phi)], axis=1)
    return np.stack([apex + reach[:, None] * e1, apex, apex + reach[:, None] * e2], axis=1), dist > r


def cone_strips(edges: np.ndarray, outside: np.ndarray, c: np.ndarray, r: np.ndarray, sensed: np.ndarray,
                h: np.ndarray):
    """LineStrips2D columns of one obstacle's cones over N ticks: per sensed tick the edges
    (N, 3, 2) when the apex is ``outside`` the circle (green if h >= 0, else red), then the
    circle of radius r (N,) about c (N, 2); no strips on ticks it is not sensed."""
    import rerun as rr

    outside = sensed & outside
    S = np.flatnonzero(sensed)
    circle = closed(c[S, None, :] + r[S, None, None] * UNIT_CIRCLE[None])  # (s, N + 1, 2)
    o = outside[S]
    ne, nc = edges.shape[1], circle.shape[1]
    pts = np.concatenate([edges[S], circle], axis=1)  # (s, ne + nc, 2)
    keep = np.ones((len(S), ne + nc), dtype=bool)
    keep[:, :ne] = o[:, None]
    lens = np.stack([np.where(o, ne, 0), np.full(len(S), nc)], axis=1).reshape(-1)
    cols = np.empty((len(S), 2, 4), dtype=np.uint8)
    cols[:, 0] = np.where((h[S] >= 0)[:, None], SAFE_RGBA, UNSAFE_RGBA)
    cols[:, 1] = CIRCLE_RGBA
    strips = strips_from(pts[keep], lens[lens > 0])
    colors = cols.reshape(-1, 4)[lens > 0]
    counts = outside.astype(int) + sensed.astype(int)
    return rr.LineStrips2D.columns(strips=strips, colors=colors).partition(counts)


def arrows_where(origins: np.ndarray, vectors: np.ndarray, mask: np.ndarray, rgba):
    """Arrows2D columns over N rows: one arrow on rows where ``mask`` (N,), none elsewhere."""
    import rerun as rr

    m = mask.astype(int)
    return rr.Arrows2D.columns(origins=origins[mask], vectors=vectors[mask],
                               colors=np.tile(rgba, (int(m.sum()), 1)).astype(np.uint8)).partition(m)


def flat_mesh(verts: np.ndarray, faces: np.ndarray, rgba):
    """Mesh3D with one normal per face (flat shading)."""
    import rerun as rr

    tri = verts[faces]  # (F, 3, 3)
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
    return rr.Mesh3D(vertex_positions=tri.reshape(-1, 3), triangle_indices=np.arange(tri.shape[0] * 3).reshape(-1, 3),
                     vertex_normals=np.repeat(nrm, 3, axis=0), albedo_factor=rgba)


def prism(outline: np.ndarray, height: float, rgba):
    """Closed convex prism over a CCW polygon (P, 2), from z = 0 to height."""
    p = len(outline)
    verts = np.vstack([np.c_[outline, np.zeros(p)], np.c_[outline, np.full(p, height)]])
    i = np.arange(p)
    j = (i + 1) % p
    sides = np.concatenate([np.c_[i, j, j + p], np.c_[i, j + p, i + p]])
    bottom = np.c_[np.zeros(p - 2, int), np.arange(2, p), np.arange(1, p - 1)]
    top = np.c_[np.full(p - 2, p), np.arange(1, p - 1) + p, np.arange(2, p) + p]
    return flat_mesh(verts, np.concatenate([sides, bottom, top]), rgba)
