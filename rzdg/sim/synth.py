"""Geometry-only synthetic scenes in the RZDG format, for geo-localization tests and benchmarks.

The ego drives an arc of constant curvature past roadwork objects (runs of barriers, rows of
road beacons, on both sides); every key frame gets the exact labels of the visible objects
(camera-rect, through :mod:`rzdg.structures.frames`), their ``track_0`` ids, a calibration and
an oxts pose; each scene gets its ``sequences`` file and surveyed ``geo_gt`` (plus objects the
drive never sees, to exercise ground-truth selection).  Poses can carry GNSS/INS noise (the
paper's simulator: 20 mm, 2 degrees heading) while labels stay exact.  RZDG-Sim's geometry-only
mode: no images or LiDAR, written by the simulator's own writer (:mod:`rzdg.format.writer`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rzdg.format import LabelObject
from rzdg.sim.noise import NoiseConfig, noisy_pose
from rzdg.format.writer import write_frame, write_geo_gt, write_imageset, write_sequence
from rzdg.structures.frames import (Calibration, ENUFrame, invert_rigid,
                                    lidar_box_corners, lidar_boxes_to_cam, rot_x, rot_y, rot_z,
                                    to_homogeneous)

IMAGE_W, IMAGE_H = 1280, 720
DIMS_HWL = {'road_beacon': (1.0, 0.25, 0.12), 'barrier': (1.0, 0.2, 1.6)}


@dataclass
class SynthConfig:
    """One synthetic dataset; lengths in m, angles in degrees."""

    num_scenes: int = 2
    frames_per_scene: int = 30
    key_every: int = 1                  # every n-th sequence frame is a labelled key frame
    frame_dt_s: float = 0.1             # sequence frame interval
    speed_mps: float = 8.0
    max_curvature_per_m: float = 0.004  # |1 / radius| of the drive, drawn per scene
    origins: list = field(default_factory=lambda: [(48.7665, 11.4258)])  # cycled per scene
    lateral_m: tuple = (3.0, 6.0)       # objects' distance from the path
    beacon_spacing_m: float = 6.0
    barrier_runs: int = 3
    max_range_m: float = 100.0
    roll_pitch_amp_deg: float = 1.0
    extrinsic_yaw_deg: float = 0.7      # IMU -> LiDAR mounting rotation
    pose_pos_std_m: float = 0.0
    pose_heading_std_deg: float = 0.0
    splits: tuple = ('train', 'val')    # cycled per scene
    seed: int = 0


def synth_calibration(extrinsic_yaw_deg: float = 0.7) -> Calibration:
    """A 1280x720, 90-degree camera 0.3 m below and 0.2 m ahead of the LiDAR; IMU 1.2 m behind
    and 0.9 m below the LiDAR, slightly rotated."""
    f = IMAGE_W / 2 / np.tan(np.radians(45))
    p0 = np.array([[f, 0, IMAGE_W / 2, 0], [0, f, IMAGE_H / 2, 0], [0, 0, 1, 0]], float)
    velo_to_cam = np.eye(4)
    velo_to_cam[:3, :3] = [[0, -1, 0], [0, 0, -1], [1, 0, 0]]
    velo_to_cam[:3, 3] = velo_to_cam[:3, :3] @ -np.array([0.2, 0.0, -0.3])
    imu_to_velo = invert_rigid(to_homogeneous(np.column_stack([
        rot_z(np.radians(extrinsic_yaw_deg)) @ rot_y(np.radians(0.3)), [1.2, 0.05, 0.9]])))
    return Calibration(P0=p0, R0_rect=to_homogeneous(rot_x(np.radians(0.2))),
                       Tr_velo_to_cam=velo_to_cam, Tr_imu_to_velo=imu_to_velo)


def _arc(s, kappa: float, yaw0: float):
    """(east, north) and ENU yaw at arc length ``s`` of a constant-curvature drive from the
    origin."""
    yaw = yaw0 + kappa * s
    if abs(kappa) < 1e-9:
        return s * np.cos(yaw0), s * np.sin(yaw0), yaw
    return (np.sin(yaw) - np.sin(yaw0)) / kappa, -(np.cos(yaw) - np.cos(yaw0)) / kappa, yaw


def _path(rng, cfg: SynthConfig, n: int):
    """Ego (east, north) positions, ENU yaw and arc length of n sequence frames."""
    kappa = rng.uniform(-cfg.max_curvature_per_m, cfg.max_curvature_per_m)
    yaw0 = rng.uniform(-np.pi, np.pi)
    s = np.arange(n) * cfg.speed_mps * cfg.frame_dt_s
    x, y, yaw = _arc(s, kappa, yaw0)
    return np.column_stack([x, y]), yaw, s, kappa, yaw0


def _point_on_path(s, lateral, kappa, yaw0):
    x, y, yaw = _arc(s, kappa, yaw0)
    # lateral > 0: left of the driving direction
    return np.array([x - lateral * np.sin(yaw), y + lateral * np.cos(yaw)]), yaw


# barriers of a run stand end to end every BARRIER_PITCH_M (m, centre to centre); runs on one
# side keep at least BARRIER_GAP_M between them
BARRIER_PITCH_M = 1.8
BARRIER_GAP_M = 1.0


def _layout(rng, cfg: SynthConfig, length_m: float, kappa, yaw0):
    """Objects (class, east, north, ENU yaw) along the drive, and unseen ones behind it."""
    objects = []
    side = rng.choice([-1.0, 1.0])
    s = 8.0
    while s < length_m + 40:  # a row of beacons along one side, switching sides sometimes
        if rng.random() < 0.15:
            side = -side
        lat_off = side * rng.uniform(*cfg.lateral_m)
        xy, yaw = _point_on_path(s, lat_off, kappa, yaw0)
        objects.append(('road_beacon', xy[0], xy[1], yaw))
        s += cfg.beacon_spacing_m * rng.uniform(0.8, 1.2)
    runs = []                          # (side, first s, last s) of the runs placed
    for _ in range(cfg.barrier_runs):  # runs of barriers end to end, never overlapping
        s0 = rng.uniform(10.0, max(length_m + 20, 12.0))
        side = rng.choice([-1.0, 1.0])
        lat_off = side * (cfg.lateral_m[1] + 1.5)
        count = int(rng.integers(2, 5))
        # a run that would overlap one on its side starts one gap past it instead (no extra
        # draws: the rest of the layout stays as seeded)
        spacing = BARRIER_PITCH_M + BARRIER_GAP_M       # centre to centre between runs
        for other_side, first, last in sorted(runs, key=lambda r: r[1]):
            if other_side == side and s0 - spacing < last and \
                    s0 + (count - 1) * BARRIER_PITCH_M + spacing > first:
                s0 = last + spacing
        runs.append((side, s0, s0 + (count - 1) * BARRIER_PITCH_M))
        for k in range(count):
            xy, yaw = _point_on_path(s0 + k * BARRIER_PITCH_M, lat_off, kappa, yaw0)
            objects.append(('barrier', xy[0], xy[1], yaw))
    for k in range(2):  # surveyed but behind the start: never seen
        xy, yaw = _point_on_path(-150.0 - 10 * k, 4.0, kappa, yaw0)
        objects.append(('road_beacon', xy[0], xy[1], yaw))
    return objects


def _labels(objects, ids, calib: Calibration, imu_to_enu: np.ndarray, max_range_m: float):
    """Visible objects of one frame -> (LabelObject list, object ids)."""
    enu_to_lidar = calib.Tr_imu_to_velo @ invert_rigid(imu_to_enu)
    cls = [o[0] for o in objects]
    dims = np.array([DIMS_HWL[c] for c in cls])
    pos = np.array([[o[1], o[2], 0.0] for o in objects])
    heading = np.array([[np.cos(o[3]), np.sin(o[3]), 0.0] for o in objects])
    p_lidar = pos @ enu_to_lidar[:3, :3].T + enu_to_lidar[:3, 3]
    h_lidar = heading @ enu_to_lidar[:3, :3].T
    boxes_lidar = np.column_stack([p_lidar, dims[:, 2], dims[:, 1], dims[:, 0],
                                   np.arctan2(h_lidar[:, 1], h_lidar[:, 0])])
    boxes_cam = lidar_boxes_to_cam(boxes_lidar, calib)
    corners = lidar_box_corners(boxes_lidar).reshape(-1, 3)
    corners_rect = calib.lidar_to_rect(corners).reshape(-1, 8, 3)
    out, out_ids = [], []
    for k in range(len(objects)):
        x, z = boxes_cam[k, 0], boxes_cam[k, 2]
        if not 1.0 <= z <= max_range_m or abs(np.arctan2(x, z)) > np.radians(44):
            continue
        if (corners_rect[k, :, 2] <= 0.1).any():
            continue
        uv = calib.project_rect(corners_rect[k])
        x1, y1 = uv.min(0)
        x2, y2 = uv.max(0)
        cx1, cy1 = np.clip([x1, y1], 0, [IMAGE_W, IMAGE_H])
        cx2, cy2 = np.clip([x2, y2], 0, [IMAGE_W, IMAGE_H])
        full = max((x2 - x1) * (y2 - y1), 1e-9)
        truncated = float(np.clip(1 - (cx2 - cx1) * (cy2 - cy1) / full, 0, 1))
        if truncated > 0.5:
            continue
        ry = boxes_cam[k, 6]
        out.append(LabelObject(cls[k], truncated, 0, float(np.arctan2(np.sin(ry - np.arctan2(
            x, z)), np.cos(ry - np.arctan2(x, z)))), np.array([cx1, cy1, cx2, cy2]),
            boxes_cam[k, 3:6], boxes_cam[k, 0:3], float(ry)))
        out_ids.append(ids[k])
    return out, out_ids


def write_synthetic_dataset(root, cfg: SynthConfig = SynthConfig()) -> dict:
    """Write ``cfg.num_scenes`` scenes under ``root``; returns a summary with each scene's true
    object positions (WGS84) and frame ids."""
    root = Path(root)
    rng = np.random.default_rng(cfg.seed)
    calib = synth_calibration(cfg.extrinsic_yaw_deg)
    pose_noise = NoiseConfig(pose_pos_std_m=cfg.pose_pos_std_m,
                             pose_heading_std_deg=cfg.pose_heading_std_deg, seed=cfg.seed)
    splits, summary, next_frame = {}, {}, 0
    for si in range(cfg.num_scenes):
        scene = f'synth_{cfg.seed:03d}_{si:02d}'
        lat0, lon0 = cfg.origins[si % len(cfg.origins)]
        enu = ENUFrame(lat0, lon0, 300.0)
        n_seq = cfg.frames_per_scene * cfg.key_every
        xy, yaw, s, kappa, yaw0 = _path(rng, cfg, n_seq)
        objects = _layout(rng, cfg, float(s[-1]), kappa, yaw0)
        ids = list(range(1, len(objects) + 1))
        phase = rng.uniform(0, 2 * np.pi, 2)
        frame_ids, seen = [], set()
        for k in range(n_seq):
            frame_id = f'{next_frame:06d}'
            next_frame += 1
            frame_ids.append(frame_id)
            roll = cfg.roll_pitch_amp_deg * np.sin(0.21 * k + phase[0])
            pitch = cfg.roll_pitch_amp_deg * np.sin(0.13 * k + phase[1])
            imu_to_enu = np.eye(4)
            imu_to_enu[:3, :3] = rot_z(yaw[k]) @ rot_y(np.radians(pitch)) @ rot_x(
                np.radians(roll))
            imu_to_enu[:3, 3] = [xy[k, 0], xy[k, 1], 0.9]
            true_pose = enu.pose_from_enu(imu_to_enu)
            pose = noisy_pose(true_pose, pose_noise, frame_id)
            if k % cfg.key_every:
                write_frame(root, 'training', frame_id, calib, None, None, pose)
                continue
            labels, lab_ids = _labels(objects, ids, calib, imu_to_enu, cfg.max_range_m)
            seen.update(lab_ids)
            write_frame(root, 'training', frame_id, calib, None, None, pose, labels, lab_ids)
            splits.setdefault(cfg.splits[si % len(cfg.splits)], []).append(frame_id)
        write_sequence(root, scene, frame_ids, np.arange(n_seq) * cfg.frame_dt_s)
        pos = np.array([[o[1], o[2], 0.0] for o in objects])
        lat, lon, h = enu.to_wgs84(pos)
        write_geo_gt(root, scene, [(i, o[0], la, lo, hh)
                                   for i, o, la, lo, hh in zip(ids, objects, lat, lon, h)])
        summary[scene] = dict(frames=frame_ids, split=cfg.splits[si % len(cfg.splits)],
                              object_ids=ids, classes=[o[0] for o in objects],
                              lat_deg=lat, lon_deg=lon, seen_ids=sorted(seen))
    for name in ('train', 'val', 'test'):
        write_imageset(root, name, splits.get(name, []))
    return summary
