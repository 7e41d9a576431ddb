"""The mmcv ops our models need run on CPU with hand-checked results."""
import math

import numpy as np
import pytest
import torch
from mmcv.ops import Voxelization, box_iou_rotated, nms_rotated

import rzdg.openmmlab  # noqa: F401  (applies the DynamicScatter CPU path)
from rzdg.compat import dynamic_scatter_cpu

VOXEL = [1.0, 1.0, 1.0]
RANGE = [0.0, 0.0, 0.0, 4.0, 4.0, 2.0]   # 4 x 4 x 2 voxels


def _points():
    # x, y, z, intensity
    return torch.tensor([[0.5, 0.5, 0.5, 1.0],    # voxel (x0, y0, z0)
                         [0.6, 0.4, 0.2, 2.0],    # same voxel
                         [3.5, 1.5, 1.5, 3.0],    # voxel (x3, y1, z1)
                         [9.0, 1.0, 1.0, 4.0]])   # outside the range


def test_hard_voxelization_cpu():
    voxels, coors, num_points = Voxelization(VOXEL, RANGE, max_num_points=3,
                                             max_voxels=10)(_points())
    assert voxels.shape == (2, 3, 4)
    # mmcv returns coordinates as (z, y, x), voxels in order of first appearance
    assert coors.tolist() == [[0, 0, 0], [1, 1, 3]]
    assert num_points.tolist() == [2, 1]
    assert voxels[0, :2, 3].tolist() == [1.0, 2.0] and voxels[0, 2].abs().sum() == 0


def test_dynamic_voxelization_cpu():
    coors = Voxelization(VOXEL, RANGE, max_num_points=-1)(_points())
    assert coors.tolist() == [[0, 0, 0], [0, 0, 0], [1, 1, 3], [-1, -1, -1]]


def test_box_iou_rotated_cpu():
    unit = torch.tensor([[0.0, 0.0, 1.0, 1.0, 0.0]])
    shifted = torch.tensor([[0.5, 0.0, 1.0, 1.0, 0.0]])
    turned = torch.tensor([[0.0, 0.0, 1.0, 1.0, math.pi / 4]])
    assert box_iou_rotated(unit, shifted).item() == pytest.approx(1 / 3, abs=1e-5)
    # a unit square and its 45-degree copy overlap in a regular octagon of area 2(sqrt2 - 1)
    octagon = 2 * (math.sqrt(2) - 1)
    assert box_iou_rotated(unit, turned).item() == pytest.approx(
        octagon / (2 - octagon), abs=1e-5)
    assert box_iou_rotated(unit, unit + torch.tensor([[5.0, 0, 0, 0, 0]])).item() == 0


def test_nms_rotated_cpu():
    boxes = torch.tensor([[0.0, 0.0, 2.0, 1.0, 0.0],
                          [0.1, 0.0, 2.0, 1.0, 0.05],   # IoU ~0.9 with box 0
                          [5.0, 5.0, 2.0, 1.0, 1.0]])
    scores = torch.tensor([0.8, 0.9, 0.7])
    dets, keep = nms_rotated(boxes, scores, iou_threshold=0.5)
    assert keep.tolist() == [1, 2]
    assert dets[:, -1].tolist() == pytest.approx([0.9, 0.7])


def _brute_force_scatter(feats, coors, reduce):
    out = {}
    for f, c in zip(feats, coors):
        if (c < 0).any():
            continue
        out.setdefault(tuple(c.tolist()), []).append(f)
    keys = sorted(out)
    reduced = [torch.stack(out[k]).max(0).values if reduce == 'max'
               else torch.stack(out[k]).mean(0) if reduce == 'mean'
               else torch.stack(out[k]).sum(0) for k in keys]
    return torch.stack(reduced), torch.tensor(keys, dtype=torch.int32)


