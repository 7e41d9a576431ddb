"""Vectorised ray casting of a sensor's ray grid against the ground and the scene's boxes.

A sensor is a regular grid of rays (camera pixels, LiDAR beams x azimuth columns), stored as
(3, H, W) float32 unit directions. Each box part is cast only against the rays of its screen /
range-image rectangle, so a frame costs about (rays) + (rays covered by nearby objects). The
ground is the plane z = 0 of the scene frame. Parts are upright boxes, so only their yaw matters.
"""
from __future__ import annotations

import numpy as np

from rzdg.sim.geometry import BOX_EDGES, PartTable

GROUND, NOTHING = -1, -2


class RayGrid:
    """Unit ray directions ``dirs`` (3, H, W) float32 in the sensor frame."""

    dirs: np.ndarray

    @property
    def shape(self):
        return self.dirs.shape[1:]

    def rects(self, parts: PartTable, sensor_to_world: np.ndarray, max_range_m: float):
        """[(part, r0, r1, c0, c1)] rectangles of rays that may hit each part."""
        raise NotImplementedError


def _slab(o, lx, ly, lz, half):
    """Entry distance of rays (components lx, ly, lz, any shape) from part-local origin ``o``
    into the box [-half, half]; inf where missed or behind."""
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        t_near = t_far = None
        for comp, oc, hc in ((lx, o[0], half[0]), (ly, o[1], half[1]), (lz, o[2], half[2])):
            inv = np.float32(1.0) / comp
            a = inv * np.float32(-hc - oc)
            b = inv * np.float32(hc - oc)
            lo, hi = np.minimum(a, b), np.maximum(a, b)
            t_near = lo if t_near is None else np.maximum(t_near, lo)
            t_far = hi if t_far is None else np.minimum(t_far, hi)
        return np.where((t_near <= t_far) & (t_near > 0), t_near, np.float32(np.inf))


def _rotate_yaw(yaw, dx, dy):
    """ENU direction components -> components in a frame rotated by ``yaw`` about z."""
    c, s = np.float32(np.cos(yaw)), np.float32(np.sin(yaw))
    return c * dx + s * dy, c * dy - s * dx


def cast(grid: RayGrid, parts: PartTable, sensor_to_world: np.ndarray, max_range_m: float,
         own_owners=None):
    """Nearest hit per ray.

    Returns distance (H, W) float32 (inf: no hit), hit id (H, W) (part index, GROUND or
    NOTHING), for the objects in ``own_owners`` the flat ray indices each would cover if alone,
    the rectangles cast, and the ray directions in ENU (3, H, W).
    """
    rot, origin = sensor_to_world[:3, :3], sensor_to_world[:3, 3]
    height, width = grid.shape
    dw = (rot.astype(np.float32) @ grid.dirs.reshape(3, -1)).reshape(3, height, width)
    with np.errstate(divide='ignore'):
        dist = np.where(dw[2] < -1e-7, np.float32(-origin[2]) / dw[2], np.float32(np.inf))
    dist[dist > max_range_m] = np.inf
    hit = np.where(np.isfinite(dist), GROUND, NOTHING).astype(np.int32)
    own = {}
    rects = grid.rects(parts, sensor_to_world, max_range_m)
    for p, r0, r1, c0, c1 in rects:
        yaw = parts.yaw[p]
        rel = origin - parts.centre[p]
        ox, oy = _rotate_yaw(yaw, rel[0], rel[1])
        lx, ly = _rotate_yaw(yaw, dw[0, r0:r1, c0:c1], dw[1, r0:r1, c0:c1])
        t = _slab((ox, oy, rel[2]), lx, ly, dw[2, r0:r1, c0:c1], parts.half[p])
        t[t > max_range_m] = np.inf
        sub = dist[r0:r1, c0:c1]
        win = t < sub
        sub[win] = t[win]
        hit[r0:r1, c0:c1][win] = p
        owner = parts.owner[p]
        if own_owners and owner in own_owners:
            rows, cols = np.nonzero(np.isfinite(t))
            own.setdefault(owner, []).append((rows + r0) * width + cols + c0)
    own = {k: np.unique(np.concatenate(v)) for k, v in own.items()}
    return dist, hit, own, rects, dw


def part_pixels(hit: np.ndarray, rects):
    """(part, flat ray indices) of every part that won at least one ray."""
    width = hit.shape[1]
    by_part = {}
    for p, r0, r1, c0, c1 in rects:
        rows, cols = np.nonzero(hit[r0:r1, c0:c1] == p)
        if len(rows):
            by_part.setdefault(p, []).append((rows + r0) * width + cols + c0)
    for p, chunks in by_part.items():
        yield p, np.concatenate(chunks) if len(chunks) > 1 else chunks[0]


