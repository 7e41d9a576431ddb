"""RZDGGeoMetric: geo P/R/F1 of 3D predictions inside mmengine's evaluation, and its skip path."""
import pickle
import shutil

import pytest
import torch

import rzdg.openmmlab  # noqa: F401  (registers the metric)


def _samples(sim_root, split='val', box_type='lidar'):
    """The split's ground-truth boxes dressed up as a detector's predictions."""
    from mmdet3d.structures import CameraInstance3DBoxes, LiDARInstance3DBoxes
    with open(sim_root / f'rzdg_infos_{split}.pkl', 'rb') as f:
        infos = pickle.load(f)['data_list']
    samples = []
    for idx, info in enumerate(infos):
        inst = [i for i in info['instances'] if i['bbox_label_3d'] >= 0]
        if box_type == 'lidar':
            boxes = LiDARInstance3DBoxes(torch.tensor([i['bbox_3d_lidar'] for i in inst]))
        else:
            boxes = CameraInstance3DBoxes(torch.tensor([i['bbox_3d'] for i in inst]))
        samples.append(dict(sample_idx=idx, pred_instances_3d=dict(
            bboxes_3d=boxes, scores_3d=torch.full((len(inst),), 0.9),
            labels_3d=torch.tensor([i['bbox_label_3d'] for i in inst]))))
    return samples


def _metric(root, **kwargs):
    from mmdet3d.registry import METRICS
    metric = METRICS.build(dict(type='RZDGGeoMetric', data_root=str(root),
                                ann_file=str(root / 'rzdg_infos_val.pkl'), **kwargs))
    metric.dataset_meta = dict(classes=('road_beacon', 'barrier'))
    return metric


@pytest.mark.parametrize('box_type', ['lidar', 'camera'])
def test_geo_metric_on_ground_truth_equals_run_geoloc(sim_root, tmp_path, box_type):
    """GT boxes through the metric (as LiDAR or camera predictions, written and read back as
    KITTI files) give exactly what the pipeline gives from the labels."""
    from rzdg.evaluation.geo_metric import GEO_KEYS
    from rzdg.geo.pipeline import run_geoloc
    metric = _metric(sim_root, transform='exact', threshold_m=1.0, all_gt=False,
                     pred_dir=str(tmp_path / 'pred'))
    metric.process({}, _samples(sim_root, box_type=box_type))
    result = metric.evaluate(size=2)
    want = run_geoloc(sim_root, split='val', boxes='gt', transform='exact', progress=False)
    assert want['tp'] > 0
    for key in GEO_KEYS:
        if key in ('mean_error_m', 'median_error_m') and box_type == 'lidar':
            # LiDAR -> camera -> 4 decimals: the positions move by < 0.1 mm
            assert result[f'geo/{key}'] == pytest.approx(want[key], abs=1e-4), key
        else:
            assert result[f'geo/{key}'] == want[key], key
    assert len(list((tmp_path / 'pred').glob('*.txt'))) == 2


def test_geo_metric_paper_transform_is_configurable(sim_root):
    exact = _metric(sim_root, transform='exact')
    paper = _metric(sim_root, transform='paper')
    for metric in (exact, paper):
        metric.process({}, _samples(sim_root))
    f1_exact, f1_paper = exact.evaluate(size=2)['geo/f1'], paper.evaluate(size=2)['geo/f1']
    # the paper's |x| mirrors the objects right of the car: its transform scores lower
    assert f1_exact > f1_paper


def test_geo_metric_skips_a_split_without_geo_truth(sim_root, tmp_path):
    from mmengine.logging import MMLogger
    root = tmp_path / 'no_geo'
    shutil.copytree(sim_root, root)
    shutil.rmtree(root / 'geo_gt')
    metric = _metric(root)
    metric.process({}, _samples(root))
    log = tmp_path / 'log.txt'
    MMLogger.get_instance('geo_skip_test', log_file=str(log), log_level='INFO')
    assert metric.evaluate(size=2) == {}
    assert 'geo-evaluation skipped' in log.read_text()
