"""Per-box quantities of the detection-error report (:mod:`rzdg.evaluation.detection_errors`):
barrier kinds by box length, the report's GT groups, nuScenes-style TP errors (ATE with its
longitudinal / lateral parts, radial depth error, AOE, ASE), and the statistics its
summaries take (None for no values). LiDAR boxes ``x y z_bottom l w h yaw``."""
from __future__ import annotations

import numpy as np

from rzdg.format import CLASSES
from rzdg.structures.frames import wrap_angle_rad

# the simulator's barrier kinds (rzdg.sim.barriers) by GT box length, which separates them with
# 0.1 m to spare: board and double_board 1.6 m (one box: the second rail is lower, inside it),
# guide walls 1.8 m (plastic) and 2.0 m (concrete), fence panels 3.45 m
BARRIER_KIND_LENGTH_BINS_M = (('board', 0.0, 1.7), ('wall', 1.7, 2.6), ('fence', 2.6, np.inf))
# a barrier's box looks the same turned by 180 deg, so its yaw error is taken modulo pi
YAW_PERIOD_RAD = {'road_beacon': 2 * np.pi, 'barrier': np.pi}


def barrier_kind(length_m) -> np.ndarray:
    """GT box length (m) -> BARRIER_KIND_LENGTH_BINS_M name per box."""
    length = np.asarray(length_m, dtype=np.float64)
    kind = np.full(length.shape, '', dtype=object)
    for name, lo, hi in BARRIER_KIND_LENGTH_BINS_M:
        kind[(length >= lo) & (length < hi)] = name
    return kind


def group_names() -> list[str]:
    """The report's GT groups: each class, and each barrier kind as ``barrier/<kind>``."""
    return [*CLASSES, *(f'barrier/{k}' for k, _, _ in BARRIER_KIND_LENGTH_BINS_M)]


def gt_groups(classes, boxes) -> np.ndarray:
    """(G, len(group_names())) bool: which groups each GT box is in."""
    classes = np.asarray(classes)
    kind = barrier_kind(np.asarray(boxes, dtype=np.float64).reshape(-1, 7)[:, 3])
    names = group_names()
    return np.stack([classes == name if '/' not in name else
                     (classes == 'barrier') & (kind == name.split('/')[1])
                     for name in names], axis=1).reshape(len(classes), len(names))


def centre_errors_m(det_boxes, gt_boxes):
    """Matched pairs -> (ATE, longitudinal, lateral) (m): the BEV centre distance and the
    detection's offset along the GT box's length axis and across it (signed)."""
    det = np.asarray(det_boxes, dtype=np.float64).reshape(-1, 7)
    gt = np.asarray(gt_boxes, dtype=np.float64).reshape(-1, 7)
    dx, dy = det[:, 0] - gt[:, 0], det[:, 1] - gt[:, 1]
    cos, sin = np.cos(gt[:, 6]), np.sin(gt[:, 6])
    return np.hypot(dx, dy), dx * cos + dy * sin, -dx * sin + dy * cos


def radial_errors_m(det_boxes, gt_boxes) -> np.ndarray:
    """Matched pairs -> the detection's signed offset along the sensor's ray to the GT centre
    (m, BEV; positive: farther), a monocular detector's depth error."""
    det = np.asarray(det_boxes, dtype=np.float64).reshape(-1, 7)
    gt = np.asarray(gt_boxes, dtype=np.float64).reshape(-1, 7)
    norm = np.maximum(np.hypot(gt[:, 0], gt[:, 1]), 1e-9)
    return ((det[:, 0] - gt[:, 0]) * gt[:, 0] + (det[:, 1] - gt[:, 1]) * gt[:, 1]) / norm


def yaw_errors_rad(det_yaw_rad, gt_yaw_rad, period_rad) -> np.ndarray:
    """Absolute yaw difference modulo ``period_rad``, in [0, period / 2]."""
    diff = np.asarray(det_yaw_rad, dtype=np.float64) - np.asarray(gt_yaw_rad, dtype=np.float64)
    period = np.asarray(period_rad, dtype=np.float64)
    return np.abs(wrap_angle_rad(diff * (2 * np.pi / period)) * (period / (2 * np.pi)))


def aligned_iou3d(det_boxes, gt_boxes) -> np.ndarray:
    """3D IoU of matched pairs after moving and turning the detection onto its GT box (only the
    sizes count): 1 - ASE."""
    det = np.asarray(det_boxes, dtype=np.float64).reshape(-1, 7)[:, 3:6]
    gt = np.asarray(gt_boxes, dtype=np.float64).reshape(-1, 7)[:, 3:6]
    inter = np.prod(np.minimum(det, gt), axis=1)
    return inter / (np.prod(det, axis=1) + np.prod(gt, axis=1) - inter)


def mean_or_none(values):
    return float(np.mean(values)) if len(values) else None


def median_or_none(values):
    return float(np.median(values)) if len(values) else None


def std_or_none(values):
    return float(np.std(values)) if len(values) else None


def finite_mean_or_none(values):
    values = np.asarray(values, dtype=np.float64)
    return mean_or_none(values) if len(values) and np.isfinite(values).all() else None