def local_hits(parts: PartTable, p: int, origin, dirs_world, dist):
    """Part-local hit points (N, 3), face axis (N,) and |cos| of incidence (N,) for rays with
    ENU directions (3, N) hitting part ``p`` at ``dist`` (N,)."""
    yaw = parts.yaw[p]
    rel = origin - parts.centre[p]
    ox, oy = _rotate_yaw(yaw, rel[0], rel[1])
    lx, ly = _rotate_yaw(yaw, dirs_world[0], dirs_world[1])
    local_dirs = np.stack([lx, ly, dirs_world[2]], axis=1)
    local = np.array([ox, oy, rel[2]], np.float32) + local_dirs * dist[:, None]
    axis = np.argmax(np.abs(local) / parts.half[p].astype(np.float32), axis=1)
    cos = np.abs(local_dirs[np.arange(len(axis)), axis])
    return local, axis, cos


def normals_world(parts: PartTable, p: int, local, axis):
    """Outward face normals (N, 3) in ENU of part-local surface points."""
    normal = np.zeros(local.shape, np.float32)
    rows = np.arange(len(axis))
    normal[rows, axis] = np.sign(local[rows, axis])
    c, s = np.cos(parts.yaw[p]), np.sin(parts.yaw[p])
    return np.stack([c * normal[:, 0] - s * normal[:, 1], s * normal[:, 0] + c * normal[:, 1],
                     normal[:, 2]], axis=1)


# ---------------------------------------------------------------- camera
class PinholeGrid(RayGrid):
    """Camera rays through pixel centres (integer pixel coordinates, OpenCV convention)."""

    def __init__(self, p0: np.ndarray, width: int, height: int, near_m: float = 0.05):
        self.p0, self.width, self.height, self.near_m = p0, width, height, near_m
        fx, fy, cx, cy = p0[0, 0], p0[1, 1], p0[0, 2], p0[1, 2]
        u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
        dirs = np.stack([(u - cx) / fx, (v - cy) / fy, np.ones_like(u)])
        self.dirs = (dirs / np.linalg.norm(dirs, axis=0, keepdims=True)).astype(np.float32)

    def rects(self, parts, sensor_to_world, max_range_m):
        if not len(parts):
            return []
        world_to_cam = np.linalg.inv(sensor_to_world)
        dist = np.linalg.norm(parts.centre - sensor_to_world[:3, 3], axis=1)
        cand = np.flatnonzero(dist - parts.radius < max_range_m)
        if not len(cand):
            return []
        corners = parts.corners[cand] @ world_to_cam[:3, :3].T + world_to_cam[:3, 3]
        lo, hi, ok = project_extent(corners, self.p0, self.near_m)
        with np.errstate(invalid='ignore'):
            c0 = np.clip(np.floor(lo[:, 0]) - 1, 0, self.width)
            c1 = np.clip(np.ceil(hi[:, 0]) + 2, 0, self.width)
            r0 = np.clip(np.floor(lo[:, 1]) - 1, 0, self.height)
            r1 = np.clip(np.ceil(hi[:, 1]) + 2, 0, self.height)
        keep = ok & (c1 > c0) & (r1 > r0)
        return list(zip(cand[keep].tolist(), r0[keep].astype(int).tolist(),
                        r1[keep].astype(int).tolist(), c0[keep].astype(int).tolist(),
                        c1[keep].astype(int).tolist()))


def project_extent(corners_cam: np.ndarray, p0: np.ndarray, near_m: float):
    """Pixel extent (lo (N, 2), hi (N, 2), any-in-front (N,)) of boxes given by their corners
    (N, 8, 3) in a camera frame: the box edges are clipped at z = near_m, then projected (exact
    for convex boxes)."""
    a, b = corners_cam[:, BOX_EDGES[:, 0]], corners_cam[:, BOX_EDGES[:, 1]]
    za, zb = a[..., 2:3], b[..., 2:3]
    with np.errstate(divide='ignore', invalid='ignore'):
        frac = (near_m - za) / (zb - za)
    crossing = ((za - near_m) * (zb - near_m) < 0)[..., 0]
    cut = a + np.clip(np.nan_to_num(frac), 0, 1) * (b - a)
    pts = np.concatenate([a, b, cut], axis=1)
    valid = np.concatenate([za[..., 0] >= near_m, zb[..., 0] >= near_m, crossing], axis=1)
    z = np.where(valid, pts[..., 2], 1.0)
    uv = (pts @ p0[:, :3].T + p0[:, 3])[..., :2] / np.maximum(z, 1e-9)[..., None]
    lo = np.where(valid[..., None], uv, np.inf).min(axis=1)
    hi = np.where(valid[..., None], uv, -np.inf).max(axis=1)
    return lo, hi, valid.any(axis=1)


