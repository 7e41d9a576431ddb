"""Merging of tracklets that are one static object seen twice.

A track that loses its object for ``max_age`` frames (misses, heading noise far away) dies and
a new one is born for the same object: two tracklets, one of them a false positive.  For static
objects two tracklets of one class whose fused positions lie within
``min(max_m, max(dist_m, sigma_k * sqrt(sigma_a^2 + sigma_b^2)))`` and that never share a frame
(a detector reports an object once per frame) are one object: merge them, closest pair first,
re-fusing the union of their observations.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rzdg.tracking.tracker import Tracklet


@dataclass(frozen=True)
class MergeParams:
    """Merge radius (m): at least ``dist_m``, ``sigma_k`` combined sigmas, at most ``max_m``
    (the geo config's ``merge`` section)."""

    dist_m: float
    sigma_k: float
    max_m: float

    @classmethod
    def from_dict(cls, cfg):
        if cfg is None or cfg is False:
            return None
        return cls(**dict(cfg))


def merge_tracklets(tracklets: list[Tracklet], fused: list, refuse, params: MergeParams,
                    num_steps: int):
    """``fused``: (ENU position, sigma) per tracklet; ``refuse(tracklet)`` fuses a merged one.
    Returns the new (tracklets, fused) lists (merged tracklets keep the smaller id)."""
    tracklets, fused = list(tracklets), list(fused)
    if len(tracklets) < 2:
        return tracklets, fused
    occ = np.zeros((len(tracklets), num_steps), dtype=np.float32)
    for i, t in enumerate(tracklets):
        occ[i, t.steps] = 1.0
    n = len(tracklets)
    share = (occ @ occ.T) > 0  # tracklets seen in a common frame are two objects
    pos = np.array([p[:2] for p, _ in fused])
    sig = np.array([s for _, s in fused])
    cls = np.array([t.cls for t in tracklets], dtype=object)
    candidate = np.triu((cls[:, None] == cls[None]) & ~share, 1)
    alive = np.ones(n, dtype=bool)
    while True:
        dist = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
        radius = np.clip(params.sigma_k * np.sqrt(sig[:, None] ** 2 + sig[None] ** 2),
                         params.dist_m, params.max_m)
        ok = candidate & (dist <= radius)
        if not ok.any():
            break
        i, j = np.unravel_index(np.argmin(np.where(ok, dist, np.inf)), dist.shape)
        a, b = tracklets[i], tracklets[j]
        order = np.argsort(np.concatenate([a.steps, b.steps]), kind='stable')
        merged = Tracklet(min(a.track_id, b.track_id), a.cls,
                          np.concatenate([a.steps, b.steps])[order],
                          np.concatenate([a.det_ids, b.det_ids])[order],
                          np.concatenate([a.scores, b.scores])[order])
        tracklets[i], fused[i] = merged, refuse(merged)
        pos[i], sig[i] = fused[i][0][:2], fused[i][1]
        alive[j] = False
        share[i] |= share[j]
        share[:, i] = share[i]
        same = cls == cls[i]
        candidate[i, :] = same & ~share[i] & alive & (np.arange(n) > i)
        candidate[:, i] = same & ~share[i] & alive & (np.arange(n) < i)
        candidate[j, :] = candidate[:, j] = False
    keep = np.flatnonzero(alive)
    return [tracklets[k] for k in keep], [fused[k] for k in keep]
