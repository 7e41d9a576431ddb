"""``geo_gt/<scene>.txt``: the surveyed objects of a scene in WGS84."""
from __future__ import annotations

import re
from dataclasses import dataclass

from rzdg.format.classes import normalize_class
from rzdg.format.errors import RZDGFormatError, parse_floats, text_fields


@dataclass
class GeoObject:
    """A surveyed object: WGS84 position of its box centre (alt: bottom), degrees."""

    object_id: int
    cls: str
    lat_deg: float
    lon_deg: float
    alt_m: float | None = None


def read_geo_gt(path) -> list[GeoObject]:
    """Read ``geo_gt/<scene>.txt`` (``object_id class lat lon [alt]``)."""
    objects, seen = [], set()
    for line_no, fields in text_fields(path):
        if len(fields) not in (4, 5):
            raise RZDGFormatError(path, f'{len(fields)} columns, expected 4 or 5 '
                                        '(object_id class lat lon [alt])', line_no)
        if not re.fullmatch(r'-?\d+', fields[0]):
            raise RZDGFormatError(path, f'object_id must be an integer, got {fields[0]!r}',
                                  line_no)
        obj_id = int(fields[0])
        if obj_id in seen:
            raise RZDGFormatError(path, f'duplicate object_id {obj_id}', line_no)
        seen.add(obj_id)
        cls = normalize_class(fields[1], path, line_no)
        values = parse_floats(fields[2:], path, line_no)
        objects.append(GeoObject(obj_id, cls, values[0], values[1],
                                 values[2] if len(values) == 3 else None))
    return objects
