"""Say, before a GPU-sized training starts on a machine without CUDA, what its batch would cost
here (from measured steps, benchmarks/results/cpu_step.json) and which CPU recipe to use."""
from __future__ import annotations

import json
from pathlib import Path

from rzdg.utils.provenance import machine_memory_gib
from rzdg.utils.shipped import shipped_path

CPU_STEP_FILE = shipped_path('benchmarks/results/cpu_step.json')


def value_at_batch(rows, key, batch):
    """``key`` at ``batch`` on the line through the measured (batch, key) rows."""
    rows = sorted(rows, key=lambda r: r['batch'])
    if len(rows) == 1:
        return rows[0][key] * batch / rows[0]['batch']
    (b0, v0), (b1, v1) = (rows[0]['batch'], rows[0][key]), (rows[-1]['batch'], rows[-1][key])
    return v0 + (v1 - v0) * (batch - b0) / (b1 - b0)


def cpu_recipe(config_path) -> Path | None:
    """``configs/<model>_rzdg_sim_cpu.py`` (relative) for a ``<model>_rzdg_*`` config, if it
    exists."""
    stem = Path(config_path).stem
    if '_rzdg_' not in stem or stem.endswith('_cpu'):
        return None
    relative = f'configs/{stem.split("_rzdg_")[0]}_rzdg_sim_cpu.py'
    return Path(relative) if shipped_path(relative).is_file() else None


def gpu_sized_warning(cfg, config_path, cuda: bool, step_file: Path = CPU_STEP_FILE):
    """The warning text, or None when CUDA is there or the config is already a CPU recipe."""
    recipe = cpu_recipe(config_path)
    if cuda or recipe is None:
        return None
    batch = int(cfg.train_dataloader.batch_size)
    text = [f'{config_path} is a GPU recipe: batch {batch} per process, and this machine has '
            'no CUDA device.']
    measured = {}
    if Path(step_file).is_file():
        measured = json.loads(Path(step_file).read_text()).get(Path(config_path).name, {})
    if measured.get('rows'):
        rows = measured['rows']
        gib = value_at_batch(rows, 'peak_rss_gib', batch)
        secs = value_at_batch(rows, 's_per_iter', batch)
        text.append(f'On this CPU ({measured["machine"]}) batch {batch} needs about {gib:.1f} '
                    f'GiB and {secs:.0f} s per iteration (measured at batch '
                    f'{", ".join(str(r["batch"]) for r in rows)}: {step_file.name}); this '
                    f'machine has {machine_memory_gib():.0f} GiB'
                    + (', so the kernel would kill it without a message.' if
                       gib > machine_memory_gib() else '.'))
    else:
        text.append(f'Its CPU cost is not in {step_file.name} (tools/benchmark_cpu_step.py '
                    'measures it).')
    text.append(f'Use the CPU recipe instead: python tools/train.py {recipe}')
    return '\n  '.join(text)
