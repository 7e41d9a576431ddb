"""The three RZDG segmenters (DeepLabv3+, UperNet Swin-T, SegFormer MiT-B0) x (real, sim) configs:
each builds offline, real and sim differ only in data root and frame size, pretrained weights are
opt-in from a local file, and tools/train.py + tools/test.py run them end to end on a tiny RZDG-Sim
set (2 iterations of 64x64 crops, then mIoU on the val frames)."""
import copy
import functools
import re
from pathlib import Path

import numpy as np
import pytest
import torch
from mmengine.config import Config
from mmengine.hooks import Hook
from mmengine.registry import HOOKS, DefaultScope

import rzdg.openmmlab  # noqa: F401  (registers RZDGSegDataset, checkpoint compat layer)
from cfg_fixture import build_schedule
from rzdg.apis import build_test_config, run_test
from cli_lib import run_tool

REPO = Path(__file__).resolve().parents[2]
MODELS_ = ('deeplabv3plus', 'swin', 'segformer')
CONFIGS = [f'{m}_rzdg_{d}' for m in MODELS_ for d in ('real', 'sim')]
URL = re.compile(r'[a-z][a-z0-9+.-]*://', re.IGNORECASE)  # http(s)://, open-mmlab://, ...


@functools.lru_cache(maxsize=None)
def _load(name):
    return Config.fromfile(str(REPO / 'configs' / f'{name}.py'))


def _cfg(name):
    """A fresh copy of the resolved config (parsing one takes about a second)."""
    return copy.deepcopy(_load(name))


@pytest.fixture(autouse=True, scope='module')
def _one_torch_thread():
    """One intra-op thread: on the shared 2-core machine torch's default pool thrashes (a 64x64
    DeepLabv3+ step took 4-15 s with 2 threads under load, 1.3 s with one)."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def _strings(node, path=''):
    """(path, value) of every string in a resolved config."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _strings(v, f'{path}.{k}' if path else str(k))
    elif isinstance(node, (list, tuple)):
        for i, v in enumerate(node):
            yield from _strings(v, f'{path}.{i}')
    elif isinstance(node, str):
        yield path, node


def _urls(cfg):
    return [(p, s) for p, s in _strings(cfg.to_dict()) if URL.search(s)]


def _build(model_cfg):
    from mmseg.registry import MODELS
    with DefaultScope.overwrite_default_scope('mmseg'):
        return MODELS.build(copy.deepcopy(model_cfg))


def _parsed_options(opts) -> dict:
    """``--cfg-options`` strings as the command line parses them (mmengine's DictAction)."""
    import argparse

    from mmengine.config import DictAction
    parser = argparse.ArgumentParser()
    parser.add_argument('--cfg-options', nargs='+', action=DictAction)
    return parser.parse_args(['--cfg-options', *opts]).cfg_options


def test_url_check_catches_mmseg_stock_download():
    # the check below must see the download that mmseg's own segformer config has
    from mmengine.hub import get_config
    stock = get_config('mmseg::segformer/segformer_mit-b0_8xb2-160k_ade20k-512x512.py')
    assert any('download.openmmlab.com' in s for _, s in _urls(stock))


@pytest.mark.parametrize('name', CONFIGS + [f'{m}_rzdg_sim_cpu' for m in MODELS_])
def test_config_builds_offline(name):
    cfg = _cfg(name)
    assert cfg.default_scope == 'mmseg'
    assert cfg.custom_imports == dict(imports=['rzdg.openmmlab'], allow_failed_imports=False)
    assert _urls(cfg) == [], f'{name} downloads: {_urls(cfg)}'
    assert cfg.model.pretrained is None
    assert 'SyncBN' not in cfg.pretty_text
    assert cfg.val_evaluator.type == 'RZDGIoUMetric' and cfg.test_evaluator.type == 'RZDGIoUMetric'
    assert cfg.train_dataloader.dataset.type == 'RZDGSegDataset'
    assert cfg.model.data_preprocessor.size == cfg.crop_size
    model = _build(cfg.model)
    with DefaultScope.overwrite_default_scope('mmseg'):
        build_schedule(cfg, model)
    assert model.decode_head.num_classes == 3
    if hasattr(model, 'auxiliary_head'):
        assert model.auxiliary_head.num_classes == 3
    assert not any(isinstance(m, torch.nn.SyncBatchNorm) for m in model.modules())
    assert all(getattr(m, 'init_cfg', None) is None or m.init_cfg.get('type') != 'Pretrained'
               for m in model.modules() if isinstance(getattr(m, 'init_cfg', None), dict))


