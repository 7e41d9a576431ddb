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
