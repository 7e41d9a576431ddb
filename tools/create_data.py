"""Convert an RZDG-format dataset into mmdet3d info files and the GT database.

    python tools/create_data.py --root data/rzdg_sim [--out DIR] [--workers N]
    python tools/create_data.py --root data/rzdg_sim --sweeps val [train ...]

Writes ``rzdg_infos_{train,val,test}.pkl`` (splits whose ImageSets file exists),
``rzdg_dbinfos_train.pkl`` and ``kitti_gt_database/`` (:func:`rzdg.apis.create_infos`). Every
frame is checked first (:func:`rzdg.datasets.check.check_frame`, as ``tools/check_data.py``:
images fully decoded, mask sizes, empty or truncated scans). Every file is written atomically;
on bad input it exits non-zero naming the file and line, and writes no info file for that split.
``--sweeps SPLIT ...`` writes only ``rzdg_infos_<split>_sweeps.pkl``: every frame of the split's
scenes, unannotated sweeps included (:func:`rzdg.apis.create_sweep_infos`), for a detector's
predictions on every sweep (``tools/test.py CONFIG CKPT --format-only --ann-file ...``).
"""
from __future__ import annotations

import argparse
import sys

from rzdg.apis import create_infos, create_sweep_infos
from rzdg.format import RZDGFormatError


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--root', required=True, help='RZDG dataset root')
    parser.add_argument('--out', help='output folder (default: the root)')
    parser.add_argument('--workers', type=int, default=1, help='parallel worker processes')
    parser.add_argument('--sweeps', nargs='+', metavar='SPLIT',
                        choices=['train', 'val', 'test'],
                        help="only the sweep infos of these splits' scenes")
    args = parser.parse_args(argv)
    try:
        if args.sweeps:
            create_sweep_infos(args.root, args.sweeps, args.out, args.workers)
        else:
            create_infos(args.root, args.out, args.workers)
    except RZDGFormatError as err:
        print(f'error: {err}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
