"""Where a measurement ran: the machine and the commit, recorded next to benchmark numbers."""
from __future__ import annotations

import json
import os
import platform
import subprocess
from pathlib import Path


def machine_memory_gib() -> float:
    try:
        return os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES') / 2 ** 30
    except (ValueError, OSError):
        return float('nan')


def machine_description() -> str:
    """e.g. ``x86_64, 2 cores, 24 GiB, CPython 3.11.7``."""
    return (f'{platform.machine()}, {os.cpu_count()} cores, {machine_memory_gib():.0f} GiB, '
            f'{platform.python_implementation()} {platform.python_version()}')


# what benchmarks write and their docs: a change there changes no measured number, so a run
# after another run's results (or README edits) is still one of the clean commit
NOT_CODE = ('benchmarks/results', 'README.md', 'docs')


def git_commit(repo: Path) -> str:
    """HEAD of ``repo``, with ``-dirty`` when tracked files other than :data:`NOT_CODE`
    differ from it."""
    try:
        out = subprocess.run(['git', 'rev-parse', 'HEAD'], cwd=repo, capture_output=True,
                             text=True, check=True).stdout.strip()
        dirty = subprocess.run(['git', 'status', '--porcelain', '--untracked-files=no', '--',
                                '.', *(f':(exclude){p}' for p in NOT_CODE)],
                               cwd=repo, capture_output=True, text=True).stdout.strip()
        return out + ('-dirty' if dirty else '')
    except (OSError, subprocess.CalledProcessError):
        return 'unknown'


def data_seed(data_root) -> int | None:
    """The simulator seed of a dataset root (its ``sim_config.json``), None for other data."""
    path = Path(data_root) / 'sim_config.json'
    return json.loads(path.read_text()).get('seed') if path.is_file() else None
