"""The object classes of the RZDG format, in label order (class index = position), and the
class names label files may use for them."""
from __future__ import annotations

import re

from rzdg.format.errors import RZDGFormatError

CLASSES = ('road_beacon', 'barrier')
IGNORE_CLASS = 'DontCare'
_CLASS_ALIASES = {'roadbeacon': 'road_beacon', 'beacon': 'road_beacon', 'barrier': 'barrier'}


def normalize_class(name: str, path='<label>', line_no=None) -> str:
    """Map 'Road beacon', 'ROAD_BEACON', 'Barrier', ... to a canonical class or 'DontCare'."""
    if name == IGNORE_CLASS:
        return IGNORE_CLASS
    key = re.sub(r'[\s_\-]+', '', name).lower()
    if key in _CLASS_ALIASES:
        return _CLASS_ALIASES[key]
    raise RZDGFormatError(path, f'unknown class {name!r} (expected one of {CLASSES} or '
                                f'{IGNORE_CLASS!r})', line_no)
