"""3D predictions as KITTI result objects, one builder for both RZDG metrics: ``RZDGKittiMetric``
writes them to ``pred_dir``, ``RZDGGeoMetric`` hands the same boxes (rzdg/evaluation/valid_boxes.py)
to the geo pipeline in memory."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from rzdg.format import LabelObject, format_label
from rzdg.utils.io import atomic_write_text

# format_label's decimals: objects carry the values their result file holds, so scoring them in
# memory or from the files (tools/geoloc.py --pred) gives the same numbers
RESULT_DECIMALS = 4


def _at_file_precision(values) -> np.ndarray:
    return np.array([round(float(v), RESULT_DECIMALS) for v in np.ravel(values)])


def result_object(cls: str, location_rect, dims_hwl, rotation_y: float, score: float,
                  alpha: float | None = None, bbox2d=None) -> LabelObject:
    """One predicted box (camera-rect bottom centre, ``h w l``) as a scored KITTI object;
    ``alpha`` defaults to the box's observation angle, ``bbox2d`` to zeros."""
    location = _at_file_precision(location_rect)
    if alpha is None:
        alpha = float(rotation_y) - float(np.arctan2(location[0], location[2]))
    return LabelObject(
        cls=str(cls), truncated=0.0, occluded=0, alpha=float(_at_file_precision([alpha])[0]),
        bbox2d=_at_file_precision(np.zeros(4) if bbox2d is None else bbox2d),
        dims_hwl=_at_file_precision(dims_hwl), location_rect=location,
        rotation_y=float(_at_file_precision([rotation_y])[0]),
        score=float(_at_file_precision([score])[0]))


def write_prediction_files(pred_dir, objects_by_frame: dict) -> None:
    """``<pred_dir>/<frame>.txt`` (16 columns, empty when no box) for every frame, atomically."""
    for frame_id, objects in objects_by_frame.items():
        atomic_write_text(Path(pred_dir) / f'{frame_id}.txt',
                          ''.join(format_label(obj) for obj in objects))
