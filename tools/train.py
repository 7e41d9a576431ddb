"""Train a detector or segmenter with mmengine's Runner (mmdet3d / mmseg style).

    python tools/train.py CONFIG [--work-dir DIR] [--resume [CKPT]] [--amp] [--force]
        [--cfg-options k=v ...] [--launcher none|pytorch|slurm|mpi]

Before the Runner starts it checks the splits, the GT sampler's classes and, on a machine
without CUDA, whether a training step of the config's batch fits in the available memory
(:func:`rzdg.apis.train_model`).
"""
from __future__ import annotations

import argparse

from rzdg.apis import build_train_config, check_training, train_model
from rzdg.apis.cli import add_common_args, load_kwargs, parse_common
from rzdg.format import RZDGFormatError
from rzdg.datasets.sampler_check import GTSamplerError
from rzdg.utils.memory_check import MemoryCheckError
from rzdg.utils.step_cost import StepMeasurementError


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description='Train an RZDG model')
    parser.add_argument('config', help='train config file path')
    parser.add_argument('--amp', action='store_true', help='automatic mixed precision (GPU)')
    parser.add_argument('--auto-scale-lr', action='store_true',
                        help='scale the learning rate with the total batch size')
    parser.add_argument('--resume', nargs='?', type=str, const='auto',
                        help='resume from CKPT, or from the latest checkpoint of the work dir')
    parser.add_argument('--force', action='store_true',
                        help='skip the memory check on CPU: train even if a step of the batch '
                             'would not fit in the available memory')
    add_common_args(parser)
    return parse_common(parser, argv)


def main(argv=None):
    args = parse_args(argv)
    try:
        cfg = build_train_config(args.config, amp=args.amp, auto_scale_lr=args.auto_scale_lr,
                                 resume=args.resume, **load_kwargs(args))
        check_training(cfg, args.config, force=args.force,
                       measured_config=args.cfg_options is None,
                       progress=lambda text: print(text, flush=True))
    except (RZDGFormatError, GTSamplerError, MemoryCheckError, ValueError) as err:
        raise SystemExit(f'error: {err}') from None
    except StepMeasurementError as err:
        raise SystemExit(f'error: {err}\n(--force skips the memory check)') from None
    train_model(cfg)


if __name__ == '__main__':
    main()
