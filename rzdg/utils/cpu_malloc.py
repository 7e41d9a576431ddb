"""glibc malloc settings for training on the CPU: freed tensor memory stays in the heap.

glibc serves every block above its mmap threshold (32 MiB at most) with a fresh mapping and
unmaps it on free, so a CPU step re-faults and zero-fills its large activations page by page
(MVXNet's CPU recipe: 40,000-70,000 minor page faults a second). ``mallopt`` with no mmap
blocks and a high trim threshold keeps those pages mapped for the next step: that recipe's step
at batch 2 went from 3.64 to 3.07 s (the two rows of benchmarks/results/cpu_step.json; peak
memory 3.60 -> 3.81 GiB). Forked data-loader workers inherit the setting.
"""
from __future__ import annotations

import ctypes
import sys

_M_TRIM_THRESHOLD = -1     # glibc's malloc.h
_M_MMAP_MAX = -4
TRIM_THRESHOLD_BYTES = 1 << 30
# The same two settings as glibc tunables for a child process: set before it starts, they also
# cover the blocks its imports allocate (MVXNet's step: 2.88 s against 3.07 s set at run time).
MALLOC_ENV = {'MALLOC_MMAP_MAX_': '0', 'MALLOC_TRIM_THRESHOLD_': str(TRIM_THRESHOLD_BYTES)}


def keep_freed_memory() -> bool:
    """Tell glibc to serve large blocks from the heap and keep up to 1 GiB of freed memory;
    False (nothing changed) where the C library is not glibc."""
    if not sys.platform.startswith('linux'):
        return False
    try:
        libc = ctypes.CDLL('libc.so.6')
        mallopt = libc.mallopt
    except (OSError, AttributeError):     # musl and others: no glibc mallopt
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return bool(mallopt(_M_MMAP_MAX, 0) and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES))


def keep_freed_memory_on_cpu() -> bool:
    """:func:`keep_freed_memory` when torch sees no CUDA device (CUDA memory has its own
    caching allocator)."""
    import torch
    return not torch.cuda.is_available() and keep_freed_memory()
