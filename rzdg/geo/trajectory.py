"""Positions relative to the ego trajectory, in metres of a local ENU frame: distance along it
(``along_m``, extended straight past both ends) and signed offset across it (``cross_m``, left
of the direction of travel positive), and the compass heading of travel there.

Orders a zone's devices in the direction of travel (WZDx geometry) and gives the lateral offsets
lane inference reads.
"""
from __future__ import annotations

import numpy as np

from rzdg.structures.frames import enu_yaw_rad_to_compass_deg

#: WZDx direction per quadrant of the compass heading of travel (centred on N, E, S, W)
COMPASS_DIRECTIONS = ('northbound', 'eastbound', 'southbound', 'westbound')


def distinct_vertices(traj_xy) -> np.ndarray:
    """The (M, 2) trajectory without repeated consecutive positions (a standing ego); raises
    when fewer than two are left, as no direction of travel is defined then."""
    xy = np.asarray(traj_xy, dtype=np.float64).reshape(-1, 2)
    if len(xy):
        keep = np.r_[True, np.any(np.diff(xy, axis=0) != 0.0, axis=1)]
        xy = xy[keep]
    if len(xy) < 2:
        raise ValueError('the ego trajectory has fewer than two distinct positions: no '
                         'direction of travel')
    return xy


def along_cross_m(traj_xy, points_xy) -> tuple[np.ndarray, np.ndarray]:
    """(N, 2) points -> distance along the (M, 2) trajectory polyline and signed offset across
    it (left positive), both in metres; points before its start or past its end are measured on
    its first / last segment extended."""
    verts = distinct_vertices(traj_xy)
    pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
    start, seg = verts[:-1], np.diff(verts, axis=0)                     # (S, 2)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.r_[0.0, np.cumsum(seg_len)[:-1]]
    rel = pts[:, None, :] - start[None, :, :]                            # (N, S, 2)
    t = np.einsum('nsk,sk->ns', rel, seg) / seg_len ** 2
    low = np.zeros(len(seg))
    high = np.ones(len(seg))
    low[0], high[-1] = -np.inf, np.inf                                   # extend the ends
    t = np.clip(t, low, high)
    foot = start[None] + t[..., None] * seg[None]
    nearest = np.argmin(np.sum((pts[:, None, :] - foot) ** 2, axis=2), axis=1)
    rows = np.arange(len(pts))
    along = cum[nearest] + t[rows, nearest] * seg_len[nearest]
    d = seg[nearest] / seg_len[nearest, None]
    r = rel[rows, nearest]
    cross = d[:, 0] * r[:, 1] - d[:, 1] * r[:, 0]
    return along, cross


def heading_deg(traj_xy, along_m: float) -> float:
    """Compass heading of travel (0 = North, clockwise, degrees in [0, 360)) of the trajectory
    segment at distance ``along_m`` (clamped to the trajectory)."""
    verts = distinct_vertices(traj_xy)
    seg = np.diff(verts, axis=0)
    ends = np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))
    k = min(int(np.searchsorted(ends, along_m)), len(seg) - 1)
    return float(enu_yaw_rad_to_compass_deg(np.arctan2(seg[k, 1], seg[k, 0])))


def compass_direction(heading: float) -> str:
    """Compass heading (degrees) -> ``northbound`` / ``eastbound`` / ``southbound`` /
    ``westbound``, each the 90 degrees centred on its axis."""
    return COMPASS_DIRECTIONS[int(((heading + 45.0) % 360.0) // 90.0)]
