"""``LookupDynamicVFE``: mmdet3d's ``DynamicVFE`` that maps voxel features back to their points by
a sorted lookup of voxel keys instead of a dense index canvas of the whole grid.

mmdet3d's ``map_voxel_center_to_point`` zero-fills an int64 canvas with one cell per voxel of the
grid (MVXNet's CPU recipe: 40 x 576 x 896 cells, 165 MB) twice a step, to look up a few
thousand occupied ones. Sorting the occupied voxels' keys and searching the points' keys among
them returns the same voxel per point; weights and state dict keys are those of ``DynamicVFE``.
"""
from __future__ import annotations

import torch
from mmdet3d.models.voxel_encoders import DynamicVFE
from mmdet3d.registry import MODELS

from rzdg.compat.dynamic_scatter import row_keys


@MODELS.register_module()
class LookupDynamicVFE(DynamicVFE):
    """``DynamicVFE`` (same arguments, same weights) whose voxel-to-point mapping needs memory
    for the occupied voxels only."""

    def map_voxel_center_to_point(self, pts_coors: torch.Tensor, voxel_mean: torch.Tensor,
                                  voxel_coors: torch.Tensor) -> torch.Tensor:
        """The row of ``voxel_mean`` of each point's voxel. A point outside the grid (a negative
        coordinate, which the scatter drops) gets voxel 0, as mmdet3d's canvas lookup gives it
        (its negative index reads an empty cell at the canvas end)."""
        if voxel_coors.shape[0] == 0:
            return voxel_mean.new_zeros((pts_coors.shape[0], *voxel_mean.shape[1:]))
        inside = (pts_coors >= 0).all(dim=1)
        extent = torch.maximum(pts_coors.amax(dim=0), voxel_coors.amax(dim=0)).to(torch.int64) + 1
        voxel_keys, order = torch.sort(row_keys(voxel_coors, extent))
        point_keys = row_keys(pts_coors.clamp(min=0), extent)
        slot = torch.searchsorted(voxel_keys, point_keys).clamp(max=voxel_keys.shape[0] - 1)
        found = inside & (voxel_keys[slot] == point_keys)
        if not bool(found[inside].all()):
            raise ValueError('a point inside the grid has no voxel: voxel_coors must hold every '
                             "occupied voxel of pts_coors (the scatter's output)")
        index = torch.where(found, order[slot], torch.zeros_like(slot))
        return voxel_mean[index]
