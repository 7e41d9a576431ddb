"""Ground-truth database for mmdet3d's ``ObjectSample`` (``DataBaseSampler``).

Each training object's LiDAR points, shifted to its box's bottom centre, are written to
``kitti_gt_database/<frame>_<class>_<index>.bin``; the index (``rzdg_dbinfos_train.pkl``) holds
one entry per object with the keys ``DataBaseSampler`` reads.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from rzdg.format import CLASSES, RZDGRoot
from rzdg.structures.frames import points_in_lidar_boxes
from rzdg.utils.io import atomic_write_bytes

GT_DATABASE_DIR = 'kitti_gt_database'


def frame_gt_objects(root: RZDGRoot, info: dict, out_root: Path, points=None) -> list[dict]:
    """Write the object point clouds of one frame; return their dbinfo entries.
    ``points``: the frame's LiDAR scan if the caller has already read it."""
    instances = [inst for inst in info['instances'] if inst['bbox_label_3d'] >= 0]
    if not instances:
        return []
    points = root.lidar(info['frame_id']) if points is None else points
    boxes = np.array([inst['bbox_3d_lidar'] for inst in instances])
    inside = points_in_lidar_boxes(points, boxes)
    entries = []
    for i, inst in enumerate(instances):
        name = CLASSES[inst['bbox_label_3d']]
        rel_path = f"{GT_DATABASE_DIR}/{info['frame_id']}_{name}_{inst['index']}.bin"
        obj_points = points[inside[:, i]].copy()
        obj_points[:, :3] -= boxes[i, :3]
        atomic_write_bytes(out_root / rel_path, obj_points.astype('<f4').tobytes())
        entries.append({
            'name': name, 'path': rel_path, 'image_idx': info['sample_idx'],
            'gt_idx': inst['index'], 'box3d_lidar': boxes[i].astype(np.float32),
            'num_points_in_gt': int(inside[:, i].sum()), 'difficulty': inst['difficulty'],
            'group_id': inst['group_id'], 'score': 0.0,
        })
    return entries


def group_by_class(entries) -> dict[str, list[dict]]:
    db = {name: [] for name in CLASSES}
    for entry in entries:
        db[entry['name']].append(entry)
    return db
