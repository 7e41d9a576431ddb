"""``make demo`` end to end on a tiny drive: the committed CPU PointPillars loads through the
safe checkpoint path, detects on fresh sim frames, and its predictions are geo-localized."""
import json
from pathlib import Path

from tools import demo

CKPT = Path(demo.DEMO_CHECKPOINT)


def test_demo_checkpoint_is_small_weights_only_and_documented():
    import torch
    assert CKPT.stat().st_size <= 3e6
    state = torch.load(CKPT, map_location='cpu', weights_only=True)   # no pickled objects
    assert set(state) == {'state_dict', 'meta'}
    record = json.loads(CKPT.with_suffix('.json').read_text())
    assert record['command'].startswith('python tools/benchmark_learning.py')
    assert {'AP3D_moderate', 'geo'} <= set(record['metrics'])


def test_demo_prints_detector_rows(tmp_path, capsys):
    assert demo.main(['--out', str(tmp_path), '--scenes', '1', '--frames', '12']) == 0
    out = capsys.readouterr().out
    rows = json.loads((tmp_path / 'table.json').read_text())
    detector = [r for r in rows if r['boxes'] == 'pointpillars (trained)']
    assert len(detector) == 6 and 'pointpillars (trained)' in out
    # the detector finds the objects of the drive: some true positives, exact transform
    assert max(r['tp'] for r in detector if r['transform'] == 'exact') > 0
    assert len(list((tmp_path / 'predictions').glob('*.txt'))) == 12
