#!/usr/bin/env python
"""Check an RZDG dataset before converting or training on it; every bad file named.

    python tools/check_data.py --root data/rzdg_sim [--splits train val test] [--max-errors 20]

Decodes every image, checks mask values and sizes against their image, LiDAR scans (empty,
truncated, NaN), calibration, poses, labels and track ids of each split's frames, and reports
empty ImageSets files (a note). Exits 1 if anything is wrong. ``tools/create_data.py`` runs the same
per-frame check.
"""
from __future__ import annotations

import argparse
import sys

from rzdg.datasets.check import check_dataset
from rzdg.format import RZDGFormatError


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--root', required=True, help='RZDG dataset root')
    parser.add_argument('--splits', nargs='+', default=['train', 'val', 'test'])
    parser.add_argument('--max-errors', type=int, default=20)
    args = parser.parse_args(argv)
    try:
        errors, notes = check_dataset(args.root, args.splits, args.max_errors)
    except RZDGFormatError as err:
        errors, notes = [str(err)], []
    for msg in notes:
        print(f'note: {msg}', file=sys.stderr)
    for msg in errors:
        print(f'error: {msg}', file=sys.stderr)
    if errors:
        return 1
    print(f'{args.root}: ok')
    return 0


if __name__ == '__main__':
    sys.exit(main())
