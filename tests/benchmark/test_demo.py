"""``make demo`` end to end on a tiny drive: the committed CPU PointPillars loads through the
safe checkpoint path, detects on sim frames of a seed it was not trained on, and its
predictions are geo-localized."""
import json
from pathlib import Path

from rzdg.benchmark import demo
from rzdg.benchmark.learning import TUNING_SEEDS
from cli_lib import run_tool

CKPT = Path(demo.DEMO_CHECKPOINT)
REPO = Path(__file__).resolve().parents[2]


def test_demo_seed_is_no_shipped_models_training_seed():
    records = sorted((REPO / 'checkpoints').glob('*.json'))
    assert records
    seeds = [demo.training_seed(r) for r in records]       # CKPT.json of each release
    assert None not in seeds and 2026 in seeds
    assert demo.DEMO_SEED not in set(seeds) | set(TUNING_SEEDS)
    # the shipped detector accepts it
    assert demo.seed_problem(CKPT, demo.DEMO_SEED) == (None, None)


def test_demo_refuses_the_detectors_training_seed(tmp_path, capsys):
    seed = demo.training_seed(CKPT)
    assert run_tool('demo', ['--seed', seed, '--out', tmp_path / 'refused']) == 2   # argparse
    assert f'--seed {seed} is the training seed' in capsys.readouterr().err
    assert not (tmp_path / 'refused').exists()
    # without the detector any seed goes: GT boxes and simulated noise only
    out = tmp_path / 'no_detector'
    assert run_tool('demo', ['--seed', seed, '--no-detector', '--out', out, '--scenes', 1,
                             '--frames', 4]) == 0
    rows = json.loads((out / 'table.json').read_text())
    assert rows and {r['boxes'] for r in rows} == {'GT boxes', 'noisy detections'}


def test_demo_checkpoint_is_small_weights_only_and_documented():
    import torch
    assert CKPT.stat().st_size <= 3e6
    state = torch.load(CKPT, map_location='cpu', weights_only=True)   # no pickled objects
    assert set(state) == {'state_dict', 'meta'}
    record = json.loads(CKPT.with_suffix('.json').read_text())
    assert record['command'].startswith('python tools/benchmark_learning.py')
    assert {'AP3D_moderate', 'geo'} <= set(record['metrics'])


def test_demo_prints_detector_rows(tmp_path, capsys):
    assert run_tool('demo', ['--out', tmp_path, '--scenes', 1, '--frames', 12]) == 0
    out = capsys.readouterr().out
    rows = json.loads((tmp_path / 'table.json').read_text())
    detector = [r for r in rows if r['boxes'] == 'pointpillars (trained)']
    assert len(detector) == 6 and 'pointpillars (trained)' in out
    # the detector finds the objects of the drive: some true positives, exact transform
    assert max(r['tp'] for r in detector if r['transform'] == 'exact') > 0
    assert len(list((tmp_path / 'predictions').glob('*.txt'))) == 12


def test_demo_writes_the_wzdx_feeds(tmp_path):
    """The map-user outputs: both WZDx 4.2 feeds, valid, one device per published object."""
    from rzdg.publish.wzdx_spec import device_feed_errors, work_zone_feed_errors
    assert run_tool('demo', ['--out', tmp_path, '--scenes', 1, '--frames', 12,
                             '--no-detector']) == 0
    work = json.loads((tmp_path / demo.WZDX_WORK_ZONES).read_text())
    devices = json.loads((tmp_path / demo.WZDX_DEVICES).read_text())
    assert work_zone_feed_errors(work) == [] and device_feed_errors(devices) == []
    results = json.loads((tmp_path / 'results.json').read_text())
    assert len(devices['features']) == results['num_predictions'] > 0
    assert work['features'] and work['feed_info']['version'] == '4.2'
