"""FiniteOptimWrapper + FiniteStepHook on a toy runner whose data holds NaN batches: the guarded
run skips exactly those updates and ends with finite weights and BN statistics; the same run
with mmengine's plain OptimWrapper ends with NaN weights (so the test can fail)."""
import math

import pytest
import torch

import rzdg.openmmlab  # noqa: F401  (registers the wrapper and the hook)

BAD = {3, 11}          # batches (iterations) whose inputs are NaN


def _run(tmp_path, guarded: bool, max_iters=20, **wrapper):
    from mmengine.model import BaseModel
    from mmengine.runner import Runner

    class Toy(BaseModel):
        def __init__(self):
            super().__init__()
            self.bn = torch.nn.BatchNorm1d(1)
            self.w = torch.nn.Parameter(torch.zeros(1))

        def forward(self, inputs, data_samples=None, mode='loss'):
            x = self.bn(inputs.float().reshape(-1, 1))
            return {'loss': ((self.w - x) ** 2).mean()}

    data = [dict(inputs=torch.tensor([math.nan if k // 2 in BAD else float(k % 5)]))
            for k in range(2 * (max_iters + 2))]
    loader = dict(dataset=data, batch_size=2, collate_fn=dict(type='default_collate'),
                  sampler=dict(type='DefaultSampler', shuffle=False))
    optim = dict(optimizer=dict(type='SGD', lr=0.1), **wrapper)
    if guarded:
        optim['type'] = 'FiniteOptimWrapper'
    runner = Runner(model=Toy(), work_dir=str(tmp_path), default_scope='mmdet3d',
                    experiment_name=f'finite_{guarded}_{tmp_path.name}',
                    train_dataloader=loader, optim_wrapper=optim,
                    train_cfg=dict(type='IterBasedTrainLoop', max_iters=max_iters),
                    custom_hooks=[dict(type='FiniteStepHook')] if guarded else [],
                    default_hooks=dict(checkpoint=None))
    runner.train()
    return runner


def test_guarded_run_skips_the_bad_batches_and_stays_finite(tmp_path):
    runner = _run(tmp_path / 'guarded', guarded=True)
    model = runner.model
    assert runner.optim_wrapper.skipped == len(BAD)
    assert torch.isfinite(model.w).all() and float(model.w) != 0.0      # it trained
    assert torch.isfinite(model.bn.running_mean).all()
    assert torch.isfinite(model.bn.running_var).all()


def test_unguarded_run_is_poisoned_by_one_bad_batch(tmp_path):
    runner = _run(tmp_path / 'plain', guarded=False)
    assert not torch.isfinite(runner.model.w).all()


def test_a_diverged_model_stops_the_run(tmp_path):
    global BAD
    keep, BAD = BAD, set(range(2, 40))
    try:
        with pytest.raises(FloatingPointError, match='in a row'):
            _run(tmp_path / 'diverged', guarded=True, max_consecutive=4)
    finally:
        BAD = keep


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_a_non_finite_gradient_in_any_tensor_skips_the_step(bad):
    from rzdg.engine import FiniteOptimWrapper
    params = [torch.nn.Parameter(torch.ones(3)) for _ in range(4)]
    wrapper = FiniteOptimWrapper(torch.optim.SGD(params, lr=0.5))
    for p in params:
        p.grad = torch.ones(3)
    params[2].grad[1] = bad                      # one value of one tensor
    wrapper.step()
    assert wrapper.skipped == 1 and wrapper.last_skipped
    assert all(torch.equal(p, torch.ones(3)) for p in params)
    params[2].grad[1] = 1.0
    wrapper.step()
    assert wrapper.skipped == 1
    assert all(torch.equal(p, torch.full((3,), 0.5)) for p in params)
