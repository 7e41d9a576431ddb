"""Build mmdet3d 1.4-style info dicts (the schema ``KittiDataset`` reads) from an RZDG root.

Pure numpy; used by ``tools/create_data.py``. Differences from mmdet3d's KITTI infos: the one
camera is ``CAM0`` (``image_0``, ``P0``), paths are relative to the dataset root, and each frame
carries what geo-localization needs (scene, timestamp, ego pose, geo object ids).
"""
from __future__ import annotations

import numpy as np

from rzdg.format import CLASSES, IGNORE_CLASS, RZDGRoot, kitti_difficulty
from rzdg.format.boxes import label_to_camera_box
from rzdg.structures.frames import cam_boxes_to_lidar, points_in_lidar_boxes, to_homogeneous

CAM_KEY = 'CAM0'
INFO_VERSION = '1.1'


def _camera_box(obj) -> list:
    """mmdet3d CameraInstance3DBoxes order: x y z (bottom centre) l h w ry."""
    return label_to_camera_box(obj.location_rect, obj.dims_hwl, obj.rotation_y).tolist()


def build_frame_info(root: RZDGRoot, frame_id: str, with_labels: bool = True,
                     points=None) -> dict:
    """Info dict of one frame; instances only when ``with_labels`` and a label file exists.
    ``points``: the frame's LiDAR scan if the caller has already read it."""
    top = root.frame_dir(frame_id)
    calib = root.calib(frame_id)
    image_path = root.path(frame_id, 'image_0')
    height, width = root.image_size(frame_id)
    cam2img = to_homogeneous(calib.P0)
    scene = root.scene_of(frame_id)
    timestamp = None
    if scene is not None:
        seq = root.scenes()[scene]
        timestamp = float(seq.timestamps_s[seq.frame_ids.index(frame_id)])
    info = {
        'sample_idx': int(frame_id) if frame_id.isdigit() else frame_id,
        'frame_id': frame_id,
        'scene': scene,
        'timestamp_s': timestamp,
        'ego_pose': root.pose(frame_id).as_array().tolist(),
        'images': {CAM_KEY: {
            'img_path': str(image_path.relative_to(root.root)),
            'height': int(height), 'width': int(width),
            'cam2img': cam2img.tolist(),
            'lidar2cam': calib.lidar_to_cam_rect.tolist(),
            'lidar2img': calib.lidar_to_image.tolist(),
        }},
        'lidar_points': {
            'num_pts_feats': 4,
            'lidar_path': str(root.path(frame_id, 'lidar').relative_to(root.root)),
            'Tr_velo_to_cam': calib.Tr_velo_to_cam.tolist(),
            'Tr_imu_to_velo': calib.Tr_imu_to_velo.tolist(),
        },
        'calib': {'P0': calib.P0.tolist(), 'R0_rect': calib.R0_rect.tolist(),
                  'Tr_velo_to_cam': calib.Tr_velo_to_cam.tolist(),
                  'Tr_imu_to_velo': calib.Tr_imu_to_velo.tolist()},
        'instances': [],
        'cam_instances': {CAM_KEY: []},
    }
    if top == 'training' and with_labels and root.has_labels(frame_id):
        info['instances'], info['cam_instances'][CAM_KEY] = _instances(root, frame_id, calib,
                                                                       points)
    return info


def _instances(root: RZDGRoot, frame_id: str, calib, points=None):
    labels = root.labels(frame_id)
    geo_ids = root.track_ids(frame_id, len(labels))
    if not labels:
        return [], []
    boxes_lidar = cam_boxes_to_lidar(np.stack([o.box_cam for o in labels]), calib)
    points = root.lidar(frame_id) if points is None else points
    inside = points_in_lidar_boxes(points, boxes_lidar)
    instances, cam_instances = [], []
    for i, obj in enumerate(labels):
        label = CLASSES.index(obj.cls) if obj.cls != IGNORE_CLASS else -1
        box_cam = _camera_box(obj)
        gravity_centre = np.array(obj.location_rect) - [0.0, obj.dims_hwl[0] / 2, 0.0]
        centre_2d = calib.project_rect(gravity_centre[None])[0]
        inst = {
            'bbox': [float(v) for v in obj.bbox2d], 'bbox_label': label,
            'bbox_3d': box_cam, 'bbox_label_3d': label,
            'bbox_3d_lidar': [float(v) for v in boxes_lidar[i]],
            'center_2d': [float(v) for v in centre_2d], 'depth': float(gravity_centre[2]),
            'num_lidar_pts': int(inside[:, i].sum()),
            'difficulty': kitti_difficulty(obj), 'truncated': float(obj.truncated),
            'occluded': int(obj.occluded), 'alpha': float(obj.alpha), 'score': 0.0,
            'index': i, 'group_id': i,
            'geo_object_id': int(geo_ids[i]) if geo_ids is not None else -1,
        }
        instances.append(inst)
        if label >= 0:
            cam_instances.append({k: inst[k] for k in (
                'bbox', 'bbox_label', 'bbox_3d', 'bbox_label_3d', 'center_2d', 'depth')})
    return instances, cam_instances


def info_metainfo(split: str) -> dict:
    return {'categories': {name: i for i, name in enumerate(CLASSES)}, 'dataset': 'rzdg',
            'info_version': INFO_VERSION, 'split': split}
