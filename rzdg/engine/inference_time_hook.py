"""``InferenceTimeHook``: model time per frame during testing, as the paper reports it."""
from __future__ import annotations

import time

import torch
from mmengine.hooks import Hook
from mmengine.registry import HOOKS

# Message-hub key; tools/test.py copies it into metrics.json as ``inference_ms_per_frame``.
SCALAR = 'test/inference_ms_per_frame'


@HOOKS.register_module()
class InferenceTimeHook(Hook):
    """Times each test iteration without data loading (synchronising CUDA), skipping ``warmup``
    iterations, and publishes the mean milliseconds per frame as the ``SCALAR`` of the runner's
    message hub, so LoggerHook logs it with the test metrics."""

    # NORMAL: ahead of LoggerHook (BELOW_NORMAL), which reads the hub after each test epoch
    priority = 'NORMAL'

    def __init__(self, warmup: int = 1):
        self.warmup = warmup

    def before_test_epoch(self, runner) -> None:
        self._elapsed_s, self._frames, self._seen = 0.0, 0, 0

    def before_test_iter(self, runner, batch_idx, data_batch=None) -> None:
        if torch.cuda.is_available():
            torch.cuda.synchronize()
        self._start = time.perf_counter()

    def after_test_iter(self, runner, batch_idx, data_batch=None, outputs=None) -> None:
        if torch.cuda.is_available():
            torch.cuda.synchronize()
        elapsed = time.perf_counter() - self._start
        self._seen += 1
        if self._seen > self.warmup:
            self._elapsed_s += elapsed
            self._frames += len(outputs) if outputs is not None else 1

    def after_test_epoch(self, runner, metrics=None) -> None:
        if not self._frames:
            runner.logger.info('inference time: too few test iterations to time '
                               f'(warmup={self.warmup})')
            return
        ms = 1000.0 * self._elapsed_s / self._frames
        runner.logger.info(f'inference time: {ms:.1f} ms per frame over {self._frames} frames '
                           f'({"GPU" if torch.cuda.is_available() else "CPU"})')
        runner.message_hub.update_scalar(SCALAR, ms)
