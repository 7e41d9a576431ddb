"""keep_freed_memory (rzdg/utils/cpu_malloc.py): a freed large tensor's pages are reused by the
next allocation instead of being unmapped and faulted in again."""
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = """
import resource, sys, torch
from rzdg.utils.cpu_malloc import keep_freed_memory
if sys.argv[1] == 'keep':
    assert keep_freed_memory()
faults = []
for _ in range(20):                              # 64 MiB allocated, written and freed
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    torch.empty(16 << 20).fill_(1.0)
    faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
print(sum(faults[-5:]))                          # in the steady state
"""


def _faults(mode: str) -> int:
    out = subprocess.run([sys.executable, '-c', SCRIPT, mode], check=True, capture_output=True,
                         text=True, env={'OMP_NUM_THREADS': '1', 'PATH': ''},
                         cwd=Path(__file__).resolve().parents[2])
    return int(out.stdout.split()[-1])


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='glibc mallopt')
def test_keep_freed_memory_stops_refaulting_large_tensors():
    default, kept = _faults('default'), _faults('keep')
    # by default each 64 MiB block is mapped and faulted in again (16,384 pages of 4 KiB, or
    # 32 huge pages where transparent huge pages are always on); kept, a freed block's pages
    # serve the next one (set at run time, glibc re-faults a few blocks before it settles)
    assert kept * 4 < default, (kept, default)
