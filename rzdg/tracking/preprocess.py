"""The tracker's input stage: per-class BEV non-maximum suppression of a frame's detections.

A detector tuned for AP keeps overlapping boxes (its NMS lets barriers set end to end survive),
and every duplicate left unmatched would be born as a track of its own. SimpleTrack's
pre-processing NMS removes them before association; here the IoU threshold is per class.
"""
from __future__ import annotations

import numpy as np

from rzdg.tracking.association import bev_iou


def nms_bev(boxes, scores, iou_thr: float) -> np.ndarray:
    """Indices of the boxes kept by greedy NMS (highest score first): a box goes when its BEV
    IoU with a kept box exceeds ``iou_thr``. ``boxes`` (N, 7) ``x y z_bottom l w h yaw``."""
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    order = np.argsort(-np.asarray(scores, dtype=np.float64).reshape(len(boxes)), kind='stable')
    iou = bev_iou(boxes[order], boxes[order])
    alive = np.ones(len(order), dtype=bool)
    for i in range(len(order)):
        if alive[i]:
            alive[i + 1:] &= iou[i, i + 1:] <= iou_thr
    return np.sort(order[alive])


def suppress_duplicates(boxes, classes, scores, iou_thr_by_class: dict) -> np.ndarray:
    """Indices kept after :func:`nms_bev` within each class that has a threshold (a class
    mapped to None, or absent, keeps all its boxes)."""
    classes = np.asarray(classes, dtype=object).reshape(len(scores))
    keep = []
    for cls in dict.fromkeys(classes.tolist()):
        idx = np.flatnonzero(classes == cls)
        thr = iou_thr_by_class.get(cls)
        keep.append(idx if thr is None else idx[nms_bev(np.asarray(boxes)[idx],
                                                         np.asarray(scores)[idx], thr)])
    return np.sort(np.concatenate(keep)) if keep else np.zeros(0, dtype=np.int64)
