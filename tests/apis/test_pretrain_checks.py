"""tools/train.py's checks before mmengine's Runner: a GT-sampler class that the sampler's
filters empty (rzdg/datasets/sampler_check.py) and, on CPU, a training step whose batch would
not fit in the available memory (rzdg/utils/memory_check.py, rzdg/utils/step_cost.py)."""
import json
import pickle

import numpy as np
import pytest
import torch
from mmengine.config import Config

import rzdg.openmmlab  # noqa: F401  (compat layer: restricted info loading)
from rzdg.datasets.sampler_check import GTSamplerError, check_config_gt_samplers
from rzdg.utils import memory_check
from rzdg.utils.config import set_data_root
from rzdg.utils.memory_check import MemoryCheckError, StepCost, check_memory

REAL = 'configs/pointpillars_rzdg_real.py'
SAMPLE_GROUPS_KEY = 'train_dataloader.dataset.dataset.pipeline.2.db_sampler'
needs_cpu_only = pytest.mark.skipif(torch.cuda.is_available(),
                                    reason='the memory check runs only without CUDA')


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


def test_train_stops_on_an_emptied_sampler_class_before_the_runner(tmp_path, monkeypatch):
    from cli_lib import run_tool
    root = _small_root(tmp_path / 'data')
    monkeypatch.setattr(memory_check, 'measure_step_cost', _must_not_measure)
    code = run_tool('train', [REAL, '--data-root', root, '--work-dir', tmp_path / 'work'])
    assert str(code).startswith("error: the GT sampler (ObjectSample) of the train "
                                "pipeline samples up to 12 'barrier'")
    assert not (tmp_path / 'work').exists()


# ------------------------------------------------------------------ memory
# the pointpillars_rzdg_sim.py rows of benchmarks/results/cpu_step.json, rounded
SIM_ROWS = [{'batch': 1, 'peak_rss_gib': 2.4, 's_per_iter': 5.6},
            {'batch': 2, 'peak_rss_gib': 3.9, 's_per_iter': 11.2}]


def _must_not_measure(cfg):
    raise AssertionError('the memory check measured a step it should not have measured')


def test_available_memory_reads_meminfo_and_the_override(tmp_path, monkeypatch):
    meminfo = tmp_path / 'meminfo'
    meminfo.write_text('MemTotal:       24576000 kB\nMemFree:  1000 kB\n'
                       'MemAvailable:   22020096 kB\n')
    monkeypatch.delenv(memory_check.MEM_AVAILABLE_ENV, raising=False)
    assert memory_check.available_memory_gib(meminfo) == pytest.approx(21.0)
    monkeypatch.setenv(memory_check.MEM_AVAILABLE_ENV, '0.1')
    assert memory_check.available_memory_gib(meminfo) == 0.1


def test_step_cost_is_the_same_line_from_cpu_step_rows_or_one_measured_step(tmp_path):
    step_file = tmp_path / 'cpu_step.json'
    step_file.write_text(json.dumps({'pointpillars_rzdg_sim.py': {
        'machine': 'x86_64, 2 cores, 24 GiB', 'rows': SIM_ROWS}}))
    from_rows = memory_check.cost_from_step_file('configs/pointpillars_rzdg_sim.py', step_file)
    assert memory_check.cost_from_step_file(REAL, step_file) is None
    from_step = memory_check.cost_from_measurement(
        {'batch': 1, 'peak_rss_gib': 2.4, 'base_rss_gib': 0.9, 's_per_iter': 5.6})
    for cost in (from_rows, from_step):
        assert cost.peak_gib(24) == pytest.approx(0.9 + 24 * 1.5)
        assert cost.s_per_iter(24) == pytest.approx(24 * 5.6)
        assert cost.largest_batch(21.0) == 13 and cost.largest_batch(2.0) == 0
    assert 'batch 1, 2 measured on x86_64, 2 cores, 24 GiB' in from_rows.source
    assert '0.9 GiB + 1.50 GiB per sample' in from_step.source


def test_memory_check_names_estimate_memory_largest_batch_and_cpu_recipe():
    cfg = Config.fromfile(REAL)
    cost = StepCost(0.9, 1.5, 0.0, 5.6, 'measured')
    with pytest.raises(MemoryCheckError) as exc:
        check_memory(cfg, REAL, cost, available_gib=21.0)
    text = str(exc.value)
    assert f'a training step of {REAL} at batch 24 needs about 36.9 GiB (measured; its 4 loader ' \
           'workers come on top)' in text
    assert 'this machine has 21.0 GiB available' in text and 'exit 137' in text
    assert 'The largest batch that fits is 13 (--cfg-options train_dataloader.batch_size=13)' \
        in text
    assert 'the CPU recipe to use is configs/pointpillars_rzdg_sim_cpu.py' in text
    assert '--force trains anyway' in text
    with pytest.raises(MemoryCheckError, match=r'Not even batch 1 fits \(2.4 GiB\)'):
        check_memory(cfg, REAL, cost, available_gib=1.0)
    fits = check_memory(cfg, REAL, cost, available_gib=40.0)
    assert 'needs about 36.9 GiB' in fits and '40.0 GiB available' in fits
    assert 'Expected time: about 134.4 s per iteration' in fits


