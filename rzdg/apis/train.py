"""Train a built config with mmengine's Runner, after the pre-training checks."""
from __future__ import annotations

import sys

from mmengine.runner import Runner

from rzdg.apis.checks import check_gt_samplers, check_memory, check_splits


def check_training(cfg, config_path, force: bool = False, measured_config: bool = True,
                   progress=print):
    """Before anything is written: warn when ``config_path`` is a GPU recipe on a machine
    without CUDA, check the train / val splits, the GT samplers and (unless ``force``) the
    memory of a step; their errors propagate (:mod:`rzdg.apis.checks`)."""
    import torch

    from rzdg.utils.cpu_guard import gpu_sized_warning
    warning = gpu_sized_warning(cfg, config_path, torch.cuda.is_available())
    if warning:
        print(f'WARNING: {warning}', file=sys.stderr, flush=True)
    check_splits(cfg, ('train', 'val'))
    check_gt_samplers(cfg)
    if force:
        progress('memory check: skipped (--force)')
        return
    estimate = check_memory(cfg, config_path, measured_config, progress)
    if estimate is not None:
        progress(f'memory check: {estimate}')


def train_model(cfg) -> Runner:
    """Build mmengine's Runner from ``cfg`` and train; returns the runner. On a machine without
    CUDA, glibc keeps freed tensor memory mapped (:mod:`rzdg.utils.cpu_malloc`)."""
    from rzdg.utils.cpu_malloc import keep_freed_memory_on_cpu
    keep_freed_memory_on_cpu()
    runner = Runner.from_cfg(cfg)
    runner.train()
    return runner
