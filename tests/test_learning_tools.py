"""The learning benchmark's parts that need no training: budget config, learning curve,
tables, the CPU guard of tools/train.py and the CPU recipes' relation to the sim ones."""
import json

import pytest
import torch
from mmengine.config import Config

import rzdg.openmmlab  # noqa: F401  (registers TrainBudgetHook)
from rzdg.benchmark import learning as lb
from rzdg.benchmark import report
from rzdg.utils.cpu_guard import cpu_recipe, gpu_sized_warning

DETECTORS = ('pointpillars', 'smoke', 'mvxnet')
SEGMENTERS = ('deeplabv3plus', 'swin', 'segformer')


def test_budget_config_inherits_the_recipe(tmp_path):
    path = lb.write_budget_config(tmp_path, 'configs/pointpillars_rzdg_sim_cpu.py', 12.5)
    cfg = Config.fromfile(str(path))
    assert cfg.custom_hooks == [dict(type='InferenceTimeHook'),
                                dict(type='TrainBudgetHook', minutes=12.5, fit_schedule=True)]
    assert cfg.train_dataloader.batch_size == 4


def test_read_curve_splits_train_and_val_records(tmp_path):
    run = tmp_path / '20261215_000000' / 'vis_data'
    run.mkdir(parents=True)
    records = [{'loss': 2.0, 'iter': 20, 'step': 20}, {'loss': 1.0, 'iter': 40, 'step': 40},
               {'RZDG/barrier_3D_AP40_moderate': 33.0, 'step': 40}]
    (run / 'scalars.json').write_text(''.join(json.dumps(r) + '\n' for r in records))
    curve = lb.read_curve(tmp_path)
    assert [r['loss'] for r in curve['train']] == [2.0, 1.0]
    assert curve['val'] == [{'iter': 40, 'RZDG/barrier_3D_AP40_moderate': 33.0}]


def test_summary_and_tables_carry_the_test_metrics():
    metrics = {f'RZDG/{c}_{k}_{lv}': float(i) for i, (c, k, lv) in enumerate(
        (c, k, lv) for c in ('road_beacon', 'barrier') for k in ('3D_AP40', 'BEV_AP40')
        for lv in ('easy', 'moderate', 'hard'))}
    metrics['inference_ms_per_frame'] = 80.0
    curve = {'train': [{'iter': 1500, 'loss': 0.3}], 'val': []}
    assert lb.summarise('pointpillars', metrics, curve, 44.0, iterations=1172)['iterations'] == 1172
    assert lb.checkpoint_iterations('work/train/iter_1172.pth') == 1172
    with pytest.raises(ValueError, match='iter_N'):
        lb.checkpoint_iterations('work/train/epoch_3.pth')
    entry = lb.summarise('pointpillars', metrics, curve, 44.0)
    assert entry['AP3D_moderate'] == {'road_beacon': 1.0, 'barrier': 7.0}
    assert entry['APBEV_hard'] == {'road_beacon': 5.0, 'barrier': 11.0}
    assert entry['iterations'] == 1500 and entry['ms_per_frame'] == 80.0
    entry['geo'] = {k: {'precision': 0.5, 'recall': 0.25, 'f1': 1 / 3} for k in
                    ('default', 'lf', 'wa')}
    text = report.format_tables({'pointpillars': entry})
    assert 'pointpillars road_beacon AP3D       0.0    1.0    2.0   95.29' in text
    assert '0.500 / 0.250 / 0.333' in text and '0.515 / 0.809 / 0.626' in text


def test_cpu_guard_names_batch_memory_time_and_the_cpu_recipe(tmp_path):
    cfg = Config.fromfile('configs/pointpillars_rzdg_sim.py')
    step = tmp_path / 'cpu_step.json'
    step.write_text(json.dumps({'pointpillars_rzdg_sim.py': {
        'machine': 'x86_64, 2 cores, 24 GiB',
        'rows': [{'batch': 1, 's_per_iter': 5.0, 'peak_rss_gib': 3.0},
                 {'batch': 2, 's_per_iter': 9.0, 'peak_rss_gib': 4.0}]}}))
    text = gpu_sized_warning(cfg, 'configs/pointpillars_rzdg_sim.py', cuda=False,
                             step_file=step)
    assert 'batch 24' in text and '26.0 GiB' in text and '97 s per iteration' in text
    assert 'configs/pointpillars_rzdg_sim_cpu.py' in text
    assert gpu_sized_warning(cfg, 'configs/pointpillars_rzdg_sim.py', cuda=True) is None
    cpu = Config.fromfile('configs/pointpillars_rzdg_sim_cpu.py')
    assert gpu_sized_warning(cpu, 'configs/pointpillars_rzdg_sim_cpu.py', cuda=False) is None


