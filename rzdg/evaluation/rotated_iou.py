"""Rotated BEV and 3D box overlaps of KITTI camera boxes on the CPU: ``mmcv.ops.box_iou_rotated``,
with shapely for the pairs mmcv gets wrong (nearly parallel edges, see NEAR_PARALLEL_RAD).

Drop-in replacements for mmdet3d's ``rotate_iou_gpu_eval`` (numba.cuda) with the same semantics:
a BEV box is ``(x, z, l, w, ry)`` in camera-rect, ``ry`` in radians; its length axis points along
``(cos ry, -sin ry)`` in the (x, z) plane (mmdet3d's ``rbbox_to_corners``). mmcv's default
(``clockwise=True``) turns the width axis to ``(cos a, sin a)``, so the boxes go in with
``clockwise=False``, which negates the angle.
``criterion``: -1 IoU, 0 intersection / area of ``boxes``, 1 intersection / area of ``qboxes``,
2 intersection area (m^2).
"""
from __future__ import annotations

import numpy as np

CRITERIA = (-1, 0, 1, 2)
# mmcv's float32 kernel is wrong (errors up to the whole IoU) for boxes with nearly parallel
# edges: seen up to 3e-4 rad apart, e.g. a prediction almost equal to its GT, or boxes sharing a
# yaw. Such pairs are recomputed exactly (shapely, float64) below this angle.
NEAR_PARALLEL_RAD = 1e-2


def bev_corners(boxes) -> np.ndarray:
    """(N, 5) BEV boxes ``x z l w ry`` -> (N, 4, 2) corners in (x, z), float64."""
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 5)
    cos, sin = np.cos(boxes[:, 4]), np.sin(boxes[:, 4])
    length_axis = np.stack([cos, -sin], axis=-1) * boxes[:, 2:3] / 2
    width_axis = np.stack([sin, cos], axis=-1) * boxes[:, 3:4] / 2
    signs = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=np.float64)
    return (boxes[:, None, 0:2] + signs[None, :, 0:1] * length_axis[:, None]
            + signs[None, :, 1:2] * width_axis[:, None])


def _candidate_pairs(boxes, qboxes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rows, cols, near_parallel) of the pairs whose circumscribed circles meet; only those
    can overlap. near_parallel: their edges are within NEAR_PARALLEL_RAD of parallel."""
    reach = np.hypot(boxes[:, 2], boxes[:, 3])[:, None] / 2 + np.hypot(qboxes[:, 2],
                                                                        qboxes[:, 3]) / 2
    dist = np.hypot(boxes[:, None, 0] - qboxes[None, :, 0], boxes[:, None, 1] - qboxes[None, :, 1])
    rows, cols = np.nonzero(dist <= reach)
    diff = np.mod(boxes[rows, 4] - qboxes[cols, 4], np.pi / 2)
    return rows, cols, np.minimum(diff, np.pi / 2 - diff) < NEAR_PARALLEL_RAD


def bev_intersection_cpu(boxes, qboxes) -> np.ndarray:
    """(N, 5), (K, 5) BEV boxes ``x z l w ry`` -> (N, K) intersection areas (m^2), float64."""
    import shapely
    import torch
    from mmcv.ops import box_iou_rotated

    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 5)
    qboxes = np.asarray(qboxes, dtype=np.float64).reshape(-1, 5)
    inter = np.zeros((len(boxes), len(qboxes)))
    rows, cols, parallel = _candidate_pairs(boxes, qboxes)
    fast_r, fast_c = rows[~parallel], cols[~parallel]
    if len(fast_r):
        # mmcv's CPU kernel is float32 only, like the GPU kernel it replaces; 'iof' divides
        # the intersection by the area of the first box of each (aligned) pair
        with torch.no_grad():
            iof = box_iou_rotated(torch.from_numpy(boxes[fast_r].astype(np.float32)),
                                  torch.from_numpy(qboxes[fast_c].astype(np.float32)),
                                  mode='iof', aligned=True, clockwise=False).numpy()
        inter[fast_r, fast_c] = iof * boxes[fast_r, 2] * boxes[fast_r, 3]
    if parallel.any():
        exact = shapely.intersection(shapely.polygons(bev_corners(boxes[rows[parallel]])),
                                     shapely.polygons(bev_corners(qboxes[cols[parallel]])))
        inter[rows[parallel], cols[parallel]] = shapely.area(exact)
    return inter


def bev_overlap_cpu(boxes, qboxes, criterion: int = -1) -> np.ndarray:
    """(N, 5) and (K, 5) BEV boxes ``x z l w ry`` -> (N, K) float32 overlaps (see module doc)."""
    if criterion not in CRITERIA:
        raise ValueError(f'criterion must be one of {CRITERIA}, got {criterion!r}')
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 5)
    qboxes = np.asarray(qboxes, dtype=np.float64).reshape(-1, 5)
    inter = bev_intersection_cpu(boxes, qboxes)
    if criterion == 2:
        return inter.astype(np.float32)
    area_a = (boxes[:, 2] * boxes[:, 3])[:, None]
    area_b = (qboxes[:, 2] * qboxes[:, 3])[None, :]
    denom = {-1: area_a + area_b - inter, 0: area_a + 0 * inter, 1: area_b + 0 * inter}[criterion]
    out = np.divide(inter, denom, out=np.zeros_like(inter), where=denom > 0)
    return out.astype(np.float32)


def box3d_overlap_cpu(boxes, qboxes, criterion: int = -1) -> np.ndarray:
    """(N, 7) and (K, 7) KITTI camera boxes ``x y z l h w ry`` (``y`` = bottom, camera y down,
    as in mmdet3d's kitti annos) -> (N, K) 3D overlaps, same criteria as :func:`bev_overlap_cpu`.

    The BEV intersection comes from :func:`bev_intersection_cpu`; the height overlap and the
    division are mmdet3d's own CPU numba kernel ``d3_box_overlap_kernel``.
    """
    from mmdet3d.evaluation.functional.kitti_utils import eval as mm_eval

    if criterion not in (-1, 0, 1):
        raise ValueError(f'criterion must be -1, 0 or 1, got {criterion!r}')
    boxes = np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, 7)
    qboxes = np.ascontiguousarray(qboxes, dtype=np.float64).reshape(-1, 7)
    bev_cols = [0, 2, 3, 5, 6]
    inter = bev_overlap_cpu(boxes[:, bev_cols], qboxes[:, bev_cols], criterion=2)
    if inter.size:
        mm_eval.d3_box_overlap_kernel(boxes, qboxes, inter, criterion)
    return inter
