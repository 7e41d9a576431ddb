"""``TrainBudgetHook``: train within a wall-clock budget, with a last checkpoint.

A recipe's iteration count is sized on one machine; on a slower one a hard stop would cut a
one-cycle schedule at its peak learning rate. With ``fit_schedule=True`` the hook measures the
first iterations (and each validation run during training) and, when the schedule would not fit,
shrinks it: the part of the schedule still ahead is mapped onto the iterations that fit, so every
scheduler phase keeps its share of what is left and each phase still ends at its ``eta_min``.
The pace is that of the iterations since the previous fit, so a slow spell (another job on the
cores) shrinks the schedule only while it lasts: once the machine is fast again the next refit
lengthens it back, never beyond the recipe's length. Elapsed time and the fitted length live in
the message hub, which checkpoints carry, so a resumed run keeps its budget and refits.
"""
from __future__ import annotations

import time
from collections import Counter

from mmengine.hooks import Hook
from mmengine.registry import HOOKS

def _schedulers(runner) -> list:
    found = runner.param_schedulers or []
    if isinstance(found, dict):
        return [s for group in found.values() for s in group]
    return list(found)


def _refit_linear(scheduler, new_total: int) -> None:
    """A running LinearLR-style phase (factor ``start_factor`` -> ``end_factor`` over
    ``total_iters`` steps) given ``new_total`` steps: ``start_factor`` is re-based so the
    factor it holds now stays and the chain still reaches ``end_factor`` at the new last step."""
    k, old = scheduler.last_step, scheduler.total_iters
    start, end = scheduler.start_factor, scheduler.end_factor
    if 0 < k < new_total and old > 0:
        now = start + k * (end - start) / old
        scheduler.start_factor = (now - k * end / new_total) / (1 - k / new_total)
    scheduler.total_iters = new_total


def shrink_schedulers(schedulers, done: int, planned: int, new_max: int) -> None:
    """Map the schedule still ahead (iterations ``done``..``planned``) onto ``done``..``new_max``
    (shorter or longer).

    Boundaries already passed stay; later ones move proportionally, so phases stay contiguous.
    A phase's step count becomes its last step, ``end - 1 - begin``: a cosine's ``T_max`` and a
    poly's ``total_iters`` (mmengine's chainable forms reach ``eta_min`` exactly at that step
    from whatever value they hold, so a phase that is running when it is refitted still ends
    annealed; mmengine fixes ``total_iters`` at construction, so a moved ``end`` alone leaves
    the decay running toward the old one); a linear phase's ``total_iters`` with its start
    re-based (:func:`_refit_linear`); a multi-step phase's milestones move with the boundaries
    (unmoved, a milestone past the new end would never decay the rate)."""
    ratio = (new_max - done) / (planned - done)

    def moved(boundary: int) -> int:
        # at least 2 ahead: the rate of iteration ``done`` is already set, so a phase ending at
        # done + 1 could not take its new step count into account
        return boundary if boundary <= done else done + max(2, round((boundary - done) * ratio))

    for scheduler in schedulers:
        if scheduler.end <= done or scheduler.end > planned:   # finished, or open-ended
            continue
        old_begin = scheduler.begin
        scheduler.begin = moved(scheduler.begin)
        scheduler.end = moved(scheduler.end)
        if hasattr(scheduler, 'milestones'):     # MultiStepLR: steps counted from ``begin``
            scheduler.milestones = Counter(
                {moved(old_begin + m) - scheduler.begin: n
                 for m, n in scheduler.milestones.items()})
        steps = max(1, scheduler.end - 1 - scheduler.begin)
        if hasattr(scheduler, 'T_max'):
            scheduler.T_max = steps
        elif hasattr(scheduler, 'start_factor') and hasattr(scheduler, 'total_iters'):
            _refit_linear(scheduler, steps)
        elif hasattr(scheduler, 'total_iters'):
            scheduler.total_iters = steps


