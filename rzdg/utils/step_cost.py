"""What one training step of a config costs on this CPU: seconds per iteration and peak resident
memory, measured in a child process (peak RSS is per process, and a step too big for the machine
then kills the child, not the caller).

Used by ``tools/benchmark_cpu_step.py`` (``benchmarks/results/cpu_step.json``) and by the memory
check of ``tools/train.py`` (:mod:`rzdg.utils.memory_check`). The child is forked before any
model exists in the caller, so its peak is that of a training process at that batch.
"""
from __future__ import annotations

import multiprocessing
import os
import resource
import tempfile
import time
import traceback
from pathlib import Path


class StepMeasurementError(RuntimeError):
    """The child process measuring a training step failed (an exit by signal 9 is the kernel's
    OOM killer)."""


def _rss_gib() -> float:
    """Resident memory of this process now (Linux ``/proc``; elsewhere the peak so far)."""
    try:
        pages = int(Path('/proc/self/statm').read_text().split()[1])
        return pages * os.sysconf('SC_PAGE_SIZE') / 2 ** 30
    except (OSError, ValueError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2 ** 20


class _ForwardTimer:
    """Wall time of the forward passes of a model's top-level submodules (the data
    preprocessor, backbones, necks, heads), summed while ``active``: where a step's time goes."""

    def __init__(self, model):
        self.active = False
        self.seconds = {}
        self._started = {}
        self._handles = []
        for name, module in model.named_children():
            self._handles.append(module.register_forward_pre_hook(self._pre(name)))
            self._handles.append(module.register_forward_hook(self._post(name)))

    def _pre(self, name):
        def hook(module, args):
            self._started[name] = time.perf_counter()
        return hook

    def _post(self, name):
        def hook(module, args, output):
            if self.active and name in self._started:
                spent = time.perf_counter() - self._started.pop(name)
                self.seconds[name] = self.seconds.get(name, 0.0) + spent
        return hook

    def remove(self) -> None:
        for handle in self._handles:
            handle.remove()


def measure_train_step(cfg, batch: int, iters: int, warmup: bool = True,
                       by_module: bool = False) -> dict:
    """In this process: build the runner of ``cfg``, run an untimed warm-up step (if
    ``warmup``) and ``iters`` timed steps at ``batch`` (no loader workers). ``base_rss_gib`` is
    the resident memory before the first batch (interpreter, model, optimizer, dataset),
    ``peak_rss_gib`` the process's peak. ``by_module`` adds ``forward_s_by_module``: seconds
    per step in each top-level submodule's ``forward``; ``rest_s`` is the remainder of a step
    (losses and target assignment outside a ``forward``, backward, optimizer update)."""
    from mmengine.runner import Runner

    from rzdg.utils.cpu_malloc import keep_freed_memory_on_cpu
    if iters < 1:
        raise ValueError('iters must be >= 1')
    keep_freed_memory_on_cpu()       # as a CPU training (rzdg.apis.train_model)
    cfg.launcher = 'none'
    cfg.train_dataloader.batch_size = batch
    cfg.train_dataloader.num_workers = 0
    cfg.train_dataloader.persistent_workers = False
    runner = Runner.from_cfg(cfg)
    loader = iter(runner.build_dataloader(cfg.train_dataloader))
    wrapper = runner.build_optim_wrapper(cfg.optim_wrapper)
    model = runner.model
    model.train()
    timer = _ForwardTimer(model) if by_module else None
    base_gib = _rss_gib()
    times = []
    for i in range(iters + int(warmup)):
        data = next(loader)
        if timer is not None:
            timer.active = bool(i or not warmup)
        start = time.perf_counter()
        model.train_step(data, optim_wrapper=wrapper)
        if i or not warmup:
            times.append(time.perf_counter() - start)
    peak_gib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2 ** 20
    s_per_iter = sum(times) / len(times)
    row = {'batch': batch, 's_per_iter': s_per_iter, 'peak_rss_gib': peak_gib,
           'base_rss_gib': base_gib, 'warmup_steps': int(warmup)}
    if timer is not None:
        timer.remove()
        row['forward_s_by_module'] = {name: spent / len(times)
                                      for name, spent in sorted(timer.seconds.items())}
        row['rest_s'] = s_per_iter - sum(row['forward_s_by_module'].values())
    return row


def _child(cfg, batch: int, iters: int, warmup: bool, by_module: bool, work_dir: str, sender):
    """Forked child: the runner in ``work_dir``, mmengine's logs to ``child.log`` in it, the
    measured row (or a traceback) sent back. Changes to ``cfg`` stay in this process."""
    log = os.open(Path(work_dir) / 'child.log', os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    for fd in (1, 2):
        os.dup2(log, fd)
    cfg.work_dir = work_dir
    try:
        sender.send(measure_train_step(cfg, batch, iters, warmup, by_module))
    except BaseException:
        sender.send(traceback.format_exc())
        raise


def measure_in_child(cfg, batch: int, iters: int, work_dir=None, warmup: bool = True,
                     by_module: bool = False) -> dict:
    """:func:`measure_train_step` of ``cfg`` in a forked child process (it inherits this
    process's imports: no second start-up; ``cfg`` here stays unchanged); raises
    :class:`StepMeasurementError` if it fails or is killed. Fork before any OpenMP region of
    more than one thread ran here (torch's, or numba's parallel kernels such as mmdet3d's
    KITTI evaluation): GNU libgomp's thread pool does not survive a fork, and the child hangs
    in its first parallel region (tools/train.py measures before anything else runs)."""
    context = multiprocessing.get_context('fork')
    with tempfile.TemporaryDirectory(prefix='rzdg_step_') as tmp:
        work_dir = Path(work_dir or tmp)
        work_dir.mkdir(parents=True, exist_ok=True)
        log_path = work_dir / 'child.log'
        receiver, sender = context.Pipe(duplex=False)
        child = context.Process(target=_child, daemon=True,
                                args=(cfg, batch, iters, warmup, by_module, str(work_dir),
                                      sender))
        child.start()
        sender.close()
        try:
            result = receiver.recv()
        except EOFError:                    # killed before it could answer
            result = None
        child.join()
        tail = log_path.read_text(errors='replace')[-2000:] if log_path.is_file() else ''
    if child.exitcode != 0 or not isinstance(result, dict):
        detail = result[-2000:] if isinstance(result, str) else tail
        raise StepMeasurementError(f'measuring a training step at batch {batch} failed (exit '
                                   f'{child.exitcode}; -9 is the kernel OOM killer):\n{detail}')
    return result
