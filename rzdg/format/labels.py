"""``label_0/<frame>.txt`` (KITTI labels; 16 columns with a score: prediction files) and
``track_0/<frame>.txt`` (the surveyed object id of each label line)."""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from rzdg.format.classes import normalize_class
from rzdg.format.errors import RZDGFormatError, parse_floats, text_fields


@dataclass
class LabelObject:
    """One KITTI label line; location is the bottom centre in camera-rect."""

    cls: str
    truncated: float
    occluded: int
    alpha: float
    bbox2d: np.ndarray          # x1 y1 x2 y2 (pixels)
    dims_hwl: np.ndarray        # h w l (m)
    location_rect: np.ndarray   # x y z (m)
    rotation_y: float           # rad
    score: float | None = None
    line_no: int = 0

    @property
    def box_cam(self) -> np.ndarray:
        """``x y z h w l ry`` as used by :func:`rzdg.structures.frames.cam_boxes_to_lidar`."""
        return np.concatenate([self.location_rect, self.dims_hwl, [self.rotation_y]])


def read_label(path, with_score: bool | None = None) -> list[LabelObject]:
    """Read a KITTI label (15 columns) or prediction (16 columns, with score) file."""
    objects = []
    allowed = {True: (16,), False: (15,), None: (15, 16)}[with_score]
    for line_no, fields in text_fields(path, comments=False):
        if len(fields) not in allowed:
            raise RZDGFormatError(path, f'{len(fields)} columns, expected '
                                        f'{" or ".join(map(str, allowed))}', line_no)
        # KITTI class names have no spaces ('Road_beacon'): a space adds a column
        cls = normalize_class(fields[0], path, line_no)
        v = parse_floats(fields[1:], path, line_no)
        if v[1] != int(v[1]) or not 0 <= v[1] <= 3:
            raise RZDGFormatError(path, f'occluded must be 0..3, got {fields[2]}', line_no)
        objects.append(LabelObject(
            cls=cls, truncated=v[0], occluded=int(v[1]), alpha=v[2],
            bbox2d=np.array(v[3:7]), dims_hwl=np.array(v[7:10]),
            location_rect=np.array(v[10:13]), rotation_y=v[13],
            score=v[14] if len(v) == 15 else None, line_no=line_no))
    return objects


def format_label(obj: LabelObject) -> str:
    """LabelObject -> one KITTI line (16 columns when it has a score)."""
    values = [obj.truncated, obj.occluded, obj.alpha, *obj.bbox2d, *obj.dims_hwl,
              *obj.location_rect, obj.rotation_y]
    text = obj.cls + ' ' + ' '.join(
        str(int(x)) if i == 1 else f'{x:.4f}' for i, x in enumerate(values))
    return text + (f' {obj.score:.4f}' if obj.score is not None else '') + '\n'


def kitti_difficulty(obj: LabelObject) -> int:
    """KITTI criteria as mmdet3d applies them (2D height strictly above 40/25/25 px):
    0 easy, 1 moderate, 2 hard, -1 none."""
    height = obj.bbox2d[3] - obj.bbox2d[1]
    for level, (min_h, max_occ, max_trunc) in enumerate(
            [(40, 0, 0.15), (25, 1, 0.30), (25, 2, 0.50)]):
        if height > min_h and obj.occluded <= max_occ and obj.truncated <= max_trunc:
            return level
    return -1


def read_track_ids(path, num_labels: int | None = None) -> np.ndarray:
    """Read ``track_0/<frame>.txt``: one geo object id per label line (-1 = not surveyed)."""
    ids = []
    for line_no, fields in text_fields(path):
        if len(fields) != 1 or not re.fullmatch(r'-?\d+', fields[0]):
            raise RZDGFormatError(path, f'expected one integer, got {" ".join(fields)!r}',
                                  line_no)
        ids.append(int(fields[0]))
    if num_labels is not None and len(ids) != num_labels:
        raise RZDGFormatError(path, f'{len(ids)} ids for {num_labels} label lines')
    return np.array(ids, dtype=np.int64)
