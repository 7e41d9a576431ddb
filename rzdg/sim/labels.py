"""KITTI labels of one frame from the true geometry and the renders.

An object is labelled when its box centre is within ``label_range_m`` of the camera and it is in
the camera's field of view: at least one of its pixels is visible, or at least one of its LiDAR
returns projects into the image (so objects hidden from the camera but seen by the LiDAR keep
their box); with ``require_visible=False`` (``SimConfig.label_occluded``, the paper's CARLA
annotation: objects within 100 m in the camera's FOV) hidden ones too, as long as their box
projects into the image. Then
- 2D box: the 3D box's 8 corners (edges clipped at the near plane) projected, and the rectangle
  clipped to the image [0, W-1] x [0, H-1];
- truncated: 1 - (clipped rectangle area) / (unclipped rectangle area);
- occluded: from the visible fraction v = visible pixels / pixels the object covers when alone:
  0 if v >= 0.9, 1 if v >= 0.4, else 2.
"""
from __future__ import annotations

import numpy as np

from rzdg.format import LabelObject
from rzdg.sim.geometry import box_corners
from rzdg.sim.raycast import project_extent
from rzdg.structures.frames import lidar_boxes_to_cam, wrap_angle_rad

NEAR_M = 0.05


def boxes_in_sensor(boxes_world: np.ndarray, sensor_to_world: np.ndarray) -> np.ndarray:
    """(N, 7) ENU boxes (x, y, z_bottom, l, w, h, yaw) -> the same boxes in a level sensor frame."""
    world_to_sensor = np.linalg.inv(sensor_to_world)
    xyz = boxes_world[:, :3] @ world_to_sensor[:3, :3].T + world_to_sensor[:3, 3]
    yaw_sensor = np.arctan2(sensor_to_world[1, 0], sensor_to_world[0, 0])
    yaw = wrap_angle_rad(boxes_world[:, 6] - yaw_sensor)
    return np.column_stack([xyz, boxes_world[:, 3:6], yaw])


def world_box_corners(boxes_world: np.ndarray) -> np.ndarray:
    centre = boxes_world[:, :3] + np.column_stack([np.zeros((len(boxes_world), 2)),
                                                   boxes_world[:, 5] / 2])
    return box_corners(centre, boxes_world[:, 3:6] / 2, boxes_world[:, 6])


def frame_labels(scene, calib, lidar_to_world, cam_to_world, render, scan, label_range_m,
                 require_visible: bool = True):
    """-> (list of LabelObject, list of geo object ids), targets ordered by object id."""
    targets = [i for i, o in enumerate(scene.objects) if o.is_target]
    if not targets:
        return [], []
    width, height = render.image.shape[1], render.image.shape[0]
    boxes = np.array([scene.objects[i].box for i in targets])
    centre = boxes[:, :3].copy()
    centre[:, 2] += boxes[:, 5] / 2
    in_range = np.linalg.norm(centre - cam_to_world[:3, 3], axis=1) <= label_range_m
    world_to_cam = np.linalg.inv(cam_to_world)
    corners = world_box_corners(boxes) @ world_to_cam[:3, :3].T + world_to_cam[:3, 3]
    lo, hi, in_front = project_extent(corners, calib.P0, NEAR_M)
    visible = np.bincount(render.owner[render.owner >= 0], minlength=len(scene.objects))
    # LiDAR returns of each object that project into the image
    pts_rect = calib.lidar_to_rect(scan.points[:, :3])
    front = pts_rect[:, 2] > NEAR_M
    uv = np.full((len(pts_rect), 2), -1.0)
    uv[front] = calib.project_rect(pts_rect[front])
    inside = front & (uv[:, 0] >= -0.5) & (uv[:, 0] <= width - 0.5) & (uv[:, 1] >= -0.5) \
        & (uv[:, 1] <= height - 0.5)
    lidar_seen = np.bincount(scan.owner[inside & (scan.owner >= 0)], minlength=len(scene.objects))
    boxes_lidar = boxes_in_sensor(boxes, lidar_to_world)
    boxes_cam = lidar_boxes_to_cam(boxes_lidar, calib)
    labels, ids = [], []
    for k, index in enumerate(targets):
        if not (in_range[k] and in_front[k]):
            continue
        if require_visible and visible[index] == 0 and lidar_seen[index] == 0:
            continue
        x1, y1 = max(lo[k, 0], 0.0), max(lo[k, 1], 0.0)
        x2, y2 = min(hi[k, 0], width - 1.0), min(hi[k, 1], height - 1.0)
        if x2 <= x1 or y2 <= y1:
            continue
        full_area = (hi[k, 0] - lo[k, 0]) * (hi[k, 1] - lo[k, 1])
        truncated = float(np.clip(1.0 - (x2 - x1) * (y2 - y1) / max(full_area, 1e-9), 0, 1))
        own = len(render.own.get(index, ()))
        fraction = visible[index] / own if own else 0.0
        occluded = 0 if fraction >= 0.9 else 1 if fraction >= 0.4 else 2
        x, y, z, h, w, l, ry = boxes_cam[k]
        alpha = float(wrap_angle_rad(ry - np.arctan2(x, z)))
        obj = scene.objects[index]
        labels.append(LabelObject(cls=obj.cls, truncated=truncated, occluded=occluded,
                                  alpha=alpha, bbox2d=np.array([x1, y1, x2, y2]),
                                  dims_hwl=np.array([h, w, l]),
                                  location_rect=np.array([x, y, z]),
                                  rotation_y=float(wrap_angle_rad(ry))))
        ids.append(obj.object_id)
    return labels, ids