class _RunnerReached(Exception):
    """Raised by the stand-in Runner: tools/train.py got past its checks."""


class _StubRunner:
    @staticmethod
    def from_cfg(cfg):
        raise _RunnerReached(cfg.train_dataloader.batch_size)


@needs_cpu_only
def test_train_stops_when_the_step_does_not_fit_and_proceeds_when_it_does(
        tmp_path, monkeypatch, capsys):
    """An injected batch-1 measurement (the measuring itself: the test below) against a faked
    MemAvailable: 0.1 GiB stops before the Runner, 1000 GiB reaches it, --force skips."""
    import rzdg.apis.train
    from cli_lib import run_tool
    root = _small_root(tmp_path / 'data', barrier_difficulty=0)
    measured = []
    monkeypatch.setattr(memory_check, 'measure_step_cost',
                        lambda cfg: measured.append(cfg) or StepCost(0.5, 0.25, 0.0, 2.0, 'x'))
    monkeypatch.setattr(rzdg.apis.train, 'Runner', _StubRunner)
    argv = [REAL, '--data-root', str(root), '--work-dir', str(tmp_path / 'work')]
    monkeypatch.setenv(memory_check.MEM_AVAILABLE_ENV, '0.1')
    code = run_tool('train', argv)
    assert str(code).startswith(f'error: a training step of {REAL} at batch 24 needs '
                                'about 6.5 GiB')
    assert 'this machine has 0.1 GiB available' in code
    assert len(measured) == 1 and measured[0].data_root == f'{root}/'
    assert not (tmp_path / 'work').exists()

    monkeypatch.setenv(memory_check.MEM_AVAILABLE_ENV, '1000')
    with pytest.raises(_RunnerReached):
        run_tool('train', argv)
    out = capsys.readouterr().out
    assert 'memory check: a training step' in out and 'about 48.0 s per iteration' in out

    monkeypatch.setenv(memory_check.MEM_AVAILABLE_ENV, '0.1')
    with pytest.raises(_RunnerReached):
        run_tool('train', argv + ['--force'])
    assert len(measured) == 2 and 'memory check: skipped (--force)' in capsys.readouterr().out


@needs_cpu_only
def test_train_uses_cpu_step_json_when_it_has_the_config(tmp_path, monkeypatch):
    from cli_lib import run_tool
    root = _small_root(tmp_path / 'data', barrier_difficulty=0)
    monkeypatch.setattr(memory_check, 'measure_step_cost', _must_not_measure)
    monkeypatch.setenv(memory_check.MEM_AVAILABLE_ENV, '0.1')
    code = run_tool('train', ['configs/pointpillars_rzdg_sim.py', '--data-root', root])
    assert 'cpu_step.json: batch 1, 2 measured on' in code
    assert 'the CPU recipe to use is configs/pointpillars_rzdg_sim_cpu.py' in code


def test_one_measured_step_of_a_small_config_fits_a_large_but_not_a_tiny_memory(sim_root):
    """The one real measurement of the suite: a batch-2 step of the CPU PointPillars on the
    fixture's grid, in a child process."""
    from cfg_fixture import retarget, shrink_lidar_grid
    from rzdg.apis import build_train_config
    config = 'configs/pointpillars_rzdg_sim_cpu.py'
    cfg = shrink_lidar_grid(retarget(build_train_config(config), str(sim_root)))
    cfg.train_dataloader.update(num_workers=2, batch_size=2)
    before = cfg.to_dict()
    cost = memory_check.measure_step_cost(cfg)
    assert cfg.to_dict() == before          # the child's changes (work dir, workers) stay there
    assert 0.2 < cost.base_gib < cost.peak_gib(1) < 8 and cost.s_per_iter(1) > 0
    assert cost.peak_gib(4) - cost.peak_gib(1) == pytest.approx(3 * cost.per_sample_gib)
    with pytest.raises(MemoryCheckError, match='Not even batch 1 fits'):
        check_memory(cfg, config, cost, available_gib=0.1)
    fits = check_memory(cfg, config, cost, available_gib=1000.0)
    assert 'the first step at batch 2 measured in a child process' in fits
    assert 'Expected time: at most' in fits      # the first step pays one-time set-up


def test_a_failing_measurement_names_the_exit_and_the_child_s_error(tmp_path):
    from rzdg.utils.step_cost import StepMeasurementError
    from rzdg.apis import build_train_config
    cfg = build_train_config('configs/pointpillars_rzdg_sim_cpu.py',
                             data_root=tmp_path)          # no info files there
    with pytest.raises(StepMeasurementError) as exc:
        memory_check.measure_step_cost(cfg)
    assert 'measuring a training step at batch 2 failed (exit 1' in str(exc.value)
    text = str(exc.value)
    assert 'No such file or directory' in text and 'rzdg_dbinfos_train.pkl' in text
