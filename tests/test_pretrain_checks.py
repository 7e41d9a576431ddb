"""tools/train.py's checks before mmengine's Runner: a GT-sampler class that the sampler's
filters empty (rzdg/datasets/sampler_check.py)."""
import pickle

import numpy as np
import pytest
from mmengine.config import Config

import rzdg.openmmlab  # noqa: F401  (compat layer: restricted info loading)
from rzdg.datasets.sampler_check import GTSamplerError, check_config_gt_samplers
from rzdg.utils.config import set_data_root

REAL = 'configs/pointpillars_rzdg_real.py'
SAMPLE_GROUPS_KEY = 'train_dataloader.dataset.dataset.pipeline.2.db_sampler'


def _entry(name, index, difficulty, points):
    return {'name': name, 'path': f'kitti_gt_database/000000_{name}_{index}.bin',
            'image_idx': 0, 'gt_idx': index, 'difficulty': difficulty, 'group_id': index,
            'box3d_lidar': np.array([10.0 + 3 * index, 0, -1.95, 0.3, 0.3, 1.0, 0], np.float32),
            'num_points_in_gt': points, 'score': 0.0}


def _small_root(root, barrier_difficulty=-1, beacon_points=12):
    """ImageSets with one train / val frame and a GT database of 3 beacons and 4 barriers
    (each with its point file), the barriers all of ``barrier_difficulty``."""
    (root / 'ImageSets').mkdir(parents=True)
    for split in ('train', 'val'):
        (root / 'ImageSets' / f'{split}.txt').write_text('000000\n')
    db = {'road_beacon': [_entry('road_beacon', i, 0, beacon_points) for i in range(3)],
          'barrier': [_entry('barrier', 3 + i, barrier_difficulty, 20) for i in range(4)]}
    (root / 'kitti_gt_database').mkdir()
    for entry in db['road_beacon'] + db['barrier']:
        np.zeros((entry['num_points_in_gt'], 4), np.float32).tofile(root / entry['path'])
    with open(root / 'rzdg_dbinfos_train.pkl', 'wb') as f:
        pickle.dump(db, f)
    return root


def _real_config(root):
    return set_data_root(Config.fromfile(REAL), str(root))


# ------------------------------------------------------------------ GT sampler
def test_sampler_check_names_the_emptied_class_its_counts_and_the_fixes(tmp_path):
    """The barriers, all of difficulty -1, are dropped by filter_by_difficulty [-1]: mmdet3d's
    own sampler then fails as the message says, and each suggested option fixes it."""
    from mmdet3d.datasets.transforms.dbsampler import DataBaseSampler
    cfg = _real_config(_small_root(tmp_path))
    with pytest.raises(GTSamplerError) as exc:
        check_config_gt_samplers(cfg)
    text = str(exc.value)
    assert "up to 12 'barrier' per frame (4 loaded, 0 after filter_by_difficulty [-1], 0 " \
           'after filter_by_min_points 5)' in text
    assert 'road_beacon' not in text.split('Fix')[0]             # 3 beacons pass the filters
    assert 'need at least one array to stack' in text and 'more scenes or frames' in text
    looser = f'{SAMPLE_GROUPS_KEY}.prepare.filter_by_difficulty=[]'
    no_sampling = f'{SAMPLE_GROUPS_KEY}.sample_groups.barrier=0'
    assert f'--cfg-options {looser}' in text and f'--cfg-options {no_sampling}' in text

    sampler_cfg = cfg.train_dataloader.dataset.dataset.pipeline[2].db_sampler
    no_boxes = np.zeros((0, 7), np.float32)
    with pytest.raises(ValueError, match='need at least one array to stack'):
        DataBaseSampler(**sampler_cfg).sample_all(no_boxes, np.zeros(0, np.int64))
    for option, value in ((looser, []), (no_sampling, 0)):
        fixed = _real_config(tmp_path)
        fixed.merge_from_dict({option.split('=')[0]: value})
        check_config_gt_samplers(fixed)
        sampler = DataBaseSampler(**fixed.train_dataloader.dataset.dataset.pipeline[2].db_sampler)
        assert len(sampler.sample_all(no_boxes, np.zeros(0, np.int64))['gt_labels_3d']) > 0


def test_sampler_check_names_the_min_points_filter_that_empties_a_class(tmp_path):
    cfg = _real_config(_small_root(tmp_path, barrier_difficulty=0, beacon_points=3))
    with pytest.raises(GTSamplerError) as exc:
        check_config_gt_samplers(cfg)
    text = str(exc.value)
    assert "up to 6 'road_beacon' per frame (3 loaded, 3 after filter_by_difficulty [-1], 0 " \
           'after filter_by_min_points 5)' in text
    assert f'{SAMPLE_GROUPS_KEY}.prepare.filter_by_min_points.road_beacon=0' in text
    assert 'KITTI difficulty' not in text            # the difficulty filter emptied nothing
    cfg.merge_from_dict({f'{SAMPLE_GROUPS_KEY}.sample_groups.road_beacon': 0})
    check_config_gt_samplers(cfg)
    (tmp_path / 'rzdg_dbinfos_train.pkl').unlink()
    with pytest.raises(GTSamplerError, match='rzdg_dbinfos_train.pkl: missing GT-database index'):
        check_config_gt_samplers(cfg)


def test_train_stops_on_an_emptied_sampler_class_before_the_runner(tmp_path):
    from tools import train
    root = _small_root(tmp_path / 'data')
    with pytest.raises(SystemExit) as exc:
        train.main([REAL, '--data-root', str(root), '--work-dir', str(tmp_path / 'work')])
    assert str(exc.value.code).startswith("error: the GT sampler (ObjectSample) of the train "
                                          "pipeline samples up to 12 'barrier'")
    assert not (tmp_path / 'work').exists()
