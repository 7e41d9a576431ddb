"""Writes generated frames and scenes in the RZDG format (docs/dataset_format.md), atomically.

Everything is formatted by the readers' ``format_*`` helpers or fixed printf formats, and PNGs are
encoded by OpenCV with fixed parameters, so the same inputs give the same bytes.
"""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from rzdg.format import format_calib, format_label, format_pose
from rzdg.structures.frames import Pose
from rzdg.utils.io import atomic_write_bytes, atomic_write_text

_PNG_PARAMS = [cv2.IMWRITE_PNG_COMPRESSION, 1]   # fast; noisy images hardly compress more


def _png(array: np.ndarray) -> bytes:
    ok, data = cv2.imencode('.png', array, _PNG_PARAMS)
    if not ok:
        raise RuntimeError('PNG encoding failed')
    return data.tobytes()


def clean_pose(pose: Pose) -> Pose:
    """Round angles as format_pose prints them, so 359.9999999 is written as 0 (not 360) and
    -1e-9 as 0 (not -0)."""
    return Pose(pose.lat_deg, pose.lon_deg, pose.alt_m, round(pose.roll_deg, 6) + 0.0,
                round(pose.pitch_deg, 6) + 0.0, round(pose.yaw_deg, 6) % 360.0)


def write_frame(root: Path, top: str, frame_id: str, calib, image_rgb, points, pose,
                labels=None, track_ids=None, mask=None):
    """One frame: calib, oxts, and image_0 / lidar / label_0 / track_0 / mask_0 when given
    (the geometry-only scenes of :mod:`rzdg.sim.synth` have no image or LiDAR)."""
    base = Path(root) / top
    atomic_write_text(base / 'calib' / f'{frame_id}.txt', format_calib(calib))
    if image_rgb is not None:
        bgr = np.ascontiguousarray(image_rgb[..., ::-1])
        atomic_write_bytes(base / 'image_0' / f'{frame_id}.png', _png(bgr))
    if points is not None:
        atomic_write_bytes(base / 'lidar' / f'{frame_id}.bin',
                           np.ascontiguousarray(points, dtype='<f4').tobytes())
    atomic_write_text(base / 'oxts' / f'{frame_id}.txt', format_pose(clean_pose(pose)))
    if labels is not None:
        atomic_write_text(base / 'label_0' / f'{frame_id}.txt',
                          ''.join(format_label(obj) for obj in labels))
        atomic_write_text(base / 'track_0' / f'{frame_id}.txt',
                          ''.join(f'{int(i)}\n' for i in track_ids))
    if mask is not None:
        atomic_write_bytes(base / 'mask_0' / f'{frame_id}.png', _png(mask))


def write_sequence(root: Path, scene: str, frame_ids, timestamps_s):
    lines = [f'# scene: {scene}\n'] + [f'{f} {t:.6f}\n' for f, t in zip(frame_ids, timestamps_s)]
    atomic_write_text(Path(root) / 'sequences' / f'{scene}.txt', ''.join(lines))


def write_geo_gt(root: Path, scene: str, rows):
    """rows: (object_id, class, lat_deg, lon_deg, alt_m) of every surveyed object."""
    text = '# object_id class lat_deg lon_deg alt_m (box centre from above, bottom face)\n'
    text += ''.join(f'{i} {c} {lat:.10f} {lon:.10f} {alt:.4f}\n' for i, c, lat, lon, alt in rows)
    atomic_write_text(Path(root) / 'geo_gt' / f'{scene}.txt', text)


def write_imageset(root: Path, name: str, frame_ids):
    atomic_write_text(Path(root) / 'ImageSets' / f'{name}.txt',
                      ''.join(f'{f}\n' for f in frame_ids))


def write_road(root: Path, scene: str, record: dict):
    """``road/<scene>.json``: the scene's road model and zone truth (:mod:`rzdg.format.road`)."""
    from rzdg.utils.io import atomic_dump_json
    atomic_dump_json(Path(root) / 'road' / f'{scene}.json', record)
