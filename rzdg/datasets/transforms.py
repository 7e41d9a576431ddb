"""Data transforms RZDG adds to mmdet3d's (registered in mmdet3d's TRANSFORMS)."""
from __future__ import annotations

import numpy as np
from mmcv.transforms import BaseTransform
from mmdet3d.registry import TRANSFORMS

#: the caffe-style BGR mean the MVXNet recipe normalises by (configs/_base_/models/mvxnet_rzdg.py)
CAFFE_MEAN_BGR = (102.9801, 115.9465, 122.7717)


@TRANSFORMS.register_module()
class BlankImage(BaseTransform):
    """Replace the loaded image by a constant one of the same size, ``fill`` per channel (default
    the recipe's mean, which the data preprocessor normalises to zero): a fusion model then sees
    no camera evidence, so testing with and without it measures what its image branch adds.
    Geometry (image size, calibration, point projection) is left as it was."""

    def __init__(self, fill=CAFFE_MEAN_BGR):
        fill = np.asarray(fill, dtype=np.float32).reshape(-1)
        if fill.size not in (1, 3):
            raise ValueError(f'BlankImage: fill needs 1 or 3 values, got {fill.size}')
        self.fill = fill

    def transform(self, results: dict) -> dict:
        if 'img' not in results:
            raise KeyError('BlankImage: no "img" in the results; put it after LoadImageFromFile')
        img = results['img']
        channels = img.shape[-1] if img.ndim == 3 else 1
        if self.fill.size not in (1, channels):
            raise ValueError(f'BlankImage: {self.fill.size} fill values for a {channels}-channel '
                             'image')
        # float32, so the mean is exact (uint8 would round it); the preprocessor casts anyway
        results['img'] = np.broadcast_to(self.fill if img.ndim == 3 else self.fill[0],
                                         img.shape).astype(np.float32)
        return results

    def __repr__(self) -> str:
        return f'{type(self).__name__}(fill={self.fill.tolist()})'
