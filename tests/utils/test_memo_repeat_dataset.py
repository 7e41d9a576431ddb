"""The overfit runs' MemoRepeatDataset (tests/cfg_fixture.py) runs each frame through the
pipeline once, and that changes nothing because every overfit train pipeline is deterministic."""
import numpy as np
import pytest
import torch
from mmengine.dataset import BaseDataset
from mmengine.registry import DATASETS, TRANSFORMS
from mmengine.structures import BaseDataElement

import rzdg.openmmlab  # noqa: F401
from cfg_fixture import MemoRepeatDataset, overfit
from overfit_lib import small_mvxnet, small_pointpillars, small_smoke
from rzdg.apis import build_train_config


@TRANSFORMS.register_module()
class _CountingTransform:
    """Counts its calls and adds a fresh array to the sample."""
    calls = 0

    def __call__(self, results):
        type(self).calls += 1
        results['array'] = np.full(3, results['value'])
        return results


class _TinyDataset(BaseDataset):
    def load_data_list(self):
        return [dict(value=v) for v in (1.0, 2.0, 3.0)]


def test_memo_repeat_dataset_runs_each_frame_once_and_hands_out_copies():
    _CountingTransform.calls = 0
    memo = MemoRepeatDataset(_TinyDataset(pipeline=[dict(type='_CountingTransform')],
                                          serialize_data=False), times=4)
    assert len(memo) == 12
    first = [memo[i]['value'] for i in range(12)]
    assert first == [1.0, 2.0, 3.0] * 4
    assert _CountingTransform.calls == 3
    sample = memo[1]
    sample['array'][:] = -1          # a consumer that writes into its sample
    assert memo[4]['array'].tolist() == [2.0, 2.0, 2.0]


def _same(a, b) -> bool:
    """Deep equality of packed samples: tensors, arrays, boxes, data elements, containers."""
    if isinstance(a, torch.Tensor):
        return a.shape == b.shape and bool(torch.equal(a, b))
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and np.array_equal(a, b)
    if hasattr(a, 'tensor') and not isinstance(a, BaseDataElement):      # 3D boxes
        return _same(a.tensor, b.tensor)
    if isinstance(a, BaseDataElement):
        return (_same(dict(a.metainfo_items()), dict(b.metainfo_items()))
                and _same(dict(a.all_items()), dict(b.all_items())))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


@pytest.mark.parametrize('config, reduce', [
    ('configs/pointpillars_rzdg_sim_cpu.py', small_pointpillars),
    ('configs/mvxnet_rzdg_sim_cpu.py', small_mvxnet()),
    ('configs/smoke_rzdg_sim_cpu.py', small_smoke())])
def test_overfit_train_pipelines_are_deterministic(config, reduce, sim_root, tmp_path):
    """Two runs of a frame through an overfit's train pipeline give the same sample, so handing
    out the first run's copy (MemoRepeatDataset) trains on what the pipeline would give."""
    cfg = reduce(overfit(build_train_config(config, work_dir=tmp_path), str(sim_root), 4))
    memo = DATASETS.build(cfg.train_dataloader.dataset)
    assert isinstance(memo, MemoRepeatDataset)
    inner = memo.dataset
    for idx in range(len(inner)):
        np.random.seed(idx)
        first = inner[idx]
        np.random.seed(100 + idx)       # a transform drawing random numbers would now differ
        torch.manual_seed(100 + idx)
        assert _same(first, inner[idx]), f'{config}: frame {idx} differs between two runs'
        assert _same(first, memo[idx])