# ---------------------------------------------------------------- LiDAR
class SpinningGrid(RayGrid):
    """Spinning LiDAR: rows = beams from the top (uniform elevation), columns = azimuth from
    -pi, counter-clockwise (x forward, y left)."""

    def __init__(self, beams: int, columns: int, vfov_min_deg: float, vfov_max_deg: float):
        self.beams, self.columns = beams, columns
        self.el_max = np.radians(vfov_max_deg)
        self.el_step = (np.radians(vfov_max_deg) - np.radians(vfov_min_deg)) / max(beams - 1, 1)
        self.az_step = 2 * np.pi / columns
        el = self.el_max - np.arange(beams) * self.el_step
        az = -np.pi + (np.arange(columns) + 0.5) * self.az_step
        el, az = np.meshgrid(el, az, indexing='ij')
        self.dirs = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az),
                              np.sin(el)]).astype(np.float32)

    def rects(self, parts, sensor_to_world, max_range_m):
        if not len(parts):
            return []
        origin = sensor_to_world[:3, 3]
        # sensor position in each part's frame -> nearest horizontal distance to its footprint
        rel = origin - parts.centre
        c, s = np.cos(parts.yaw), np.sin(parts.yaw)
        lx, ly = rel[:, 0] * c + rel[:, 1] * s, -rel[:, 0] * s + rel[:, 1] * c
        qx = np.maximum(np.abs(lx) - parts.half[:, 0], 0)
        qy = np.maximum(np.abs(ly) - parts.half[:, 1], 0)
        d_min = np.hypot(qx, qy)
        qz = np.maximum(np.abs(rel[:, 2]) - parts.half[:, 2], 0)
        cand = np.flatnonzero(np.hypot(d_min, qz) < max_range_m)
        if not len(cand):
            return []
        world_to_sensor = np.linalg.inv(sensor_to_world)
        corners = parts.corners[cand] @ world_to_sensor[:3, :3].T + world_to_sensor[:3, 3]
        centre = parts.centre[cand] @ world_to_sensor[:3, :3].T + world_to_sensor[:3, 3]
        d_min = d_min[cand]
        d_max = np.hypot(corners[..., 0], corners[..., 1]).max(axis=1)
        z_top, z_bot = corners[..., 2].max(axis=1), corners[..., 2].min(axis=1)
        el_hi = np.arctan2(z_top, np.where(z_top > 0, d_min, d_max))
        el_lo = np.arctan2(z_bot, np.where(z_bot < 0, d_min, d_max))
        r0 = np.clip(np.floor((self.el_max - el_hi) / self.el_step) - 1, 0, self.beams)
        r1 = np.clip(np.ceil((self.el_max - el_lo) / self.el_step) + 2, 0, self.beams)
        az_c = np.arctan2(centre[:, 1], centre[:, 0])
        rel_az = np.arctan2(corners[..., 1], corners[..., 0]) - az_c[:, None]
        rel_az = (rel_az + np.pi) % (2 * np.pi) - np.pi
        a0, a1 = az_c + rel_az.min(axis=1), az_c + rel_az.max(axis=1)
        c0 = np.floor((a0 + np.pi) / self.az_step - 0.5).astype(np.int64) - 1
        c1 = np.ceil((a1 + np.pi) / self.az_step - 0.5).astype(np.int64) + 2
        full = (d_min == 0) | (c1 - c0 >= self.columns)
        span = c1 - c0
        c0 = c0 % self.columns
        c1 = c0 + span
        out = []
        for p, i0, i1, j0, j1, whole in zip(cand.tolist(), r0.astype(int).tolist(),
                                            r1.astype(int).tolist(), c0.tolist(), c1.tolist(),
                                            full.tolist()):
            if i1 <= i0:
                continue
            if whole:
                out.append((p, i0, i1, 0, self.columns))
            elif j1 > self.columns:
                out += [(p, i0, i1, j0, self.columns), (p, i0, i1, 0, j1 - self.columns)]
            else:
                out.append((p, i0, i1, j0, j1))
        return out
