"""An RZDG-format dataset -> mmdet3d info files and the GT database, every frame checked first
(:func:`rzdg.datasets.check.check_frame`) and every file written atomically."""
from __future__ import annotations

import sys
from functools import lru_cache, partial
from multiprocessing import Pool
from pathlib import Path

from tqdm import tqdm

from rzdg.datasets.check import check_frame
from rzdg.datasets.gt_database import frame_gt_objects, group_by_class
from rzdg.datasets.infos import build_frame_info, info_metainfo
from rzdg.format import RZDGFormatError, RZDGRoot
from rzdg.utils.io import atomic_dump_pickle

SPLITS = ('train', 'val', 'test')


@lru_cache(maxsize=4)
def _root(root_dir: str) -> RZDGRoot:
    """One index per worker process: sequences and poses are parsed once, not per frame."""
    return RZDGRoot(root_dir)


def _frame_job(frame_id, root_dir, out_dir, with_gt_db):
    root = _root(root_dir)
    points = root.lidar(frame_id)   # read once: checked, then used for the boxes
    check_frame(root, frame_id, points)
    info = build_frame_info(root, frame_id, points=points)
    entries = frame_gt_objects(root, info, Path(out_dir), points) if with_gt_db else []
    return info, entries


def _frame_infos(root: RZDGRoot, frame_ids, out_dir: Path, with_gt_db: bool, workers: int,
                 desc: str) -> list:
    """(info, GT-database entries) of every frame, checked first, in ``workers`` processes."""
    job = partial(_frame_job, root_dir=str(root.root), out_dir=str(out_dir),
                  with_gt_db=with_gt_db)
    if workers > 1:
        with Pool(workers) as pool:
            return list(tqdm(pool.imap(job, frame_ids, chunksize=4), total=len(frame_ids),
                             desc=f'{desc} infos'))
    return [job(f) for f in tqdm(frame_ids, desc=f'{desc} infos')]


def create_sweep_infos(root_dir, splits=('val',), out_dir=None, workers: int = 1) -> dict:
    """Write ``rzdg_infos_<split>_sweeps.pkl``: every frame of the split's scenes, in time
    order, labels where a key frame has them, for a detector's predictions on every sweep
    (``tools/test.py ... --format-only``; the geo stage's ``--sweeps``). Returns the paths."""
    from rzdg.datasets.scenes import split_sweeps
    root = RZDGRoot(root_dir)
    out_dir = Path(out_dir or root_dir)
    written = {}
    for split in splits:
        frame_ids = split_sweeps(root, split)
        if not frame_ids:
            raise RZDGFormatError(root.root / 'ImageSets' / f'{split}.txt',
                                  'no frame of this split is in a sequences/<scene>.txt')
        results = _frame_infos(root, frame_ids, out_dir, False, workers, f'{split} sweeps')
        infos = {'metainfo': info_metainfo(split), 'data_list': [r[0] for r in results]}
        path = out_dir / f'rzdg_infos_{split}_sweeps.pkl'
        atomic_dump_pickle(path, infos)
        written[split] = path
        print(f'{split} sweeps: {len(frame_ids)} frames of '
              f'{len({i["scene"] for i in infos["data_list"]})} scenes -> {path}')
    return written


def create_infos(root_dir, out_dir=None, workers: int = 1, splits=SPLITS) -> dict[str, Path]:
    """Write ``rzdg_infos_<split>.pkl`` for every split that has an ImageSets file, and for
    train ``rzdg_dbinfos_train.pkl`` with ``kitti_gt_database/``; returns their paths. Bad
    input raises :class:`RZDGFormatError` naming the file, and that split's info file is not
    written."""
    root = RZDGRoot(root_dir)
    out_dir = Path(out_dir or root_dir)
    written = {}
    for split in splits:
        if not (root.root / 'ImageSets' / f'{split}.txt').is_file():
            continue
        frame_ids = root.split(split)
        if not frame_ids:
            print(f"warning: {root.root / 'ImageSets' / f'{split}.txt'}: empty split; a config "
                  'that trains or validates on it stops in tools/train.py', file=sys.stderr)
        results = _frame_infos(root, frame_ids, out_dir, split == 'train', workers, split)
        infos = {'metainfo': info_metainfo(split), 'data_list': [r[0] for r in results]}
        path = out_dir / f'rzdg_infos_{split}.pkl'
        atomic_dump_pickle(path, infos)
        written[split] = path
        if split == 'train':
            db = group_by_class(e for r in results for e in r[1])
            atomic_dump_pickle(out_dir / 'rzdg_dbinfos_train.pkl', db)
            written['dbinfos'] = out_dir / 'rzdg_dbinfos_train.pkl'
        print(f'{split}: {len(infos["data_list"])} frames, '
              f'{sum(len(i["instances"]) for i in infos["data_list"])} boxes -> {path}')
    if not written:
        raise RZDGFormatError(root.root / 'ImageSets', 'no split file (train/val/test.txt)')
    return written
