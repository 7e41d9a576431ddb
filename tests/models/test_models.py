"""RZDG's model components against the mmdet3d modules they replace."""
import torch

import rzdg.openmmlab  # noqa: F401


def _pillars(n=300, m=16, seed=0):
    gen = torch.Generator().manual_seed(seed)
    num = torch.randint(1, m + 1, (n,), generator=gen)
    feats = torch.rand(n, m, 4, generator=gen) * torch.tensor([40.0, 30.0, 4.0, 1.0])
    feats -= torch.tensor([0.0, 15.0, 3.0, 0.0])
    feats *= (torch.arange(m)[None, :] < num[:, None]).unsqueeze(-1)
    coors = torch.stack([torch.zeros(n), torch.zeros(n), torch.randint(0, 192, (n,)),
                         torch.randint(0, 288, (n,))], 1).int()
    return feats, num, coors


def test_flat_bn_pillar_net_equals_mmdet3d_pillar_net():
    """Same weights, same pillars: outputs and weight gradients equal mmdet3d's
    PillarFeatureNet in train and eval mode (a BN over the wrong axis fails both)."""
    from mmdet3d.models.voxel_encoders import PillarFeatureNet
    from mmdet3d.registry import MODELS
    kwargs = dict(in_channels=4, feat_channels=[64], voxel_size=[0.16, 0.16, 4],
                  point_cloud_range=[0, -15.36, -3, 46.08, 15.36, 1])
    torch.manual_seed(0)
    ref = PillarFeatureNet(**kwargs)
    after_ref = torch.rand(1)
    torch.manual_seed(0)
    flat = MODELS.build(dict(type='FlatBNPillarFeatureNet', **kwargs))
    # a seeded model initialises as with mmdet3d's class: same weights, same RNG draws after
    assert torch.equal(torch.rand(1), after_ref)
    assert all(torch.equal(v, ref.state_dict()[k]) for k, v in flat.state_dict().items())
    ref.pfn_layers[0].norm.weight.data.uniform_(0.5, 1.5)   # non-trivial BN affine parameters
    ref.pfn_layers[0].norm.bias.data.fill_(0.1)
    flat.load_state_dict(ref.state_dict())                   # strict: the same keys
    ref.double()       # float64: the two reduction orders agree to rounding, not to 1e-3
    flat.double()
    feats, num, coors = _pillars()
    feats = feats.double()
    for train in (True, False):
        ref.train(train)
        flat.train(train)
        outs = []
        for module in (ref, flat):
            module.zero_grad()
            out = module(feats.clone(), num, coors)   # legacy mode edits its input
            (out ** 2).sum().backward()
            outs.append((out.detach(), module.pfn_layers[0].linear.weight.grad.clone()))
        assert outs[0][0].shape == (300, 64)
        torch.testing.assert_close(outs[1][0], outs[0][0], rtol=1e-9, atol=1e-9)
        torch.testing.assert_close(outs[1][1], outs[0][1], rtol=1e-9, atol=1e-9)
    torch.testing.assert_close(flat.pfn_layers[0].norm.running_var,
                               ref.pfn_layers[0].norm.running_var)


def _points(n=2000, seed=0, batches=2):
    """Points of ``batches`` samples over MVXNet's CPU grid, many sharing a voxel, and their
    (batch, z, y, x) voxel coordinates as mmdet3d's dynamic voxelization gives them."""
    gen = torch.Generator().manual_seed(seed)
    centres = torch.rand(n // 8, 3, generator=gen) * torch.tensor([44.7, 28.7, 3.9])
    xyz = centres.repeat_interleave(8, 0) + 0.03 * torch.rand(n, 3, generator=gen)
    xyz -= torch.tensor([0.0, 14.4, 3.0])
    feats = torch.cat([xyz, torch.rand(n, 1, generator=gen)], 1)
    voxel = torch.tensor([0.05, 0.05, 0.1])
    cell = ((xyz - torch.tensor([0.0, -14.4, -3.0])) / voxel).floor().long()
    batch = torch.arange(n) * batches // n
    coors = torch.stack([batch, cell[:, 2], cell[:, 1], cell[:, 0]], 1).int()
    return feats, coors


def test_lookup_dynamic_vfe_equals_mmdet3d_dynamic_vfe():
    """Same weights, same points (two samples, shared voxels): voxel features, coordinates and
    weight gradients equal mmdet3d's DynamicVFE, whose canvas lookup it replaces; so does the
    mapping itself for points outside the grid (voxel 0, as the canvas gives them)."""
    from mmdet3d.models.voxel_encoders import DynamicVFE
    from mmdet3d.registry import MODELS
    kwargs = dict(in_channels=4, feat_channels=[64, 64], with_distance=False,
                  voxel_size=[0.05, 0.05, 0.1], with_cluster_center=True,
                  with_voxel_center=True, point_cloud_range=[0, -14.4, -3, 44.8, 14.4, 1])
    torch.manual_seed(0)
    ref = DynamicVFE(**kwargs)
    lookup = MODELS.build(dict(type='LookupDynamicVFE', **kwargs))
    lookup.load_state_dict(ref.state_dict())                 # strict: the same keys
    feats, coors = _points()
    outs = []
    for module in (ref, lookup):
        module.zero_grad()
        voxel_feats, voxel_coors = module(feats, coors)
        (voxel_feats ** 2).sum().backward()
        outs.append((voxel_feats.detach(), voxel_coors, module.vfe_layers[0][0].weight.grad))
    assert outs[0][0].shape[0] < len(feats)                  # points did share voxels
    for got, want in zip(outs[1], outs[0]):
        torch.testing.assert_close(got, want)
    voxel_mean, voxel_coors = ref.cluster_scatter(feats, coors)
    outside = coors.clone()
    outside[::97, 3] = -1
    torch.testing.assert_close(lookup.map_voxel_center_to_point(outside, voxel_mean, voxel_coors),
                               ref.map_voxel_center_to_point(outside, voxel_mean, voxel_coors))


def test_lookup_dynamic_vfe_maps_the_last_grid_column_to_its_own_voxel():
    """mmdet3d's canvas sizes the grid with int(44.8 / 0.05) = 895 columns for MVXNet's CPU range
    (896 cells), so a point in the last column reads the voxel of the next row's first one; the
    lookup gives each point its own voxel's mean."""
    from mmdet3d.models.voxel_encoders import DynamicVFE
    from mmdet3d.registry import MODELS
    kwargs = dict(in_channels=4, feat_channels=[64], voxel_size=[0.05, 0.05, 0.1],
                  with_cluster_center=True, point_cloud_range=[0, -14.4, -3, 44.8, 14.4, 1])
    ref = DynamicVFE(**kwargs)
    lookup = MODELS.build(dict(type='LookupDynamicVFE', **kwargs))
    # (batch, z, y, x): the last column of row 10, then the first column of row 11
    coors = torch.tensor([[0, 5, 10, 895], [0, 5, 11, 0]], dtype=torch.int32)
    feats = torch.tensor([[44.78, -13.88, -2.45, 0.0], [0.02, -13.83, -2.45, 1.0]])
    voxel_mean, voxel_coors = ref.cluster_scatter(feats, coors)
    torch.testing.assert_close(lookup.map_voxel_center_to_point(coors, voxel_mean, voxel_coors),
                               voxel_mean[[0, 1]])
    assert torch.equal(ref.map_voxel_center_to_point(coors, voxel_mean, voxel_coors)[0],
                       ref.map_voxel_center_to_point(coors, voxel_mean, voxel_coors)[1])
