"""The sensor files: ``lidar/<frame>.bin``, ``image_0/<frame>.png`` and the segmentation
``mask_0/<frame>.png``."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from rzdg.format.errors import RZDGFormatError


def read_lidar(path) -> np.ndarray:
    """Read ``lidar/<frame>.bin`` -> (N, 4) float32 x, y, z, intensity."""
    path = Path(path)
    if not path.is_file():
        raise RZDGFormatError(path, 'missing file')
    size = path.stat().st_size
    if size % 16:
        raise RZDGFormatError(path, f'truncated point cloud: {size} bytes is not a multiple '
                                    'of 16 (4 float32 per point)')
    points = np.fromfile(path, dtype='<f4').reshape(-1, 4)
    if not np.isfinite(points).all():
        raise RZDGFormatError(path, 'NaN or infinite coordinate')
    return points


def _read_png(path, flags):
    import cv2
    path = Path(path)
    if not path.is_file():
        raise RZDGFormatError(path, 'missing file')
    img = cv2.imread(str(path), flags)
    if img is None:
        raise RZDGFormatError(path, 'not a readable image')
    return img


def read_image(path) -> np.ndarray:
    """Read ``image_0/<frame>.png`` -> HxWx3 uint8 RGB."""
    import cv2
    img = _read_png(path, cv2.IMREAD_COLOR)
    return img[..., ::-1].copy()


def read_image_size(path, decode: bool = False) -> tuple[int, int]:
    """(height, width) of an image from its header; ``decode`` also decodes every pixel (a
    truncated PNG has a valid header)."""
    from PIL import Image, UnidentifiedImageError
    path = Path(path)
    if not path.is_file():
        raise RZDGFormatError(path, 'missing file')
    try:
        with Image.open(path) as img:
            if decode:
                img.load()
            width, height = img.size
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as err:
        if decode:
            raise RZDGFormatError(path, f'image does not decode ({err})') from None
        if isinstance(err, UnidentifiedImageError):
            raise RZDGFormatError(path, 'not a readable image') from None
        raise
    return height, width


def read_mask(path) -> np.ndarray:
    """Read ``mask_0/<frame>.png`` -> HxW uint8 class indices (0, 1, 2 or 255)."""
    import cv2
    mask = _read_png(path, cv2.IMREAD_UNCHANGED)
    if mask.ndim != 2 or mask.dtype != np.uint8:
        raise RZDGFormatError(path, f'mask must be 8-bit single-channel, got shape '
                                    f'{mask.shape} {mask.dtype}')
    bad = ~np.isin(mask, (0, 1, 2, 255))
    if bad.any():
        y, x = np.argwhere(bad)[0]
        raise RZDGFormatError(path, f'pixel ({x}, {y}) has value {mask[y, x]}, '
                                    'expected 0, 1, 2 or 255')
    return mask
