"""benchmark_cpu_step --by-module: the forward time of each top-level submodule
(rzdg/utils/step_cost.py), checked on a model whose submodules' costs are known."""
import time

import torch
from torch import nn

from rzdg.utils.step_cost import _ForwardTimer


class _Sleeper(nn.Module):
    def __init__(self, seconds):
        super().__init__()
        self.seconds = seconds
        self.linear = nn.Linear(2, 2)

    def forward(self, x):
        time.sleep(self.seconds)
        return self.linear(x)


class _TwoStage(nn.Module):
    def __init__(self):
        super().__init__()
        self.backbone = _Sleeper(0.05)
        self.head = _Sleeper(0.0)

    def forward(self, x):
        return self.head(self.backbone(x))


def test_forward_timer_attributes_each_submodule_its_own_time_only_while_active():
    model = _TwoStage()
    timer = _ForwardTimer(model)
    model(torch.zeros(1, 2))                  # inactive (a warm-up step): not counted
    assert timer.seconds == {}
    timer.active = True
    for _ in range(2):
        model(torch.zeros(1, 2))
    assert set(timer.seconds) == {'backbone', 'head'}
    assert 0.1 <= timer.seconds['backbone'] < 1.0      # 2 x 50 ms of sleep
    assert timer.seconds['head'] < timer.seconds['backbone'] / 5
    timer.remove()
    model(torch.zeros(1, 2))
    assert timer.seconds['backbone'] < 1.0 and len(model.backbone._forward_hooks) == 0
