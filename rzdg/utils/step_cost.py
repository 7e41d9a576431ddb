"""What one training step of a config costs on this CPU: seconds per iteration and peak resident
memory, measured in a child process (peak RSS is per process, and a step too big for the machine
then kills the child, not the caller).

Used by ``tools/benchmark_cpu_step.py`` (``benchmarks/results/cpu_step.json``) and by the memory
check of ``tools/train.py`` (:mod:`rzdg.utils.memory_check`). Child entry point:

    python -m rzdg.utils.step_cost CONFIG --batch N --iters K --work-dir DIR
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
RESULT_PREFIX = 'RESULT '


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


def measure_train_step(cfg, batch: int, iters: int) -> dict:
    """In this process: build the runner of ``cfg``, run one warm-up and ``iters`` timed steps
    at ``batch`` (no loader workers). ``base_rss_gib`` is the resident memory before the first
    batch (interpreter, model, optimizer, dataset), ``peak_rss_gib`` the process's peak."""
    from mmengine.runner import Runner
    if iters < 1:
        raise ValueError('iters must be >= 1 (the warm-up step is not timed)')
    cfg.launcher = 'none'
    cfg.train_dataloader.batch_size = batch
    cfg.train_dataloader.num_workers = 0
    cfg.train_dataloader.persistent_workers = False
    runner = Runner.from_cfg(cfg)
    loader = iter(runner.build_dataloader(cfg.train_dataloader))
    wrapper = runner.build_optim_wrapper(cfg.optim_wrapper)
    model = runner.model
    model.train()
    base_gib = _rss_gib()
    times = []
    for i in range(iters + 1):
        data = next(loader)
        start = time.perf_counter()
        model.train_step(data, optim_wrapper=wrapper)
        if i:
            times.append(time.perf_counter() - start)
    peak_gib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2 ** 20
    return {'batch': batch, 's_per_iter': sum(times) / len(times), 'peak_rss_gib': peak_gib,
            'base_rss_gib': base_gib}


def measure_in_child(cfg, batch: int, iters: int, work_dir=None) -> dict:
    """:func:`measure_train_step` of ``cfg`` (a built Config, dumped to a temporary file) in a
    child process of this interpreter; raises :class:`StepMeasurementError` if it fails."""
    with tempfile.TemporaryDirectory(prefix='rzdg_step_') as tmp:
        config_file = Path(tmp) / 'config.py'
        cfg.dump(str(config_file))
        cmd = [sys.executable, '-m', 'rzdg.utils.step_cost', str(config_file), '--batch',
               str(batch), '--iters', str(iters), '--work-dir', str(work_dir or Path(tmp))]
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [str(REPO), *filter(None, [os.environ.get('PYTHONPATH')])]))
        # the parent's working directory: relative data roots resolve as they do for it
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith(RESULT_PREFIX)]
    if proc.returncode != 0 or not lines:
        tail = (proc.stdout + proc.stderr)[-2000:]
        raise StepMeasurementError(f'measuring a training step at batch {batch} failed (exit '
                                   f'{proc.returncode}; -9 is the kernel OOM killer):\n{tail}')
    return json.loads(lines[-1][len(RESULT_PREFIX):])


def main(argv=None):
    parser = argparse.ArgumentParser(description='Measure training steps of a built config '
                                                 '(child of measure_in_child)')
    parser.add_argument('config')
    parser.add_argument('--batch', type=int, required=True)
    parser.add_argument('--iters', type=int, required=True)
    parser.add_argument('--work-dir', required=True)
    args = parser.parse_args(argv)
    from mmengine.config import Config
    cfg = Config.fromfile(args.config)
    cfg.work_dir = args.work_dir
    print(RESULT_PREFIX + json.dumps(measure_train_step(cfg, args.batch, args.iters)),
          flush=True)


if __name__ == '__main__':
    main()
