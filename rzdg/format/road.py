"""``road/<scene>.json``: what an HD map holds of a scene's road (the centre line in WGS84 and
the lane layout) and, for evaluation, the truth of its roadwork zones (their surveyed objects
and the status of each lane of the direction of travel; :mod:`rzdg.structures.lanes`)."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rzdg.format.errors import RZDGFormatError
from rzdg.structures.lanes import STATUSES


@dataclass
class ZoneTruth:
    """A roadwork zone as laid out: its kind, surveyed objects and lane statuses (left-most
    lane of the direction of travel first)."""

    kind: str
    object_ids: list[int]
    lanes: list[str]


@dataclass
class RoadModel:
    """A scene's road: centre line (N, 2) lat/lon (degrees) in the direction of travel, lanes
    each way and their width; ``zones``: the truth, empty where none is recorded."""

    centre_latlon: np.ndarray
    lanes_right: int
    lanes_left: int
    lane_width_m: float
    zones: list[ZoneTruth] = field(default_factory=list)


def read_road(path) -> RoadModel:
    """Read and check a ``road/<scene>.json``; malformed content names the file and field."""
    path = Path(path)
    if not path.is_file():
        raise RZDGFormatError(path, 'missing file')
    try:
        rec = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise RZDGFormatError(path, f'not JSON ({err.msg})', err.lineno) from None
    for key in ('centre_line_latlon', 'lanes_right', 'lanes_left', 'lane_width_m'):
        if key not in rec:
            raise RZDGFormatError(path, f'missing key {key!r}')
    centre = np.asarray(rec['centre_line_latlon'], dtype=np.float64)
    if centre.ndim != 2 or centre.shape[1] != 2 or len(centre) < 2:
        raise RZDGFormatError(path, 'centre_line_latlon: expected at least 2 [lat, lon] points')
    if int(rec['lanes_right']) < 1 or float(rec['lane_width_m']) <= 0:
        raise RZDGFormatError(path, 'lanes_right must be >= 1 and lane_width_m > 0')
    zones = [_zone(z, path, k, int(rec["lanes_right"]))
             for k, z in enumerate(rec.get("zones", []))]
    return RoadModel(centre, int(rec['lanes_right']), int(rec['lanes_left']),
                     float(rec['lane_width_m']), zones)


def _zone(rec: dict, path, k: int, num_lanes: int) -> ZoneTruth:
    lanes = list(rec.get('lanes', []))
    if len(lanes) != num_lanes or any(s not in STATUSES for s in lanes):
        raise RZDGFormatError(path, f'zones[{k}].lanes: expected {num_lanes} of {STATUSES}, '
                                    f'got {lanes}')
    return ZoneTruth(str(rec.get('kind', '')), [int(i) for i in rec.get('object_ids', [])], lanes)
