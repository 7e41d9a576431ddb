"""Command-line options that ``tools/train.py`` and ``tools/test.py`` share (mmdet3d / mmseg
names), and the keyword arguments of :func:`rzdg.apis.load_config` they stand for."""
from __future__ import annotations

import argparse
import os

from mmengine.config import DictAction


def add_common_args(parser: argparse.ArgumentParser):
    """``--work-dir``, ``--data-root``, ``--cfg-options``, ``--launcher``, ``--local-rank``."""
    parser.add_argument('--work-dir', help='the dir to save logs, models and metrics')
    parser.add_argument('--data-root', help="use this dataset root instead of the config's "
                                           '(every dataset, GT sampler and metric)')
    parser.add_argument('--cfg-options', nargs='+', action=DictAction,
                        help='override config settings, key=value (xxx=[a,b] for lists)')
    parser.add_argument('--launcher', choices=['none', 'pytorch', 'slurm', 'mpi'],
                        default='none', help='job launcher')
    parser.add_argument('--local_rank', '--local-rank', type=int, default=0)


def parse_common(parser: argparse.ArgumentParser, argv=None):
    """Parsed arguments, with ``LOCAL_RANK`` exported for the launcher when unset."""
    args = parser.parse_args(argv)
    if 'LOCAL_RANK' not in os.environ:
        os.environ['LOCAL_RANK'] = str(args.local_rank)
    return args


def load_kwargs(args) -> dict:
    """The common options as :func:`rzdg.apis.load_config` keyword arguments."""
    return dict(data_root=args.data_root, cfg_options=args.cfg_options, work_dir=args.work_dir,
                launcher=args.launcher)
