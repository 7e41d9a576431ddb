"""Checkpoint round trip through a real mmengine Runner on CPU: train, save, resume, test."""
import copy
import pickle

import pytest
import torch
from mmengine.evaluator import BaseMetric
from mmengine.model import BaseModel
from mmengine.registry import DATASETS, METRICS, MODELS
from mmengine.runner import Runner
from torch.utils.data import Dataset

import rzdg.openmmlab  # noqa: F401  (checkpoint compat layer)
from rzdg.compat.checkpoint import TRUST_ENV, load_checkpoint_file


@DATASETS.register_module(force=True)
class _Line(Dataset):
    def __len__(self):
        return 16

    def __getitem__(self, i):
        x = torch.tensor([i / 16.0])
        return dict(inputs=x, targets=3 * x + 1)


@MODELS.register_module(force=True)
class _TinyRegressor(BaseModel):
    def __init__(self):
        super().__init__()
        self.linear = torch.nn.Linear(1, 1)

    def forward(self, inputs, targets, mode='tensor'):
        pred = self.linear(torch.stack(inputs) if isinstance(inputs, list) else inputs)
        targets = torch.stack(targets) if isinstance(targets, list) else targets
        if mode == 'loss':
            return dict(loss=((pred - targets) ** 2).mean())
        return [dict(pred=p, target=t) for p, t in zip(pred, targets)]


@METRICS.register_module(force=True)
class _MSE(BaseMetric):
    def process(self, data_batch, data_samples):
        self.results.extend(float((s['pred'] - s['target']) ** 2) for s in data_samples)

    def compute_metrics(self, results):
        return dict(mse=sum(results) / len(results))


def _cfg(work_dir, max_epochs):
    loader = dict(dataset=dict(type='_Line'), sampler=dict(type='DefaultSampler', shuffle=False),
                  batch_size=4, num_workers=0)
    return dict(
        model=dict(type='_TinyRegressor'), work_dir=str(work_dir),
        train_dataloader=loader, test_dataloader=copy.deepcopy(loader),
        train_cfg=dict(by_epoch=True, max_epochs=max_epochs), test_cfg=dict(),
        test_evaluator=dict(type='_MSE'),
        optim_wrapper=dict(optimizer=dict(type='SGD', lr=0.1)),
        default_hooks=dict(checkpoint=dict(type='CheckpointHook', interval=1)),
        env_cfg=dict(dist_cfg=dict(backend='gloo')), default_scope='mmengine',
        log_level='WARNING')


def test_train_save_resume_and_test(tmp_path):
    Runner.from_cfg(_cfg(tmp_path, max_epochs=1)).train()
    ckpt = tmp_path / 'epoch_1.pth'
    assert ckpt.is_file()
    # the checkpoint holds mmengine's own objects that torch's weights-only unpickler rejects
    with pytest.raises(pickle.UnpicklingError):
        torch.load(ckpt, weights_only=True)

    resumed = Runner.from_cfg(dict(_cfg(tmp_path, max_epochs=2), resume=True))
    resumed.train()
    assert resumed.epoch == 2 and (tmp_path / 'epoch_2.pth').is_file()
    state = load_checkpoint_file(str(tmp_path / 'epoch_2.pth'))
    assert state['meta']['epoch'] == 2

    tester = Runner.from_cfg(dict(_cfg(tmp_path / 'test', max_epochs=2),
                                  load_from=str(tmp_path / 'epoch_2.pth')))
    metrics = tester.test()
    weight = state['state_dict']['linear.weight']
    assert torch.equal(tester.model.linear.weight.detach(), weight)
    # the test loop scored the loaded weights: its MSE is the one of w x + b on the 16 points
    w, b = float(weight), float(state['state_dict']['linear.bias'])
    x = torch.arange(16, dtype=torch.float64) / 16.0
    expected = float(((w * x + b - (3 * x + 1)) ** 2).mean())
    assert metrics['mse'] == pytest.approx(expected, rel=1e-5)
    # and it is not what the weights of the first epoch give
    first = load_checkpoint_file(str(tmp_path / 'epoch_1.pth'))['state_dict']
    w1, b1 = float(first['linear.weight']), float(first['linear.bias'])
    assert metrics['mse'] != pytest.approx(float(((w1 * x + b1 - (3 * x + 1)) ** 2).mean()),
                                           rel=1e-5)


class _Evil:
    def __reduce__(self):
        return (print, ('unpickled arbitrary code',))


def test_untrusted_objects_are_refused_unless_trusted(tmp_path, monkeypatch):
    path = tmp_path / 'evil.pth'
    torch.save({'state_dict': {}, 'payload': _Evil()}, path)
    monkeypatch.delenv(TRUST_ENV, raising=False)
    with pytest.raises(RuntimeError, match=TRUST_ENV):
        load_checkpoint_file(str(path))
    monkeypatch.setenv(TRUST_ENV, '1')
    assert 'payload' in load_checkpoint_file(str(path))
