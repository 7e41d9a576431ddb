"""Object shapes (unions of upright boxes) and the scene's table of box parts.

Every object has a yaw-only pose and is a union of upright boxes ("parts") in its own frame
(x along its length, y across, z up, origin at the bottom centre of its 3D box). The 3D ground-truth
box is the tight bounding box of the parts, so every LiDAR return on the object lies in it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rzdg.format import CLASSES
from rzdg.sim import materials as mat

TARGET_CLASSES = CLASSES    # the labelled ones; distractors have other names


@dataclass
class SimObject:
    """One placed object; ``box`` is (x, y, z_bottom, l, w, h, yaw) in the scene's ENU frame."""

    cls: str                      # 'road_beacon', 'barrier' or a distractor kind ('car', ...)
    box: np.ndarray
    parts: list = field(default_factory=list)   # (centre_local (3,), size (3,), Appearance)
    object_id: int = -1           # geo_gt id for targets, -1 for distractors

    @property
    def is_target(self) -> bool:
        return self.cls in TARGET_CLASSES


def make_object(cls, parts, x, y, yaw_rad, object_id=-1) -> SimObject:
    """Place a shape: recentre its parts on their bounding box so the box is tight."""
    centres = np.array([p[0] for p in parts], dtype=np.float64)
    sizes = np.array([p[1] for p in parts], dtype=np.float64)
    lo, hi = (centres - sizes / 2).min(0), (centres + sizes / 2).max(0)
    shift = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])
    parts = [(c - shift, s, a) for c, s, a in zip(centres, sizes, [p[2] for p in parts])]
    size = hi - lo
    box = np.array([x, y, 0.0, size[0], size[1], size[2], yaw_rad], dtype=np.float64)
    return SimObject(cls, box, parts, object_id)


# ---------------------------------------------------------------- shapes (object frame)
def beacon_shape(rng):
    """Road beacon (Leitbake): 0.25 m wide, 1 m tall striped panel on a foot; some carry a lamp."""
    parts = [((0, 0, 0.55), (0.25, 0.05, 0.9), mat.BEACON_PANEL),
             ((0, 0, 0.05), (0.30, 0.36, 0.10), mat.BEACON_FOOT)]
    if rng.random() < 0.3:
        parts.append(((0, 0, 1.07), (0.16, 0.08, 0.14), mat.Appearance(
            mat.SOLID, (240, 200, 30), (240, 200, 30), 0.7, 0.7)))
    return parts


def car_shape(rng):
    length, width = rng.uniform(4.0, 4.9), rng.uniform(1.75, 1.9)
    paint = mat.car_paint(rng)
    tyre = mat.Appearance(mat.SOLID, (20, 20, 20), (20, 20, 20), 0.05, 0.05)
    parts = [((0, 0, 0.6), (length, width, 0.75), paint),
             ((-0.1 * length, 0, 1.2), (0.5 * length, width - 0.12, 0.5), mat.GLASS)]
    for sx in (-0.32 * length, 0.32 * length):
        for sy in (-(width / 2 - 0.12), width / 2 - 0.12):
            parts.append(((sx, sy, 0.32), (0.64, 0.24, 0.64), tyre))
    return parts


def street_light_shape(rng, arm_side=1.0):
    height = rng.uniform(6.0, 9.0)
    return [((0, 0, height / 2), (0.18, 0.18, height), mat.POLE),
            ((0, arm_side * 0.9, height - 0.1), (0.12, 1.8, 0.12), mat.POLE)]


def delineator_shape(rng):
    return [((0, 0, 0.5), (0.12, 0.10, 1.0), mat.DELINEATOR)]


def sign_shape(rng):
    return [((0, 0, 1.1), (0.06, 0.06, 2.2), mat.POLE),
            ((0, 0, 2.6), (0.04, 0.9, 0.8), mat.sign_face(rng))]


def tree_shape(rng):
    trunk_h, crown = rng.uniform(1.8, 3.0), rng.uniform(2.5, 5.0)
    return [((0, 0, trunk_h / 2), (0.3, 0.3, trunk_h), mat.TRUNK),
            ((0, 0, trunk_h + crown * 0.45), (crown, crown, crown * 0.9), mat.foliage(rng))]


def bush_shape(rng):
    return [((0, 0, 0.5), (rng.uniform(1, 4), rng.uniform(0.8, 1.8), rng.uniform(0.6, 1.6)),
             mat.foliage(rng))]


def building_shape(rng):
    return [((0, 0, 0), (rng.uniform(8, 30), rng.uniform(8, 15), rng.uniform(4, 15)),
             mat.facade(rng))]


# ---------------------------------------------------------------- all parts of a scene as arrays
class PartTable:
    """Upright boxes of all objects in ENU: centre (P, 3), half size (P, 3), yaw (P,), owner."""

    def __init__(self, objects: list[SimObject]):
        centres, halves, yaws, owners, apps = [], [], [], [], []
        for index, obj in enumerate(objects):
            x, y, z0, yaw = obj.box[0], obj.box[1], obj.box[2], obj.box[6]
            c, s = np.cos(yaw), np.sin(yaw)
            for centre, size, app in obj.parts:
                centre = np.asarray(centre, np.float64)
                size = np.asarray(size, np.float64)
                centres.append([x + c * centre[0] - s * centre[1],
                                y + s * centre[0] + c * centre[1], z0 + centre[2]])
                halves.append(size / 2)
                yaws.append(yaw)
                owners.append(index)
                apps.append(app)
        self.centre = np.array(centres, np.float64).reshape(-1, 3)
        self.half = np.array(halves, np.float64).reshape(-1, 3)
        self.yaw = np.array(yaws, np.float64)
        self.owner = np.array(owners, np.int64)
        self.appearance = apps
        self.radius = np.linalg.norm(self.half, axis=1)
        self.corners = box_corners(self.centre, self.half, self.yaw)

    def __len__(self):
        return len(self.yaw)

    def contains(self, points, margin_m=0.0) -> np.ndarray:
        """(N, 3) ENU points -> (N,) index of a part containing the point, -1 if none."""
        out = np.full(len(points), -1, np.int64)
        for index in range(len(self)):
            rel = points - self.centre[index]
            c, s = np.cos(self.yaw[index]), np.sin(self.yaw[index])
            lx, ly = rel[:, 0] * c + rel[:, 1] * s, -rel[:, 0] * s + rel[:, 1] * c
            inside = ((np.abs(lx) <= self.half[index, 0] + margin_m)
                      & (np.abs(ly) <= self.half[index, 1] + margin_m)
                      & (np.abs(rel[:, 2]) <= self.half[index, 2] + margin_m))
            out[inside & (out < 0)] = index
        return out


def box_corners(centre, half, yaw) -> np.ndarray:
    """Upright boxes (centre (N, 3), half size (N, 3), yaw (N,)) -> (N, 8, 3) corners."""
    signs = np.array([[sx, sy, sz] for sz in (-1, 1) for sx, sy in
                      ((1, 1), (1, -1), (-1, -1), (-1, 1))], np.float64)
    local = signs[None] * half[:, None, :]
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    x = local[..., 0] * c - local[..., 1] * s
    y = local[..., 0] * s + local[..., 1] * c
    return np.stack([x, y, local[..., 2]], axis=-1) + centre[:, None, :]


BOX_EDGES = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4],
                      [0, 4], [1, 5], [2, 6], [3, 7]])
