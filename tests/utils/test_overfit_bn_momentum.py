"""The overfit tests' BN momentum reaches every batch norm of the built model, also those whose
momentum is a class default that no config key names (cfg_fixture.overfit)."""
from types import SimpleNamespace

import torch
from mmdet3d.registry import MODELS
from mmdet3d.utils import register_all_modules

import rzdg.openmmlab  # noqa: F401
from cfg_fixture import overfit
from rzdg.apis import build_train_config


def _momenta(model):
    return {m.momentum for m in model.modules()
            if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)}


def test_overfit_sets_the_momentum_of_mvxnet_s_defaulted_batch_norms(tmp_path):
    register_all_modules()
    cfg = overfit(build_train_config('configs/mvxnet_rzdg_sim_cpu.py', work_dir=tmp_path),
                  str(tmp_path), 10, bn_momentum=0.1)
    hooks = [h for h in cfg.custom_hooks if h['type'] == 'OverfitBNMomentumHook']
    assert hooks == [dict(type='OverfitBNMomentumHook', momentum=0.1)]
    model = MODELS.build(cfg.model)
    assert 0.01 in _momenta(model)     # the sparse encoder's and point fusion's defaults
    from mmengine.registry import HOOKS
    HOOKS.build(hooks[0]).before_train(SimpleNamespace(model=model))
    assert _momenta(model) == {0.1}
