"""Checks of an RZDG dataset before long work: every frame's files decode and agree.

``tools/create_data.py`` runs :func:`check_frame` on each frame it converts and
``tools/check_data.py`` on a whole root; :func:`check_config_splits` lets ``tools/train.py`` /
``tools/test.py`` stop on an empty split before mmengine builds a dataloader.
"""
from __future__ import annotations

import re
from pathlib import Path

from rzdg.format import (RZDGFormatError, RZDGRoot, read_image_size, read_imageset,
                                   read_mask)

# rzdg_infos_<split>.pkl, and rzdg_infos_<split>_sweeps.pkl (every sweep of the split's scenes)
_INFO_NAME = re.compile(r'rzdg_infos_(\w+?)(?:_sweeps)?\.pkl$')


def check_frame(root: RZDGRoot, frame_id: str, points=None):
    """Raise :class:`RZDGFormatError` for the first bad file of a frame: calibration, pose,
    image (fully decoded), mask (values and size), LiDAR scan (empty or truncated), labels.
    ``points``: the scan if the caller has already read it."""
    root.calib(frame_id)
    root.pose(frame_id)
    height, width = read_image_size(root.path(frame_id, 'image_0'), decode=True)
    mask_path = root.path(frame_id, 'mask_0')
    if mask_path.is_file():
        mask = read_mask(mask_path)
        if mask.shape != (height, width):
            raise RZDGFormatError(mask_path, f'mask is {mask.shape[1]}x{mask.shape[0]} '
                                             f'pixels, its image is {width}x{height}')
    if points is None:
        points = root.lidar(frame_id)          # truncated scans raise here
    if len(points) == 0:
        raise RZDGFormatError(root.path(frame_id, 'lidar'), 'empty point cloud (0 points)')
    if root.has_labels(frame_id):
        labels = root.labels(frame_id)
        root.track_ids(frame_id, len(labels))


def check_dataset(root_dir, splits=('train', 'val', 'test'), max_errors: int = 20):
    """``(errors, notes)``: every problem of the splits' frames (at most ``max_errors``) and
    the empty ImageSets files (legal, but no config can train or validate on them)."""
    root = RZDGRoot(root_dir)
    errors, notes, seen = [], [], set()
    for split in splits:
        path = root.root / 'ImageSets' / f'{split}.txt'
        if not path.is_file():
            continue
        try:
            ids = read_imageset(path)
        except RZDGFormatError as err:
            errors.append(str(err))
            continue
        if not ids:
            notes.append(f'{path}: empty split {split!r} (no frame ids)')
        for frame_id in ids:
            if frame_id in seen:
                continue
            seen.add(frame_id)
            try:
                check_frame(root, frame_id)
            except RZDGFormatError as err:
                errors.append(str(err))
            if len(errors) >= max_errors:
                return errors, notes
    return errors, notes


def _dataset_cfgs(node):
    """The innermost dataset dicts of a dataloader's (possibly wrapped) dataset config."""
    inner = node.get('dataset')
    if isinstance(inner, dict):
        yield from _dataset_cfgs(inner)
    elif isinstance(node.get('datasets'), (list, tuple)):
        for d in node['datasets']:
            yield from _dataset_cfgs(d)
    else:
        yield node


def split_file_of(dataset_cfg) -> Path | None:
    """The ImageSets file behind an RZDG dataset config (detector infos or seg list)."""
    ann = dataset_cfg.get('ann_file')
    if not isinstance(ann, str):
        return None
    root = Path(dataset_cfg.get('data_root') or '')
    if dataset_cfg.get('type') == 'RZDGSegDataset':
        return root / ann
    match = _INFO_NAME.search(ann)
    if dataset_cfg.get('type') == 'RZDGDataset' and match:
        return root / 'ImageSets' / f'{match.group(1)}.txt'
    return None


def check_config_splits(cfg, loops=('train', 'val', 'test')):
    """Raise :class:`RZDGFormatError` naming ``ImageSets/<split>.txt`` if a split that one of
    the config's loops needs is missing or empty."""
    for loop in loops:
        loader = cfg.get(f'{loop}_dataloader')
        if not loader or (loop != 'train' and cfg.get(f'{loop}_cfg') is None):
            continue
        for dataset in _dataset_cfgs(loader['dataset']):
            path = split_file_of(dataset)
            if path is None:
                continue
            if not path.is_file():
                raise RZDGFormatError(path, f'missing file (the {loop} loop of the config '
                                            'reads this split)')
            if not read_imageset(path):
                raise RZDGFormatError(path, f'empty split: the {loop} loop of the config needs '
                                            'at least one frame (a dataset of one scene has '
                                            'no val scene; regenerate with more scenes or '
                                            'drop the val loop)')
