"""A training step that refuses non-finite updates: one bad batch then costs one step, not the
run (the CPU MVXNet benchmark's loss turned NaN at iteration 761-780 of 831 and every weight
with it).

- :class:`FiniteOptimWrapper` (``optim_wrapper=dict(type='FiniteOptimWrapper', ...)``): when
  the loss or any gradient is NaN / inf it drops the gradients instead of stepping (as AMP's
  GradScaler does for fp16 overflow), counts the skip, and raises after ``max_consecutive``
  skips in a row (the model itself is broken then, not a batch);
- :class:`FiniteStepHook` (``custom_hooks``): BN running statistics are updated in the forward
  pass, before any loss exists, so it keeps a copy of the model's buffers before each
  iteration and puts it back when the wrapper skipped, and logs the batch's samples (what to
  look at for the cause).
"""
from __future__ import annotations

import torch
from mmengine.hooks import Hook
from mmengine.logging import print_log
from mmengine.optim import OptimWrapper
from mmengine.registry import HOOKS, OPTIM_WRAPPERS


@OPTIM_WRAPPERS.register_module()
class FiniteOptimWrapper(OptimWrapper):
    """:class:`~mmengine.optim.OptimWrapper` that skips the update of a non-finite loss or
    gradient (module doc); ``skipped`` counts the skips, ``last_skipped`` says whether the
    latest update was one."""

    def __init__(self, *args, max_consecutive: int = 10, **kwargs):
        super().__init__(*args, **kwargs)
        if max_consecutive < 1:
            raise ValueError(f'max_consecutive must be >= 1, got {max_consecutive}')
        self.max_consecutive = max_consecutive
        self.skipped, self.last_skipped, self._in_a_row = 0, False, 0

    def update_params(self, loss, step_kwargs=None, zero_kwargs=None) -> None:
        self.last_skipped = False
        if not torch.isfinite(loss).all():
            self._skip('loss')
            self.zero_grad(**(zero_kwargs or {}))
            return
        super().update_params(loss, step_kwargs, zero_kwargs)
        if not self.last_skipped:
            self._in_a_row = 0

    def step(self, **kwargs) -> None:
        grads = [p.grad for group in self.optimizer.param_groups for p in group['params']
                 if p.grad is not None]
        # one norm over all gradients is NaN / inf iff one of them is (or its square sum
        # overflows float32 beyond 1e38: no usable update either); a check per tensor cost
        # the reduced MVXNet 30 ms of a 0.5 s CPU step
        if grads and not torch.isfinite(torch.nn.utils.get_total_norm(grads)):
            self._skip('gradient')
            return
        super().step(**kwargs)

    def _skip(self, what: str):
        self.skipped += 1
        self._in_a_row += 1
        self.last_skipped = True
        print_log(f'FiniteOptimWrapper: non-finite {what}, update skipped ({self.skipped} so '
                  f'far)', logger='current', level=30)
        if self._in_a_row >= self.max_consecutive:
            raise FloatingPointError(f'FiniteOptimWrapper: {self._in_a_row} non-finite updates '
                                     'in a row: the model diverged, not a batch')


@HOOKS.register_module()
class FiniteStepHook(Hook):
    """Restores the model's buffers (BN running statistics) of an iteration whose update
    :class:`FiniteOptimWrapper` skipped, and logs that batch's sample ids."""

    priority = 'VERY_HIGH'

    def before_train_iter(self, runner, batch_idx, data_batch=None) -> None:
        model = getattr(runner.model, 'module', runner.model)
        self._buffers = {k: v.detach().clone() for k, v in model.named_buffers()}

    def after_train_iter(self, runner, batch_idx, data_batch=None, outputs=None) -> None:
        wrapper = runner.optim_wrapper
        if not getattr(wrapper, 'last_skipped', False):
            return
        model = getattr(runner.model, 'module', runner.model)
        with torch.no_grad():
            for name, buf in model.named_buffers():
                if name in self._buffers:
                    buf.copy_(self._buffers[name])
        print_log(f'FiniteStepHook: iteration {runner.iter + 1} skipped, buffers restored; '
                  f'batch {_sample_ids(data_batch)}', logger='current', level=30)


def _sample_ids(data_batch) -> list:
    """The batch's sample ids (mmdet3d's ``sample_idx`` / file paths) where it has them."""
    ids = []
    for sample in (data_batch or {}).get('data_samples', []) or []:
        meta = getattr(sample, 'metainfo', {}) or {}
        ids.append(meta.get('sample_idx', meta.get('lidar_path', meta.get('img_path'))))
    return ids
