"""``FlatBNPillarFeatureNet``: mmdet3d's ``PillarFeatureNet`` with its BN run on a flat view.

mmdet3d's ``PFNLayer`` normalises the ``(pillars, points, C)`` tensor as ``(pillars, C, points)``
through two permute copies; on CPU that BN (forward + backward) was a third of a PointPillars
training step (1.4 of 4.1 s at batch 4, 18 K pillars). A BN1d over the ``(pillars * points, C)``
view reduces over the same elements per channel, so statistics, outputs and gradients are those
of the original up to float rounding, and the state dict keys are unchanged (checkpoints load
either way).
"""
from __future__ import annotations

import torch
import torch.nn.functional as F
from mmdet3d.models.voxel_encoders import PillarFeatureNet
from mmdet3d.models.voxel_encoders.utils import PFNLayer
from mmdet3d.registry import MODELS


class FlatBNPFNLayer(PFNLayer):
    """``PFNLayer`` whose BN1d sees ``(N * M, C)`` instead of a permuted ``(N, C, M)`` copy."""

    def forward(self, inputs, num_voxels=None, aligned_distance=None):
        x = self.linear(inputs)
        x = F.relu(self.norm(x.reshape(-1, x.shape[-1])).view(x.shape))
        if aligned_distance is not None:
            x = x.mul(aligned_distance.unsqueeze(-1))
        if self.mode == 'max':
            x_max = torch.max(x, dim=1, keepdim=True)[0]
        else:
            x_max = x.sum(dim=1, keepdim=True) / num_voxels.type_as(inputs).view(-1, 1, 1)
        if self.last_vfe:
            return x_max
        return torch.cat([x, x_max.repeat(1, inputs.shape[1], 1)], dim=2)


@MODELS.register_module()
class FlatBNPillarFeatureNet(PillarFeatureNet):
    """``PillarFeatureNet`` built from :class:`FlatBNPFNLayer` (same arguments, same weights)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # the built layers keep their parameters (and the RNG draws that made them, so a seeded
        # run initialises as with mmdet3d's class); only their forward changes
        for layer in self.pfn_layers:
            layer.__class__ = FlatBNPFNLayer
