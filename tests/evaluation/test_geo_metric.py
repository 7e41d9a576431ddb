"""RZDGGeoMetric: geo P/R/F1 of 3D predictions inside mmengine's evaluation, and its skip path."""
import pickle
import shutil
from pathlib import Path

import pytest
from mmengine.hooks import Hook

import rzdg.openmmlab  # noqa: F401  (registers the metric)
from geo_metric_lib import geo_metric, gt_samples

REPO = Path(__file__).resolve().parents[2]
CONFIG = 'configs/pointpillars_rzdg_sim_cpu.py'
CHECKPOINT = 'checkpoints/pointpillars_rzdg_sim_cpu.pth'


@pytest.mark.parametrize('box_type', ['lidar', 'camera'])
def test_geo_metric_on_ground_truth_equals_run_geoloc(sim_root, box_type):
    """GT boxes through the metric (as LiDAR or camera predictions, at the prediction files'
    precision) give exactly what the pipeline gives from the labels."""
    from rzdg.evaluation.geo_metric import GEO_KEYS
    from rzdg.geo.config import load_geoloc_config
    from rzdg.geo.run import run_geoloc
    metric = geo_metric(sim_root, transform='exact', threshold_m=1.0, all_gt=False)
    metric.process({}, gt_samples(sim_root, box_type=box_type))
    result = metric.evaluate(size=2)
    want = run_geoloc(sim_root, split='val', config=load_geoloc_config(None, transform='exact'),
                      progress=False).results
    assert want['tp'] > 0
    for key in GEO_KEYS:
        if key in ('mean_error_m', 'median_error_m') and box_type == 'lidar':
            # LiDAR -> camera -> 4 decimals: the positions move by < 0.1 mm
            assert result[f'geo/{key}'] == pytest.approx(want[key], abs=1e-4), key
        else:
            assert result[f'geo/{key}'] == want[key], key


def test_geo_metric_paper_transform_is_configurable(sim_root):
    exact = geo_metric(sim_root, transform='exact')
    paper = geo_metric(sim_root, transform='paper_printed')
    for metric in (exact, paper):
        metric.process({}, gt_samples(sim_root))
    f1_exact, f1_paper = exact.evaluate(size=2)['geo/f1'], paper.evaluate(size=2)['geo/f1']
    # the paper's |x| mirrors the objects right of the car: its transform scores lower
    assert f1_exact > f1_paper


def test_geo_metric_skips_a_split_without_geo_truth(sim_root, tmp_path):
    from mmengine.logging import MMLogger
    root = tmp_path / 'no_geo'
    shutil.copytree(sim_root, root)
    shutil.rmtree(root / 'geo_gt')
    metric = geo_metric(root)
    metric.process({}, gt_samples(root))
    log = tmp_path / 'log.txt'
    MMLogger.get_instance('geo_skip_test', log_file=str(log), log_level='INFO')
    assert metric.evaluate(size=2) == {}
    assert 'geo-evaluation skipped' in log.read_text()


class _RawPredictions(Hook):
    """Every box the detector output, before any metric filters it."""

    def __init__(self):
        self.frames = []

    def after_test_iter(self, runner, batch_idx, data_batch=None, outputs=None):
        for sample in outputs:
            self.frames.append((sample.sample_idx,
                                sample.pred_instances_3d.bboxes_3d.tensor[:, :7].numpy().copy()))


def _in_view(root, frame_id, boxes):
    """Per LiDAR box, computed apart from the metrics with the frame's calibration: whether its
    projected corners' 2D box overlaps the image, whether its bottom centre is in EVAL_RANGE."""
    from rzdg.evaluation.valid_boxes import EVAL_RANGE
    from rzdg.structures.frames import lidar_box_corners
    calib, (height, width) = root.calib(frame_id), root.image_size(frame_id)
    corners = lidar_box_corners(boxes).reshape(-1, 3)
    uvw = corners @ calib.lidar_to_image[:3, :3].T + calib.lidar_to_image[:3, 3]
    uv = (uvw[:, :2] / uvw[:, 2:3]).reshape(len(boxes), 8, 2)
    lo, hi = uv.min(axis=1), uv.max(axis=1)
    in_image = (lo[:, 0] < width) & (lo[:, 1] < height) & (hi[:, 0] > 0) & (hi[:, 1] > 0)
    in_range = ((boxes[:, :3] > EVAL_RANGE[:3]) & (boxes[:, :3] < EVAL_RANGE[3:])).all(axis=1)
    return in_image, in_range


def test_trained_detector_metric_equals_geoloc_on_its_files(sim_root, tmp_path):
    """tools/test.py with the committed CPU PointPillars: RZDGGeoMetric's numbers are those of
    `tools/geoloc.py --pred` on the files RZDGKittiMetric wrote, though the detector also put
    boxes outside the image, which neither path keeps."""
    from mmengine.runner import Runner
    from rzdg.format import RZDGRoot, read_label
    from rzdg.evaluation.geo_metric import GEO_KEYS
    from rzdg.geo.run import run_geoloc
    from rzdg.apis import build_test_config
    pred_dir = tmp_path / 'predictions'
    cfg = build_test_config(REPO / CONFIG, REPO / CHECKPOINT, data_root=sim_root,
                            work_dir=tmp_path / 'work', pred_dir=pred_dir)
    cfg.test_dataloader.update(num_workers=0, persistent_workers=False)
    runner = Runner.from_cfg(cfg)
    raw = _RawPredictions()
    runner.register_hook(raw)
    metrics = runner.test()

    want = run_geoloc(sim_root, split='val', source=pred_dir, progress=False).results
    assert want['tp'] + want['fp'] > 0
    for key in GEO_KEYS:
        assert metrics[f'geo/{key}'] == want[key], key

    with open(sim_root / 'rzdg_infos_val.pkl', 'rb') as f:
        frames = [info['frame_id'] for info in pickle.load(f)['data_list']]
    root = RZDGRoot(sim_root)
    outside, kept = 0, 0
    for sample_idx, boxes in raw.frames:
        in_image, in_range = _in_view(root, frames[sample_idx], boxes)
        outside += int((~in_image).sum())
        kept += int((in_image & in_range).sum())
    assert outside > 0        # the detector did predict boxes outside the image
    in_files = sum(len(read_label(p, with_score=True)) for p in pred_dir.glob('*.txt'))
    assert in_files == kept   # and the files (so the metric) hold exactly those in view
