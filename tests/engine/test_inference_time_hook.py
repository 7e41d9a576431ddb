"""InferenceTimeHook, configured by the runtime bases, publishes the model time per frame through
the message hub: LoggerHook logs it with the test metrics, tools/test.py puts it in metrics.json."""
import json
from pathlib import Path

import pytest
import torch
from mmengine.config import Config
from mmengine.evaluator import BaseMetric
from mmengine.model import BaseModel
from mmengine.registry import METRICS
from mmengine.runner import Runner

import rzdg.openmmlab  # noqa: F401  (registers InferenceTimeHook)
from rzdg.apis import metrics_with_hook_scalars


class _Echo(BaseModel):
    """Returns one prediction per input: the test loop's smallest model."""

    def forward(self, inputs, data_samples=None, mode='tensor'):
        return [dict(value=float(v)) for v in inputs]


@METRICS.register_module(force=True)
class _FrameCount(BaseMetric):
    """Counts the predictions it was given."""

    def process(self, data_batch, data_samples):
        self.results.extend(sample['value'] for sample in data_samples)

    def compute_metrics(self, results):
        return {'frames': len(results)}


@pytest.mark.parametrize('config', ['configs/pointpillars_rzdg_sim_cpu.py',
                                    'configs/segformer_rzdg_sim_cpu.py'])
def test_runtime_bases_configure_the_hook(config):
    assert dict(type='InferenceTimeHook') in Config.fromfile(config).custom_hooks


def test_ms_per_frame_reaches_the_scalars_the_log_and_the_metrics(tmp_path):
    runner = Runner(model=_Echo(), work_dir=str(tmp_path), default_scope='mmdet3d',
                    test_dataloader=dict(dataset=[dict(inputs=torch.ones(1))] * 6, batch_size=2,
                                         sampler=dict(type='DefaultSampler', shuffle=False),
                                         collate_fn=dict(type='default_collate')),
                    test_evaluator=dict(type='_FrameCount'), test_cfg=dict(type='TestLoop'),
                    custom_hooks=[dict(type='InferenceTimeHook')])
    metrics = metrics_with_hook_scalars(runner)
    assert metrics['frames'] == 6
    ms = runner.message_hub.get_scalar('test/inference_ms_per_frame').current()
    assert ms > 0 and metrics['inference_ms_per_frame'] == ms
    logged = json.loads((Path(runner.log_dir) / f'{runner.timestamp}.json').read_text())
    assert logged['inference_ms_per_frame'] == pytest.approx(ms)
