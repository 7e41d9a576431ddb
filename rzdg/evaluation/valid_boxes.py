"""The one set of predicted boxes both RZDG metrics evaluate: those in the detector's evaluated
view, i.e. whose projection overlaps the camera image and (LiDAR boxes) whose bottom centre
lies inside ``pcd_limit_range`` -- the validity criterion of mmdet3d's ``KittiMetric``.

``RZDGKittiMetric`` scores and writes this set (its prediction files), ``RZDGGeoMetric``
geo-localizes it in memory, so ``tools/geoloc.py --pred`` on the files gives the geo metric's
numbers. RZDG-Sim labels only objects in the camera's view: the detector never learned, and
nothing can score, a box outside it (README, "Geo-localization").
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np
import torch
from mmdet3d.structures import Box3DMode, LiDARInstance3DBoxes, points_cam2img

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


def valid_boxes(pred: dict, camera: dict, pcd_limit_range=EVAL_RANGE) -> dict:
    """One frame's predictions (``bboxes_3d`` LiDAR or camera boxes, ``scores_3d``,
    ``labels_3d``) reduced to the finite ones in the evaluated view of ``camera`` (an
    ``info['images']`` entry), in the layout of ``KittiMetric.convert_valid_bboxes``: ``bbox``
    (projected 2D box), ``box3d_camera`` / ``box3d_lidar`` (N, 7) with yaw in [-pi, pi),
    ``scores``, ``label_preds``, ``pred_box_type_3d``; plus ``num_non_finite`` dropped."""
    boxes = pred['bboxes_3d'].clone()   # limit_yaw works in place: the caller's boxes stay
    scores, labels = pred['scores_3d'], pred['labels_3d']
    boxes.limit_yaw(offset=0.5, period=2 * np.pi)
    lidar2cam = np.asarray(camera['lidar2cam'], dtype=np.float32)
    is_lidar = isinstance(boxes, LiDARInstance3DBoxes)
    if is_lidar:
        lidar, cam = boxes, boxes.convert_to(Box3DMode.CAM, lidar2cam)
    else:
        cam, lidar = boxes, boxes.convert_to(Box3DMode.LIDAR, np.linalg.inv(lidar2cam))
    cam2img = cam.tensor.new_tensor(np.asarray(camera['cam2img'], dtype=np.float32))
    corners_px = points_cam2img(cam.corners, cam2img)            # (N, 8, 2)
    bbox = torch.cat([corners_px.min(dim=1)[0], corners_px.max(dim=1)[0]], dim=1)
    keep = ((bbox[:, 0] < camera['width']) & (bbox[:, 1] < camera['height'])
            & (bbox[:, 2] > 0) & (bbox[:, 3] > 0))
    if is_lidar:   # a camera detector's boxes have no LiDAR range
        low, high = lidar.tensor.new_tensor(pcd_limit_range).reshape(2, 3)
        keep &= ((lidar.bottom_center > low) & (lidar.bottom_center < high)).all(dim=1)
    # a diverging model can emit inf / NaN boxes: neither scored nor localized
    finite = torch.isfinite(boxes.tensor[:, :7]).all(dim=1) & torch.isfinite(scores)
    keep &= finite
    return dict(bbox=bbox[keep].numpy(), box3d_camera=cam[keep].numpy(),
                box3d_lidar=lidar[keep].numpy(), scores=scores[keep].numpy(),
                label_preds=labels[keep].numpy(), pred_box_type_3d=type(boxes),
                num_non_finite=int((~finite).sum()))
