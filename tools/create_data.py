"""Convert an RZDG-format dataset into mmdet3d info files and the GT database.

    python tools/create_data.py --root data/rzdg_sim [--out DIR] [--workers N]

Writes ``rzdg_infos_{train,val,test}.pkl`` (splits whose ImageSets file exists),
``rzdg_dbinfos_train.pkl`` and ``kitti_gt_database/`` (:func:`rzdg.apis.create_infos`). Every
frame is checked first (:func:`rzdg.datasets.check.check_frame`, as ``tools/check_data.py``:
images fully decoded, mask sizes, empty or truncated scans). Every file is written atomically;
on bad input it exits non-zero naming the file and line, and writes no info file for that split.
"""
from __future__ import annotations

import argparse
import sys

from rzdg.apis import create_infos
from rzdg.format import RZDGFormatError


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--root', required=True, help='RZDG dataset root')
    parser.add_argument('--out', help='output folder (default: the root)')
    parser.add_argument('--workers', type=int, default=1, help='parallel worker processes')
    args = parser.parse_args(argv)
    try:
        create_infos(args.root, args.out, args.workers)
    except RZDGFormatError as err:
        print(f'error: {err}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
