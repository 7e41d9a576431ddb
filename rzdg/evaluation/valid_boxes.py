"""The one set of predicted boxes both RZDG metrics evaluate: those in the detector's evaluated
view, i.e. whose projection overlaps the camera image and (LiDAR boxes) whose bottom centre
lies inside ``pcd_limit_range`` -- the validity criterion of mmdet3d's ``KittiMetric``.

``RZDGKittiMetric`` scores and writes this set (its prediction files), ``RZDGGeoMetric``
geo-localizes it in memory, so ``tools/geoloc.py --pred`` on the files gives the geo metric's
numbers. RZDG-Sim labels only objects in the camera's view: the detector never learned, and
nothing can score, a box outside it (README, "Geo-localization").
"""
from __future__ import annotations

from types import SimpleNamespace
from typing import Optional, Sequence

import torch
from mmdet3d.evaluation.metrics import KittiMetric

# mmdet3d KittiMetric's default pcd_limit_range (LiDAR frame, x y z min then max, metres)
EVAL_RANGE = (0, -40, -3, 70.4, 40, 0.0)


def evaluation_camera(data_list: Sequence[dict], cam_key: Optional[str], where: str) -> str:
    """The camera of ``info['images']`` the boxes are projected into: ``cam_key``, else the only
    camera with ``cam2img``, else 'CAM2'; ``where`` (the info file) names it in errors."""
    images = data_list[0].get('images', {}) if data_list else {}
    if cam_key is None:
        cams = [k for k, v in images.items() if isinstance(v, dict) and 'cam2img' in v]
        cam_key = cams[0] if len(cams) == 1 else 'CAM2'
    if cam_key not in images:
        raise ValueError(f'{where}: no camera {cam_key!r} in info["images"] '
                         f'({sorted(images)}); set default_cam_key')
    return cam_key


def valid_boxes(pred: dict, info: dict, cam_key: str, pcd_limit_range=EVAL_RANGE) -> dict:
    """One frame's predictions (``bboxes_3d`` LiDAR or camera boxes, ``scores_3d``,
    ``labels_3d``) reduced to the finite ones in the evaluated view of ``info['images'][cam_key]``:
    mmdet3d's ``KittiMetric.convert_valid_bboxes`` (its output layout) on a copy, so the caller's
    boxes keep their yaw (it limits yaw in place); plus ``num_non_finite`` dropped first (a
    diverging model's inf / NaN boxes are neither scored nor localized)."""
    boxes, scores = pred['bboxes_3d'], pred['scores_3d']
    finite = torch.isfinite(boxes.tensor[:, :7]).all(dim=1) & torch.isfinite(scores)
    kept = dict(bboxes_3d=boxes[finite].clone(), scores_3d=scores[finite],
                labels_3d=pred['labels_3d'][finite])
    # the method reads only these two attributes of the metric
    view = SimpleNamespace(default_cam_key=cam_key, pcd_limit_range=pcd_limit_range)
    out = KittiMetric.convert_valid_bboxes(view, kept, info)
    out['num_non_finite'] = int((~finite).sum())
    return out