@pytest.mark.parametrize('model', DETECTORS + SEGMENTERS)
def test_every_gpu_recipe_has_a_cpu_recipe_with_the_same_model(model):
    for domain in ('real', 'sim'):
        assert cpu_recipe(f'configs/{model}_rzdg_{domain}.py').name == \
            f'{model}_rzdg_sim_cpu.py'
    sim = Config.fromfile(f'configs/{model}_rzdg_sim.py')
    cpu = Config.fromfile(f'configs/{model}_rzdg_sim_cpu.py')
    assert cpu.model.type == sim.model.type
    assert cpu.data_root == sim.data_root
    for key in ('loss_cls', 'loss_bbox', 'loss_dir', 'bbox_coder', 'num_classes'):
        for head in ('bbox_head', 'pts_bbox_head', 'decode_head'):
            if head in sim.model and key in sim.model[head]:
                assert cpu.model[head][key] == sim.model[head][key], (head, key)
    if 'custom_imports' in sim:
        assert cpu.custom_imports == sim.custom_imports
    assert cpu.train_cfg.type == 'IterBasedTrainLoop'
    assert cpu.train_dataloader.num_workers <= 2      # 2 cores


def test_release_record_comes_from_the_results_json(tmp_path):
    """tools/publish_model.py --record: float16 weights plus a .json with the run's command,
    seed and metrics from the results file; a missing model entry fails before any write."""
    from tools.publish_model import main
    ckpt = tmp_path / 'iter_2.pth'
    torch.save({'state_dict': {'w': torch.ones(3), 'n': torch.tensor(2)},
                'meta': {'iter': 2}}, ckpt)
    results = tmp_path / 'learning.json'
    run = dict(command='python tools/benchmark_learning.py --seed 5', seed=5, data={'scenes': 2},
               machine='m', commit='abc')
    results.write_text(json.dumps({'models': {'pointpillars': dict(
        config='configs/pointpillars_rzdg_sim_cpu.py', AP3D_moderate={'barrier': 70.0},
        iterations=2, train_minutes=0.1, train_commit='abc', run=run)}}))
    out = tmp_path / 'release' / 'pp.pth'
    with pytest.raises(KeyError, match='smoke'):
        main([str(ckpt), str(out), '--fp16', '--record', str(results), '--model', 'smoke'])
    assert not out.exists()
    main([str(ckpt), str(out), '--fp16', '--record', str(results), '--model', 'pointpillars'])
    record = json.loads(out.with_suffix('.json').read_text())
    assert record['command'] == run['command'] and record['seed'] == 5
    assert record['metrics'] == {'AP3D_moderate': {'barrier': 70.0}}
    weights = torch.load(out, weights_only=True)['state_dict']
    assert weights['w'].dtype == torch.float16 and weights['n'].dtype == torch.int64


def test_anchor_coverage_counts_boxes_without_a_positive_anchor(sim_root):
    """tools/anchor_coverage.py: per-class shares from the config's own anchors and assigner;
    a box the size of the anchor and a few-cm-deep panel of the same length differ as they must."""
    import numpy as np
    from tools.anchor_coverage import coverage, summarize
    from tools.train import build_config, parse_args
    table = np.array([[2.14, 0.0, 0.9], [3.45, np.pi / 2, 0.13], [3.45, -np.pi / 2, 0.1]])
    row = summarize(table, dict(min_pos_iou=0.2, pos_iou_thr=0.35))
    assert row['all']['n'] == 3 and row['all']['below_min_pos_iou'] == pytest.approx(2 / 3)
    assert row['by_length']['2.6-9 m']['below_min_pos_iou'] == 1.0
    assert row['by_yaw']['75-90 deg']['n'] == 2
    cfg = build_config(parse_args(['configs/pointpillars_rzdg_sim_cpu.py', '--data-root',
                                   str(sim_root)]))
    result = coverage(cfg, sim_root, 'train', 10)
    assert set(result) <= {'road_beacon', 'barrier'} and result
    for row in result.values():
        assert row['all']['n'] > 0 and 0 <= row['all']['median_best_iou'] <= 1
