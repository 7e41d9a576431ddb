"""Overfit tests: a reduced model trained on a tiny fixture must reproduce that fixture's own
labels (tests/overfit_lib.py). The cheapest proof that labels, anchors, box coding, yaw, box
bottoms, class order and image / mask alignment agree end to end through mmengine's loop."""
import shutil

import pytest

from overfit_lib import run_overfit, small_pointpillars

MOD_AP3D = 'RZDG/{}_3D_AP40_moderate'


@pytest.fixture(scope='module')
def pointpillars_run(overfit_root, tmp_path_factory):
    work = tmp_path_factory.mktemp('pp_overfit')
    metrics = run_overfit('configs/pointpillars_rzdg_sim_cpu.py', overfit_root, work,
                          iterations=PP_ITERS, reduce=small_pointpillars, lr=PP_LR,
                          decay_at=PP_DECAY_AT)
    return metrics, work


# 450 iterations of a 16/32/64 PointPillars at batch 1, lr 3e-3 dropped 10x at 75 %, seed 0,
# on the fixture with the RSA 21 barrier population: mod AP3D 30.0 (beacon) / 49.1 (barrier),
# 5 min on this project's slow 2-core machine. Short runs of this size are chaotic: float
# rounding alone (mmdet3d's PillarFeatureNet vs FlatBNPillarFeatureNet, equal to 1e-9 in
# float64) or a constant learning rate moved them between 18-75 (beacon) and 12-52 (barrier).
# So the bars only separate "learns its labels" from a broken convention, which scores ~0
# (the swapped-l/w test below); the issue's >= 90 is not reached within the suite's budget.
PP_ITERS, PP_LR, PP_DECAY_AT = 450, 3e-3, 0.75
MIN_AP3D = {'road_beacon': 5.0, 'barrier': 15.0}


def test_pointpillars_reproduces_its_labels(pointpillars_run):
    metrics, _ = pointpillars_run
    for cls, least in MIN_AP3D.items():
        assert metrics[MOD_AP3D.format(cls)] >= least, (cls, metrics[MOD_AP3D.format(cls)])


def test_swapped_length_and_width_fail_the_overfit(pointpillars_run, overfit_root, tmp_path):
    """The same predictions against labels with l and w swapped: barriers (1.6-3.45 m long,
    0.3-0.65 m deep) no longer match, so the overfit test catches an l/w or yaw convention
    error; the nearly square beacons (0.30 x 0.36 m) hide it, as they would in a real training."""
    from tools.create_data import create_infos
    original, work = pointpillars_run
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
    barrier, beacon = (MOD_AP3D.format(c) for c in ('barrier', 'road_beacon'))
    assert metrics[barrier] < min(5.0, 0.2 * original[barrier]), (metrics[barrier], original)
    assert metrics[beacon] >= 0.5 * original[beacon], (metrics[beacon], original)
