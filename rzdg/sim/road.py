"""Road geometry (a chain of straights and circular arcs) and its painted surface.

The road lives on the ground plane z = 0 of the scene's ENU frame. A point is addressed by
(s, d): arc length along the centre line and lateral offset, positive to the left. Germany drives
on the right, so the ego's lanes are d in [-n_right * w, 0] and oncoming lanes d in [0, n_left * w].
Before s = 0 and after the last piece the road continues straight without end.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rzdg.sim.materials import hash01

ASPHALT, MARKING, SIDEWALK, GRASS = range(4)
_COLOURS = np.array([(88, 88, 92), (228, 228, 222), (150, 147, 142), (80, 118, 52)], np.float32)
_REFL = np.array([0.10, 0.60, 0.22, 0.30], np.float32)
_JITTER = np.array([0.12, 0.06, 0.12, 0.35], np.float32)


@dataclass(frozen=True)
class LaneSpec:
    kind: str            # 'town', 'rural' or 'motorway'
    n_right: int         # lanes in the ego's direction
    n_left: int          # oncoming lanes
    lane_width_m: float
    line_width_m: float = 0.15
    dash_m: float = 3.0  # German Leitlinie: 3 m / 6 m in towns, 6 m / 12 m outside
    gap_m: float = 6.0
    shoulder_m: float = 0.5
    sidewalk_m: float = 0.0

    @property
    def d_min(self) -> float:
        return -self.n_right * self.lane_width_m

    @property
    def d_max(self) -> float:
        return self.n_left * self.lane_width_m

    def lane_centre(self, lane: int) -> float:
        """Centre offset of ego-direction lane ``lane`` (0 = next to the centre line)."""
        return -(lane + 0.5) * self.lane_width_m


class Road:
    """Centre line through ``start_xy`` at s = 0 with ENU yaw ``start_yaw_rad``, then ``pieces``
    ``(length_m, curvature_1pm)`` (positive curvature turns left)."""

    def __init__(self, start_xy, start_yaw_rad: float, pieces, lanes: LaneSpec):
        self.lanes = lanes
        # piece 0: the straight before s = 0; then the given pieces; then a final straight
        self.s0 = np.zeros(1)
        self.kappa = np.zeros(1)
        self.p0 = np.asarray(start_xy, np.float64).reshape(1, 2)
        self.yaw0 = np.array([start_yaw_rad], np.float64)
        s, xy, yaw = 0.0, self.p0[0], float(start_yaw_rad)
        for length, curv in list(pieces) + [(np.inf, 0.0)]:
            self.s0 = np.append(self.s0, s)
            self.kappa = np.append(self.kappa, float(curv))
            self.p0 = np.vstack([self.p0, xy])
            self.yaw0 = np.append(self.yaw0, yaw)
            if np.isfinite(length):
                s += float(length)
                end_xy, end_yaw = self.centre_pose(np.array([s]))
                xy, yaw = end_xy[0], float(end_yaw[0])

    # ---------------------------------------------------------------- centre line
    def _piece(self, s):
        return np.clip(np.searchsorted(self.s0, s, side='right') - 1, 0, len(self.s0) - 1)

    def centre_pose(self, s):
        """Arc length (N,) -> centre-line point (N, 2) and ENU yaw (N,)."""
        s = np.asarray(s, np.float64)
        k = self._piece(s)
        ds, kap, yaw0, p0 = s - self.s0[k], self.kappa[k], self.yaw0[k], self.p0[k]
        yaw = yaw0 + kap * ds
        straight = np.abs(kap) < 1e-12
        safe = np.where(straight, 1.0, kap)
        dx = np.where(straight, ds * np.cos(yaw0), (np.sin(yaw) - np.sin(yaw0)) / safe)
        dy = np.where(straight, ds * np.sin(yaw0), (np.cos(yaw0) - np.cos(yaw)) / safe)
        return p0 + np.stack([dx, dy], axis=-1), yaw

    def point(self, s, d):
        """(s, d) -> ENU xy (N, 2) and the road's yaw there."""
        xy, yaw = self.centre_pose(s)
        d = np.asarray(d, np.float64)
        return xy + d[..., None] * np.stack([-np.sin(yaw), np.cos(yaw)], axis=-1), yaw

    def to_sd(self, x, y):
        """ENU x, y (N,) -> (s, d). Exact within a piece's wedge, i.e. anywhere near the road."""
        x, y = np.asarray(x), np.asarray(y)
        k = np.zeros(x.shape, np.int8)
        for j in range(1, len(self.s0)):
            c, sn = np.cos(self.yaw0[j]), np.sin(self.yaw0[j])
            k += ((x - self.p0[j, 0]) * c + (y - self.p0[j, 1]) * sn >= 0.0)
        s, d = np.empty(x.shape, x.dtype), np.empty(x.shape, x.dtype)
        for j in range(len(self.s0)):
            sel = np.flatnonzero(k == j)
            if not len(sel):
                continue
            rx, ry = x[sel] - self.p0[j, 0], y[sel] - self.p0[j, 1]
            c, sn = np.cos(self.yaw0[j]), np.sin(self.yaw0[j])
            kap = self.kappa[j]
            if abs(kap) < 1e-12:
                s[sel] = self.s0[j] + rx * c + ry * sn
                d[sel] = -rx * sn + ry * c
            else:
                cx, cy = -sn / kap, c / kap                  # circle centre relative to p0
                vx, vy = rx - cx, ry - cy
                ang = np.arctan2(vy, vx) - np.arctan2(-cy, -cx)
                ang = (ang + np.pi) % (2 * np.pi) - np.pi
                s[sel] = self.s0[j] + ang / kap
                d[sel] = 1.0 / kap - np.sign(kap) * np.hypot(vx, vy)
        return s, d

    # ---------------------------------------------------------------- painted surface
    def surface(self, x, y):
        """Ground category, RGB (N, 3) float32 and LiDAR reflectivity (N,) at ENU x, y (N,)."""
        s, d = self.to_sd(x, y)
        ln = self.lanes
        cat = np.full(s.shape, GRASS, np.int8)
        if ln.sidewalk_m > 0:
            cat[(d >= ln.d_min - ln.shoulder_m - ln.sidewalk_m)
                & (d <= ln.d_max + ln.shoulder_m + ln.sidewalk_m)] = SIDEWALK
        cat[(d >= ln.d_min - ln.shoulder_m) & (d <= ln.d_max + ln.shoulder_m)] = ASPHALT
        half = ln.line_width_m / 2
        lines = [(ln.d_min + half, False), (ln.d_max - half, False)]
        lines += [(-i * ln.lane_width_m, True) for i in range(1, ln.n_right)]
        lines += [(i * ln.lane_width_m, True) for i in range(1, ln.n_left)]
        if ln.n_left:
            lines.append((0.0, ln.kind != 'town'))
        near = np.abs(d) <= max(abs(ln.d_min), ln.d_max) + half
        idx = np.flatnonzero(near)
        dn, sn = d[idx], s[idx]
        dashed_on = (sn % (ln.dash_m + ln.gap_m)) < ln.dash_m
        marked = np.zeros(len(idx), bool)
        for centre, dashed in lines:
            on = np.abs(dn - centre) <= half
            marked |= (on & dashed_on) if dashed else on
        cat[idx[marked]] = MARKING
        colour = _COLOURS[cat]
        jitter = hash01(11, np.floor(x * 2.0).astype(np.int64), np.floor(y * 2.0).astype(np.int64))
        colour *= (1.0 + _JITTER[cat] * (jitter.astype(np.float32) - 0.5))[:, None]
        return cat, colour, _REFL[cat]
