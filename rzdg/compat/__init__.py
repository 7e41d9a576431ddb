"""Compatibility layer between the pinned OpenMMLab stack and torch 2.13 on CPU.

Applied once by ``import rzdg.openmmlab`` (the configs' ``custom_imports``); never edits
site-packages. Each patch is small, idempotent and documented in its module: checkpoint loading
under torch's ``weights_only`` default, dataset info files through a restricted unpickler, a CPU
path for mmcv's DynamicScatter, spconv's CUDA-only stream lookup in its backward pass, and
mmengine's CUDA-only distributed setup.
"""
from .checkpoint import patch_checkpoint_loading
from .dist_cpu import patch_cpu_distributed
from .dynamic_scatter import dynamic_scatter_cpu, patch_dynamic_scatter
from .info_pickle import patch_info_loading
from .spconv_cpu import patch_spconv_cpu_backward

_applied = False


def apply_all():
    """Apply every patch (safe to call repeatedly)."""
    global _applied
    if _applied:
        return
    patch_checkpoint_loading()
    patch_info_loading()
    patch_dynamic_scatter()
    patch_spconv_cpu_backward()
    patch_cpu_distributed()
    _applied = True


__all__ = ['apply_all', 'dynamic_scatter_cpu', 'patch_checkpoint_loading', 'patch_cpu_distributed',
           'patch_dynamic_scatter', 'patch_info_loading', 'patch_spconv_cpu_backward']