@pytest.mark.parametrize('reduce', ['max', 'mean', 'sum'])
def test_dynamic_scatter_cpu_matches_brute_force(reduce):
    gen = torch.Generator().manual_seed(1)
    feats = torch.randn(300, 5, generator=gen, dtype=torch.float64)
    coors = torch.randint(-1, 4, (300, 3), generator=gen)
    got, got_coors = dynamic_scatter_cpu(feats.requires_grad_(), coors, reduce)
    ref_feats = feats.detach().clone().requires_grad_()
    want, want_coors = _brute_force_scatter(ref_feats, coors, reduce)
    assert torch.equal(got_coors, want_coors)
    assert torch.allclose(got, want)
    weights = torch.randn_like(want)
    (got * weights).sum().backward()
    (want * weights).sum().backward()
    assert torch.allclose(feats.grad, ref_feats.grad)
    dropped = (coors < 0).any(1)
    assert dropped.any() and feats.grad[dropped].abs().sum() == 0


@pytest.mark.parametrize('high', [(2, 41, 576, 896), (3, 3, 3), (1,)])
def test_unique_rows_equals_torch_unique_dim0(high):
    """The linear-key unique gives torch.unique(dim=0)'s rows, order and inverse (voxel grids
    of MVXNet's size, tiny ones with many repeats, one column, no rows)."""
    from rzdg.compat.dynamic_scatter import unique_rows
    gen = torch.Generator().manual_seed(2)
    coors = torch.stack([torch.randint(0, h, (2000,), generator=gen) for h in high], 1)
    for rows in (coors.to(torch.int32), coors[:0]):
        want, want_inv = torch.unique(rows, dim=0, return_inverse=True)
        got, got_inv = unique_rows(rows)
        assert torch.equal(got, want) and torch.equal(got_inv, want_inv) and got.dtype == rows.dtype


def test_mmcv_dynamic_scatter_dispatches_to_cpu_path():
    from mmcv.ops import DynamicScatter
    feats = torch.randn(50, 4)
    coors = torch.randint(0, 3, (50, 4))
    coors[:, 0] = torch.arange(50) % 2   # batch index
    voxels, voxel_coors = DynamicScatter(VOXEL, RANGE, average_points=True)(feats, coors)
    assert voxel_coors.shape[1] == 4 and voxels.shape[0] == voxel_coors.shape[0]
    for b in (0, 1):
        sel = coors[:, 0] == b
        want, _ = _brute_force_scatter(feats[sel], coors[sel, 1:], 'mean')
        assert torch.allclose(voxels[voxel_coors[:, 0] == b], want, atol=1e-6)


def _build_vfe(models):
    return models.build(dict(
        type='DynamicVFE', in_channels=4, feat_channels=[16, 16], with_distance=False,
        voxel_size=[0.5, 0.5, 2.0], with_cluster_center=True, with_voxel_center=True,
        point_cloud_range=[0, -4, -1, 8, 4, 1], norm_cfg=dict(type='BN1d', eps=1e-3,
                                                               momentum=0.01)))


def test_dynamic_vfe_forward_backward_cpu():
    from mmdet3d.registry import MODELS
    from mmengine.registry import DefaultScope
    with DefaultScope.overwrite_default_scope('mmdet3d'):
        vfe = _build_vfe(MODELS)
    rng = np.random.default_rng(0)
    points = torch.tensor(rng.uniform([0, -4, -1, 0], [8, 4, 1, 1], (400, 4)),
                          dtype=torch.float32)
    voxelize = Voxelization([0.5, 0.5, 2.0], [0, -4, -1, 8, 4, 1], max_num_points=-1)
    coors = torch.cat([torch.zeros(400, 1, dtype=torch.int32),
                       voxelize(points)], dim=1)   # (batch, z, y, x)
    feats, voxel_coors = vfe(points, coors)
    assert feats.shape == (voxel_coors.shape[0], 16) and feats.shape[0] > 10
    feats.sum().backward()
    assert all(p.grad is not None and torch.isfinite(p.grad).all()
               for p in vfe.parameters() if p.requires_grad)
