"""Detector configs: build, train 2 iterations through mmengine's loop on the fixture, save a
checkpoint, evaluate it with tools/test.py (AP and geo metrics)."""
import glob
import json
import os

import pytest
import torch
from mmengine.config import Config
from mmengine.runner import Runner

from cfg_fixture import retarget, shrink_for_cpu

DETECTORS = ['pointpillars', 'smoke', 'mvxnet']
DOMAINS = ['real', 'sim', 'sim2real']
CONFIGS = [f'configs/{m}_rzdg_{d}.py' for m in DETECTORS for d in DOMAINS]


def _no_url(node):
    text = str(node)
    return 'http://' not in text and 'https://' not in text


@pytest.mark.parametrize('path', CONFIGS + [f'configs/{m}_rzdg_sim_cpu.py' for m in DETECTORS])
def test_config_builds_without_downloads(path):
    from mmdet3d.registry import MODELS
    from mmengine.registry import DefaultScope
    import rzdg  # noqa: F401
    cfg = Config.fromfile(path)
    assert cfg.custom_imports.imports == ['rzdg']
    assert _no_url(cfg._cfg_dict.to_dict())
    with DefaultScope.overwrite_default_scope('mmdet3d'):
        model = MODELS.build(cfg.model)
    assert sum(p.numel() for p in model.parameters()) > 1e5


def _train(config, root, work_dir, extra=()):
    from tools.train import build_config, parse_args
    cfg = build_config(parse_args([config, '--work-dir', str(work_dir), *extra]))
    cfg = shrink_for_cpu(retarget(cfg, root))
    runner = Runner.from_cfg(cfg)
    runner.train()
    return runner, work_dir / 'iter_2.pth'


@pytest.fixture(scope='module')
def sim_checkpoint(sim_root, tmp_path_factory):
    """model -> a checkpoint of its *_sim config after 2 iterations (trained once per model)."""
    done = {}

    def get(model):
        if model not in done:
            work_dir = tmp_path_factory.mktemp(f'{model}_sim')
            done[model] = _train(f'configs/{model}_rzdg_sim.py', sim_root, work_dir)[1]
        return done[model]
    return get


@pytest.mark.parametrize('model', DETECTORS)
@pytest.mark.parametrize('domain', ['sim', 'real'])
def test_train_two_iterations_then_test(model, domain, sim_root, sim_checkpoint, tmp_path,
                                        capsys):
    config = f'configs/{model}_rzdg_{domain}.py'
    if domain == 'sim':
        ckpt = sim_checkpoint(model)
    else:
        ckpt = _train(config, sim_root, tmp_path / 'train')[1]
    assert ckpt.is_file()

    from tools.test import build_config, parse_args, run_test
    cfg = build_config(parse_args([config, str(ckpt), '--work-dir', str(tmp_path / 'test')]))
    metrics = run_test(shrink_for_cpu(retarget(cfg, sim_root)))
    assert 'RZDG/mAP_3D_AP40_moderate' in metrics and 'RZDG/mAP_BEV_AP11_moderate' in metrics
    assert {'geo/precision', 'geo/recall', 'geo/f1'} <= set(metrics)
    assert metrics['inference_ms_per_frame'] > 0
    out = capsys.readouterr().out
    assert 'road_beacon AP40' in out and 'geo-localization @1.00 m' in out
    saved = json.loads((tmp_path / 'test' / 'metrics.json').read_text())
    assert saved['geo/f1'] == pytest.approx(metrics['geo/f1'])
    # per-frame predictions that tools/geoloc.py --pred reads
    from rzdg.datasets.readers import read_imageset, read_label
    for frame_id in read_imageset(sim_root / 'ImageSets' / 'val.txt'):
        read_label(tmp_path / 'test' / 'predictions' / f'{frame_id}.txt', with_score=True)


@pytest.mark.parametrize('model', DETECTORS)
def test_sim2real_starts_from_the_sim_weights(model, sim_root, sim_checkpoint, tmp_path):
    sim_ckpt = sim_checkpoint(model)
    from tools.train import build_config, parse_args
    cfg = build_config(parse_args([f'configs/{model}_rzdg_sim2real.py', '--work-dir',
                                   str(tmp_path / 'ft'), '--cfg-options',
                                   f'load_from={sim_ckpt}']))
    cfg = shrink_for_cpu(retarget(cfg, sim_root))
    runner = Runner.from_cfg(cfg)
    runner.load_or_resume()
    want = torch.load(sim_ckpt, map_location='cpu', weights_only=False)['state_dict']
    got = runner.model.state_dict()
    assert all(torch.equal(got[k], want[k]) for k in want)
    runner.train()                       # and fine-tuning runs from there
    assert (tmp_path / 'ft' / 'iter_2.pth').is_file()


@pytest.mark.parametrize('model', DETECTORS)
def test_real_and_sim_configs_differ_only_in_data(model):
    """What trains on the fixture as *_sim trains the same way as *_real and *_sim2real."""
    from rzdg.utils.config import set_data_root, walk_config
    real = Config.fromfile(f'configs/{model}_rzdg_real.py')
    sim = set_data_root(Config.fromfile(f'configs/{model}_rzdg_sim.py'), real.data_root)
    sim2real = Config.fromfile(f'configs/{model}_rzdg_sim2real.py')
    assert sim2real.load_from.startswith(f'work_dirs/{model}_rzdg_sim/')
    for cfg in (real, sim):
        for node in walk_config(cfg._cfg_dict):
            node.pop('sample_groups', None)     # GT sampling follows each domain's statistics
        cfg._cfg_dict.pop('db_sampler', None)
    assert sim._cfg_dict.to_dict() == real._cfg_dict.to_dict()
    sim2real._cfg_dict.pop('load_from')
    real._cfg_dict.pop('load_from')
    for node in walk_config(sim2real._cfg_dict):
        node.pop('sample_groups', None)
    sim2real._cfg_dict.pop('db_sampler', None)
    assert sim2real._cfg_dict.to_dict() == real._cfg_dict.to_dict()


def test_two_process_gloo_training(sim_root, tmp_path):
    """tools/dist_train.sh with 2 CPU processes (gloo) runs 2 iterations and saves a checkpoint."""
    import socket
    import subprocess
    import sys
    from tools.train import build_config, parse_args
    cfg = build_config(parse_args(['configs/pointpillars_rzdg_sim.py']))
    cfg = shrink_for_cpu(retarget(cfg, sim_root))
    cfg.work_dir = str(tmp_path / 'dist')
    config = tmp_path / 'dist_config.py'
    cfg.dump(str(config))
    with socket.socket() as sock:          # a free port for the rendezvous
        sock.bind(('127.0.0.1', 0))
        port = sock.getsockname()[1]
    env = dict(os.environ, PORT=str(port), PYTHON=sys.executable, OMP_NUM_THREADS='1')
    proc = subprocess.run(['bash', 'tools/dist_train.sh', str(config), '2'], env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert (tmp_path / 'dist' / 'iter_2.pth').is_file()
    logs = glob.glob(str(tmp_path / 'dist' / '*' / '*.log'))
    text = open(logs[0]).read()
    assert 'Distributed training: True' in text and "'backend': 'gloo'" in text
    assert 'GPU number: 2' in text          # mmengine's name for the world size
