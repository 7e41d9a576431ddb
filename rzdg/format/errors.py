"""The format's error and the line reader every text file of it goes through: malformed
input raises :class:`RZDGFormatError` naming the file and the 1-based line."""
from __future__ import annotations

import math
from pathlib import Path


class RZDGFormatError(ValueError):
    """Malformed RZDG file; the message names the file and, where known, the line."""

    def __init__(self, path, message: str, line_no: int | None = None):
        where = f'{path}' if line_no is None else f'{path}:{line_no}'
        super().__init__(f'{where}: {message}')
        self.path, self.message, self.line_no = str(path), message, line_no

    def __reduce__(self):
        # picklable with its own arguments, so it crosses worker-process boundaries intact
        return type(self), (self.path, self.message, self.line_no)


def text_fields(path, comments: bool = True):
    """(line_no, fields) of the non-empty lines of a text file; lines starting with '#' are
    skipped when ``comments``."""
    path = Path(path)
    if not path.is_file():
        raise RZDGFormatError(path, 'missing file')
    with open(path, encoding='ascii', errors='replace') as f:
        for line_no, line in enumerate(f, 1):
            fields = line.split()
            if fields and not (comments and fields[0].startswith('#')):
                yield line_no, fields


def parse_floats(fields, path, line_no, what='value'):
    """The fields as floats; a non-numeric or non-finite one raises, naming the line."""
    try:
        values = [float(v) for v in fields]
    except ValueError as err:
        raise RZDGFormatError(path, f'non-numeric {what}: {err}', line_no) from None
    if not all(math.isfinite(v) for v in values):
        raise RZDGFormatError(path, f'NaN or infinite {what}', line_no)
    return values
