"""Stop a training on CPU, before mmengine's Runner starts, whose step at the config's batch
would need more memory than the machine has available: the kernel's OOM killer would end it
(exit 137) without a message.

The cost of a step is a line in the batch size. It comes from ``benchmarks/results/cpu_step.json``
when that file has the config (the line through its measured batch sizes), else from the first
step at batch 2 (1 if the config trains at 1) measured in a child process
(:mod:`rzdg.utils.step_cost`): the resident memory before the first batch (interpreter,
model, optimizer, dataset) is the batch-independent part, the step's peak above it the cost of
the batch's samples; time per iteration is proportional to the batch. Only the main process is
counted: loader workers come on top.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

from rzdg.utils.cpu_guard import CPU_STEP_FILE, cpu_recipe, value_at_batch
from rzdg.utils.provenance import machine_memory_gib

MEM_AVAILABLE_ENV = 'RZDG_MEM_AVAILABLE_GIB'   # pretend this much memory is available (tests)
MEMINFO = Path('/proc/meminfo')


class MemoryCheckError(RuntimeError):
    """A training step of the config's batch would not fit in the available memory."""


@dataclass(frozen=True)
class StepCost:
    """Peak memory and seconds of one training step as lines in the batch size."""
    base_gib: float
    per_sample_gib: float
    base_s: float
    per_sample_s: float
    source: str          # where the numbers come from, for the messages
    time_is_upper_bound: bool = False    # timed on a first step, with its one-time set-up

    def peak_gib(self, batch: int) -> float:
        return self.base_gib + batch * self.per_sample_gib

    def s_per_iter(self, batch: int) -> float:
        return self.base_s + batch * self.per_sample_s

    def largest_batch(self, available_gib: float) -> int | float:
        """The largest batch whose step fits in ``available_gib`` (0: not even one sample;
        ``math.inf`` if the memory does not grow with the batch)."""
        if self.per_sample_gib <= 0:
            return 0 if self.base_gib > available_gib else math.inf
        return max(0, math.floor((available_gib - self.base_gib) / self.per_sample_gib))


def available_memory_gib(meminfo: Path = MEMINFO) -> float:
    """``MemAvailable`` of ``/proc/meminfo`` (env ``RZDG_MEM_AVAILABLE_GIB`` overrides it; the
    machine's total memory where there is no such file)."""
    if os.environ.get(MEM_AVAILABLE_ENV):
        return float(os.environ[MEM_AVAILABLE_ENV])
    try:
        for line in Path(meminfo).read_text().splitlines():
            if line.startswith('MemAvailable:'):
                return int(line.split()[1]) / 2 ** 20        # kB
    except OSError:
        pass
    return machine_memory_gib()


def cost_from_step_file(config_path, step_file: Path = CPU_STEP_FILE) -> StepCost | None:
    """The config's measured rows in ``cpu_step.json`` as a :class:`StepCost`, if it has them."""
    if not Path(step_file).is_file():
        return None
    entry = json.loads(Path(step_file).read_text()).get(Path(config_path).name, {})
    rows = entry.get('rows')
    if not rows:
        return None
    base_gib, base_s = (value_at_batch(rows, key, 0) for key in ('peak_rss_gib', 's_per_iter'))
    batches = ', '.join(str(r['batch']) for r in rows)
    return StepCost(base_gib, value_at_batch(rows, 'peak_rss_gib', 1) - base_gib, base_s,
                    value_at_batch(rows, 's_per_iter', 1) - base_s,
                    f'{Path(step_file).name}: batch {batches} measured on {entry["machine"]}')


def cost_from_measurement(row: dict) -> StepCost:
    """A :class:`StepCost` from one row of :func:`rzdg.utils.step_cost.measure_train_step`."""
    batch, base_gib = row['batch'], row['base_rss_gib']
    per_sample_gib = (row['peak_rss_gib'] - base_gib) / batch
    first_step = not row.get('warmup_steps')
    return StepCost(base_gib, per_sample_gib, 0.0, row['s_per_iter'] / batch,
                    f'{"the first step" if first_step else "a step after warm-up"} at batch '
                    f'{batch} measured in a child process: {base_gib:.1f} GiB + '
                    f'{per_sample_gib:.2f} GiB per sample', time_is_upper_bound=first_step)


def measured_batch(cfg) -> int:
    """The batch :func:`measure_step_cost` measures: 2, or 1 if the config trains at 1."""
    return min(2, int(cfg.train_dataloader.batch_size))


def measure_step_cost(cfg) -> StepCost:
    """Measure the first training step of ``cfg`` at batch 2 (1 if the config's is 1) in a
    child process (no warm-up: its time includes one-time set-up, an upper bound that keeps the
    check short). Not batch 1: batch norm on a 1 x 1 map, as in DeepLabv3+'s ASPP image
    pooling, cannot train on one sample."""
    from rzdg.utils.step_cost import measure_in_child
    return cost_from_measurement(measure_in_child(cfg, batch=measured_batch(cfg), iters=1,
                                                  warmup=False))


def check_memory(cfg, config_path, cost: StepCost, available_gib: float) -> str:
    """The estimate for the config's batch as a one-paragraph text if it fits in
    ``available_gib``; else raise :class:`MemoryCheckError` naming the estimate, the machine's
    memory, the largest batch that fits and the CPU recipe."""
    loader = cfg.train_dataloader
    batch = int(loader.batch_size)
    need_gib = cost.peak_gib(batch)
    workers = int(loader.get('num_workers', 0))
    estimate = (f'a training step of {config_path} at batch {batch} needs about {need_gib:.1f} '
                f'GiB ({cost.source}'
                + (f'; its {workers} loader workers come on top' if workers else '') + ')')
    if need_gib <= available_gib:
        bound = 'at most' if cost.time_is_upper_bound else 'about'
        return (f'{estimate}; {available_gib:.1f} GiB available. Expected time: {bound} '
                f'{cost.s_per_iter(batch):.1f} s per iteration.')
    fits = cost.largest_batch(available_gib)
    recipe = cpu_recipe(config_path)
    if fits:
        advice = [f'the largest batch that fits is {fits} (--cfg-options '
                  f'train_dataloader.batch_size={fits})']
    else:
        advice = [f'not even batch 1 fits ({cost.peak_gib(1):.1f} GiB)']
    if recipe is not None:
        advice.append(f'the CPU recipe to use is {recipe}')
    advice.append('--force trains anyway (without this check)')
    advice_text = '; '.join(advice)
    raise MemoryCheckError(
        f'{estimate}, and this machine has {available_gib:.1f} GiB available '
        f'({machine_memory_gib():.1f} GiB in total): the kernel would kill the training '
        f'(exit 137) without a message. {advice_text[0].upper() + advice_text[1:]}.')
