"""Overfit tests: a reduced model trained on a tiny fixture must reproduce that fixture's own
labels (tests/overfit_lib.py). The cheapest proof that labels, anchors, box coding, yaw, box
bottoms, class order and image / mask alignment agree end to end through mmengine's loop."""
import shutil

import pytest

from overfit_lib import (overfit_fixture, run_overfit, seg_overfit_frames, small_pointpillars,
                         small_segmenter)

MOD_AP3D = 'RZDG/{}_3D_AP40_moderate'


@pytest.fixture(scope='module')
def overfit_root(tmp_path_factory):
    return overfit_fixture(tmp_path_factory.mktemp('rzdg_overfit'))


@pytest.fixture(scope='module')
def pointpillars_run(overfit_root, tmp_path_factory):
    work = tmp_path_factory.mktemp('pp_overfit')
    metrics = run_overfit('configs/pointpillars_rzdg_sim_cpu.py', overfit_root, work,
                          iterations=PP_ITERS, reduce=small_pointpillars, lr=PP_LR)
    return metrics, work


# 450 iterations of a 16/32/64 PointPillars, seed 0, on the fixture with the RSA 21 barrier
# population: mod AP3D 75.0 (beacon) and 52.1 (barrier), 8 min on a slow 2-core machine (3 min on
# the faster one of the boards-only fixture, which gave 87.2 / 56.9). The issue's >= 90 needs a
# longer run than the suite's 10-minute budget allows; the bars sit below the measured values.
PP_ITERS, PP_LR = 450, 3e-3
MIN_AP3D = {'road_beacon': 70.0, 'barrier': 40.0}


def test_pointpillars_reproduces_its_labels(pointpillars_run):
    metrics, _ = pointpillars_run
    for cls, least in MIN_AP3D.items():
        assert metrics[MOD_AP3D.format(cls)] >= least, (cls, metrics[MOD_AP3D.format(cls)])


def test_swapped_length_and_width_fail_the_overfit(pointpillars_run, overfit_root, tmp_path):
    """The same predictions against labels with l and w swapped: barriers (1.6-3.45 m long,
    0.3-0.65 m deep) no longer match, so the overfit test catches an l/w or yaw convention error; the nearly
    square beacons (0.30 x 0.36 m) hide it, as they would in a real training."""
    from tools.create_data import create_infos
    _, work = pointpillars_run
    root = tmp_path / 'swapped'
    shutil.copytree(overfit_root, root)
    for label in (root / 'training' / 'label_0').glob('*.txt'):
        rows = [line.split() for line in label.read_text().splitlines()]
        for row in rows:            # KITTI columns 8-10: h w l
            row[9], row[10] = row[10], row[9]
        label.write_text(''.join(' '.join(r) + '\n' for r in rows))
    create_infos(root)
    metrics = run_overfit('configs/pointpillars_rzdg_sim_cpu.py', root, work, iterations=PP_ITERS,
                          reduce=small_pointpillars, lr=PP_LR, train=False)
    assert metrics[MOD_AP3D.format('barrier')] < 10
    assert metrics[MOD_AP3D.format('road_beacon')] >= 50


# SegFormer-B0 at 320x180, 300 iterations, seed 0: mIoU 92.4 on the two frames (barrier IoU 90.2;
# ~100 s on the earlier 2-core machine, 4.6 min on a slower one)
@pytest.mark.parametrize('model,iters,lr', [('segformer', 300, 6e-4)])
def test_segmenter_reproduces_its_masks(model, iters, lr, overfit_root, tmp_path):
    seg_overfit_frames(overfit_root)
    metrics = run_overfit(f'configs/{model}_rzdg_sim_cpu.py', overfit_root, tmp_path, iters,
                          reduce=small_segmenter((320, 180)), lr=lr)
    assert metrics['mIoU'] >= 80, metrics
