"""spconv 2.3.8 on a CPU-only torch.

Its backward pass (``spconv.pytorch.ops.indice_conv_backward`` and friends) asks
``torch.cuda.current_stream()`` for a stream even for CPU tensors, which asserts on a torch built
without CUDA. Where CUDA is unavailable the stream is irrelevant: the C++ ops take 0 for CPU work.
"""
from __future__ import annotations


def patch_spconv_cpu_backward():
    """Return stream 0 from spconv's stream lookup when torch has no CUDA; no-op without spconv."""
    import torch
    try:
        from spconv.pytorch import cppcore, ops
    except ImportError:
        return
    if getattr(ops.get_current_stream, '_rzdg_cpu_path', False):
        return
    cuda_lookup = ops.get_current_stream

    def get_current_stream():
        return cuda_lookup() if torch.cuda.is_available() else 0

    get_current_stream._rzdg_cpu_path = True
    ops.get_current_stream = get_current_stream
    cppcore.get_current_stream = get_current_stream
