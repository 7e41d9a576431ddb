"""FrozenNormCheckHook (rzdg/engine/frozen_norm_check.py): a ResNet whose zero-initialised
residual norms are frozen without pretrained weights is refused; the MVXNet recipes trained
from random weights let their image norms train."""
from types import SimpleNamespace

import pytest
import torch
from mmdet.models.backbones import ResNet
from mmengine.config import Config

import rzdg.openmmlab  # noqa: F401
from rzdg.engine.frozen_norm_check import (FrozenNormCheckHook, FrozenZeroNormError,
                                           frozen_zero_norms)


def _resnet18(frozen: bool):
    net = ResNet(depth=18, norm_cfg=dict(type='BN', requires_grad=not frozen),
                 norm_eval=frozen, frozen_stages=1 if frozen else -1)
    net.init_weights()
    return net


def test_frozen_zero_initialised_residual_norms_are_found_and_refused():
    net = _resnet18(frozen=True)
    found = frozen_zero_norms(net)
    # mmdet's zero_init_residual: the second BN of each of ResNet-18's 8 basic blocks
    assert found == [f'layer{i}.{j}.bn2' for i in range(1, 5) for j in range(2)]
    with pytest.raises(FrozenZeroNormError, match=r'8 norm layer\(s\) .*layer1\.0\.bn2.* and 4 '
                                                  r'more.*Load pretrained weights'):
        FrozenNormCheckHook().before_train(SimpleNamespace(model=net))


def test_trainable_or_loaded_norms_pass():
    assert frozen_zero_norms(_resnet18(frozen=False)) == []
    net = _resnet18(frozen=True)
    with torch.no_grad():                     # as after loading pretrained weights
        for name in frozen_zero_norms(net):
            net.get_submodule(name).weight.fill_(0.5)
    FrozenNormCheckHook().before_train(SimpleNamespace(model=net))


@pytest.mark.parametrize('config', ['configs/mvxnet_rzdg_sim.py', 'configs/mvxnet_rzdg_sim_cpu.py'])
def test_mvxnet_from_random_weights_trains_its_image_norms(config):
    from mmdet3d.registry import MODELS
    cfg = Config.fromfile(config)
    assert dict(type='FrozenNormCheckHook') in cfg.custom_hooks
    model = MODELS.build(cfg.model)
    model.init_weights()
    assert frozen_zero_norms(model) == []
    assert model.img_backbone.layer1[0].norm3.weight.requires_grad
