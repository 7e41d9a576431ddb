"""Train a detector or segmenter with mmengine's Runner (mmdet3d / mmseg style).

    python tools/train.py CONFIG [--work-dir DIR] [--resume [CKPT]] [--amp] [--force]
        [--cfg-options k=v ...] [--launcher none|pytorch|slurm|mpi]

Before the Runner starts it checks the splits, the GT sampler's classes and, on a machine
without CUDA, whether a training step of the config's batch fits in the available memory.
"""
from __future__ import annotations

import argparse
import os
import os.path as osp
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mmengine.config import Config, DictAction  # noqa: E402
from mmengine.runner import Runner  # noqa: E402

from rzdg.utils.config import set_data_root  # noqa: E402


def add_common_args(parser: argparse.ArgumentParser):
    """Arguments tools/train.py and tools/test.py share (mmdet3d / mmseg names)."""
    parser.add_argument('--data-root', help="use this dataset root instead of the config's "
                                           '(every dataset, GT sampler and metric)')
    parser.add_argument('--cfg-options', nargs='+', action=DictAction,
                        help='override config settings, key=value (xxx=[a,b] for lists)')
    parser.add_argument('--launcher', choices=['none', 'pytorch', 'slurm', 'mpi'],
                        default='none', help='job launcher')
    parser.add_argument('--local_rank', '--local-rank', type=int, default=0)


def finish_args(args):
    if 'LOCAL_RANK' not in os.environ:
        os.environ['LOCAL_RANK'] = str(args.local_rank)
    return args


def load_config(args) -> Config:
    """The config with --data-root, --cfg-options, --work-dir and the launcher applied."""
    cfg = Config.fromfile(args.config)
    cfg.launcher = args.launcher
    if args.data_root is not None:
        set_data_root(cfg, args.data_root)
    if args.cfg_options is not None:
        cfg.merge_from_dict(args.cfg_options)
    if args.work_dir is not None:
        cfg.work_dir = args.work_dir
    elif cfg.get('work_dir', None) is None:
        cfg.work_dir = osp.join('./work_dirs', osp.splitext(osp.basename(args.config))[0])
    use_cpu_collectives(cfg)
    return cfg


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description='Train an RZDG model')
    parser.add_argument('config', help='train config file path')
    parser.add_argument('--work-dir', help='the dir to save logs and models')
    parser.add_argument('--amp', action='store_true', help='automatic mixed precision (GPU)')
    parser.add_argument('--auto-scale-lr', action='store_true',
                        help='scale the learning rate with the total batch size')
    parser.add_argument('--resume', nargs='?', type=str, const='auto',
                        help='resume from CKPT, or from the latest checkpoint of the work dir')
    parser.add_argument('--force', action='store_true',
                        help='skip the memory check on CPU: train even if a step of the batch '
                             'would not fit in the available memory')
    add_common_args(parser)
    return finish_args(parser.parse_args(argv))


def build_config(args) -> Config:
    cfg = load_config(args)
    if args.amp:
        import torch
        if not torch.cuda.is_available():
            raise SystemExit('--amp needs a CUDA device (mmengine AmpOptimWrapper)')
        cfg.optim_wrapper.type = 'AmpOptimWrapper'
        cfg.optim_wrapper.loss_scale = 'dynamic'
    if args.auto_scale_lr:
        cfg.auto_scale_lr = dict(cfg.get('auto_scale_lr', {}), enable=True)
    if args.resume == 'auto':
        cfg.resume, cfg.load_from = True, None
    elif args.resume is not None:
        cfg.resume, cfg.load_from = True, args.resume
    return cfg


def check_splits(cfg: Config, loops):
    """Stop, naming ``ImageSets/<split>.txt``, if a loop's split is missing or empty (else
    mmengine fails much later, inside its dataloader or metric)."""
    from rzdg.datasets.check import check_config_splits
    from rzdg.datasets.readers import RZDGFormatError
    try:
        check_config_splits(cfg, loops)
    except RZDGFormatError as err:
        raise SystemExit(f'error: {err}') from None


def check_gt_samplers(cfg: Config):
    """Stop, naming the class, its entries through each filter and the fix, if a GT sampler of
    the train pipeline keeps no entry of a class it samples (mmdet3d's ObjectSample would fail
    in the first batch)."""
    from rzdg.datasets.sampler_check import GTSamplerError, check_config_gt_samplers
    try:
        check_config_gt_samplers(cfg)
    except GTSamplerError as err:
        raise SystemExit(f'error: {err}') from None


def check_memory(cfg: Config, args):
    """On a machine without CUDA, stop if a training step of the config's batch would not fit
    in the available memory (the kernel would kill it without a message); else print the
    estimate and the time per iteration. See rzdg/utils/memory_check.py."""
    import torch
    if torch.cuda.is_available() or cfg.launcher != 'none':
        return
    if args.force:
        print('memory check: skipped (--force)', flush=True)
        return
    from rzdg.utils import memory_check
    from rzdg.utils.step_cost import StepMeasurementError
    # cpu_step.json measured the config as written: not with --cfg-options changes
    cost = memory_check.cost_from_step_file(args.config) if args.cfg_options is None else None
    if cost is None:
        print('memory check: measuring one training step at batch 1 in a child process',
              flush=True)
        try:
            cost = memory_check.measure_step_cost(cfg)
        except StepMeasurementError as err:
            raise SystemExit(f'error: {err}\n(--force skips the memory check)') from None
    try:
        estimate = memory_check.check_memory(cfg, args.config, cost,
                                             memory_check.available_memory_gib())
    except memory_check.MemoryCheckError as err:
        raise SystemExit(f'error: {err}') from None
    print(f'memory check: {estimate}', flush=True)


def use_cpu_collectives(cfg: Config):
    """nccl needs CUDA: on a CPU-only machine distributed runs use gloo."""
    import torch
    dist_cfg = cfg.setdefault('env_cfg', {}).setdefault('dist_cfg', {})
    if not torch.cuda.is_available() and dist_cfg.get('backend', 'nccl') == 'nccl':
        dist_cfg['backend'] = 'gloo'


def main(argv=None):
    args = parse_args(argv)
    cfg = build_config(args)
    import torch
    from rzdg.utils.cpu_guard import gpu_sized_warning
    warning = gpu_sized_warning(cfg, args.config, torch.cuda.is_available())
    if warning:
        print(f'WARNING: {warning}', file=sys.stderr, flush=True)
    check_splits(cfg, ('train', 'val'))
    check_gt_samplers(cfg)
    check_memory(cfg, args)
    runner = Runner.from_cfg(cfg)
    runner.train()


if __name__ == '__main__':
    main()
