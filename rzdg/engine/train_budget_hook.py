"""``TrainBudgetHook``: train within a wall-clock budget, with a last checkpoint.

A recipe's iteration count is sized on one machine; on a slower one a hard stop would cut a
one-cycle schedule at its peak learning rate. With ``fit_schedule=True`` the hook measures the
first iterations (and each validation run during training) and, when the schedule would not fit,
shrinks it: the loop's ``max_iters`` and every parameter scheduler's ``begin`` / ``end`` /
``T_max`` scale by the same factor, so the schedule still completes. It never lengthens one.
"""
from __future__ import annotations

import time

from mmengine.hooks import Hook
from mmengine.registry import HOOKS

def _schedulers(runner) -> list:
    found = runner.param_schedulers or []
    if isinstance(found, dict):
        return [s for group in found.values() for s in group]
    return list(found)


@HOOKS.register_module()
class TrainBudgetHook(Hook):
    """Stops the train loop once ``minutes`` of training (validations included) have passed;
    the loop then ends as after its last iteration, so the CheckpointHook's ``save_last`` and the
    final validation still run. ``fit_schedule`` shrinks the schedule to the budget after
    ``calibrate_iters`` timed iterations (the first one, warm-up, is not timed) and again after
    each validation."""

    priority = 'VERY_LOW'

    def __init__(self, minutes: float, fit_schedule: bool = False, calibrate_iters: int = 20):
        if not minutes > 0:
            raise ValueError(f'TrainBudgetHook: minutes must be > 0, got {minutes}')
        if calibrate_iters < 1:
            raise ValueError(f'TrainBudgetHook: calibrate_iters must be >= 1, got '
                             f'{calibrate_iters}')
        self.minutes = float(minutes)
        self.fit_schedule = fit_schedule
        self.calibrate_iters = int(calibrate_iters)
        self._reset(start=None)

    def _reset(self, start) -> None:
        self._start = start
        self._timed_from = None     # (time, iteration) when timing began, after the warm-up
        self._val_start = None      # start of the running validation
        self._val_s = 0.0           # the last validation's duration
        self._val_total_s = 0.0     # validation time since timing began

    def before_train(self, runner) -> None:
        self._reset(start=time.monotonic())

    def before_train_iter(self, runner, batch_idx, data_batch=None) -> None:
        now = time.monotonic()
        elapsed_min = (now - self._start) / 60.0
        loop = runner.train_loop
        if elapsed_min >= self.minutes and loop.iter + 1 < loop.max_iters:
            runner.logger.info(f'TrainBudgetHook: {elapsed_min:.1f} of {self.minutes:g} min '
                               f'used: iteration {loop.iter + 1} is the last')
            # this iteration becomes the last: CheckpointHook's save_last and the final
            # validation see it as such
            loop._max_iters = loop.iter + 1
            runner.message_hub.update_info('train_budget_stopped_at', loop.iter + 1)
        if loop.iter == 1:          # iteration 0 (warm-up) is not timed
            self._timed_from = (now, 1)
        elif (self.fit_schedule and self._timed_from is not None
              and loop.iter == 1 + self.calibrate_iters):
            self._fit(runner, now)

    def before_val_epoch(self, runner) -> None:
        self._val_start = time.monotonic()

    def after_val_epoch(self, runner, metrics=None) -> None:
        # validations inside training count against the budget: refit with their measured cost
        start, self._val_start = self._val_start, None
        if start is None or self._timed_from is None:   # a validation outside training
            return
        now = time.monotonic()
        self._val_s = now - start
        self._val_total_s += self._val_s
        if self.fit_schedule and runner.train_loop.iter > self.calibrate_iters:
            self._fit(runner, now)

    def _fit(self, runner, now: float) -> None:
        loop = runner.train_loop
        done, planned = loop.iter, loop.max_iters       # iterations finished, planned
        t0, i0 = self._timed_from
        s_per_iter = (now - t0 - self._val_total_s) / (done - i0)   # data loading included
        new_max = self.fitting_iters(runner, done, planned, s_per_iter, now)
        if new_max >= planned:
            return
        scale = new_max / planned
        for scheduler in _schedulers(runner):
            if scheduler.end <= done:         # finished: leave it as it ran
                continue
            if scheduler.begin > done:
                scheduler.begin = round(scheduler.begin * scale)
            scheduler.end = max(done + 1, round(scheduler.end * scale))
            if hasattr(scheduler, 'T_max'):   # cosine: a duration, it shrinks with the phase
                scheduler.T_max = max(1, round(scheduler.T_max * scale))
        loop._max_iters = new_max
        runner.message_hub.update_info('train_budget_fitted_iters', new_max)
        runner.logger.info(
            f'TrainBudgetHook: {s_per_iter:.2f} s/iter, '
            f'{self._val_s:.0f} s per validation: the {planned}-iteration schedule does not fit '
            f'{self.minutes:g} min; shrunk to {new_max} iterations (x{scale:.3f})')

    def fitting_iters(self, runner, done: int, planned: int, s_per_iter: float,
                      now: float) -> int:
        """The largest iteration count <= ``planned`` whose projected wall time fits."""
        left_s = self.minutes * 60.0 - (now - self._start)
        interval = getattr(runner.train_loop, 'val_interval', 0) or 0
        n = planned
        for _ in range(20):      # vals depend on n: iterate to the fixed point (monotone)
            vals = (n // interval - done // interval + (n % interval != 0)) if interval else 0
            fit = done + int((left_s - vals * self._val_s) / s_per_iter)
            if fit >= n:
                break
            n = max(done + 1, fit)
        return n