@HOOKS.register_module()
class TrainBudgetHook(Hook):
    """Stops the train loop once ``minutes`` of training (validations included) have passed;
    the loop then ends as after its last iteration, so the CheckpointHook's ``save_last`` and the
    final validation still run. ``fit_schedule`` fits the schedule to the budget after
    ``calibrate_iters`` timed iterations (the first one of a run, warm-up, is not timed) and
    again after each validation, from the pace since the previous fit; a resumed run times
    itself anew and refits."""

    priority = 'VERY_LOW'
    ELAPSED_KEY = 'train_budget_elapsed_s'
    FITTED_KEY = 'train_budget_fitted_iters'

    def __init__(self, minutes: float, fit_schedule: bool = False, calibrate_iters: int = 20):
        if not minutes > 0:
            raise ValueError(f'TrainBudgetHook: minutes must be > 0, got {minutes}')
        if calibrate_iters < 1:
            raise ValueError(f'TrainBudgetHook: calibrate_iters must be >= 1, got '
                             f'{calibrate_iters}')
        self.minutes = float(minutes)
        self.fit_schedule = fit_schedule
        self.calibrate_iters = int(calibrate_iters)
        self._recipe_iters = None
        self._reset(start=None, first_iter=0, prior_s=0.0)

    def _reset(self, start, first_iter: int, prior_s: float) -> None:
        self._start = start
        self._first_iter = first_iter   # the iteration this run (fresh or resumed) starts at
        self._prior_s = prior_s         # budget used before a resume
        self._timed_from = None         # (time, iteration, validation s so far) the pace is
                                        # measured from: the warm-up's end, then the last fit
        self._val_start = None          # start of the running validation
        self._val_s = 0.0               # the last validation's duration
        self._val_total_s = 0.0         # validation time since timing began

    def before_train(self, runner) -> None:
        loop, hub = runner.train_loop, runner.message_hub
        resumed = loop.iter > 0
        prior = float(hub.get_info(self.ELAPSED_KEY) or 0.0) if resumed else 0.0
        fitted = hub.get_info(self.FITTED_KEY) if resumed else None
        self._recipe_iters = loop.max_iters     # the longest a refit may make the schedule
        if fitted is not None and loop.iter < fitted < loop.max_iters:
            loop._max_iters = int(fitted)   # the schedulers were restored already fitted
            runner.logger.info(f'TrainBudgetHook: resumed at iteration {loop.iter} with '
                               f'{prior / 60:.1f} min used; fitted schedule of {fitted}')
        self._reset(start=time.monotonic(), first_iter=loop.iter, prior_s=prior)

    def _elapsed_s(self, now: float) -> float:
        return self._prior_s + now - self._start

    def before_train_iter(self, runner, batch_idx, data_batch=None) -> None:
        now = time.monotonic()
        elapsed_s = self._elapsed_s(now)
        elapsed_min = elapsed_s / 60.0
        runner.message_hub.update_info(self.ELAPSED_KEY, elapsed_s)
        loop = runner.train_loop
        if elapsed_min >= self.minutes and loop.iter + 1 < loop.max_iters:
            runner.logger.info(f'TrainBudgetHook: {elapsed_min:.1f} of {self.minutes:g} min '
                               f'used: iteration {loop.iter + 1} is the last')
            # this iteration becomes the last: CheckpointHook's save_last and the final
            # validation see it as such
            loop._max_iters = loop.iter + 1
            runner.message_hub.update_info('train_budget_stopped_at', loop.iter + 1)
        if loop.iter == self._first_iter + 1:     # the run's first iteration (warm-up) untimed
            self._timed_from = (now, loop.iter, self._val_total_s)
        elif (self.fit_schedule and self._timed_from is not None
              and loop.iter == self._first_iter + 1 + self.calibrate_iters):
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
        if (self.fit_schedule
                and runner.train_loop.iter > self._first_iter + self.calibrate_iters):
            self._fit(runner, now)

    def _fit(self, runner, now: float) -> None:
        loop = runner.train_loop
        done, planned = loop.iter, loop.max_iters       # iterations finished, planned
        t0, i0, val0 = self._timed_from
        if done <= i0 or done >= planned - 1:   # nothing timed yet, or too late to refit
            return
        # the pace since the last fit, validations excluded (data loading included)
        s_per_iter = (now - t0 - (self._val_total_s - val0)) / (done - i0)
        self._timed_from = (now, done, self._val_total_s)
        longest = max(planned, self._recipe_iters or planned)
        new_max = self.fitting_iters(runner, done, longest, s_per_iter, now)
        if new_max == planned:
            return
        shrink_schedulers(_schedulers(runner), done, planned, new_max)
        loop._max_iters = new_max
        runner.message_hub.update_info(self.FITTED_KEY, new_max)
        verdict = (f'does not fit {self.minutes:g} min; shrunk' if new_max < planned else
                   f'leaves time in {self.minutes:g} min; lengthened')
        runner.logger.info(
            f'TrainBudgetHook: {s_per_iter:.2f} s/iter, {self._val_s:.0f} s per validation: the '
            f'{planned}-iteration schedule {verdict} to {new_max} iterations '
            f'(x{new_max / planned:.3f})')

    def fitting_iters(self, runner, done: int, planned: int, s_per_iter: float,
                      now: float) -> int:
        """The largest iteration count <= ``planned`` whose projected wall time fits."""
        left_s = self.minutes * 60.0 - self._elapsed_s(now)
        interval = getattr(runner.train_loop, 'val_interval', 0) or 0
        n = planned
        for _ in range(20):      # vals depend on n: iterate to the fixed point (monotone)
            vals = (n // interval - done // interval + (n % interval != 0)) if interval else 0
            fit = done + int((left_s - vals * self._val_s) / s_per_iter)
            if fit >= n:
                break
            n = max(done + 2, fit)
        return n
