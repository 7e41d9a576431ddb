"""The three box-size layouts RZDG meets, and the one place that converts between them.

- KITTI label files (``label_0/*.txt``, :class:`~rzdg.format.LabelObject`): sizes
  ``h w l``; the label-order camera box ``x y z h w l ry`` (``LabelObject.box_cam``) is what
  :func:`rzdg.structures.frames.cam_boxes_to_lidar` takes;
- mmdet3d camera boxes (infos' ``bbox_3d``, ``CameraInstance3DBoxes``, KITTI annos'
  ``dimensions``): ``x y z l h w ry``, sizes ``l h w`` (x along the box, y down, z across);
- mmdet3d LiDAR boxes (infos' ``bbox_3d_lidar``, ``LiDARInstance3DBoxes``): ``x y z l w h
  yaw`` in the LiDAR frame (:func:`rzdg.structures.frames.cam_boxes_to_lidar`).
"""
from __future__ import annotations

import numpy as np

HWL_TO_LHW = [2, 0, 1]       # label h w l -> camera l h w
LHW_TO_HWL = [1, 2, 0]       # camera l h w -> label h w l


def label_dims_to_camera(dims_hwl) -> np.ndarray:
    """KITTI label sizes ``h w l`` (..., 3) as mmdet3d camera-box sizes ``l h w``."""
    return np.asarray(dims_hwl, dtype=np.float64)[..., HWL_TO_LHW]


def camera_dims_to_label(dims_lhw) -> np.ndarray:
    """mmdet3d camera-box sizes ``l h w`` (..., 3) as KITTI label sizes ``h w l``."""
    return np.asarray(dims_lhw, dtype=np.float64)[..., LHW_TO_HWL]


def label_to_camera_box(location_rect, dims_hwl, rotation_y) -> np.ndarray:
    """One label's camera box ``x y z l h w ry`` (bottom centre, as mmdet3d's camera boxes)."""
    return np.concatenate([np.asarray(location_rect, dtype=np.float64).reshape(3),
                           label_dims_to_camera(np.reshape(dims_hwl, 3)), [float(rotation_y)]])


def camera_box_to_label(box) -> tuple[np.ndarray, np.ndarray, float]:
    """A camera box ``x y z l h w ry`` as a label's (location, dims ``h w l``, rotation_y)."""
    box = np.asarray(box, dtype=np.float64).reshape(7)
    return box[:3].copy(), camera_dims_to_label(box[3:6]), float(box[6])
