"""``FrozenNormCheckHook``: refuse to train a model with frozen norm layers whose scale is 0.

mmdet's ResNet zero-initialises the last norm of every residual block; frozen (mmdet3d's KITTI
MVXNet image branch, made for pretrained weights) and never loaded, that scale stays 0 and no
residual branch can ever learn. The check runs after weight initialisation and ``load_from``.
"""
from __future__ import annotations

import torch
from mmengine.hooks import Hook
from mmengine.model import is_model_wrapper
from mmengine.registry import HOOKS
from torch import nn

NORMS = (nn.modules.batchnorm._NormBase, nn.GroupNorm, nn.LayerNorm)


def frozen_zero_norms(model: nn.Module) -> list:
    """Names of the norm layers whose affine scale is all 0 and does not train."""
    found = []
    for name, module in model.named_modules():
        weight = getattr(module, 'weight', None)
        if (isinstance(module, NORMS) and isinstance(weight, torch.Tensor)
                and not weight.requires_grad and weight.numel()
                and not bool(weight.detach().any())):
            found.append(name)
    return found


class FrozenZeroNormError(RuntimeError):
    """Training would start with residual branches that cannot learn."""


@HOOKS.register_module()
class FrozenNormCheckHook(Hook):
    """Raises :class:`FrozenZeroNormError` before the first iteration if any norm layer is frozen
    at scale 0, naming the layers and the two ways out."""

    priority = 'VERY_HIGH'

    def before_train(self, runner) -> None:
        model = runner.model.module if is_model_wrapper(runner.model) else runner.model
        found = frozen_zero_norms(model)
        if not found:
            return
        shown = ', '.join(found[:4]) + (f' and {len(found) - 4} more' if len(found) > 4 else '')
        raise FrozenZeroNormError(
            f'{len(found)} norm layer(s) are frozen (requires_grad=False) at scale 0: {shown}. '
            f'The branches they end output 0 and can never train: mmdet\'s ResNet '
            f'zero-initialises them for training, and frozen norms are meant for pretrained '
            f'weights. Load pretrained weights (the backbone\'s init_cfg or load_from) or let '
            f'the norms train (norm_cfg requires_grad=True, norm_eval=False).')