def _without_dataset_specifics(cfg):
    """The resolved config with data roots and resize scales blanked out."""
    d = cfg.to_dict()
    d.pop('data_root'), d.pop('img_scale')
    for key in ('train_pipeline', 'test_pipeline'):
        for step in d[key]:
            step.pop('scale', None)
    for key in ('train_dataloader', 'val_dataloader', 'test_dataloader'):
        d[key]['dataset'].pop('data_root')
        for step in d[key]['dataset']['pipeline']:
            step.pop('scale', None)
    return d


@pytest.mark.parametrize('model', MODELS_)
def test_sim_differs_from_real_only_in_root_and_scale(model):
    real, sim = _cfg(f'{model}_rzdg_real'), _cfg(f'{model}_rzdg_sim')
    assert (real.data_root, sim.data_root) == ('data/rzdg_real/', 'data/rzdg_sim/')
    assert (real.img_scale, sim.img_scale) == ((1838, 1031), (1280, 720))  # paper frame sizes
    for cfg in (real, sim):
        loaders = [cfg.train_dataloader, cfg.val_dataloader, cfg.test_dataloader]
        assert {loader.dataset.data_root for loader in loaders} == {cfg.data_root}
        scales = [s.scale for loader in loaders for s in loader.dataset.pipeline if 'scale' in s]
        assert scales and set(scales) == {cfg.img_scale}
    assert _without_dataset_specifics(real) == _without_dataset_specifics(sim)


def test_schedules_follow_mmseg_defaults():
    deeplab, swin, segformer = (_cfg(f'{m}_rzdg_real') for m in MODELS_)
    assert deeplab.optim_wrapper.optimizer == dict(type='SGD', lr=0.01, momentum=0.9,
                                                   weight_decay=0.0005)
    assert deeplab.train_cfg.max_iters == 80000
    for cfg in (swin, segformer):
        optimizer = cfg.optim_wrapper.optimizer
        assert optimizer.type == 'AdamW' and optimizer.lr == 6e-5 and optimizer.weight_decay == 0.01
        assert cfg.train_cfg.max_iters == 160000 and cfg.param_scheduler[-1].end == 160000
    assert segformer.optim_wrapper.paramwise_cfg.custom_keys.head == dict(lr_mult=10.)
    assert 'head' not in swin.optim_wrapper.paramwise_cfg.custom_keys


@pytest.mark.parametrize('model', MODELS_)
def test_pretrained_backbone_is_opt_in_from_local_file(model, tmp_path):
    cfg = _cfg(f'{model}_rzdg_real')
    source = _build(cfg.model)
    weights = tmp_path / 'backbone.pth'
    torch.save(source.backbone.state_dict(), weights)
    cfg.merge_from_dict({'model.pretrained': str(weights)})
    target = _build(cfg.model)
    target.init_weights()
    for key, value in source.backbone.state_dict().items():
        if value.is_floating_point() and value.numel() > 1:
            assert torch.equal(target.backbone.state_dict()[key], value), key


# ----------------------------------------------------------------- end to end through the tools
FIXTURE_SCALE = (320, 180)  # the 'small' preset of rzdg.sim


@pytest.fixture(scope='module')
def sim_set(tmp_path_factory):
    from rzdg.sim import generate_dataset
    root = tmp_path_factory.mktemp('rzdg_seg') / 'data'
    summary = generate_dataset(root, preset='small', scenes=2, frames=2, progress=False)
    assert summary['frames']['seg_train'] >= 2 and summary['frames']['seg_val'] >= 1
    return root


def _index(pipeline, kind):
    return next(i for i, step in enumerate(pipeline) if step['type'] == kind)


def _small_run_options(name, root, native_test_scale):
    """cfg-options that shrink data, crop, batch and iterations, nothing about the model.
    Training keeps the config's resize (to the paper's frame size, x0.5-2) before the 64x64 crop;
    inference stays at the fixture's 320x180 unless ``native_test_scale``. Batch 2: the ASPP
    image-pool (DeepLabv3+) and PPM scale-1 (UperNet) branches apply BN to a 1x1 map, which
    needs more than one sample in training."""
    cfg = _cfg(name)
    train_pipe = cfg.train_dataloader.dataset.pipeline
    opts = [f'{split}_dataloader.{key}' for split in ('train', 'val', 'test')
            for key in (f'dataset.data_root={root}/', 'num_workers=0',
                        'persistent_workers=False')]
    opts += [
        f'train_dataloader.dataset.pipeline.{_index(train_pipe, "RandomCrop")}.crop_size=(64,64)',
        'model.data_preprocessor.size=(64,64)', 'train_dataloader.batch_size=2',
        'train_cfg.max_iters=2', 'train_cfg.val_interval=1000', 'train_cfg.val_begin=1000',
        'default_hooks.checkpoint.interval=2', 'default_hooks.checkpoint.save_optimizer=False',
        'default_hooks.logger.interval=1']
    if not native_test_scale:
        for split in ('val', 'test'):
            pipe = cfg[f'{split}_dataloader'].dataset.pipeline
            opts.append(f'{split}_dataloader.dataset.pipeline.{_index(pipe, "Resize")}'
                        '.scale=({},{})'.format(*FIXTURE_SCALE))
    return opts


