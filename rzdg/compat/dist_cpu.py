"""Distributed training on CPU-only machines (gloo) with mmengine 0.10.7.

mmengine's pytorch launcher calls ``torch.cuda.set_device`` unconditionally and its Runner gives
``MMDistributedDataParallel`` ``device_ids=[LOCAL_RANK]``; both fail without CUDA. Where CUDA is
unavailable we initialise the process group without selecting a device and wrap CPU modules
without device ids, as torch's DDP requires. GPU runs are untouched.
"""
from __future__ import annotations


def patch_cpu_distributed():
    import torch
    from mmengine.dist import utils as dist_utils
    from mmengine.model.wrappers import distributed as ddp_module

    if getattr(dist_utils._init_dist_pytorch, '_rzdg_cpu_path', False):
        return
    init_with_cuda = dist_utils._init_dist_pytorch

    def _init_dist_pytorch(backend, init_backend='torch', **kwargs):
        if torch.cuda.is_available() or init_backend != 'torch':
            return init_with_cuda(backend, init_backend=init_backend, **kwargs)
        torch.distributed.init_process_group(backend=backend, **kwargs)

    _init_dist_pytorch._rzdg_cpu_path = True
    dist_utils._init_dist_pytorch = _init_dist_pytorch

    wrapper = ddp_module.MMDistributedDataParallel
    ddp_init = wrapper.__init__

    def __init__(self, module, detect_anomalous_params=False, **kwargs):
        on_cpu = all(p.device.type == 'cpu' for p in module.parameters())
        if on_cpu and not torch.cuda.is_available():
            kwargs.pop('device_ids', None)
            kwargs.pop('output_device', None)
        ddp_init(self, module=module, detect_anomalous_params=detect_anomalous_params, **kwargs)

    wrapper.__init__ = __init__
