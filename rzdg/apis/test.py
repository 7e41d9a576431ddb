"""Test a built config with mmengine's Runner: its metrics plus the hooks' figures."""
from __future__ import annotations

import os.path as osp

from mmengine.runner import Runner

from rzdg.utils.io import atomic_dump_json


def metrics_with_hook_scalars(runner: Runner) -> dict:
    """``runner.test()``'s metrics plus the hooks' figures from the message hub (the config's
    InferenceTimeHook publishes ``inference_ms_per_frame`` there)."""
    from rzdg.engine.inference_time_hook import SCALAR
    metrics = runner.test()
    if SCALAR in runner.message_hub.log_scalars:
        metrics[SCALAR.split('/', 1)[1]] = runner.message_hub.get_scalar(SCALAR).current()
    return metrics


def run_test(cfg) -> dict:
    """Test with a built config (:func:`rzdg.apis.build_test_config`); writes
    ``<work_dir>/metrics.json``."""
    runner = Runner.from_cfg(cfg)
    metrics = metrics_with_hook_scalars(runner)
    if runner.rank == 0:
        path = osp.join(cfg.work_dir, 'metrics.json')
        atomic_dump_json(path, {k: float(v) if hasattr(v, '__float__') else v
                                for k, v in metrics.items()})
        runner.logger.info(f'metrics written to {path}')
    return metrics
