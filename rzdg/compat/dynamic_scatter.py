"""Pure-torch CPU path for ``mmcv.ops.DynamicScatter`` (MVXNet's dynamic voxel encoder).

mmcv 2.1.0 ships the op for CUDA only. On CPU tensors we reproduce its semantics: points with any
negative voxel coordinate are dropped, voxels are the unique coordinates in lexicographic order,
features are reduced by max, mean or sum, and gradients flow to the features through autograd.
CUDA tensors keep mmcv's kernel.
"""
from __future__ import annotations

import torch

_REDUCTIONS = {'max': 'amax', 'mean': 'mean', 'sum': 'sum'}


def row_keys(coors: torch.Tensor, extent) -> torch.Tensor:
    """One int64 per row of non-negative integer coordinates below ``extent`` (per column),
    row-major, so the keys sort as the rows do lexicographically."""
    key = torch.zeros(coors.shape[0], dtype=torch.int64, device=coors.device)
    for column, size in zip(coors.to(torch.int64).unbind(1), torch.as_tensor(extent).tolist()):
        key = key * size + column
    return key


def unique_rows(coors: torch.Tensor):
    """``torch.unique(coors, dim=0, return_inverse=True)`` for non-negative integer rows, via
    one int64 key per row (row-major, so the keys sort as the rows do): ``unique(dim=0)``
    compares rows one by one on CPU (the reduced overfit MVXNet's voxel encoder forward:
    0.275 -> 0.217 s on one thread)."""
    if coors.shape[0] == 0:
        return torch.unique(coors, dim=0, return_inverse=True)
    rows = coors.to(torch.int64)
    extent = rows.amax(dim=0) + 1
    if float(torch.prod(extent.to(torch.float64))) >= 2.0 ** 62:
        return torch.unique(coors, dim=0, return_inverse=True)
    unique_keys, inverse = torch.unique(row_keys(rows, extent), return_inverse=True)
    first = torch.full((unique_keys.shape[0],), rows.shape[0], dtype=torch.int64)
    first = first.scatter_reduce(0, inverse, torch.arange(rows.shape[0]), 'amin')
    return coors[first], inverse


def dynamic_scatter_cpu(feats: torch.Tensor, coors: torch.Tensor, reduce_type: str = 'max'):
    """Reduce point features (N, C) into voxels given integer voxel coordinates (N, D).

    Returns (voxel_feats (M, C), voxel_coors (M, D) int32), as mmcv's ``dynamic_scatter``.
    """
    if reduce_type not in _REDUCTIONS:
        raise ValueError(f'reduce_type must be one of {sorted(_REDUCTIONS)}, got {reduce_type!r}')
    keep = (coors >= 0).all(dim=1)
    feats, coors = feats[keep], coors[keep]
    voxel_coors, point_to_voxel = unique_rows(coors)
    index = point_to_voxel.unsqueeze(1).expand(-1, feats.shape[1])
    voxel_feats = feats.new_zeros((voxel_coors.shape[0], feats.shape[1]))
    voxel_feats = voxel_feats.scatter_reduce(0, index, feats, _REDUCTIONS[reduce_type],
                                             include_self=False)
    return voxel_feats, voxel_coors.to(torch.int32)


def patch_dynamic_scatter():
    """Make ``mmcv.ops.dynamic_scatter`` (and so ``DynamicScatter``) dispatch CPU tensors to
    :func:`dynamic_scatter_cpu`."""
    import mmcv.ops
    from mmcv.ops import scatter_points

    if getattr(scatter_points.dynamic_scatter, '_rzdg_cpu_path', False):
        return
    cuda_kernel = scatter_points.dynamic_scatter

    def dynamic_scatter(feats, coors, reduce_type='max'):
        if feats.is_cuda:
            return cuda_kernel(feats, coors, reduce_type)
        return dynamic_scatter_cpu(feats, coors, reduce_type)

    dynamic_scatter._rzdg_cpu_path = True
    scatter_points.dynamic_scatter = dynamic_scatter
    mmcv.ops.dynamic_scatter = dynamic_scatter
