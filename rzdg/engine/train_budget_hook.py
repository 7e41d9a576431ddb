"""``TrainBudgetHook``: end training after a wall-clock budget, with a last checkpoint."""
from __future__ import annotations

import time

from mmengine.hooks import Hook
from mmengine.registry import HOOKS


@HOOKS.register_module()
class TrainBudgetHook(Hook):
    """Stops the train loop once ``minutes`` of training have passed (CPU benchmarks run each
    recipe within a fixed budget); the loop then ends as after its last iteration, so the
    CheckpointHook's ``save_last`` and the final validation still run."""

    priority = 'VERY_LOW'

    def __init__(self, minutes: float):
        if not minutes > 0:
            raise ValueError(f'TrainBudgetHook: minutes must be > 0, got {minutes}')
        self.minutes = float(minutes)

    def before_train(self, runner) -> None:
        self._start = time.monotonic()

    def before_train_iter(self, runner, batch_idx, data_batch=None) -> None:
        elapsed_min = (time.monotonic() - self._start) / 60.0
        loop = runner.train_loop
        if elapsed_min >= self.minutes and loop.iter + 1 < loop.max_iters:
            runner.logger.info(f'TrainBudgetHook: {elapsed_min:.1f} of {self.minutes:g} min '
                               f'used: iteration {loop.iter + 1} is the last')
            # this iteration becomes the last: CheckpointHook's save_last and the final
            # validation see it as such
            loop._max_iters = loop.iter + 1
            runner.message_hub.update_info('train_budget_stopped_at', loop.iter + 1)
