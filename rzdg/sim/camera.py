"""RGB camera: ray cast with a z-buffer, textured Lambert shading, sky, distance haze, noise.

The semantic mask (0 background, 1 road_beacon, 2 barrier) comes from the same hit buffer, so
image and mask agree pixel for pixel.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from rzdg.format import CLASSES
from rzdg.sim import raycast
from rzdg.sim.materials import appearance_at

CLASS_INDEX = {c: i + 1 for i, c in enumerate(CLASSES)}   # mask values; 0 background
_HORIZON = np.array([205.0, 214.0, 224.0], np.float32)
_ZENITH = np.array([95.0, 140.0, 205.0], np.float32)


@dataclass
class CameraRender:
    image: np.ndarray        # (H, W, 3) uint8 RGB
    mask: np.ndarray         # (H, W) uint8 class index
    hit: np.ndarray          # (H, W) part index / GROUND / NOTHING
    owner: np.ndarray        # (H, W) object index, -1 where no object
    own: dict                # object index -> flat pixel indices it covers when alone


class Camera:
    """Pinhole camera of calibration P0; ``render`` takes the camera (optical) -> ENU pose."""

    def __init__(self, p0, width, height, far_m=3000.0):
        self.grid = raycast.PinholeGrid(p0, width, height)
        self.far_m = far_m

    def render(self, scene, cam_to_world, rng, noise_sigma=2.0, own_owners=()) -> CameraRender:
        parts = scene.parts
        dist, hit, own, rects, dw = raycast.cast(self.grid, parts, cam_to_world, self.far_m,
                                                 set(own_owners))
        height, width = self.grid.shape
        dw = dw.reshape(3, -1)
        origin = cam_to_world[:3, 3]
        flat_hit, flat_dist = hit.reshape(-1), dist.reshape(-1)
        sun = scene.sun_dir.astype(np.float32)
        ambient, diffuse = np.float32(scene.ambient), np.float32(1 - scene.ambient)
        # planar (3, N) colour, starting as the sky gradient
        up = np.clip(dw[2] * np.float32(2.5), 0, 1)
        colour = _HORIZON[:, None] + (_ZENITH - _HORIZON)[:, None] * up
        # ground
        ground = np.flatnonzero(flat_hit == raycast.GROUND)
        t = flat_dist[ground]
        _, ground_rgb, _ = scene.road.surface(np.float32(origin[0]) + dw[0, ground] * t,
                                              np.float32(origin[1]) + dw[1, ground] * t)
        colour[:, ground] = ground_rgb.T * (ambient + diffuse * max(sun[2], 0))
        # objects
        owner = np.full(height * width, -1, np.int64)
        for p, idx in raycast.part_pixels(hit, rects):
            local, axis, _ = raycast.local_hits(parts, p, origin, dw[:, idx], flat_dist[idx])
            rgb, _ = appearance_at(parts.appearance[p], local, parts.half[p], axis)
            lambert = np.clip(raycast.normals_world(parts, p, local, axis) @ sun, 0, 1)
            colour[:, idx] = rgb.T * (ambient + diffuse * lambert)
            owner[idx] = parts.owner[p]
        # haze towards the horizon colour (not on the sky itself)
        with np.errstate(over='ignore'):
            fog = np.exp(flat_dist * np.float32(-1.0 / scene.fog_m))
        fog[flat_hit == raycast.NOTHING] = 1.0
        colour = colour * fog + _HORIZON[:, None] * (1 - fog)
        if noise_sigma > 0:   # luminance noise, the same on the three channels
            colour += _noise_table(noise_sigma)[rng.integers(0, 256, len(fog), dtype=np.uint8)]
        colour += np.float32(0.5)
        image = np.clip(colour, 0, 255).astype(np.uint8).T.reshape(height, width, 3)
        mask = np.zeros(height * width, np.uint8)
        obj_mask = owner >= 0
        mask[obj_mask] = scene.class_index[owner[obj_mask]]
        return CameraRender(np.ascontiguousarray(image), mask.reshape(height, width), hit,
                            owner.reshape(height, width), own)


@lru_cache(maxsize=8)
def _noise_table(sigma: float) -> np.ndarray:
    """256 equiprobable Gaussian quantiles: uniform bytes -> N(0, sigma^2) noise, cheaply."""
    from statistics import NormalDist
    dist = NormalDist(0.0, sigma)
    return np.array([dist.inv_cdf((i + 0.5) / 256) for i in range(256)], np.float32)
