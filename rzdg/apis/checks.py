"""What ``tools/train.py`` checks before mmengine's Runner starts, each failure a typed error
naming the file or setting to change: the splits, the GT samplers, and on a machine without
CUDA whether a training step of the config's batch fits in memory."""
from __future__ import annotations

from rzdg.datasets.check import check_config_splits as check_splits
from rzdg.datasets.sampler_check import check_config_gt_samplers as check_gt_samplers

__all__ = ['check_splits', 'check_gt_samplers', 'check_memory']


def check_memory(cfg, config_path, measured_config: bool = True, progress=print) -> str | None:
    """The memory estimate of a training step of ``cfg``'s batch on this CPU-only machine
    (None with CUDA or a distributed launcher); raises
    :class:`~rzdg.utils.memory_check.MemoryCheckError` when it would not fit and
    :class:`~rzdg.utils.step_cost.StepMeasurementError` when measuring failed.

    ``measured_config``: ``cfg`` is the file as written, so its step cost may come from
    ``cpu_step.json``; otherwise (overrides applied) one step at batch 2 is measured in a child
    process, announced through ``progress``. See :mod:`rzdg.utils.memory_check`."""
    import torch

    from rzdg.utils import memory_check
    if torch.cuda.is_available() or cfg.launcher != 'none':
        return None
    cost = memory_check.cost_from_step_file(config_path) if measured_config else None
    if cost is None:
        progress('memory check: measuring one training step at batch '
                 f'{memory_check.measured_batch(cfg)} in a child process')
        cost = memory_check.measure_step_cost(cfg)
    return memory_check.check_memory(cfg, config_path, cost, memory_check.available_memory_gib())