# Whole-image inference at the paper's frame size is affordable on CPU for SegFormer on the sim
# frames (1280x720) only; the other runs evaluate at the fixture's own size.
# the sim configs only: each real config differs from its sim one in data root and frame size
# alone (test_sim_differs_from_real_only_in_root_and_scale), so it trains and tests the same way
RUNS = [(f'{m}_rzdg_sim', m == 'segformer') for m in MODELS_]


PREDICTIONS = []


@HOOKS.register_module(force=True)
class _KeepSegPredictions(Hook):
    """Keeps each test frame's predicted class map (at the mask's size) and its image path."""

    def after_test_iter(self, runner, batch_idx, data_batch=None, outputs=None):
        PREDICTIONS.extend((s.img_path, s.pred_sem_seg.data[0].numpy()) for s in outputs)


def _metrics_from_masks(predictions, num_classes=3, ignore=255):
    """aAcc / mIoU / mAcc (%) from the predicted maps and the mask files, read with
    rzdg's reader: a confusion matrix in numpy, classes absent from the masks left out."""
    from rzdg.format import read_mask
    conf = np.zeros((num_classes, num_classes), np.int64)
    for img_path, pred in predictions:
        gt = read_mask(str(img_path).replace('image_0', 'mask_0'))
        assert pred.shape == gt.shape
        keep = gt != ignore
        conf += np.bincount(num_classes * gt[keep].astype(np.int64) + pred[keep],
                            minlength=num_classes ** 2).reshape(num_classes, num_classes)
    tp, gt_n, pred_n = np.diag(conf), conf.sum(1), conf.sum(0)
    with np.errstate(invalid='ignore', divide='ignore'):
        iou, acc = tp / (gt_n + pred_n - tp), tp / gt_n
    return dict(aAcc=100 * tp.sum() / conf.sum(), mIoU=100 * np.nanmean(iou),
                mAcc=100 * np.nanmean(acc))


@pytest.mark.parametrize('name,native_test_scale', RUNS)
def test_train_then_test_through_tools(name, native_test_scale, sim_set, tmp_path):
    config = str(REPO / 'configs' / f'{name}.py')
    opts = _small_run_options(name, sim_set, native_test_scale)
    work_dir = tmp_path / 'work'
    # --force: no memory-check step measurement (tests/apis/test_pretrain_checks.py tests it)
    assert run_tool('train', [config, '--work-dir', work_dir, '--force',
                              '--cfg-options', *opts]) == 0
    checkpoint = work_dir / 'iter_2.pth'
    assert checkpoint.is_file()
    assert (work_dir / 'last_checkpoint').read_text().strip().endswith('iter_2.pth')

    test_dir = tmp_path / 'test'
    cfg = build_test_config(config, checkpoint, work_dir=test_dir,
                            cfg_options=_parsed_options(opts))
    cfg.custom_hooks = [*cfg.custom_hooks, dict(type='_KeepSegPredictions')]
    PREDICTIONS.clear()
    metrics = run_test(cfg)
    val_ids = (sim_set / 'ImageSets' / 'seg_val.txt').read_text().split()
    assert sorted(Path(p).stem for p, _ in PREDICTIONS) == sorted(val_ids)
    # the metric is the IoU of the model's own maps against the mask files (mmseg rounds to
    # 2 decimals)
    want = _metrics_from_masks(PREDICTIONS)
    for key in ('aAcc', 'mIoU', 'mAcc'):
        assert metrics[key] == pytest.approx(want[key], abs=0.006), (key, metrics, want)
    log = next(test_dir.glob('*/*.log')).read_text()
    assert f'Load checkpoint from {checkpoint}' in log
    table = log[log.index('per class results:'):]
    header = re.search(r'\|\s*Class\s*\|\s*IoU\s*\|\s*Acc\s*\|', table)
    assert header, 'per-class IoU / Acc table missing from the test log'
    for cls in ('background', 'road_beacon', 'barrier'):
        number = r'\s*(?:[\d.]+|nan)\s*'
        assert re.search(rf'\|\s*{cls}\s*\|{number}\|{number}\|', table), cls
