"""One frame's detections matched to its GT boxes, greedily by score, and the reason each
unmatched detection is a false positive. Boxes are mmdet3d LiDAR boxes ``x y z_bottom l w h yaw``
(m, rad); pure numpy + shapely.

Greedy by descending score means that the matches of the detections scoring at least ``t`` are
those of matching only them: recall, TPs and FP categories at a score threshold are read off one
matching.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rzdg.structures.frames import lidar_box_corners

CRITERIA = ('centre', 'iou3d')
# why an unmatched detection is wrong, in order of precedence; "near" is a BEV centre distance
# of at most Matcher.near_m to a GT box, looked at when the detection's turn comes
FP_CATEGORIES = ('duplicate',      # near a same-class GT already matched (by a higher score)
                 'mislocalized',   # near an unmatched same-class GT it does not match (iou3d)
                 'wrong_class',    # near a GT of another class only
                 'background')     # no GT near


@dataclass(frozen=True)
class Matcher:
    """``centre``: same class and BEV centre distance <= ``threshold`` (m), nearest first;
    ``iou3d``: same class and 3D IoU >= ``threshold``, highest first."""

    criterion: str = 'centre'
    threshold: float = 0.5
    near_m: float = 0.5

    def __post_init__(self):
        if self.criterion not in CRITERIA:
            raise ValueError(f'criterion must be one of {CRITERIA}, got {self.criterion!r}')

    @property
    def name(self) -> str:
        """e.g. ``centre_0.5m``, ``iou3d_0.5`` (the report's key)."""
        return (f'centre_{self.threshold:g}m' if self.criterion == 'centre'
                else f'iou3d_{self.threshold:g}')


@dataclass
class FrameMatch:
    """``det_gt``: per detection its GT index or -1; ``fp_category``: per detection its entry
    of FP_CATEGORIES ('' for a TP); ``gt_det``: per GT box its detection index or -1."""

    det_gt: np.ndarray
    fp_category: np.ndarray
    gt_det: np.ndarray


def bev_centre_distances_m(boxes_a, boxes_b) -> np.ndarray:
    """(N, 7), (K, 7) LiDAR boxes -> (N, K) distances of their centres seen from above (m)."""
    a = np.asarray(boxes_a, dtype=np.float64).reshape(-1, 7)
    b = np.asarray(boxes_b, dtype=np.float64).reshape(-1, 7)
    return np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])


def iou3d(boxes_a, boxes_b) -> np.ndarray:
    """(N, 7), (K, 7) LiDAR boxes -> (N, K) rotated 3D IoU (exact, shapely footprints)."""
    import shapely
    a = np.asarray(boxes_a, dtype=np.float64).reshape(-1, 7)
    b = np.asarray(boxes_b, dtype=np.float64).reshape(-1, 7)
    if not len(a) or not len(b):
        return np.zeros((len(a), len(b)))
    foot_a = shapely.polygons(lidar_box_corners(a)[:, :4, :2])
    foot_b = shapely.polygons(lidar_box_corners(b)[:, :4, :2])
    area = shapely.area(shapely.intersection(foot_a[:, None], foot_b[None, :]))
    height = np.clip(np.minimum(a[:, None, 2] + a[:, None, 5], b[None, :, 2] + b[None, :, 5])
                     - np.maximum(a[:, None, 2], b[None, :, 2]), 0.0, None)
    inter = area * height
    volume_a, volume_b = np.prod(a[:, 3:6], axis=1), np.prod(b[:, 3:6], axis=1)
    union = volume_a[:, None] + volume_b[None, :] - inter
    return np.divide(inter, union, out=np.zeros_like(inter), where=union > 0)


def match_frame(det_boxes, det_classes, det_scores, gt_boxes, gt_classes,
                matcher: Matcher = Matcher()) -> FrameMatch:
    """Match detections in descending score order (ties: file order) to the best unmatched
    eligible GT box of their class; categorise the others (FP_CATEGORIES)."""
    det_classes, gt_classes = np.asarray(det_classes), np.asarray(gt_classes)
    num_det, num_gt = len(det_classes), len(gt_classes)
    distance = bev_centre_distances_m(det_boxes, gt_boxes)
    same_class = det_classes[:, None] == gt_classes[None, :]
    near = distance <= matcher.near_m
    if matcher.criterion == 'centre':
        quality, eligible = -distance, distance <= matcher.threshold
    else:
        quality = iou3d(det_boxes, gt_boxes)
        eligible = quality >= matcher.threshold
    eligible &= same_class
    det_gt = np.full(num_det, -1)
    gt_det = np.full(num_gt, -1)
    category = np.full(num_det, '', dtype=object)
    for d in np.argsort(-np.asarray(det_scores, dtype=np.float64), kind='stable'):
        free = eligible[d] & (gt_det < 0)
        if free.any():
            g = int(np.argmax(np.where(free, quality[d], -np.inf)))
            det_gt[d], gt_det[g] = g, d
        elif (near[d] & same_class[d] & (gt_det >= 0)).any():
            category[d] = 'duplicate'
        elif (near[d] & same_class[d]).any():
            category[d] = 'mislocalized'
        elif (near[d] & ~same_class[d]).any():
            category[d] = 'wrong_class'
        else:
            category[d] = 'background'
    return FrameMatch(det_gt, category, gt_det)
