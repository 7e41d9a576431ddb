"""Geo-localization on every sweep: frame selection, the tracker's frame counts at the sweep rate,
the sweep infos and the test config that writes a detector's boxes for them."""
import json
import pickle

import pytest

from rzdg.datasets.scenes import scene_key_frames, split_sweeps, sweeps_per_key_frame
from rzdg.format import RZDGRoot
from rzdg.geo.config import at_sweep_rate, load_geoloc_config
from rzdg.geo.run import BoxSource, run_geoloc
from rzdg.sim.synth import SynthConfig, write_synthetic_dataset


@pytest.fixture(scope='module')
def drives(tmp_path_factory):
    """Two noise-free synthetic drives, a key frame every 3rd frame (train, val)."""
    root = tmp_path_factory.mktemp('sweeps') / 'synth'
    write_synthetic_dataset(root, SynthConfig(num_scenes=2, frames_per_scene=12, key_every=3,
                                              frame_dt_s=0.1, splits=('train', 'val'), seed=9))
    return root


def test_at_sweep_rate_scales_the_frame_counts_only():
    cfg = load_geoloc_config()
    assert at_sweep_rate(cfg, 1) is cfg
    fast = at_sweep_rate(cfg, 4)
    for cls, c in cfg['tracker']['classes'].items():
        f = fast['tracker']['classes'][cls]
        assert (f['min_hits'], f['max_age']) == (4 * c['min_hits'], 4 * c['max_age'])
        assert f['gate'] == c['gate'] and f['nms_iou'] == c['nms_iou']
    assert fast['confidence'] == cfg['confidence'] and fast['tracker']['kf'] == cfg['tracker']['kf']
    assert cfg['tracker']['classes']['barrier']['min_hits'] == 2     # the original untouched
    bare = dict(cfg, tracker=dict(cfg['tracker'], classes=None))
    assert at_sweep_rate(bare, 3)['tracker']['classes'] == {'default': dict(min_hits=3,
                                                                            max_age=3)}
    with pytest.raises(ValueError, match='>= 1'):
        at_sweep_rate(cfg, 0)


def test_sweeps_of_a_split_and_their_rate(drives):
    root = RZDGRoot(drives)
    val_keys = root.split('val')
    sweeps = split_sweeps(root, 'val')
    (scene,) = {root.scene_of(f) for f in sweeps}
    assert sweeps == root.scenes()[scene].frame_ids and len(sweeps) == 3 * len(val_keys)
    assert set(val_keys) < set(sweeps)
    assert sweeps_per_key_frame(root, scene, val_keys) == 1
    assert sweeps_per_key_frame(root, scene, sweeps) == 3
    with pytest.raises(ValueError, match='needs predictions'):
        scene_key_frames(root, 'val', sweeps=True)
    # a sweep without a prediction is left out, as a key frame without one is
    detections = {f: [] for f in sweeps[:-1]}
    assert scene_key_frames(root, 'val', detections=detections, sweeps=True) == {
        scene: sweeps[:-1]}
    assert scene_key_frames(root, 'val', detections=detections) == {scene: val_keys}


def test_empty_sweeps_track_as_key_frames_over_the_same_time(drives):
    """The key frames' boxes with empty sweeps between them: the same objects at the same
    places as the key frames alone with min_hits scaled by the rate (max_age, scaled too,
    spans the same time), and the sweeps counted as frames in view (visibility)."""
    root = RZDGRoot(drives)
    keys = {f: root.labels(f) for f in root.split('val')}
    every = {f: keys.get(f, []) for f in split_sweeps(root, 'val')}
    cfg = load_geoloc_config()
    cfg['confidence']['min_confidence'] = {c: 0.0 for c in cfg['confidence']['min_confidence']}
    swept = run_geoloc(drives, 'val', BoxSource.in_memory(every), cfg, sweeps=True,
                       progress=False).results
    slow = json.loads(json.dumps(cfg))
    for c in slow['tracker']['classes'].values():
        c['min_hits'] *= 3
    keyed = run_geoloc(drives, 'val', BoxSource.in_memory(keys), slow, progress=False).results
    assert swept['settings']['sweeps'] and swept['settings']['sweeps_per_key_frame'] == [3]
    assert swept['num_frames'] == 3 * keyed['num_frames']
    assert keyed['tp'] > 5 and swept['tp'] == keyed['tp'] and swept['fp'] == keyed['fp']
    place = sorted((o['class'], round(o['lat_deg'], 9), round(o['lon_deg'], 9))
                   for o in keyed['objects'])
    assert sorted((o['class'], round(o['lat_deg'], 9), round(o['lon_deg'], 9))
                  for o in swept['objects']) == place
    # detected in a third of the frames it was in view: visibility about 1/3 of the key run's
    vis = {round(o['lat_deg'], 9): o['visibility'] for o in keyed['objects']}
    ratios = [o['visibility'] / vis[round(o['lat_deg'], 9)] for o in swept['objects']]
    assert max(ratios) < 0.5


def test_sweep_infos_hold_every_frame_of_the_split_scenes(tmp_path):
    from rzdg.apis import create_sweep_infos
    from rzdg.sim import generate_dataset
    generate_dataset(tmp_path, preset='small', scenes=2, frames=4, key_every=2, seed=21,
                     progress=False, image_size=(320, 180), lidar_beams=16,
                     lidar_columns=256)
    root = RZDGRoot(tmp_path)
    path = create_sweep_infos(tmp_path, ('val',))['val']
    assert path.name == 'rzdg_infos_val_sweeps.pkl'
    infos = pickle.loads(path.read_bytes())['data_list']
    assert [i['frame_id'] for i in infos] == split_sweeps(root, 'val')
    labelled = {i['frame_id'] for i in infos if i['instances']}
    assert labelled and labelled <= set(root.split('val')) and len(infos) == 2 * len(
        root.split('val'))


def test_format_only_test_config_on_other_infos(sim_root):
    from rzdg.apis import build_test_config
    cfg = build_test_config('configs/pointpillars_rzdg_sim_cpu.py', 'x.pth', pred_dir='preds',
                            data_root=str(sim_root), ann_file='rzdg_infos_val_sweeps.pkl',
                            format_only=True)
    (metric,) = cfg.test_evaluator
    assert metric['type'] == 'RZDGKittiMetric' and metric['format_only']
    assert metric['pred_dir'] == 'preds'
    assert metric['ann_file'].endswith('rzdg_infos_val_sweeps.pkl')
    dataset = cfg.test_dataloader.dataset
    while 'dataset' in dataset:
        dataset = dataset['dataset']
    assert dataset['ann_file'] == 'rzdg_infos_val_sweeps.pkl'
    with pytest.raises(ValueError, match='RZDGKittiMetric'):
        build_test_config('configs/segformer_rzdg_sim_cpu.py', 'x.pth', format_only=True)


def test_learning_benchmark_geo_test_arguments(sim_root, tmp_path, monkeypatch):
    import shutil
    from rzdg.benchmark import learning as lb
    root = tmp_path / 'data'
    shutil.copytree(sim_root, root)
    monkeypatch.setitem(lb.MODELS['pointpillars'], 'geo_sweeps', False)
    assert lb.geo_test_args('pointpillars', root) == []
    assert not (root / 'rzdg_infos_val_sweeps.pkl').exists()
    monkeypatch.setitem(lb.MODELS['pointpillars'], 'geo_sweeps', True)
    assert lb.geo_test_args('pointpillars', root) == [
        '--ann-file', 'rzdg_infos_val_sweeps.pkl', '--format-only']
    assert (root / 'rzdg_infos_val_sweeps.pkl').is_file()
