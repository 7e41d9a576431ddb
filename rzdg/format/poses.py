"""GNSS/INS poses (``oxts``) and scene sequences (``sequences/<scene>.txt``: frames in time
order)."""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rzdg.format.errors import RZDGFormatError, parse_floats, text_fields
from rzdg.structures.frames import Pose

_SCENE_NAME = re.compile(r'^[A-Za-z0-9_\-]+$')


def _pose(fields, path, line_no) -> Pose:
    if len(fields) != 6:
        raise RZDGFormatError(path, f'{len(fields)} numbers, expected 6 '
                                    '(lat lon alt roll pitch yaw)', line_no)
    lat, lon, alt, roll, pitch, yaw = parse_floats(fields, path, line_no)
    if not -90 <= lat <= 90 or not -180 <= lon <= 180:
        raise RZDGFormatError(path, f'latitude/longitude out of range: {lat}, {lon}', line_no)
    return Pose(lat, lon, alt, roll, pitch, yaw % 360.0)


def read_poses(path) -> list[Pose]:
    """Read an oxts file: one ``lat lon alt roll pitch yaw`` line per frame (degrees)."""
    return [_pose(fields, path, line_no) for line_no, fields in text_fields(path)]


def read_pose(path) -> Pose:
    """Read a per-frame ``oxts/<frame>.txt`` (exactly one pose)."""
    poses = read_poses(path)
    if len(poses) != 1:
        raise RZDGFormatError(path, f'{len(poses)} poses in a per-frame oxts file, expected 1')
    return poses[0]


def format_pose(pose: Pose) -> str:
    return (f'{pose.lat_deg:.10f} {pose.lon_deg:.10f} {pose.alt_m:.4f} {pose.roll_deg:.6f} '
            f'{pose.pitch_deg:.6f} {pose.yaw_deg:.6f}\n')


@dataclass
class Sequence:
    """Frames of one scene, in time order."""

    scene: str
    frame_ids: list
    timestamps_s: np.ndarray


def read_sequence(path) -> Sequence:
    """Read ``sequences/<scene>.txt`` (``frame_id timestamp_s`` lines)."""
    path = Path(path)
    scene = path.stem
    if not _SCENE_NAME.match(scene):
        raise RZDGFormatError(path, f'invalid scene name {scene!r}')
    frames, stamps = [], []
    for line_no, fields in text_fields(path):
        if len(fields) != 2:
            raise RZDGFormatError(path, f'{len(fields)} columns, expected 2 '
                                        '(frame_id timestamp_s)', line_no)
        stamp = parse_floats(fields[1:], path, line_no, 'timestamp')[0]
        if stamps and stamp <= stamps[-1]:
            raise RZDGFormatError(path, f'timestamp {stamp} not after {stamps[-1]}', line_no)
        frames.append(fields[0])
        stamps.append(stamp)
    if not frames:
        raise RZDGFormatError(path, 'empty sequence')
    return Sequence(scene, frames, np.array(stamps))
